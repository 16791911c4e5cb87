//! Discrete PID: derivative on the measurement through a first-order filter, clamping
//! anti-windup, output limits, bumpless gain changes.

use super::{Controller, ControllerSignal};
use crate::bounded::saturate;
use crate::scenario::controller::pid::PidSpec;

/// A running PID.
#[derive(Clone, Debug)]
pub struct Pid {
    spec: PidSpec,
    ts_secs: f64,
    /// Integral term, already multiplied by ki (so a ki change alone does not bump u).
    integral: f64,
    /// Filtered -dy/dt [output unit / s], without kd (so kd can change bumplessly).
    rate: f64,
    last_measurement: Option<f64>,
    last_error: f64,
}

impl Pid {
    /// A PID at rest (zero integral and rate) with sample time `ts_secs` [s].
    pub fn new(spec: PidSpec, ts_secs: f64) -> Self {
        Self {
            spec,
            ts_secs,
            integral: 0.0,
            rate: 0.0,
            last_measurement: None,
            last_error: 0.0,
        }
    }

    /// Current (kp, ki, kd).
    pub fn gains(&self) -> (f64, f64, f64) {
        (self.spec.kp, self.spec.ki, self.spec.kd)
    }

    /// Change the gains without a jump in the output: the integral absorbs the change of the
    /// proportional and derivative terms at the last error and rate, so the next output with
    /// the same error and rate equals the previous one. Non-finite gains are ignored.
    pub fn set_gains(&mut self, kp: f64, ki: f64, kd: f64) {
        if !(kp.is_finite() && ki.is_finite() && kd.is_finite()) {
            return;
        }
        let s = &mut self.spec;
        self.integral += (s.kp - kp) * self.last_error + (s.kd - kd) * self.rate;
        s.kp = kp;
        s.ki = ki;
        s.kd = kd;
    }

    /// Like `update`, with `offset` (e.g. a feed-forward) added before the clamp, so
    /// anti-windup sees the total actuation.
    pub fn update_with_offset(&mut self, reference: f64, measurement: f64, offset: f64) -> f64 {
        let s = &self.spec;
        let error = reference - measurement;
        // Backward-Euler filtered derivative of -y: no kick when the reference steps.
        let dy = measurement - self.last_measurement.unwrap_or(measurement);
        self.last_measurement = Some(measurement);
        let tf = s.derivative_filter_secs;
        self.rate = (tf * self.rate - dy) / (tf + self.ts_secs);
        let unclamped = s.kp * error + self.integral + s.kd * self.rate + offset;
        let u = saturate(unclamped, s.output_limit);
        // Integrate only when that does not push further into saturation.
        let winding_up = s.anti_windup
            && ((unclamped > s.output_limit && error > 0.0)
                || (unclamped < -s.output_limit && error < 0.0));
        if !winding_up {
            self.integral += s.ki * self.ts_secs * error;
        }
        self.last_error = error;
        u
    }
}

impl Controller for Pid {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        self.update_with_offset(reference, measurement, 0.0)
    }

    fn signals(&self) -> Vec<ControllerSignal> {
        vec![
            ControllerSignal::gain("kp", self.spec.kp),
            ControllerSignal::gain("ki", self.spec.ki),
            ControllerSignal::gain("kd", self.spec.kd),
        ]
    }

    fn output_limit(&self) -> f64 {
        self.spec.output_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> PidSpec {
        PidSpec {
            kp: 2.0,
            ki: 1.0,
            kd: 0.5,
            derivative_filter_secs: 0.05,
            output_limit: 1.0,
            anti_windup: true,
        }
    }

    #[test]
    fn reference_step_gives_no_derivative_kick() {
        let mut pid = Pid::new(spec(), 0.01);
        assert_eq!(pid.update(0.0, 0.0), 0.0);
        // Only the proportional part answers a reference step: 2 * 0.3 (+ one integral step after).
        assert!((pid.update(0.3, 0.0) - 0.6).abs() < 1e-12);
    }

    #[test]
    fn derivative_filter_reaches_kd_times_slope() {
        let mut pid = Pid::new(
            PidSpec {
                kp: 0.0,
                ki: 0.0,
                output_limit: 100.0,
                ..spec()
            },
            0.01,
        );
        let mut u = 0.0;
        for k in 0..2000 {
            u = pid.update(0.0, 0.01 * k as f64); // y ramps at 1 per second
        }
        assert!(
            (u + 0.5).abs() < 1e-9,
            "u = {u}, expected -kd * dy/dt = -0.5"
        );
    }

    #[test]
    fn saturation_stops_integration() {
        let mut pid = Pid::new(spec(), 0.01);
        for _ in 0..1000 {
            assert!(pid.update(10.0, 0.0) <= 1.0);
        }
        // After long saturation the integral has not wound up: the output leaves saturation
        // as soon as the error changes sign.
        assert!(pid.update(-0.1, 0.0) < 0.0);
    }

    /// Step of an integrator plant y' = u through a saturating PID; returns the peak.
    fn saturating_step_peak(anti_windup: bool) -> f64 {
        let ts = 0.01;
        let mut pid = Pid::new(
            PidSpec {
                kp: 4.0,
                ki: 4.0,
                kd: 0.0,
                anti_windup,
                ..spec()
            },
            ts,
        );
        let (mut y, mut peak) = (0.0_f64, 0.0_f64);
        for _ in 0..2000 {
            let u = pid.update(2.0, y);
            y += ts * u;
            peak = peak.max(y);
        }
        assert!((y - 2.0).abs() < 0.02, "settles at the reference, y = {y}");
        peak
    }

    #[test]
    fn anti_windup_reduces_overshoot_of_a_saturating_step() {
        let with = saturating_step_peak(true);
        let without = saturating_step_peak(false);
        // Without anti-windup the integral collects ~2 s of error during the 1/s ramp, which
        // must be paid back by an overshoot of the same area.
        assert!(with < 2.1, "peak with anti-windup {with}");
        assert!(without > with + 0.3, "peaks {without} vs {with}");
    }

    #[test]
    fn gain_change_at_steady_state_is_bumpless() {
        // Hold a constant error (no plant) so there is a steady integral and error.
        let mut pid = Pid::new(
            PidSpec {
                ki: 0.0,
                output_limit: 100.0,
                ..spec()
            },
            0.01,
        );
        let before = (0..100).map(|_| pid.update(1.0, 0.2)).last().unwrap_or(0.0);
        assert!((before - 1.6).abs() < 1e-12);
        pid.set_gains(5.0, 0.0, 3.0);
        let after = pid.update(1.0, 0.2);
        assert!((after - before).abs() < 1e-12, "{before} -> {after}");
        // The new kp acts on later error changes: +0.1 error gives +5 * 0.1.
        let next = pid.update(1.1, 0.2);
        assert!((next - after - 0.5).abs() < 1e-12, "{after} -> {next}");
        // Without the bumpless adjustment the output would have jumped by (5 - 2) * 0.8.
        assert_eq!(pid.gains(), (5.0, 0.0, 3.0));
    }
}
