//! Discrete PID: derivative on the measurement through a first-order filter, clamping
//! anti-windup, output limits.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::Controller;
use crate::config::Check;
use crate::error::Result;

/// PID gains and limits. Gains are in SI: actuator unit per output unit (e.g. V/rad).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PidSpec {
    /// Proportional gain.
    pub kp: f64,
    /// Integral gain [per second].
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain [seconds].
    #[serde(default)]
    pub kd: f64,
    /// Time constant of the derivative filter [s].
    #[serde(default = "default_filter")]
    pub derivative_filter_secs: f64,
    /// Symmetric actuator limit: the output is clamped to +-this.
    pub output_limit: f64,
}

fn default_filter() -> f64 {
    0.01
}

impl PidSpec {
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.finite(&format!("{key}.kp"), self.kp)?;
        check.finite(&format!("{key}.ki"), self.ki)?;
        check.finite(&format!("{key}.kd"), self.kd)?;
        check.positive(
            &format!("{key}.derivative_filter_secs"),
            self.derivative_filter_secs,
        )?;
        check.positive(&format!("{key}.output_limit"), self.output_limit)
    }
}

/// A running PID.
#[derive(Clone, Debug)]
pub struct Pid {
    spec: PidSpec,
    ts_secs: f64,
    integral: f64,
    derivative: f64,
    last_measurement: Option<f64>,
}

impl Pid {
    pub fn new(spec: PidSpec, ts_secs: f64) -> Self {
        Self {
            spec,
            ts_secs,
            integral: 0.0,
            derivative: 0.0,
            last_measurement: None,
        }
    }
}

impl Controller for Pid {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        let s = &self.spec;
        let error = reference - measurement;
        // Backward-Euler filtered derivative of -y: no kick when the reference steps.
        let dy = measurement - self.last_measurement.unwrap_or(measurement);
        self.last_measurement = Some(measurement);
        let tf = s.derivative_filter_secs;
        self.derivative = (tf * self.derivative - s.kd * dy) / (tf + self.ts_secs);
        let unclamped = s.kp * error + self.integral + self.derivative;
        let u = unclamped.clamp(-s.output_limit, s.output_limit);
        // Integrate only when that does not push further into saturation.
        let winding_up = (unclamped > s.output_limit && error > 0.0)
            || (unclamped < -s.output_limit && error < 0.0);
        if !winding_up {
            self.integral += s.ki * self.ts_secs * error;
        }
        u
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
}
