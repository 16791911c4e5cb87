//! Levenberg-Marquardt for `min V(theta) = (1/N) ||e(theta)||^2`, solved by QR as every
//! least-squares problem here (never the normal equations, which square the condition number
//! of J): per iteration one Householder QR `J = Q R`; the damped Gauss-Newton step is then
//! `min ||[R; sqrt(lambda N) D] delta - [Q^T e; 0]||` (a small `2d x d` QR per trial
//! lambda), the same minimiser as `(H + lambda D^2) delta = g` with `H = J^T J / N`,
//! `g = J^T e / N` and Marquardt's scaling `D^2 = diag(H)`, which makes the damping
//! independent of parameter units. A step is accepted only if the cost decreases, so the
//! accepted costs are strictly decreasing.

use nalgebra::{DMatrix, DVector, QR};

/// A nonlinear least-squares problem with preallocated evaluation.
pub(crate) trait LsProblem {
    fn n_params(&self) -> usize;
    /// Residual rows `N`.
    fn n_rows(&self) -> usize;
    /// `V(theta)`; infinite when not finite or not admissible.
    fn cost(&mut self, theta: &[f64]) -> f64;
    /// Residuals `e` (N) and Jacobian `J = de/dtheta` (N x d) at `theta`; returns `V(theta)`.
    fn residuals_and_jacobian(
        &mut self,
        theta: &[f64],
        e: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> f64;
    /// Maps a trial point into the admissible set (e.g. reflects unstable roots); `false` if
    /// that is impossible and the trial should be rejected.
    fn project(&mut self, theta: &mut [f64]) -> bool;
}

/// Stopping rules and damping of the minimiser.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LmOptions {
    /// Stop after this many accepted steps.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub cost_tolerance: f64,
    /// Stop when the Gauss-Newton expected relative improvement `-g^T delta_GN / V` is below
    /// this (MATLAB's "expected improvement" criterion; a scaled gradient norm).
    pub gradient_tolerance: f64,
    /// Initial Marquardt damping.
    pub initial_lambda: f64,
}

impl Default for LmOptions {
    fn default() -> Self {
        Self {
            max_iterations: 100,
            cost_tolerance: 1e-10,
            gradient_tolerance: 1e-10,
            initial_lambda: 1e-3,
        }
    }
}

/// What the minimiser did.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct LmResult {
    pub theta: Vec<f64>,
    pub cost: f64,
    pub iterations: usize,
    pub converged: bool,
    pub reason: String,
    /// Cost at the start and after every accepted step.
    pub history: Vec<f64>,
    /// Residuals and Jacobian at `theta`.
    pub e: DVector<f64>,
    pub j: DMatrix<f64>,
}

const LAMBDA_MAX: f64 = 1e12;

/// The Gauss-Newton normal form of one iteration, kept as the QR factor of J.
struct Linearised {
    /// `R` of `J = Q R` (min(N, d) x d, upper trapezoidal).
    r: DMatrix<f64>,
    /// The first min(N, d) entries of `Q^T e`.
    qte: DVector<f64>,
    /// `diag(J^T J) / N`, the diagonal of H.
    h_diag: Vec<f64>,
    /// `g^T H^-1 g` (the Gauss-Newton expected decrease of V); infinite when J is
    /// numerically rank deficient (H singular).
    expected: f64,
}

impl Linearised {
    fn new(j: &DMatrix<f64>, e: &DVector<f64>) -> Self {
        let (n, d) = j.shape();
        let inv_n = 1.0 / n.max(1) as f64;
        let h_diag = j.column_iter().map(|c| c.norm_squared() * inv_n).collect();
        let qr = QR::new(j.clone());
        let mut qte = e.clone();
        qr.q_tr_mul(&mut qte);
        let r = qr.r();
        let k = r.nrows();
        let qte = qte.rows(0, k).into_owned();
        // g^T H^-1 g = ||Q_1^T e||^2 / N when R is square and nonsingular.
        let diag_max = (0..k).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
        let tol = n.max(d) as f64 * f64::EPSILON * diag_max;
        let full_rank = k == d && (0..k).all(|i| r[(i, i)].abs() > tol);
        let expected = if full_rank {
            qte.norm_squared() * inv_n
        } else {
            f64::INFINITY
        };
        Self {
            r,
            qte,
            h_diag,
            expected,
        }
    }

    /// The step `delta` of `theta - delta` for damping `lambda`: least squares of
    /// `[R; sqrt(lambda N) D] delta = [Q^T e; 0]` with `D_kk^2 = max(H_kk, floor)`. `None`
    /// if that small problem is singular.
    fn step(&self, lambda: f64, floor: f64, n_rows: usize) -> Option<DVector<f64>> {
        let (k, d) = self.r.shape();
        let mut a = DMatrix::zeros(k + d, d);
        a.view_mut((0, 0), (k, d)).copy_from(&self.r);
        let scale = lambda * n_rows.max(1) as f64;
        for (i, h) in self.h_diag.iter().enumerate() {
            a[(k + i, i)] = (scale * h.max(floor)).sqrt();
        }
        let mut b = DVector::zeros(k + d);
        b.rows_mut(0, k).copy_from(&self.qte);
        let qr = QR::new(a);
        qr.q_tr_mul(&mut b);
        let r = qr.r();
        let delta = r.solve_upper_triangular(&b.rows(0, d).into_owned())?;
        delta.iter().all(|x| x.is_finite()).then_some(delta)
    }
}

/// Raise the damping `lambda` from its current value until a step from `theta` lowers
/// `cost`; the step goes to `trial` and its cost is returned (`None` past `LAMBDA_MAX`). On
/// success `lambda` is lowered for the next iteration.
fn damped_step<P: LsProblem>(
    p: &mut P,
    lin: &Linearised,
    theta: &[f64],
    trial: &mut [f64],
    lambda: &mut f64,
    cost: f64,
) -> Option<f64> {
    let (n, d) = (p.n_rows(), p.n_params());
    while *lambda <= LAMBDA_MAX {
        let Some(delta) = lin.step(*lambda, 1e-12 * (1.0 + cost), n) else {
            *lambda *= 10.0;
            continue;
        };
        for k in 0..d {
            trial[k] = theta[k] - delta[k];
        }
        let c = if p.project(trial) {
            p.cost(trial)
        } else {
            f64::INFINITY
        };
        if c < cost {
            *lambda = (*lambda / 10.0).max(1e-12);
            return Some(c);
        }
        *lambda *= 10.0;
    }
    None
}

pub(crate) fn minimise<P: LsProblem>(p: &mut P, theta0: &[f64], opt: &LmOptions) -> LmResult {
    let (n, d) = (p.n_rows(), p.n_params());
    let mut theta = theta0.to_vec();
    let mut trial = theta.clone();
    let mut e = DVector::zeros(n);
    let mut j = DMatrix::zeros(n, d);
    let mut cost = p.residuals_and_jacobian(&theta, &mut e, &mut j);
    let mut history = vec![cost];
    let mut lambda = opt.initial_lambda;
    let mut iterations = 0;
    let (converged, reason) = loop {
        if !cost.is_finite() {
            break (false, "the cost at the start is not finite".to_string());
        }
        if iterations >= opt.max_iterations {
            break (
                false,
                format!("maximum iterations ({}) reached", opt.max_iterations),
            );
        }
        let lin = Linearised::new(&j, &e);
        // Expected improvement of the undamped Gauss-Newton step.
        let expected = lin.expected;
        if expected.abs() <= opt.gradient_tolerance * cost.max(f64::MIN_POSITIVE) {
            break (
                true,
                format!(
                    "expected improvement {expected:.3e} below {:.1e} of the cost",
                    opt.gradient_tolerance
                ),
            );
        }
        let Some(new_cost) = damped_step(p, &lin, &theta, &mut trial, &mut lambda, cost) else {
            break (
                true,
                "no damped step lowers the cost (local minimum to machine precision)".to_string(),
            );
        };
        iterations += 1;
        theta.copy_from_slice(&trial);
        let rel = (cost - new_cost) / cost.max(f64::MIN_POSITIVE);
        cost = p.residuals_and_jacobian(&theta, &mut e, &mut j);
        history.push(cost);
        if rel < opt.cost_tolerance {
            break (
                true,
                format!(
                    "relative cost change {rel:.3e} below {:.1e}",
                    opt.cost_tolerance
                ),
            );
        }
    };
    LmResult {
        theta,
        cost,
        iterations,
        converged,
        reason,
        history,
        e,
        j,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Cholesky;

    /// `y(t) = a exp(-b t)` fitted to samples `(t_i, y_i)`: `e_i = y_i - a exp(-b t_i)`.
    struct ExpFit {
        t: Vec<f64>,
        y: Vec<f64>,
    }

    impl ExpFit {
        fn residuals(&self, th: &[f64]) -> Vec<f64> {
            self.t
                .iter()
                .zip(&self.y)
                .map(|(t, y)| y - th[0] * (-th[1] * t).exp())
                .collect()
        }
        fn jacobian(&self, th: &[f64]) -> DMatrix<f64> {
            DMatrix::from_fn(self.t.len(), 2, |i, k| {
                let g = (-th[1] * self.t[i]).exp();
                if k == 0 {
                    -g
                } else {
                    th[0] * self.t[i] * g
                }
            })
        }
    }

    impl LsProblem for ExpFit {
        fn n_params(&self) -> usize {
            2
        }
        fn n_rows(&self) -> usize {
            self.t.len()
        }
        fn cost(&mut self, th: &[f64]) -> f64 {
            let r = self.residuals(th);
            r.iter().map(|x| x * x).sum::<f64>() / r.len() as f64
        }
        fn residuals_and_jacobian(
            &mut self,
            th: &[f64],
            e: &mut DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> f64 {
            e.copy_from_slice(&self.residuals(th));
            j.copy_from(&self.jacobian(th));
            self.cost(th)
        }
        fn project(&mut self, _: &mut [f64]) -> bool {
            true
        }
    }

    /// Rosenbrock as least squares: `e = [10 (x2 - x1^2), 1 - x1]`, minimum 0 at (1, 1).
    struct Rosenbrock;

    impl LsProblem for Rosenbrock {
        fn n_params(&self) -> usize {
            2
        }
        fn n_rows(&self) -> usize {
            2
        }
        fn cost(&mut self, x: &[f64]) -> f64 {
            ((10.0 * (x[1] - x[0] * x[0])).powi(2) + (1.0 - x[0]).powi(2)) / 2.0
        }
        fn residuals_and_jacobian(
            &mut self,
            x: &[f64],
            e: &mut DVector<f64>,
            j: &mut DMatrix<f64>,
        ) -> f64 {
            e[0] = 10.0 * (x[1] - x[0] * x[0]);
            e[1] = 1.0 - x[0];
            j.copy_from(&DMatrix::from_row_slice(
                2,
                2,
                &[-20.0 * x[0], 10.0, -1.0, 0.0],
            ));
            self.cost(x)
        }
        fn project(&mut self, _: &mut [f64]) -> bool {
            true
        }
    }

    fn samples(noise: f64) -> ExpFit {
        let t: Vec<f64> = (0..40).map(|i| 0.1 * i as f64).collect();
        // A deterministic, zero-mean-ish disturbance.
        let y = t
            .iter()
            .enumerate()
            .map(|(i, t)| 2.5 * (-1.3 * t).exp() + noise * (((i * 7919) % 13) as f64 - 6.0))
            .collect();
        ExpFit { t, y }
    }

    #[test]
    fn exact_exponential_fit_reaches_the_true_parameters() {
        let r = minimise(&mut samples(0.0), &[1.0, 0.5], &LmOptions::default());
        assert!(r.converged, "{}", r.reason);
        assert!((r.theta[0] - 2.5).abs() < 1e-8 && (r.theta[1] - 1.3).abs() < 1e-8);
        assert!(r.cost < 1e-18, "{}", r.cost);
        assert!(r.history.windows(2).all(|w| w[1] < w[0]));
    }

    #[test]
    fn rosenbrock_valley_is_followed_to_the_minimum() {
        let r = minimise(
            &mut Rosenbrock,
            &[-1.2, 1.0],
            &LmOptions {
                max_iterations: 500,
                ..LmOptions::default()
            },
        );
        assert!(
            (r.theta[0] - 1.0).abs() < 1e-6 && (r.theta[1] - 1.0).abs() < 1e-6,
            "{:?}",
            r.theta
        );
        assert!(r.cost < 1e-12);
    }

    /// On a well-conditioned problem with nonzero residuals, the QR-based minimiser lands
    /// where plain Gauss-Newton on the normal equations (Cholesky of J^T J) converges.
    #[test]
    fn matches_gauss_newton_on_the_normal_equations() {
        let mut p = samples(0.02);
        let mut th = vec![2.0, 1.0];
        for _ in 0..50 {
            let (j, e) = (p.jacobian(&th), DVector::from_vec(p.residuals(&th)));
            let h = j.transpose() * &j;
            let Some(ch) = Cholesky::new(h) else {
                panic!("J^T J is not positive definite")
            };
            let delta = ch.solve(&(j.transpose() * e));
            th[0] -= delta[0];
            th[1] -= delta[1];
        }
        // Run to machine precision (the default tolerances stop at ~1e-7 relative).
        let tight = LmOptions {
            max_iterations: 200,
            cost_tolerance: 0.0,
            gradient_tolerance: 1e-24,
            ..LmOptions::default()
        };
        let r = minimise(&mut p, &[1.0, 0.5], &tight);
        assert!(r.converged, "{}", r.reason);
        for k in 0..2 {
            assert!(
                (r.theta[k] - th[k]).abs() < 1e-9 * th[k].abs(),
                "{:?} vs {th:?}",
                r.theta
            );
        }
        assert!(r.cost > 1e-4, "the residuals are not zero: {}", r.cost);
    }

    /// One damped step by QR equals the solution of `(H + lambda D^2) delta = g`.
    #[test]
    fn damped_qr_step_solves_the_damped_normal_equations() {
        let n = 30;
        let j = DMatrix::from_fn(n, 3, |i, k| {
            ((i * 31 + k * 17) % 11) as f64 - 5.0 + k as f64
        });
        let e = DVector::from_fn(n, |i, _| ((i * 13) % 7) as f64 - 3.0);
        let lin = Linearised::new(&j, &e);
        let h = j.transpose() * &j / n as f64;
        let g = j.transpose() * &e / n as f64;
        let want_expected = g.dot(&Cholesky::new(h.clone()).map(|c| c.solve(&g)).unwrap());
        assert!((lin.expected - want_expected).abs() < 1e-12 * want_expected);
        for lambda in [1e-6, 1e-2, 1.0, 1e3] {
            let delta = lin.step(lambda, 1e-12, n).unwrap();
            let mut damped = h.clone();
            for k in 0..3 {
                damped[(k, k)] += lambda * h[(k, k)];
            }
            let want = Cholesky::new(damped).unwrap().solve(&g);
            assert!(
                (&delta - &want).norm() < 1e-10 * want.norm(),
                "lambda {lambda}"
            );
        }
        // A rank-deficient J has no Gauss-Newton step: the expected improvement is infinite.
        let mut dep = j.clone();
        let c0 = dep.column(0).into_owned();
        dep.set_column(2, &(c0 * 2.0));
        assert_eq!(Linearised::new(&dep, &e).expected, f64::INFINITY);
    }
}
