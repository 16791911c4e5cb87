//! Levenberg-Marquardt for `min V(theta) = (1/N) ||e(theta)||^2`: Gauss-Newton on the normal
//! form `(H + lambda diag(H)) delta = -g` with `H = J^T J / N`, `g = J^T e / N`, solved by
//! Cholesky (d is small, N large, so forming `J^T J` once per iteration is the cheap part).
//! Marquardt's diagonal scaling makes the damping independent of parameter units. A step is
//! accepted only if the cost decreases, so the accepted costs are strictly decreasing.

use nalgebra::{Cholesky, DMatrix, DVector};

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

pub(crate) fn minimise<P: LsProblem>(p: &mut P, theta0: &[f64], opt: &LmOptions) -> LmResult {
    let (n, d) = (p.n_rows(), p.n_params());
    let mut theta = theta0.to_vec();
    let mut trial = theta.clone();
    let mut e = DVector::zeros(n);
    let mut j = DMatrix::zeros(n, d);
    let mut h = DMatrix::zeros(d, d);
    let mut damped = DMatrix::zeros(d, d);
    let mut g = DVector::zeros(d);
    let inv_n = 1.0 / n.max(1) as f64;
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
        h.gemm_tr(inv_n, &j, &j, 0.0);
        g.gemv_tr(inv_n, &j, &e, 0.0);
        // Expected improvement of the undamped Gauss-Newton step.
        let expected = match Cholesky::new(h.clone()) {
            Some(ch) => g.dot(&ch.solve(&g)),
            None => f64::INFINITY,
        };
        if expected.abs() <= opt.gradient_tolerance * cost.max(f64::MIN_POSITIVE) {
            break (
                true,
                format!(
                    "expected improvement {expected:.3e} below {:.1e} of the cost",
                    opt.gradient_tolerance
                ),
            );
        }
        let mut accepted = None;
        while lambda <= LAMBDA_MAX {
            damped.copy_from(&h);
            for k in 0..d {
                damped[(k, k)] += lambda * h[(k, k)].max(1e-12 * (1.0 + cost));
            }
            let Some(ch) = Cholesky::new(damped.clone()) else {
                lambda *= 10.0;
                continue;
            };
            let delta = ch.solve(&g);
            for k in 0..d {
                trial[k] = theta[k] - delta[k];
            }
            let c = if p.project(&mut trial) {
                p.cost(&trial)
            } else {
                f64::INFINITY
            };
            if c < cost {
                accepted = Some(c);
                lambda = (lambda / 10.0).max(1e-12);
                break;
            }
            lambda *= 10.0;
        }
        let Some(new_cost) = accepted else {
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
