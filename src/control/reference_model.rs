//! The second-order reference model `wn^2 / (s^2 + 2 zeta wn s + wn^2)`, discretised exactly
//! (zero-order hold), used by both MRAC flavours as the behaviour to follow and by the MIT rule
//! as the filter that approximates the sensitivity derivatives.

use nalgebra::{Matrix2, Vector2};

use crate::error::{Error, Result};
use crate::linsys::zoh;

/// A running ZOH-discretised second-order model with unit DC gain. Its state is driven only
/// by its own input, never by the plant. Valid by construction: the fields are private and
/// [`ReferenceModel::new`] rejects parameters that are not finite and > 0.
///
/// ```compile_fail,E0308
/// // No way around the check: `new` returns a `Result`, not a model.
/// let m: plantbench::control::ReferenceModel =
///     plantbench::control::ReferenceModel::new(f64::NAN, 0.7, 0.01);
/// ```
#[derive(Clone, Debug)]
pub struct ReferenceModel {
    /// Continuous state matrix, for the Lyapunov design.
    a: Matrix2<f64>,
    phi: Matrix2<f64>,
    gamma: Vector2<f64>,
    /// [position, velocity].
    x: Vector2<f64>,
}

impl ReferenceModel {
    /// The model for `wn_rad_s`, `zeta` and `ts_secs`, each finite and > 0; anything else is
    /// an `Invalid` error at `reference_model.<name>` (a matrix exponential of NaN or of a
    /// growing model is not a reference to follow).
    pub fn new(wn_rad_s: f64, zeta: f64, ts_secs: f64) -> Result<Self> {
        for (name, v) in [("wn_rad_s", wn_rad_s), ("zeta", zeta), ("ts_secs", ts_secs)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::invalid(
                    "reference_model",
                    format!("reference_model.{name}"),
                    format!("{v} must be a finite number > 0"),
                ));
            }
        }
        let w2 = wn_rad_s * wn_rad_s;
        let a = Matrix2::new(0.0, 1.0, -w2, -2.0 * zeta * wn_rad_s);
        let (phi, gamma) = zoh(&a, &Vector2::new(0.0, w2), ts_secs);
        Ok(Self {
            a,
            phi,
            gamma,
            x: Vector2::zeros(),
        })
    }

    /// Continuous-time state matrix `[[0, 1], [-wn^2, -2 zeta wn]]`.
    pub fn a(&self) -> Matrix2<f64> {
        self.a
    }

    /// Output (position) at this sample, before `step`.
    pub fn output(&self) -> f64 {
        self.x[0]
    }

    /// State [position, velocity] at this sample.
    pub fn state(&self) -> Vector2<f64> {
        self.x
    }

    /// Start from rest at `value` (e.g. the plant's initial position).
    pub fn reset_to(&mut self, value: f64) {
        self.x = Vector2::new(value, 0.0);
    }

    /// Advance one sample with `input` held constant; returns the new output.
    pub fn step(&mut self, input: f64) -> f64 {
        self.x = self.phi * self.x + self.gamma * input;
        self.x[0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn step_response_matches_the_closed_form_underdamped_response() {
        let (wn, zeta, ts) = (3.0_f64, 0.4_f64, 0.01);
        let mut m = ReferenceModel::new(wn, zeta, ts).unwrap();
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        let phase = (1.0 - zeta * zeta).sqrt().atan2(zeta);
        for k in 1..=500 {
            let y = m.step(1.0);
            let t = k as f64 * ts;
            let exact =
                1.0 - (-zeta * wn * t).exp() / (1.0 - zeta * zeta).sqrt() * (wd * t + phase).sin();
            assert!((y - exact).abs() < 1e-10, "t = {t}: {y} vs {exact}");
        }
    }

    #[test]
    fn bad_parameters_are_errors_at_their_key_not_panics() {
        let cases = [
            ((f64::NAN, 0.7, 0.01), "reference_model.wn_rad_s"),
            ((0.0, 0.7, 0.01), "reference_model.wn_rad_s"),
            ((3.0, -0.1, 0.01), "reference_model.zeta"),
            ((3.0, 0.7, f64::INFINITY), "reference_model.ts_secs"),
            ((3.0, 0.7, 0.0), "reference_model.ts_secs"),
        ];
        for ((wn, zeta, ts), key) in cases {
            match ReferenceModel::new(wn, zeta, ts) {
                Err(Error::Invalid { key: k, .. }) => assert_eq!(k, key),
                other => panic!("({wn}, {zeta}, {ts}): expected an error at {key}, got {other:?}"),
            }
        }
    }
}
