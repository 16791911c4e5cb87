//! Lyapunov-based MRAC in state-feedback form for one joint (Ioannou & Sun, *Robust Adaptive
//! Control*, ch. 6; Åström & Wittenmark ch. 5.5).
//!
//! Plant `x' = A x + b u`, `x = [position, velocity]`, `b = [0, b2]` with known sign; model
//! `x_m' = A_m x_m + b_m r` (the second-order reference model). Control
//! `u = k_x' x + k_r r`. With `e = x - x_m` and `P` from `A_m' P + P A_m = -Q`, the laws
//! `dk_x = -gamma sign(b2) (e' P [0, 1]) x`, `dk_r = -gamma sign(b2) (e' P [0, 1]) r` make
//! `V = e' P e + |b2| dk' Gamma^-1 dk` non-increasing, so `e -> 0` whenever a matching gain
//! exists (`A + b k_x*' = A_m`, `b k_r* = b_m`). The velocity is a filtered derivative of the
//! measured position; adaptation freezes while the actuator saturates.

use super::measured_rate::MeasuredRate;
use super::reference_model::ReferenceModel;
use super::{Controller, ControllerSignal, SignalKind, SignalUnit};
use crate::bounded::saturate;
use crate::error::{Error, Result};
use crate::scenario::controller::lyapunov::{LyapunovMracSpec, PlantSign};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};

impl PlantSign {
    fn value(self) -> f64 {
        match self {
            Self::Positive => 1.0,
            Self::Negative => -1.0,
        }
    }
}

/// Symmetric `P` solving `A' P + P A = -Q` for a 2x2 `A` and symmetric `Q`; `None` when the
/// equation has no unique solution (two eigenvalues of `A` summing to zero).
pub fn lyapunov_2x2(a: &Matrix2<f64>, q: &Matrix2<f64>) -> Option<Matrix2<f64>> {
    let (a11, a12, a21, a22) = (a[(0, 0)], a[(0, 1)], a[(1, 0)], a[(1, 1)]);
    // Unknowns [p11, p12, p22]; rows are entries (1,1), (1,2), (2,2) of A'P + PA.
    let m = Matrix3::new(
        2.0 * a11,
        2.0 * a21,
        0.0,
        a12,
        a11 + a22,
        a21,
        0.0,
        2.0 * a12,
        2.0 * a22,
    );
    let rhs = -Vector3::new(q[(0, 0)], 0.5 * (q[(0, 1)] + q[(1, 0)]), q[(1, 1)]);
    let p = m.lu().solve(&rhs)?;
    p.iter()
        .all(|v| v.is_finite())
        .then(|| Matrix2::new(p[0], p[1], p[1], p[2]))
}

/// A running Lyapunov MRAC.
#[derive(Clone, Debug)]
pub struct LyapunovMrac {
    spec: LyapunovMracSpec,
    ts_secs: f64,
    model: ReferenceModel,
    /// Second column of P, `P [0, 1]`.
    pb: Vector2<f64>,
    /// [k_x1, k_x2, k_r].
    theta: [f64; 3],
    velocity: MeasuredRate,
    y_model: f64,
    e_m: f64,
}

impl LyapunovMrac {
    /// An error if the reference model's parameters are not finite and > 0, or if it admits
    /// no Lyapunov matrix (not Hurwitz, which a validated spec excludes).
    pub fn new(spec: LyapunovMracSpec, ts_secs: f64) -> Result<Self> {
        let model = ReferenceModel::new(spec.wn_rad_s, spec.zeta, ts_secs)?;
        let q = Matrix2::new(spec.q_position, 0.0, 0.0, spec.q_velocity);
        let p = lyapunov_2x2(&model.a(), &q).ok_or_else(|| {
            Error::invalid(
                "controller",
                "controller",
                "the reference model admits no Lyapunov matrix",
            )
        })?;
        Ok(Self {
            theta: [spec.k_x1.initial, spec.k_x2.initial, spec.k_r.initial],
            pb: Vector2::new(p[(0, 1)], p[(1, 1)]),
            model,
            spec,
            ts_secs,
            velocity: MeasuredRate::default(),
            y_model: 0.0,
            e_m: 0.0,
        })
    }

    /// Current [k_x1, k_x2, k_r].
    pub fn gains(&self) -> [f64; 3] {
        self.theta
    }
}

impl Controller for LyapunovMrac {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        let s = &self.spec;
        let (velocity, first) =
            self.velocity
                .update(measurement, s.derivative_filter_secs, self.ts_secs);
        if first {
            self.model.reset_to(measurement);
        }
        let x = Vector2::new(measurement, velocity);
        let e = x - self.model.state();
        self.y_model = self.model.output();
        self.e_m = e[0];
        let regressor = [x[0], x[1], reference];
        let unclamped: f64 = self.theta.iter().zip(regressor).map(|(k, v)| k * v).sum();
        let u = saturate(unclamped, s.output_limit);
        if unclamped.abs() <= s.output_limit {
            let common = s.plant_sign.value() * e.dot(&self.pb) * self.ts_secs;
            let gains = [&s.k_x1, &s.k_x2, &s.k_r];
            for j in 0..3 {
                let step = -gains[j].gamma * common * regressor[j];
                self.theta[j] = gains[j].adapt(self.theta[j], step);
            }
        }
        self.model.step(reference);
        u
    }

    fn signals(&self) -> Vec<ControllerSignal> {
        vec![
            ControllerSignal::new(
                "y_model",
                SignalKind::Model,
                SignalUnit::Output,
                self.y_model,
            ),
            ControllerSignal::new("e_m", SignalKind::Other, SignalUnit::Output, self.e_m),
            ControllerSignal::gain("k_x1", self.theta[0]),
            ControllerSignal::gain("k_x2", self.theta[1]),
            ControllerSignal::gain("k_r", self.theta[2]),
        ]
    }

    fn output_limit(&self) -> f64 {
        self.spec.output_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::mrac::tests::{run, signal, PERIOD, TAU, TS};
    use crate::scenario::controller::AdaptiveGainSpec;

    #[test]
    fn p_solves_the_lyapunov_equation_and_is_positive_definite() {
        for (a, q) in [
            (
                Matrix2::new(0.0, 1.0, -16.0, -6.4),
                Matrix2::new(1.0, 0.0, 0.0, 1.0),
            ),
            (
                Matrix2::new(-1.0, 2.0, -3.0, -0.5),
                Matrix2::new(2.0, 0.3, 0.3, 0.5),
            ),
        ] {
            let p = lyapunov_2x2(&a, &q).unwrap();
            let residual = a.transpose() * p + p * a + q;
            assert!(residual.norm() < 1e-12, "residual {residual}");
            assert!(p[(0, 0)] > 0.0 && p.determinant() > 0.0, "P = {p}");
        }
        // Closed form for A = [[0, 1], [-w2, -c]], Q = I: p22 = (1 + 1/w2) / (2c),
        // p12 = 1 / (2 w2).
        let (w2, c) = (16.0, 6.4);
        let p = lyapunov_2x2(&Matrix2::new(0.0, 1.0, -w2, -c), &Matrix2::identity()).unwrap();
        assert!((p[(0, 1)] - 1.0 / (2.0 * w2)).abs() < 1e-14);
        assert!((p[(1, 1)] - (1.0 + 1.0 / w2) / (2.0 * c)).abs() < 1e-14);
        // A with eigenvalues +-1 has no unique solution.
        assert!(lyapunov_2x2(&Matrix2::new(1.0, 0.0, 0.0, -1.0), &Matrix2::identity()).is_none());
    }

    /// Gains matching wn = 4, zeta = 0.8 on K / (s (tau s + 1)):
    /// k_x1 = -tau wn^2 / K, k_x2 = (1 - 2 zeta wn tau) / K, k_r = tau wn^2 / K.
    fn spec_for_gain(design_gain: f64, gamma: f64) -> LyapunovMracSpec {
        let g = |initial: f64| AdaptiveGainSpec {
            initial,
            gamma,
            min: -1e3,
            max: 1e3,
        };
        let (wn, zeta) = (4.0, 0.8);
        LyapunovMracSpec {
            wn_rad_s: wn,
            zeta,
            k_x1: g(-TAU * wn * wn / design_gain),
            k_x2: g((1.0 - 2.0 * zeta * wn * TAU) / design_gain),
            k_r: g(TAU * wn * wn / design_gain),
            plant_sign: PlantSign::Positive,
            q_position: 1.0,
            q_velocity: 1.0,
            derivative_filter_secs: 0.01,
            output_limit: 1e6,
        }
    }

    #[test]
    fn model_following_error_shrinks_on_a_mismatched_plant() {
        let periods = 60;
        let true_gain = 0.4; // designed for K = 1: 2.5x too little gain in the plant
        let mut c = LyapunovMrac::new(spec_for_gain(1.0, 200.0), TS).unwrap();
        let rows = run(&mut c, true_gain, periods);
        let iae = |p: usize| -> f64 {
            rows[p * PERIOD..(p + 1) * PERIOD]
                .iter()
                .map(|r| signal(&r.2, "e_m").abs() * TS)
                .sum()
        };
        let (first, last) = (iae(0), iae(periods - 1));
        let g = c.gains();
        let ideal = spec_for_gain(true_gain, 0.0);
        eprintln!(
            "Lyapunov: IAE(e_m) first {first:.5} last {last:.5} ratio {:.2}; gains {g:?}, matching [{}, {}, {}]",
            first / last, ideal.k_x1.initial, ideal.k_x2.initial, ideal.k_r.initial
        );
        // The residual is set by the 10 ms velocity-filter lag, not by the gains.
        assert!(first >= 4.0 * last, "IAE first {first}, last {last}");
        // The gains moved from the design (-8, -2.2, 8) towards the match (-20, -5.5, 20).
        assert!(g[0] < -15.0 && g[1] < -4.0 && g[2] > 15.0, "{g:?}");
    }

    #[test]
    fn negative_plant_sign_mirrors_the_positive_case() {
        let pos = spec_for_gain(1.0, 200.0);
        let flip = |g: &AdaptiveGainSpec| AdaptiveGainSpec {
            initial: -g.initial,
            gamma: g.gamma,
            min: -g.max,
            max: -g.min,
        };
        let neg = LyapunovMracSpec {
            k_x1: flip(&pos.k_x1),
            k_x2: flip(&pos.k_x2),
            k_r: flip(&pos.k_r),
            plant_sign: PlantSign::Negative,
            ..pos.clone()
        };
        let mut a = LyapunovMrac::new(pos, TS).unwrap();
        let mut b = LyapunovMrac::new(neg, TS).unwrap();
        let ra = run(&mut a, 0.4, 5);
        let rb = run(&mut b, -0.4, 5);
        for (x, y) in ra.iter().zip(&rb) {
            assert_eq!(x.0, y.0, "same position");
            assert_eq!(x.1, -y.1, "mirrored actuation");
        }
        assert_eq!(a.gains().map(|g| -g), b.gains());
    }

    #[test]
    fn adaptation_freezes_while_the_actuator_saturates() {
        let spec = LyapunovMracSpec {
            output_limit: 0.05,
            ..spec_for_gain(1.0, 200.0)
        };
        let initial = [spec.k_x1.initial, spec.k_x2.initial, spec.k_r.initial];
        let mut c = LyapunovMrac::new(spec, TS).unwrap();
        // A +1 step needs u = 8 at first; 0.05 keeps the loop saturated for a long time.
        let rows = run(&mut c, 0.4, 1);
        assert!(rows[..50].iter().all(|r| r.1 == 0.05));
        assert!(signal(&rows[49].2, "e_m").abs() > 0.0);
        assert_eq!(c.gains(), initial);
    }
}
