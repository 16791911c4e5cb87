//! Model-reference adaptive PID with the MIT rule (Åström & Wittenmark, *Adaptive Control*,
//! ch. 5): the gains follow the gradient of `J = e_m^2 / 2`, `e_m = y - y_model`.
//!
//! Control law (derivative on the measurement, so reference steps do not kick):
//! `u = kp e + ki xi + kd v`, `e = r - y`, `xi = integral of e`, `v` = filtered `-dy/dt`.
//!
//! Sensitivities: `de_m/dtheta_j = dy/dtheta_j`, which for a positive plant gain is a positive
//! multiple of `phi_j = du/dtheta_j` (`e`, `xi`, `v`) filtered through the closed loop. Near
//! matching the closed loop is the reference model, so `psi_j = G_m phi_j` with the unit-DC-gain
//! reference model `G_m`; the unknown positive factor is folded into `gamma_j`.
//!
//! Sign convention: `dtheta_j = -gamma_j e_m psi_j ts` (plain) or
//! `dtheta_j = -gamma_j e_m psi_j ts / (alpha + psi' psi)` (normalised), `gamma_j >= 0`. Example:
//! kp too low, so on a rising step `y < y_model` (`e_m < 0`) while `e > 0` (`psi_kp > 0`):
//! kp grows. The plant gain (du -> dy) must be positive; flip the actuator sign otherwise.
//!
//! While the unclamped output exceeds the limit the plant does not see the law the gradient
//! assumes, so adaptation and integration freeze.

use super::measured_rate::MeasuredRate;
use super::reference_model::ReferenceModel;
use super::{Controller, ControllerSignal, SignalKind, SignalUnit};
use crate::bounded::saturate;
use crate::error::Result;
use crate::scenario::controller::mrac::{AdaptiveGainSpec, MitMracSpec};

impl AdaptiveGainSpec {
    pub(crate) fn clamp(&self, v: f64) -> f64 {
        // max/min rather than clamp: never panics on an unvalidated min > max.
        v.max(self.min).min(self.max)
    }

    /// `gain + step`, kept in the bounds; a non-finite step (diverged loop) leaves the gain
    /// where it was.
    pub(crate) fn adapt(&self, gain: f64, step: f64) -> f64 {
        if step.is_finite() {
            self.clamp(gain + step)
        } else {
            gain
        }
    }
}

/// A running MIT-rule adaptive PID; build it from a validated spec.
#[derive(Clone, Debug)]
pub struct MitMrac {
    spec: MitMracSpec,
    ts_secs: f64,
    /// [kp, ki, kd].
    theta: [f64; 3],
    model: ReferenceModel,
    /// Reference-model filters of the regressors e, xi, v.
    psi_filters: [ReferenceModel; 3],
    integral: f64,
    /// Filtered `-dy/dt`.
    rate: f64,
    measured: MeasuredRate,
    y_model: f64,
    e_m: f64,
}

impl MitMrac {
    /// An error if the reference model's parameters are not finite and > 0.
    pub fn new(spec: MitMracSpec, ts_secs: f64) -> Result<Self> {
        let model = ReferenceModel::new(spec.wn_rad_s, spec.zeta, ts_secs)?;
        Ok(Self {
            theta: [spec.kp.initial, spec.ki.initial, spec.kd.initial],
            psi_filters: [model.clone(), model.clone(), model.clone()],
            model,
            spec,
            ts_secs,
            integral: 0.0,
            rate: 0.0,
            measured: MeasuredRate::default(),
            y_model: 0.0,
            e_m: 0.0,
        })
    }

    /// Current [kp, ki, kd].
    pub fn gains(&self) -> [f64; 3] {
        self.theta
    }
}

impl Controller for MitMrac {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        let s = &self.spec;
        let (rate, first) =
            self.measured
                .update(measurement, s.derivative_filter_secs, self.ts_secs);
        if first {
            // The model starts at rest where the plant is, so e_m starts at 0.
            self.model.reset_to(measurement);
        }
        self.rate = -rate;
        let e = reference - measurement;
        self.y_model = self.model.output();
        self.e_m = measurement - self.y_model;
        let phi = [e, self.integral, self.rate];
        let psi = [
            self.psi_filters[0].output(),
            self.psi_filters[1].output(),
            self.psi_filters[2].output(),
        ];
        let [kp, ki, kd] = self.theta;
        let unclamped = kp * phi[0] + ki * phi[1] + kd * phi[2];
        let u = saturate(unclamped, s.output_limit);
        if unclamped.abs() <= s.output_limit {
            let norm = if s.normalised {
                s.alpha + psi.iter().map(|p| p * p).sum::<f64>()
            } else {
                1.0
            };
            let bounds = [&s.kp, &s.ki, &s.kd];
            for j in 0..3 {
                let step = -bounds[j].gamma * self.e_m * psi[j] * self.ts_secs / norm;
                self.theta[j] = bounds[j].adapt(self.theta[j], step);
            }
            self.integral += e * self.ts_secs;
        }
        for (f, p) in self.psi_filters.iter_mut().zip(phi) {
            f.step(p);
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
            ControllerSignal::gain("kp", self.theta[0]),
            ControllerSignal::gain("ki", self.theta[1]),
            ControllerSignal::gain("kd", self.theta[2]),
        ]
    }

    fn output_limit(&self) -> f64 {
        self.spec.output_limit
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nalgebra::Vector2;

    /// One simulated sample: (y, u, the controller's signals).
    pub(crate) type Row = (f64, f64, Vec<(&'static str, f64)>);

    /// Exact ZOH discretisation of the DC-motor position plant `K / (s (tau s + 1))`.
    pub(crate) struct Motor {
        phi: nalgebra::Matrix2<f64>,
        gamma: Vector2<f64>,
        x: Vector2<f64>,
    }

    impl Motor {
        pub(crate) fn new(gain: f64, tau_secs: f64, ts_secs: f64) -> Self {
            let a = nalgebra::Matrix2::new(0.0, 1.0, 0.0, -1.0 / tau_secs);
            let (phi, gamma) = crate::linsys::zoh(&a, &Vector2::new(0.0, gain / tau_secs), ts_secs);
            Self {
                phi,
                gamma,
                x: Vector2::zeros(),
            }
        }
        pub(crate) fn position(&self) -> f64 {
            self.x[0]
        }
        pub(crate) fn step(&mut self, u: f64) {
            self.x = self.phi * self.x + self.gamma * u;
        }
    }

    pub(crate) const TS: f64 = 0.01;
    pub(crate) const TAU: f64 = 0.5;
    /// Samples per square-wave period (4 s: 2 s at +1, 2 s at -1).
    pub(crate) const PERIOD: usize = 400;

    pub(crate) fn square(k: usize) -> f64 {
        if (k % PERIOD) < PERIOD / 2 {
            1.0
        } else {
            -1.0
        }
    }

    /// Closed loop on the motor; returns per-sample (y, u, signals).
    pub(crate) fn run(c: &mut dyn Controller, gain: f64, periods: usize) -> Vec<Row> {
        let mut plant = Motor::new(gain, TAU, TS);
        (0..periods * PERIOD)
            .map(|k| {
                let y = plant.position();
                let u = c.update(square(k), y);
                plant.step(u);
                let s = c.signals().iter().map(|s| (s.name, s.value)).collect();
                (y, u, s)
            })
            .collect()
    }

    pub(crate) fn signal(s: &[(&'static str, f64)], name: &str) -> f64 {
        s.iter().find(|(n, _)| *n == name).map_or(f64::NAN, |p| p.1)
    }

    /// Model wn = 4 rad/s, zeta = 0.8. For K / (s (tau s + 1)) a PD with derivative on y
    /// matches it exactly: kp = tau wn^2 / K, kd = (2 zeta wn tau - 1) / K, ki = 0. Tuned for
    /// K = 1: kp = 8, kd = 2.2; the plant has K = 2.5, where the match is kp = 3.2, kd = 0.88.
    fn spec([g_kp, g_ki, g_kd]: [f64; 3], normalised: bool) -> MitMracSpec {
        let g = |initial: f64, gamma: f64| AdaptiveGainSpec {
            initial,
            gamma,
            min: -1e4,
            max: 1e4,
        };
        MitMracSpec {
            wn_rad_s: 4.0,
            zeta: 0.8,
            kp: g(8.0, g_kp),
            ki: g(0.0, g_ki),
            kd: g(2.2, g_kd),
            normalised,
            alpha: 1.0,
            derivative_filter_secs: 0.01,
            output_limit: 1e6,
        }
    }

    fn iae_e_m(rows: &[Row], period: usize) -> f64 {
        rows[period * PERIOD..(period + 1) * PERIOD]
            .iter()
            .map(|r| signal(&r.2, "e_m").abs() * TS)
            .sum()
    }

    fn adapts(gammas: [f64; 3], normalised: bool, periods: usize) {
        let mut c = MitMrac::new(spec(gammas, normalised), TS).unwrap();
        let rows = run(&mut c, 2.5, periods);
        let first = iae_e_m(&rows, 0);
        let last = iae_e_m(&rows, periods - 1);
        let [kp, ki, kd] = c.gains();
        eprintln!(
            "MIT normalised={normalised} gamma {gammas:?}: IAE(e_m) first {first:.5} last {last:.5} \
             ratio {:.2}; kp {kp:.3} ki {ki:.3} kd {kd:.3} (match 3.2, 0, 0.88)",
            first / last
        );
        assert!(first >= 5.0 * last, "IAE first {first}, last {last}");
        assert!(
            (kp - 3.2).abs() < 0.4 && (kd - 0.88).abs() < 0.15,
            "kp {kp}, kd {kd}"
        );
        assert!(ki.abs() < 0.5, "ki {ki}");
    }

    #[test]
    fn plain_mit_rule_adapts_to_a_plant_gain_off_by_2_5() {
        adapts([8.0, 0.5, 2.0], false, 100);
    }

    #[test]
    fn normalised_mit_rule_adapts_to_a_plant_gain_off_by_2_5() {
        adapts([20.0, 2.0, 20.0], true, 60);
    }

    #[test]
    fn reference_model_output_does_not_depend_on_the_plant() {
        let ym = |gain: f64| -> Vec<f64> {
            let mut c = MitMrac::new(spec([8.0, 0.5, 2.0], false), TS).unwrap();
            run(&mut c, gain, 2)
                .iter()
                .map(|r| signal(&r.2, "y_model"))
                .collect()
        };
        let (a, b) = (ym(2.5), ym(0.3));
        assert_eq!(a, b);
        // And it is the model's own step response (closed form, wn = 4, zeta = 0.8).
        let (wn, zeta) = (4.0_f64, 0.8_f64);
        let root = (1.0 - zeta * zeta).sqrt();
        for (k, ym) in a.iter().enumerate().take(PERIOD / 2) {
            let t = k as f64 * TS;
            let exact =
                1.0 - (-zeta * wn * t).exp() / root * (wn * root * t + root.atan2(zeta)).sin();
            assert!((ym - exact).abs() < 1e-9, "t = {t}: {ym} vs {exact}");
        }
    }

    fn max_abs_e_m(rows: &[Row]) -> f64 {
        rows.iter()
            .map(|r| signal(&r.2, "e_m").abs())
            .fold(
                0.0,
                |a, b| if b.is_nan() { f64::INFINITY } else { a.max(b) },
            )
    }

    /// On this loop the plain rule converges for gamma = [8, 0.5, 2], drifts to a poor limit
    /// cycle (gains ~3x too high) near 12x that, and diverges at 18.75x; the normalised rule
    /// with the same gamma stays bounded (it converges up to about 12x).
    #[test]
    fn large_gamma_destabilises_the_plain_rule_but_not_the_normalised_one() {
        let gamma = [150.0, 15.0, 37.5];
        let mut plain = MitMrac::new(spec(gamma, false), TS).unwrap();
        let rows_plain = run(&mut plain, 2.5, 40);
        let mut norm = MitMrac::new(spec(gamma, true), TS).unwrap();
        let rows_norm = run(&mut norm, 2.5, 40);
        let (ep, en) = (max_abs_e_m(&rows_plain), max_abs_e_m(&rows_norm));
        let (gp, gn) = (plain.gains(), norm.gains());
        eprintln!(
            "gamma {gamma:?}: max|e_m| plain {ep:.3e} gains {gp:?}; normalised {en:.3e} gains {gn:?}"
        );
        let blown = |g: [f64; 3]| g.iter().any(|v| v.abs() > 1e3);
        assert!(
            ep > 10.0 || blown(gp),
            "plain rule stayed bounded: {ep}, {gp:?}"
        );
        assert!(en < 1.0 && !blown(gn), "normalised rule: {en}, {gn:?}");
        assert!(gn.iter().all(|v| v.abs() < 20.0), "{gn:?}");
    }

    /// gamma = 0 is the MRAC's own PID at fixed gains: on a plant 2.5x off the design the
    /// model-following error is large, yet no gain moves by a bit.
    #[test]
    fn zero_gammas_freeze_every_gain() {
        let mut c = MitMrac::new(spec([0.0; 3], true), TS).unwrap();
        let rows = run(&mut c, 2.5, 4);
        assert!(max_abs_e_m(&rows) > 0.05);
        for r in &rows {
            let gains = [signal(&r.2, "kp"), signal(&r.2, "ki"), signal(&r.2, "kd")];
            assert_eq!(gains, [8.0, 0.0, 2.2]);
        }
    }

    #[test]
    fn adaptation_freezes_while_the_actuator_saturates() {
        let mut c = MitMrac::new(
            MitMracSpec {
                output_limit: 0.05,
                ..spec([8.0, 0.5, 2.0], false)
            },
            TS,
        )
        .unwrap();
        let rows = run(&mut c, 2.5, 1);
        assert!(rows[..50].iter().all(|r| r.1 == 0.05));
        assert!(signal(&rows[49].2, "e_m").abs() > 1e-3);
        assert_eq!(c.gains(), [8.0, 0.0, 2.2]);
    }
}
