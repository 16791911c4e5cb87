//! Exact zero-order-hold discretisation of `x' = A x + b u` (input held over each sample).

use nalgebra::allocator::Allocator;
use nalgebra::{DefaultAllocator, DimMin, DimName, DimNameAdd, DimNameSum, OMatrix, OVector, U1};

/// `(Phi, Gamma)` with `x(k+1) = Phi x(k) + Gamma u(k)`, from one matrix exponential of the
/// augmented matrix: `exp([[A, b], [0, 0]] T) = [[Phi, Gamma], [0, 1]]`, i.e.
/// `Phi = e^{A T}` and `Gamma = int_0^T e^{A s} ds b`, exact for any `A` (singular included,
/// e.g. integrators). The caller checks that the result is finite.
pub fn zoh<N>(
    a: &OMatrix<f64, N, N>,
    b: &OVector<f64, N>,
    ts_secs: f64,
) -> (OMatrix<f64, N, N>, OVector<f64, N>)
where
    N: DimName + DimNameAdd<U1>,
    DimNameSum<N, U1>: DimMin<DimNameSum<N, U1>, Output = DimNameSum<N, U1>>,
    DefaultAllocator: Allocator<N, N>
        + Allocator<N>
        + Allocator<DimNameSum<N, U1>, DimNameSum<N, U1>>
        + Allocator<DimNameSum<N, U1>>,
{
    let n = N::name();
    let mut m = OMatrix::<f64, DimNameSum<N, U1>, DimNameSum<N, U1>>::zeros();
    m.generic_view_mut((0, 0), (n, n)).copy_from(&(a * ts_secs));
    m.generic_view_mut((0, n.value()), (n, U1::name()))
        .copy_from(&(b * ts_secs));
    let e = m.exp();
    (
        e.generic_view((0, 0), (n, n)).into_owned(),
        e.generic_view((0, n.value()), (n, U1::name())).into_owned(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix1, Matrix2, Vector1, Vector2};

    /// `tau x' = -x + K u`: `a = e^{-T/tau}`, `gamma = K (1 - a)`.
    #[test]
    fn first_order_lag_matches_the_closed_form() {
        let (tau, k) = (0.35, 2.5);
        for ts in [0.001, 0.01, 0.1, 1.0] {
            let (phi, gamma) = zoh(&Matrix1::new(-1.0 / tau), &Vector1::new(k / tau), ts);
            let a = (-ts / tau).exp();
            assert!((phi[0] - a).abs() < 1e-14, "T = {ts}: {} vs {a}", phi[0]);
            assert!((gamma[0] - k * (1.0 - a)).abs() < 1e-13, "T = {ts}");
        }
    }

    /// Double integrator `p'' = u`: `Phi = [[1, T], [0, 1]]`, `Gamma = [T^2/2, T]`.
    #[test]
    fn double_integrator_matches_the_closed_form() {
        let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let b = Vector2::new(0.0, 1.0);
        for ts in [0.01, 0.5, 2.0] {
            let (phi, gamma) = zoh(&a, &b, ts);
            let want_phi = Matrix2::new(1.0, ts, 0.0, 1.0);
            let want_gamma = Vector2::new(ts * ts / 2.0, ts);
            assert!(
                (phi - want_phi).norm() < 1e-14 * (1.0 + ts),
                "T = {ts}: {phi}"
            );
            assert!(
                (gamma - want_gamma).norm() < 1e-14 * (1.0 + ts * ts),
                "T = {ts}"
            );
        }
    }
}
