//! Poles, zeros and static gains of transfer functions `B(q^-1) / (F_1 F_2 ..)(q^-1)`, for
//! every model family (linear polynomial models and the linear block of Hammerstein-Wiener
//! models call the same functions, so they agree by construction).

use nalgebra::{Complex, DMatrix};

/// Roots in `z` of `p(q^-1)` multiplied through by `z^n`, i.e. of
/// `p0 z^n + p1 z^(n-1) + ... + pn`, from the eigenvalues of the companion matrix, sorted by
/// real then imaginary part. Leading zero coefficients (roots at infinity) are dropped.
/// `None` if the eigenvalue iteration does not converge or the coefficients are not finite.
pub fn roots(p: &[f64]) -> Option<Vec<Complex<f64>>> {
    if p.iter().any(|c| !c.is_finite()) {
        return None;
    }
    let start = p.iter().position(|c| *c != 0.0)?;
    let p = &p[start..];
    let n = p.len() - 1;
    if n == 0 {
        return Some(Vec::new());
    }
    let lead = p[0];
    let mut m = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        m[(0, j)] = -p[j + 1] / lead;
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    // A bounded iteration count so a pathological polynomial yields None, not a hang.
    let schur = nalgebra::linalg::Schur::try_new(m, f64::EPSILON, 10_000 * n.max(1))?;
    let mut r: Vec<Complex<f64>> = schur.complex_eigenvalues().iter().copied().collect();
    r.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    Some(r)
}

/// Why a pole or zero computation failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RootsFailure {
    /// The companion-matrix eigenvalue iteration did not converge (or a coefficient is not
    /// finite) for the denominator of input `usize` (0-based).
    Poles(usize),
    /// The same for the numerator of input `usize`.
    Zeros(usize),
}

impl RootsFailure {
    /// A sentence for an error message.
    pub fn message(&self) -> String {
        match self {
            Self::Poles(i) => format!(
                "pole computation (companion eigenvalues) did not converge for input {}",
                i + 1
            ),
            Self::Zeros(i) => format!(
                "zero computation (companion eigenvalues) did not converge for input {}",
                i + 1
            ),
        }
    }
}

/// Poles per denominator: the roots of each.
pub fn poles(denominators: &[Vec<f64>]) -> Result<Vec<Vec<Complex<f64>>>, RootsFailure> {
    denominators
        .iter()
        .enumerate()
        .map(|(i, d)| roots(d).ok_or(RootsFailure::Poles(i)))
        .collect()
}

/// Zeros per numerator: the roots of `B_i` without its `nk_i` leading delay zeros; none for
/// an all-zero numerator (or one shorter than its delay).
pub fn zeros(
    numerators: &[Vec<f64>],
    nk: &[usize],
) -> Result<Vec<Vec<Complex<f64>>>, RootsFailure> {
    numerators
        .iter()
        .zip(nk)
        .enumerate()
        .map(|(i, (b, nk))| {
            let b = b.get(*nk..).unwrap_or_default();
            if b.iter().all(|c| *c == 0.0) {
                return Ok(Vec::new());
            }
            roots(b).ok_or(RootsFailure::Zeros(i))
        })
        .collect()
}

/// Static gain `B(1) / (D_1(1) D_2(1) ..)` of `B / (D_1 D_2 ..)`, the factors of the
/// denominator evaluated separately (so `A F` need not be multiplied out); infinite for an
/// integrator.
pub fn dc_gain(b: &[f64], denominator_factors: &[&[f64]]) -> f64 {
    let den = denominator_factors
        .iter()
        .fold(1.0, |acc, d| acc * super::poly::at_one(d));
    super::poly::at_one(b) / den
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linsys::poly;

    #[test]
    fn roots_of_polynomials_with_known_roots() {
        // (1 - 0.5 q^-1)(1 - 0.8 q^-1)(1 + 0.3 q^-1): roots 0.5, 0.8, -0.3.
        let p = poly::mul(&poly::mul(&[1.0, -0.5], &[1.0, -0.8]), &[1.0, 0.3]);
        let r = roots(&p).unwrap_or_default();
        assert_eq!(r.len(), 3);
        for (got, want) in r.iter().zip([-0.3, 0.5, 0.8]) {
            assert!(
                (got.re - want).abs() < 1e-12 && got.im.abs() < 1e-12,
                "{got}"
            );
        }
        // Complex pair 0.9 e^{+-0.3i}: 1 - 2 r cos(w) q^-1 + r^2 q^-2.
        let r = roots(&[1.0, -2.0 * 0.9 * 0.3f64.cos(), 0.81]).unwrap_or_default();
        assert_eq!(r.len(), 2);
        for z in &r {
            assert!((z.norm() - 0.9).abs() < 1e-12 && (z.arg().abs() - 0.3).abs() < 1e-12);
        }
        // A non-monic polynomial: 2 z^2 - 3 z + 1 = 2 (z - 1)(z - 0.5).
        let r = roots(&[2.0, -3.0, 1.0]).unwrap_or_default();
        assert!((r[0].re - 0.5).abs() < 1e-12 && (r[1].re - 1.0).abs() < 1e-12);
        // Leading zeros (delay) are not roots; trailing zeros are roots at the origin.
        assert_eq!(roots(&[0.0, 0.0, 2.0, 1.0]).unwrap_or_default().len(), 1);
        assert!(roots(&[1.0, f64::NAN]).is_none());
    }

    #[test]
    fn poles_zeros_and_dc_gain_of_a_known_transfer_function() {
        // G = (0.4 q^-2 - 0.12 q^-3) / ((1 - 0.5 q^-1)(1 - 0.8 q^-1)): nk = 2, zero 0.3.
        let b = vec![0.0, 0.0, 0.4, -0.12];
        let (a, f) = (vec![1.0, -0.5], vec![1.0, -0.8]);
        let p = poles(&[poly::mul(&a, &f)]).unwrap_or_default();
        assert!((p[0][0].re - 0.5).abs() < 1e-12 && (p[0][1].re - 0.8).abs() < 1e-12);
        let z = zeros(&[b.clone(), vec![0.0, 0.0]], &[2, 1]).unwrap_or_default();
        assert_eq!(z[0].len(), 1);
        assert!((z[0][0].re - 0.3).abs() < 1e-12 && z[0][0].im.abs() < 1e-12);
        assert!(z[1].is_empty(), "an all-zero numerator has no zeros");
        // DC gain B(1) / (A(1) F(1)) = 0.28 / (0.5 * 0.2).
        let dc = dc_gain(&b, &[&a, &f]);
        assert!((dc - 0.28 / 0.1).abs() < 1e-12, "{dc}");
        assert_eq!(dc_gain(&[0.0, 1.0], &[&[1.0, -1.0]]), f64::INFINITY);
        assert_eq!(poles(&[vec![1.0, f64::NAN]]), Err(RootsFailure::Poles(0)));
    }
}
