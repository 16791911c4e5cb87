//! Static (memoryless) scalar nonlinearities of Hammerstein-Wiener models, each with its
//! value, derivative w.r.t. the input and gradient w.r.t. its own parameters, so the
//! estimator can push analytic sensitivities through the linear block. Kinks (saturation and
//! dead-zone corners, piecewise-linear breakpoints) take the one-sided derivative of the
//! segment the point falls in; they are a null set for continuous-valued data.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// Activation of the one-hidden-layer network.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// Hyperbolic tangent, range (-1, 1).
    Tanh,
    /// Logistic sigmoid `1 / (1 + e^-z)`, range (0, 1).
    Sigmoid,
}

impl Activation {
    fn value_and_slope(self, z: f64) -> (f64, f64) {
        match self {
            Activation::Tanh => {
                let t = z.tanh();
                (t, 1.0 - t * t)
            }
            Activation::Sigmoid => {
                let s = 1.0 / (1.0 + (-z).exp());
                (s, s * (1.0 - s))
            }
        }
    }
}

/// `y = sum_j weights_out_j act(weights_in_j x + biases_j) + bias_out (+ linear x)`
/// (MATLAB's `idNeuralNetwork` with one hidden layer, with or without its linear term).
/// The linear term lets the network extrapolate with a slope beyond the range it was
/// fitted on, where the saturating units alone would flatten.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OneHiddenLayer {
    /// Input weight of each hidden unit; its length is the number of units.
    pub weights_in: Vec<f64>,
    /// Bias of each hidden unit (same length as `weights_in`).
    pub biases: Vec<f64>,
    /// Output weight of each hidden unit (same length as `weights_in`).
    pub weights_out: Vec<f64>,
    /// Constant added to the output.
    pub bias_out: f64,
    /// Activation of the hidden units.
    pub activation: Activation,
    /// Weight of the linear term, when the network has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linear: Option<f64>,
}

impl OneHiddenLayer {
    /// `units` hidden units whose output is fitted by least squares to the identity on
    /// `[lo, hi]` (the expected input range), so a model built on a linear estimate starts at
    /// that estimate. Input weights put the units' linear regions side by side across the
    /// range; only the output layer is fitted, which is linear in its parameters.
    pub fn near_identity(units: usize, lo: f64, hi: f64, activation: Activation) -> Self {
        let units = units.max(1);
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let width = (hi - lo) / units as f64;
        let centres: Vec<f64> = (0..units).map(|j| lo + width * (j as f64 + 0.5)).collect();
        // Slope so that each unit's active region spans several unit widths (smooth sum).
        let scale = match activation {
            Activation::Tanh => 0.5,
            Activation::Sigmoid => 1.0,
        } / width.max(1e-12);
        let weights_in = vec![scale; units];
        let biases: Vec<f64> = centres.iter().map(|c| -scale * c).collect();
        let mut net = Self {
            weights_in,
            biases,
            weights_out: vec![0.0; units],
            bias_out: 0.0,
            activation,
            linear: None,
        };
        let grid = 20 * units + 20;
        let mut a = DMatrix::zeros(grid, units + 1);
        let mut y = DVector::zeros(grid);
        for r in 0..grid {
            let x = lo + (hi - lo) * r as f64 / (grid - 1) as f64;
            for j in 0..units {
                a[(r, j)] = activation
                    .value_and_slope(net.weights_in[j] * x + net.biases[j])
                    .0;
            }
            a[(r, units)] = 1.0;
            y[r] = x;
        }
        // Tiny ridge keeps the fit well posed when units overlap.
        let mut h = a.transpose() * &a;
        for k in 0..=units {
            h[(k, k)] += 1e-9;
        }
        let g = a.transpose() * y;
        if let Some(ch) = h.cholesky() {
            let w = ch.solve(&g);
            net.weights_out.copy_from_slice(&w.as_slice()[..units]);
            net.bias_out = w[units];
        }
        net
    }

    /// Exactly the identity through the linear term (`linear = 1`, output weights 0), with
    /// the units placed as in [`OneHiddenLayer::near_identity`]; the first step of the
    /// estimator gives the units their weights.
    pub fn identity_with_linear_term(
        units: usize,
        lo: f64,
        hi: f64,
        activation: Activation,
    ) -> Self {
        let mut net = Self::near_identity(units, lo, hi, activation);
        net.weights_out.iter_mut().for_each(|w| *w = 0.0);
        net.bias_out = 0.0;
        net.linear = Some(1.0);
        net
    }
}

/// A static scalar nonlinearity.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Nonlinearity {
    /// `y = x`; no parameters.
    Identity,
    /// `y = clamp(x, lower, upper)`; slope 1 inside.
    Saturation {
        /// Lower limit, in the units of `x` (must not exceed `upper`).
        lower: f64,
        /// Upper limit, in the units of `x`.
        upper: f64,
    },
    /// `y = 0` on `[lower, upper]`, `x - upper` above, `x - lower` below.
    DeadZone {
        /// Lower edge of the zero band, in the units of `x` (must not exceed `upper`).
        lower: f64,
        /// Upper edge of the zero band, in the units of `x`.
        upper: f64,
    },
    /// Linear interpolation of `values` at fixed increasing `breakpoints`, extended linearly
    /// beyond the ends; the parameters are the values.
    PiecewiseLinear {
        /// Input points, finite and strictly increasing, at least 2; kept fixed.
        breakpoints: Vec<f64>,
        /// Output at each breakpoint (one per breakpoint); these are estimated.
        values: Vec<f64>,
    },
    /// `y = sum_k coefficients_k x^k` (constant term first).
    Polynomial {
        /// Coefficients `c_0, c_1, ..` (at least one).
        coefficients: Vec<f64>,
    },
    /// One-hidden-layer neural network (see [`OneHiddenLayer`]).
    Network(OneHiddenLayer),
}

impl Nonlinearity {
    /// Number of estimated parameters.
    pub fn n_params(&self) -> usize {
        match self {
            Nonlinearity::Identity => 0,
            Nonlinearity::Saturation { .. } | Nonlinearity::DeadZone { .. } => 2,
            Nonlinearity::PiecewiseLinear { values, .. } => values.len(),
            Nonlinearity::Polynomial { coefficients } => coefficients.len(),
            Nonlinearity::Network(n) => {
                3 * n.weights_in.len() + 1 + usize::from(n.linear.is_some())
            }
        }
    }

    /// Whether scaling its output can be traded against the linear block's gain (the gain
    /// ambiguity the estimator removes by fixing a B coefficient). Identity, saturation and
    /// dead zone have slope 1 by construction and no such freedom.
    pub fn has_free_gain(&self) -> bool {
        matches!(
            self,
            Nonlinearity::PiecewiseLinear { .. }
                | Nonlinearity::Polynomial { .. }
                | Nonlinearity::Network(_)
        )
    }

    /// Parameters in a fixed order: (lower, upper); values; coefficients; network
    /// `weights_in, biases, weights_out, bias_out[, linear]`.
    pub fn params(&self) -> Vec<f64> {
        match self {
            Nonlinearity::Identity => Vec::new(),
            Nonlinearity::Saturation { lower, upper } | Nonlinearity::DeadZone { lower, upper } => {
                vec![*lower, *upper]
            }
            Nonlinearity::PiecewiseLinear { values, .. } => values.clone(),
            Nonlinearity::Polynomial { coefficients } => coefficients.clone(),
            Nonlinearity::Network(n) => {
                let mut p = n.weights_in.clone();
                p.extend_from_slice(&n.biases);
                p.extend_from_slice(&n.weights_out);
                p.push(n.bias_out);
                p.extend(n.linear);
                p
            }
        }
    }

    /// Sets the parameters from `p` (same order as [`Nonlinearity::params`]); `false`, with
    /// nothing changed, if `p` does not have [`Nonlinearity::n_params`] entries.
    pub fn set_params(&mut self, p: &[f64]) -> bool {
        if p.len() != self.n_params() {
            return false;
        }
        match self {
            Nonlinearity::Identity => {}
            Nonlinearity::Saturation { lower, upper } | Nonlinearity::DeadZone { lower, upper } => {
                *lower = p[0];
                *upper = p[1];
            }
            Nonlinearity::PiecewiseLinear { values, .. } => values.copy_from_slice(p),
            Nonlinearity::Polynomial { coefficients } => coefficients.copy_from_slice(p),
            Nonlinearity::Network(n) => {
                let h = n.weights_in.len();
                n.weights_in.copy_from_slice(&p[..h]);
                n.biases.copy_from_slice(&p[h..2 * h]);
                n.weights_out.copy_from_slice(&p[2 * h..3 * h]);
                n.bias_out = p[3 * h];
                if let Some(l) = n.linear.as_mut() {
                    *l = p[3 * h + 1];
                }
            }
        }
        true
    }

    /// Checks the shape (lengths, ordering, finiteness); `Err` says what is wrong.
    pub fn check(&self) -> std::result::Result<(), String> {
        if self.params().iter().any(|x| !x.is_finite()) {
            return Err("parameters must be finite".into());
        }
        match self {
            Nonlinearity::Saturation { lower, upper } | Nonlinearity::DeadZone { lower, upper }
                if lower > upper =>
            {
                Err(format!("lower {lower} must not exceed upper {upper}"))
            }
            Nonlinearity::PiecewiseLinear {
                breakpoints,
                values,
            } => {
                if breakpoints.len() < 2 || breakpoints.len() != values.len() {
                    Err(format!(
                        "give at least 2 breakpoints and one value per breakpoint, got {} and {}",
                        breakpoints.len(),
                        values.len()
                    ))
                } else if breakpoints
                    .windows(2)
                    .any(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
                    || breakpoints.iter().any(|b| !b.is_finite())
                {
                    Err(format!(
                        "breakpoints must be finite and strictly increasing, got {breakpoints:?}"
                    ))
                } else {
                    Ok(())
                }
            }
            Nonlinearity::Polynomial { coefficients } if coefficients.is_empty() => {
                Err("a polynomial needs at least one coefficient".into())
            }
            Nonlinearity::Network(n) => {
                let h = n.weights_in.len();
                if h == 0 || n.biases.len() != h || n.weights_out.len() != h {
                    Err(format!(
                        "a network needs equally many (>= 1) input weights, biases and output weights, got {}, {} and {}",
                        h,
                        n.biases.len(),
                        n.weights_out.len()
                    ))
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }

    /// Lengths consistent enough to evaluate without indexing out of range.
    fn shape_ok(&self) -> bool {
        match self {
            Nonlinearity::PiecewiseLinear {
                breakpoints,
                values,
            } => breakpoints.len() >= 2 && values.len() == breakpoints.len(),
            Nonlinearity::Network(n) => {
                n.biases.len() == n.weights_in.len() && n.weights_out.len() == n.weights_in.len()
            }
            _ => true,
        }
    }

    /// `f(x)`.
    pub fn eval(&self, x: f64) -> f64 {
        self.eval_with_slope(x).0
    }

    /// `(f(x), df/dx)`; NaN for a nonlinearity [`Nonlinearity::check`] refuses by shape.
    pub fn eval_with_slope(&self, x: f64) -> (f64, f64) {
        if !self.shape_ok() {
            return (f64::NAN, f64::NAN);
        }
        match self {
            Nonlinearity::Identity => (x, 1.0),
            Nonlinearity::Saturation { lower, upper } => {
                if x < *lower {
                    (*lower, 0.0)
                } else if x > *upper {
                    (*upper, 0.0)
                } else {
                    (x, 1.0)
                }
            }
            Nonlinearity::DeadZone { lower, upper } => {
                if x > *upper {
                    (x - upper, 1.0)
                } else if x < *lower {
                    (x - lower, 1.0)
                } else {
                    (0.0, 0.0)
                }
            }
            Nonlinearity::PiecewiseLinear {
                breakpoints,
                values,
            } => {
                let (k, _) = segment(breakpoints, x);
                let h = breakpoints[k + 1] - breakpoints[k];
                let slope = (values[k + 1] - values[k]) / h;
                (values[k] + slope * (x - breakpoints[k]), slope)
            }
            Nonlinearity::Polynomial { coefficients } => {
                // Horner for the value and the derivative together.
                let (mut y, mut dy) = (0.0, 0.0);
                for c in coefficients.iter().rev() {
                    dy = dy * x + y;
                    y = y * x + c;
                }
                (y, dy)
            }
            Nonlinearity::Network(n) => {
                let l = n.linear.unwrap_or(0.0);
                let (mut y, mut dy) = (n.bias_out + l * x, l);
                for j in 0..n.weights_in.len() {
                    let (a, s) = n
                        .activation
                        .value_and_slope(n.weights_in[j] * x + n.biases[j]);
                    y += n.weights_out[j] * a;
                    dy += n.weights_out[j] * s * n.weights_in[j];
                }
                (y, dy)
            }
        }
    }

    /// Writes `df/dtheta` at `x` into `grad` (length [`Nonlinearity::n_params`]); NaN when
    /// the shape is invalid or `grad` has the wrong length.
    pub fn param_gradient(&self, x: f64, grad: &mut [f64]) {
        if !self.shape_ok() || grad.len() != self.n_params() {
            grad.iter_mut().for_each(|g| *g = f64::NAN);
            return;
        }
        match self {
            Nonlinearity::Identity => {}
            Nonlinearity::Saturation { lower, upper } => {
                grad[0] = if x < *lower { 1.0 } else { 0.0 };
                grad[1] = if x > *upper && x >= *lower { 1.0 } else { 0.0 };
            }
            Nonlinearity::DeadZone { lower, upper } => {
                grad[1] = if x > *upper { -1.0 } else { 0.0 };
                grad[0] = if x < *lower && x <= *upper { -1.0 } else { 0.0 };
            }
            Nonlinearity::PiecewiseLinear { breakpoints, .. } => {
                grad.iter_mut().for_each(|g| *g = 0.0);
                let (k, t) = segment(breakpoints, x);
                grad[k] = 1.0 - t;
                grad[k + 1] = t;
            }
            Nonlinearity::Polynomial { .. } => {
                let mut p = 1.0;
                for g in grad.iter_mut() {
                    *g = p;
                    p *= x;
                }
            }
            Nonlinearity::Network(n) => {
                let h = n.weights_in.len();
                for j in 0..h {
                    let (a, s) = n
                        .activation
                        .value_and_slope(n.weights_in[j] * x + n.biases[j]);
                    grad[j] = n.weights_out[j] * s * x;
                    grad[h + j] = n.weights_out[j] * s;
                    grad[2 * h + j] = a;
                }
                grad[3 * h] = 1.0;
                if n.linear.is_some() {
                    grad[3 * h + 1] = x;
                }
            }
        }
    }
}

/// Segment index `k` (breakpoints k, k+1) and the interpolation weight `t` of `x`, with the
/// end segments extended (`t` outside [0, 1] there).
fn segment(bp: &[f64], x: f64) -> (usize, f64) {
    let last = bp.len() - 2;
    let k = bp[1..bp.len() - 1]
        .iter()
        .take_while(|b| x >= **b)
        .count()
        .min(last);
    (k, (x - bp[k]) / (bp[k + 1] - bp[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn all() -> Vec<Nonlinearity> {
        vec![
            Nonlinearity::Identity,
            Nonlinearity::Saturation {
                lower: -0.7,
                upper: 0.9,
            },
            Nonlinearity::DeadZone {
                lower: -0.3,
                upper: 0.2,
            },
            Nonlinearity::PiecewiseLinear {
                breakpoints: vec![-1.0, -0.2, 0.5, 1.3],
                values: vec![-0.8, 0.1, 0.4, 2.0],
            },
            Nonlinearity::Polynomial {
                coefficients: vec![0.1, 1.0, -0.3, 0.2],
            },
            Nonlinearity::Network(OneHiddenLayer::near_identity(
                4,
                -2.0,
                2.0,
                Activation::Tanh,
            )),
            Nonlinearity::Network(OneHiddenLayer::near_identity(
                3,
                -2.0,
                2.0,
                Activation::Sigmoid,
            )),
        ]
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-6;
        for nl in all() {
            for &x in &[-1.73, -0.91, -0.45, -0.05, 0.13, 0.37, 0.81, 1.66] {
                let (_, slope) = nl.eval_with_slope(x);
                let fd = (nl.eval(x + h) - nl.eval(x - h)) / (2.0 * h);
                assert!(
                    (slope - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                    "{nl:?} at {x}: {slope} vs {fd}"
                );
                let p = nl.params();
                let mut g = vec![0.0; p.len()];
                nl.param_gradient(x, &mut g);
                for k in 0..p.len() {
                    let mut plus = nl.clone();
                    let mut minus = nl.clone();
                    let (mut pp, mut pm) = (p.clone(), p.clone());
                    pp[k] += h;
                    pm[k] -= h;
                    plus.set_params(&pp);
                    minus.set_params(&pm);
                    let fd = (plus.eval(x) - minus.eval(x)) / (2.0 * h);
                    assert!(
                        (g[k] - fd).abs() < 1e-6 * (1.0 + fd.abs()),
                        "{nl:?} param {k} at {x}: {} vs {fd}",
                        g[k]
                    );
                }
            }
        }
    }

    #[test]
    fn network_starts_near_identity_and_round_trips_json() {
        for act in [Activation::Tanh, Activation::Sigmoid] {
            let nl = Nonlinearity::Network(OneHiddenLayer::near_identity(6, -2.0, 2.0, act));
            let worst = (0..=40)
                .map(|i| -2.0 + 0.1 * i as f64)
                .map(|x| (nl.eval(x) - x).abs())
                .fold(0.0, f64::max);
            println!("{act:?}: worst |f(x) - x| on [-2, 2] = {worst:.2e}");
            assert!(worst < 1e-2, "{act:?}: {worst}");
        }
        for nl in all() {
            let text = serde_json::to_string(&nl).unwrap();
            assert_eq!(
                serde_json::from_str::<Nonlinearity>(&text).unwrap(),
                nl,
                "{text}"
            );
            assert!(nl.check().is_ok());
        }
    }
}
