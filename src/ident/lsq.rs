//! Least squares by Householder QR (never the normal equations, which square the condition
//! number): `min ||y - Phi theta||` with `Phi = Q R`, `theta = R^-1 Q^T y`, residual sum of
//! squares from the trailing part of `Q^T y`, covariance `V (R^T R)^-1`.

use nalgebra::{DMatrix, DVector, QR};

/// The solution of one least-squares problem.
#[derive(Clone, Debug)]
pub(crate) struct LsSolution {
    pub theta: DVector<f64>,
    /// Residual sum of squares `||y - Phi theta||^2`.
    pub rss: f64,
    /// `R^-1` (d x d, upper triangular), for the covariance `V R^-1 R^-T`.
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
    let d = phi.ncols();
    if phi.nrows() < d || y.len() != phi.nrows() {
        return Err(LsFailure::RankDeficient(phi.nrows().min(d)));
    }
    let qr = QR::new(phi);
    let r = qr.r();
    qr.q_tr_mul(&mut y);
    let diag: Vec<f64> = (0..d).map(|j| r[(j, j)].abs()).collect();
    let max = diag.iter().copied().fold(0.0, f64::max);
    let tol = n_rows_for_tol.max(d) as f64 * f64::EPSILON * max;
    if let Some(j) = diag.iter().position(|x| !(*x > tol)) {
        return Err(LsFailure::RankDeficient(j));
    }
    let r = r.view((0, 0), (d, d)).into_owned();
    let qty = y.rows(0, d).into_owned();
    let theta = r
        .solve_upper_triangular(&qty)
        .ok_or(LsFailure::RankDeficient(0))?;
    let r_inv = r
        .solve_upper_triangular(&DMatrix::identity(d, d))
        .ok_or(LsFailure::RankDeficient(0))?;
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
