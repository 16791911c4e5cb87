//! Least squares by Householder QR (never the normal equations, which square the condition
//! number): `min ||y - Phi theta||` with `Phi = Q R`, `theta = R^-1 Q^T y`, residual sum of
//! squares from the trailing part of `Q^T y`, covariance `V (R^T R)^-1`.
//!
//! Single fits use [`solve_pivoted`], a column-pivoted QR `Phi P = Q R` (largest remaining
//! column norm first): the pivoting moves (numerically) dependent columns to the end, where
//! their tiny `|R_jj|` reveal the rank deficiency and name the culprit column. [`solve`] keeps the columns in order; the ARX
//! order grid needs that, as its candidates are leading column subsets of one factor.

use nalgebra::{DMatrix, DVector, QR};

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
    y: DVector<f64>,
    n_rows_for_tol: usize,
) -> Result<LsSolution, LsFailure> {
    check_shape(&phi, &y)?;
    let (r, qty, order) = pivoted_qr(phi, y);
    from_factor(r, qty, Some(&order), n_rows_for_tol)
}

/// Householder QR with column pivoting (Businger-Golub): at step k the remaining column with
/// the largest norm below row k is moved to position k, so `|R_kk|` decreases and a
/// (numerically) dependent column ends up last with a tiny `|R_kk|`. Returns `R` (d x d),
/// `Q^T y` and `order[k]`, the original index of the column at position k. The norms are
/// downdated per step and recomputed when cancellation has eaten most of them (as LAPACK's
/// `xGEQP3` does).
fn pivoted_qr(
    mut a: DMatrix<f64>,
    mut y: DVector<f64>,
) -> (DMatrix<f64>, DVector<f64>, Vec<usize>) {
    let (n, d) = a.shape();
    let mut order: Vec<usize> = (0..d).collect();
    let mut norms: Vec<f64> = a.column_iter().map(|c| c.norm_squared()).collect();
    let mut reference = norms.clone();
    let mut v = DVector::zeros(n);
    for k in 0..d {
        let p = (k..d).fold(k, |best, j| if norms[j] > norms[best] { j } else { best });
        if p != k {
            a.swap_columns(k, p);
            norms.swap(k, p);
            reference.swap(k, p);
            order.swap(k, p);
        }
        // Reflector H = I - 2 v v^T / (v^T v) mapping a[k.., k] onto r_kk e_1.
        let m = n - k;
        let alpha = a.view((k, k), (m, 1)).norm();
        if alpha == 0.0 {
            continue;
        }
        let x0 = a[(k, k)];
        let r_kk = if x0 >= 0.0 { -alpha } else { alpha };
        let mut v = v.rows_mut(0, m);
        v.copy_from(&a.view((k, k), (m, 1)));
        v[0] = x0 - r_kk;
        let vtv = v.norm_squared();
        // nalgebra's dot and axpy (unrolled accumulators) for the column updates.
        for j in k + 1..d {
            let mut cj = a.column_mut(j);
            let mut col = cj.rows_mut(k, m);
            let f = 2.0 * v.dot(&col) / vtv;
            col.axpy(-f, &v, 1.0);
        }
        let mut tail = y.rows_mut(k, m);
        let f = 2.0 * v.dot(&tail) / vtv;
        tail.axpy(-f, &v, 1.0);
        let mut col = a.column_mut(k);
        col[k] = r_kk;
        col.rows_mut(k + 1, n - k - 1).fill(0.0);
        for j in k + 1..d {
            norms[j] -= a[(k, j)] * a[(k, j)];
            if norms[j] <= 1e-6 * reference[j] {
                norms[j] = a.view((k + 1, j), (n - k - 1, 1)).norm_squared();
                reference[j] = norms[j];
            }
        }
    }
    let r = a.rows(0, d).upper_triangle();
    (r, y, order)
}

fn check_shape(phi: &DMatrix<f64>, y: &DVector<f64>) -> Result<(), LsFailure> {
    let d = phi.ncols();
    if phi.nrows() < d || y.len() != phi.nrows() {
        return Err(LsFailure::RankDeficient(phi.nrows().min(d)));
    }
    Ok(())
}

/// The solution from `R` and `Q^T y` of `Phi P = Q R` (`order = None`: no pivoting;
/// otherwise `order[k]` is the original column at position k).
fn from_factor(
    r: DMatrix<f64>,
    y: DVector<f64>,
    order: Option<&[usize]>,
    n_rows_for_tol: usize,
) -> Result<LsSolution, LsFailure> {
    let d = r.ncols();
    let original = |k: usize| order.and_then(|o| o.get(k).copied()).unwrap_or(k);
    let diag: Vec<f64> = (0..d).map(|j| r[(j, j)].abs()).collect();
    let max = diag.iter().copied().fold(0.0, f64::max);
    let tol = n_rows_for_tol.max(d) as f64 * f64::EPSILON * max;
    // Not above the tolerance, NaN included.
    let tiny = |x: &f64| x.partial_cmp(&tol) != Some(std::cmp::Ordering::Greater);
    if let Some(j) = diag.iter().position(tiny) {
        return Err(LsFailure::RankDeficient(original(j)));
    }
    let r = r.view((0, 0), (d, d)).into_owned();
    let qty = y.rows(0, d).into_owned();
    let z = r
        .solve_upper_triangular(&qty)
        .ok_or(LsFailure::RankDeficient(original(0)))?;
    let z_inv = r
        .solve_upper_triangular(&DMatrix::identity(d, d))
        .ok_or(LsFailure::RankDeficient(original(0)))?;
    // theta = P z and P R^-1: row k of the pivoted solution belongs to column order[k].
    let (theta, r_inv) = match order {
        None => (z, z_inv),
        Some(_) => {
            let mut theta = DVector::zeros(d);
            let mut r_inv = DMatrix::zeros(d, d);
            for k in 0..d {
                theta[original(k)] = z[k];
                r_inv.row_mut(original(k)).copy_from(&z_inv.row(k));
            }
            (theta, r_inv)
        }
    };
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

    /// `Phi P = Q R` with `|R_kk|` non-increasing: checked through `R^T R = (Phi P)^T (Phi P)`
    /// (Q orthogonal) on columns of very different scales, the largest moved first.
    #[test]
    fn pivoted_factor_reproduces_the_gram_matrix_with_decreasing_diagonal() {
        let phi = DMatrix::from_fn(15, 4, |i, j| {
            let t = i as f64;
            [(0.3 * t).sin(), 1e3 * (0.1 * t).cos(), t * t, 1e-2 * t][j]
        });
        let y = DVector::from_fn(15, |i, _| i as f64 * 0.5 - 2.0);
        let (r, qty, order) = pivoted_qr(phi.clone(), y.clone());
        let diag: Vec<f64> = (0..4).map(|k| r[(k, k)].abs()).collect();
        assert!(diag.windows(2).all(|w| w[1] <= w[0]), "{diag:?}");
        assert_eq!(order[0], 1, "the 1e3-scaled column has the largest norm");
        let permuted = DMatrix::from_fn(15, 4, |i, k| phi[(i, order[k])]);
        let gram = permuted.transpose() * &permuted;
        assert!((r.transpose() * &r - &gram).norm() < 1e-12 * gram.norm());
        // Q^T preserves the norm of y.
        assert!((qty.norm() - y.norm()).abs() < 1e-12 * y.norm());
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
