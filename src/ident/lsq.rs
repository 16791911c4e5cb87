//! Least squares by Householder QR (never the normal equations, which square the condition
//! number): `min ||y - Phi theta||` with `Phi = Q R`, `theta = R^-1 Q^T y`, residual sum of
//! squares from the trailing part of `Q^T y`, covariance `V (R^T R)^-1`.
//!
//! Single fits use [`solve_pivoted`], a column-pivoted QR `Phi P = Q R`: the pivoting moves
//! (numerically) dependent columns to the end, where their tiny `|R_jj|` reveal the rank
//! deficiency and name the culprit column. [`solve`] keeps the columns in order; the ARX
//! order grid needs that, as its candidates are leading column subsets of one factor.

use nalgebra::{ColPivQR, DMatrix, DVector, Dyn, PermutationSequence, QR};

/// The solution of one least-squares problem.
#[derive(Clone, Debug)]
pub(crate) struct LsSolution {
    pub theta: DVector<f64>,
    /// Residual sum of squares `||y - Phi theta||^2`.
    pub rss: f64,
    /// `P R^-1` (d x d; upper triangular `R^-1` when unpivoted), for the covariance
    /// `V (P R^-1) (P R^-1)^T`.
    pub r_inv: DMatrix<f64>,
    /// Smallest over largest |R_jj|, a cheap conditioning indicator.
    pub diag_ratio: f64,
}

/// Why a least-squares problem has no unique solution.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum LsFailure {
    /// Column `usize` (0-based) is, numerically, a combination of the earlier ones.
    RankDeficient(usize),
}

/// Solves `min ||y - phi theta||`. `n_rows_for_tol` is the row count of the original problem
/// (the compressed problems of the order grid have fewer rows but the same conditioning);
/// the rank tolerance is `max(N, d) eps max|R_jj|`, as in LAPACK-style rank decisions.
pub(crate) fn solve(
    phi: DMatrix<f64>,
    mut y: DVector<f64>,
    n_rows_for_tol: usize,
) -> Result<LsSolution, LsFailure> {
    check_shape(&phi, &y)?;
    let qr = QR::new(phi);
    qr.q_tr_mul(&mut y);
    from_factor(qr.r(), y, None, n_rows_for_tol)
}

/// [`solve`] by column-pivoted QR. The rank tolerance is the same; a rank deficiency names
/// the original index of the first pivot column whose `|R_jj|` is below it, i.e. a column that
/// is numerically a combination of the columns chosen before it.
pub(crate) fn solve_pivoted(
    phi: DMatrix<f64>,
    mut y: DVector<f64>,
    n_rows_for_tol: usize,
) -> Result<LsSolution, LsFailure> {
    check_shape(&phi, &y)?;
    let qr = ColPivQR::new(phi);
    qr.q_tr_mul(&mut y);
    from_factor(qr.r(), y, Some(qr.p()), n_rows_for_tol)
}

fn check_shape(phi: &DMatrix<f64>, y: &DVector<f64>) -> Result<(), LsFailure> {
    let d = phi.ncols();
    if phi.nrows() < d || y.len() != phi.nrows() {
        return Err(LsFailure::RankDeficient(phi.nrows().min(d)));
    }
    Ok(())
}

/// The solution from `R` and `Q^T y` of `Phi P = Q R` (`p = None`: no pivoting).
fn from_factor(
    r: DMatrix<f64>,
    y: DVector<f64>,
    p: Option<&PermutationSequence<Dyn>>,
    n_rows_for_tol: usize,
) -> Result<LsSolution, LsFailure> {
    let d = r.ncols();
    // order[j]: the original column at pivot position j.
    let mut order = DMatrix::from_fn(1, d, |_, j| j);
    if let Some(p) = p {
        p.permute_columns(&mut order);
    }
    let diag: Vec<f64> = (0..d).map(|j| r[(j, j)].abs()).collect();
    let max = diag.iter().copied().fold(0.0, f64::max);
    let tol = n_rows_for_tol.max(d) as f64 * f64::EPSILON * max;
    // Not above the tolerance, NaN included.
    let tiny = |x: &f64| x.partial_cmp(&tol) != Some(std::cmp::Ordering::Greater);
    if let Some(j) = diag.iter().position(tiny) {
        return Err(LsFailure::RankDeficient(order[j]));
    }
    let first = order.get(0).copied().unwrap_or(0);
    let r = r.view((0, 0), (d, d)).into_owned();
    let qty = y.rows(0, d).into_owned();
    let mut theta = r
        .solve_upper_triangular(&qty)
        .ok_or(LsFailure::RankDeficient(first))?;
    let mut r_inv = r
        .solve_upper_triangular(&DMatrix::identity(d, d))
        .ok_or(LsFailure::RankDeficient(first))?;
    if let Some(p) = p {
        // theta = P z and P R^-1: undo the column swaps on the rows, last swap first.
        p.inv_permute_rows(&mut theta);
        p.inv_permute_rows(&mut r_inv);
    }
    let rss = y.rows(d, y.len() - d).norm_squared();
    let min = diag.iter().copied().fold(f64::INFINITY, f64::min);
    Ok(LsSolution {
        theta,
        rss,
        r_inv,
        diag_ratio: if max > 0.0 { min / max } else { 0.0 },
    })
}

impl LsSolution {
    /// `V (R^T R)^-1 = V R^-1 R^-T`.
    pub fn covariance(&self, v: f64) -> DMatrix<f64> {
        &self.r_inv * self.r_inv.transpose() * v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An overdetermined system with a known exact solution plus an orthogonal residual.
    fn known_problem() -> (DMatrix<f64>, DVector<f64>, Vec<f64>) {
        let phi = DMatrix::from_fn(12, 3, |i, j| {
            let t = i as f64;
            [1.0, t, (0.7 * t).sin() * 40.0][j]
        });
        let theta = vec![0.5, -2.0, 0.03];
        let y = &phi * DVector::from_vec(theta.clone());
        (phi, y, theta)
    }

    #[test]
    fn pivoted_and_plain_qr_give_the_same_fit_and_covariance() {
        let (phi, mut y, theta) = known_problem();
        y[4] += 0.1;
        let a = solve(phi.clone(), y.clone(), 12).unwrap();
        let b = solve_pivoted(phi.clone(), y.clone(), 12).unwrap();
        for (k, t) in theta.iter().enumerate() {
            assert!((a.theta[k] - b.theta[k]).abs() < 1e-12 * (1.0 + t.abs()));
        }
        assert!((a.rss - b.rss).abs() < 1e-12);
        let (ca, cb) = (a.covariance(1.0), b.covariance(1.0));
        // Independent reference: (Phi^T Phi)^-1.
        let inv = (phi.transpose() * &phi).try_inverse().unwrap();
        assert!((&ca - &inv).norm() < 1e-9 * inv.norm());
        assert!((&cb - &inv).norm() < 1e-9 * inv.norm());
        // Exact data: zero residual and the true parameters.
        let (phi, y, theta) = known_problem();
        let s = solve_pivoted(phi, y, 12).unwrap();
        assert!(s.rss < 1e-20);
        assert!(theta
            .iter()
            .zip(s.theta.iter())
            .all(|(t, s)| (t - s).abs() < 1e-12));
    }

    /// A regressor with a constant column twice (e.g. a constant input next to an offset)
    /// is rank deficient; the pivoted QR says so and names one of the two columns.
    #[test]
    fn rank_deficient_regressor_is_refused_naming_a_dependent_column() {
        let phi = DMatrix::from_fn(20, 3, |i, j| match j {
            0 => (i as f64 * 0.3).cos(),
            _ => 2.0,
        });
        let y = DVector::from_fn(20, |i, _| i as f64);
        match solve_pivoted(phi, y, 20) {
            Err(LsFailure::RankDeficient(j)) => assert!(j == 1 || j == 2, "blamed column {j}"),
            Ok(s) => panic!("accepted a rank-deficient regressor: {:?}", s.theta),
        }
    }
}
