//! Gain-scheduled PID: gains interpolated from a table over a scheduling variable, applied
//! bumplessly each sample (the integral absorbs gain changes, see `Pid::set_gains`).

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pid::{default_filter, default_true, Pid, PidSpec};
use super::{Controller, ControllerSignal, SignalKind, SignalUnit};
use crate::config::Check;
use crate::error::Result;

/// What the gains are scheduled on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ScheduleVariable {
    /// The reference.
    Reference,
    /// The measurement.
    Position,
    /// Filtered derivative of the measurement [unit/s].
    Velocity,
    /// Sign of the last non-zero reference change: +1 moving up, -1 moving down (+1 before
    /// the first change). Held while the reference stays constant, so the gains of a move
    /// also hold while it settles. Needs exactly the breakpoints `[-1, 1]`.
    Direction,
}

/// Gains at one breakpoint of the scheduling variable.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainPoint {
    /// Value of the scheduling variable.
    pub at: f64,
    /// Proportional gain here, as [`PidSpec::kp`].
    pub kp: f64,
    /// Integral gain here [per second]; 0 when omitted.
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain here [seconds]; 0 when omitted.
    #[serde(default)]
    pub kd: f64,
}

/// Gain-scheduled PID. Gains are linear between breakpoints and held beyond the ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainScheduleSpec {
    /// What the gains are interpolated over.
    pub variable: ScheduleVariable,
    /// Breakpoints in strictly increasing `at`.
    pub points: Vec<GainPoint>,
    /// Time constant of the derivative (and velocity) filter [s].
    #[serde(default = "default_filter")]
    pub derivative_filter_secs: f64,
    /// Symmetric actuator limit.
    pub output_limit: f64,
    /// Clamping anti-windup, as [`PidSpec::anti_windup`]; on when omitted.
    #[serde(default = "default_true")]
    pub anti_windup: bool,
}

impl GainScheduleSpec {
    /// Check the fields; an error names `{key}.<field>` in `check`'s file.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        if self.points.is_empty() {
            return Err(check.error(&k("points"), "needs at least one breakpoint"));
        }
        for (i, p) in self.points.iter().enumerate() {
            check.finite(&k(&format!("points[{i}].at")), p.at)?;
            check.finite(&k(&format!("points[{i}].kp")), p.kp)?;
            check.finite(&k(&format!("points[{i}].ki")), p.ki)?;
            check.finite(&k(&format!("points[{i}].kd")), p.kd)?;
        }
        if let Some(i) = self.points.windows(2).position(|w| w[1].at <= w[0].at) {
            return Err(check.error(
                &k(&format!("points[{}].at", i + 1)),
                "breakpoints must increase strictly",
            ));
        }
        if self.variable == ScheduleVariable::Direction {
            let ats: Vec<f64> = self.points.iter().map(|p| p.at).collect();
            if ats != [-1.0, 1.0] {
                return Err(check.error(
                    &k("points"),
                    "`direction` takes two points, at = -1 (moving down) and at = 1 (moving up)",
                ));
            }
        }
        check.positive(&k("derivative_filter_secs"), self.derivative_filter_secs)?;
        check.positive(&k("output_limit"), self.output_limit)
    }

    /// (kp, ki, kd) at `x`: linear between breakpoints, clamped at the ends.
    pub fn gains_at(&self, x: f64) -> (f64, f64, f64) {
        let g = |p: &GainPoint| (p.kp, p.ki, p.kd);
        let (Some(first), Some(last)) = (self.points.first(), self.points.last()) else {
            return (0.0, 0.0, 0.0);
        };
        if x.is_nan() || x <= first.at {
            return g(first);
        }
        if x >= last.at {
            return g(last);
        }
        // Linear scan: tables are short, and an unvalidated unsorted table cannot index out.
        for w in self.points.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            if x <= b.at && b.at > a.at {
                let t = ((x - a.at) / (b.at - a.at)).clamp(0.0, 1.0);
                let lerp = |u: f64, v: f64| u + t * (v - u);
                return (lerp(a.kp, b.kp), lerp(a.ki, b.ki), lerp(a.kd, b.kd));
            }
        }
        g(last)
    }
}

/// A running gain-scheduled PID.
#[derive(Clone, Debug)]
pub struct GainSchedule {
    spec: GainScheduleSpec,
    ts_secs: f64,
    pid: Pid,
    velocity: f64,
    last_measurement: Option<f64>,
    last_reference: Option<f64>,
    direction: f64,
    schedule: f64,
}

impl GainSchedule {
    /// A schedule at rest with sample time `ts_secs` [s], starting with the gains at 0.
    pub fn new(spec: GainScheduleSpec, ts_secs: f64) -> Self {
        let (kp, ki, kd) = spec.gains_at(0.0);
        let pid = Pid::new(
            PidSpec {
                kp,
                ki,
                kd,
                derivative_filter_secs: spec.derivative_filter_secs,
                output_limit: spec.output_limit,
                anti_windup: spec.anti_windup,
            },
            ts_secs,
        );
        Self {
            spec,
            ts_secs,
            pid,
            velocity: 0.0,
            last_measurement: None,
            last_reference: None,
            direction: 1.0,
            schedule: 0.0,
        }
    }

    fn schedule_value(&mut self, reference: f64, measurement: f64) -> f64 {
        let last_y = self.last_measurement.unwrap_or(measurement);
        self.last_measurement = Some(measurement);
        let tf = self.spec.derivative_filter_secs;
        self.velocity = (tf * self.velocity + measurement - last_y) / (tf + self.ts_secs);
        let dr = reference - self.last_reference.unwrap_or(reference);
        self.last_reference = Some(reference);
        if dr != 0.0 {
            self.direction = dr.signum();
        }
        match self.spec.variable {
            ScheduleVariable::Reference => reference,
            ScheduleVariable::Position => measurement,
            ScheduleVariable::Velocity => self.velocity,
            ScheduleVariable::Direction => self.direction,
        }
    }
}

impl Controller for GainSchedule {
    fn update(&mut self, reference: f64, measurement: f64) -> f64 {
        self.schedule = self.schedule_value(reference, measurement);
        let (kp, ki, kd) = self.spec.gains_at(self.schedule);
        if (kp, ki, kd) != self.pid.gains() {
            self.pid.set_gains(kp, ki, kd);
        }
        self.pid.update(reference, measurement)
    }

    fn signals(&self) -> Vec<ControllerSignal> {
        let (kp, ki, kd) = self.pid.gains();
        vec![
            ControllerSignal::new(
                "schedule",
                SignalKind::Schedule,
                SignalUnit::One,
                self.schedule,
            ),
            ControllerSignal::gain("kp", kp),
            ControllerSignal::gain("ki", ki),
            ControllerSignal::gain("kd", kd),
        ]
    }

    fn output_limit(&self) -> f64 {
        self.spec.output_limit
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(at: f64, kp: f64, ki: f64, kd: f64) -> GainPoint {
        GainPoint { at, kp, ki, kd }
    }

    fn spec(variable: ScheduleVariable, points: Vec<GainPoint>) -> GainScheduleSpec {
        GainScheduleSpec {
            variable,
            points,
            derivative_filter_secs: 0.01,
            output_limit: 100.0,
            anti_windup: true,
        }
    }

    #[test]
    fn gains_interpolate_between_and_hold_beyond_breakpoints() {
        let s = spec(
            ScheduleVariable::Position,
            vec![
                point(-1.0, 1.0, 0.0, 0.1),
                point(0.0, 2.0, 1.0, 0.2),
                point(2.0, 6.0, 3.0, 0.0),
            ],
        );
        assert_eq!(s.gains_at(0.0), (2.0, 1.0, 0.2));
        assert_eq!(s.gains_at(2.0), (6.0, 3.0, 0.0));
        assert_eq!(s.gains_at(-1.0), (1.0, 0.0, 0.1));
        let (kp, ki, kd) = s.gains_at(0.5);
        assert!((kp - 3.0).abs() < 1e-12 && (ki - 1.5).abs() < 1e-12 && (kd - 0.15).abs() < 1e-12);
        let (kp, _, _) = s.gains_at(-0.25);
        assert!((kp - 1.75).abs() < 1e-12);
        assert_eq!(s.gains_at(-7.0), (1.0, 0.0, 0.1));
        assert_eq!(s.gains_at(9.0), (6.0, 3.0, 0.0));
    }

    #[test]
    fn running_controller_uses_the_scheduled_gains() {
        let s = spec(
            ScheduleVariable::Reference,
            vec![point(0.0, 1.0, 0.0, 0.0), point(1.0, 3.0, 0.0, 0.0)],
        );
        let mut c = GainSchedule::new(s, 0.01);
        // First sample: no earlier error to keep continuous, so kp(0.5) = 2 acts on it all.
        assert!((c.update(0.5, 0.0) - 1.0).abs() < 1e-12);
        let sig = c.signals();
        assert_eq!((sig[0].name, sig[0].value), ("schedule", 0.5));
        assert_eq!(sig[0].kind, SignalKind::Schedule);
        assert_eq!((sig[1].name, sig[1].value), ("kp", 2.0));
        assert_eq!(sig[1].kind, SignalKind::Gain);
    }

    #[test]
    fn direction_switches_gain_tables_with_the_reference_motion() {
        let s = spec(
            ScheduleVariable::Direction,
            vec![point(-1.0, 1.0, 0.5, 0.0), point(1.0, 4.0, 2.0, 0.0)],
        );
        let mut c = GainSchedule::new(s, 0.01);
        let kp = |c: &GainSchedule| c.signals()[1].value;
        c.update(0.0, 0.0);
        assert_eq!(
            (c.signals()[0].value, kp(&c)),
            (1.0, 4.0),
            "up before any move"
        );
        c.update(-0.1, 0.0);
        assert_eq!((c.signals()[0].value, kp(&c)), (-1.0, 1.0), "moving down");
        c.update(-0.1, -0.05);
        assert_eq!(kp(&c), 1.0, "held while the reference stays");
        c.update(0.2, -0.05);
        assert_eq!(
            (c.signals()[0].value, kp(&c)),
            (1.0, 4.0),
            "moving up again"
        );
        assert_eq!((c.signals()[2].name, c.signals()[2].value), ("ki", 2.0));
    }

    #[test]
    fn velocity_schedule_follows_the_filtered_rate() {
        let s = spec(
            ScheduleVariable::Velocity,
            vec![point(0.0, 1.0, 0.0, 0.0), point(2.0, 5.0, 0.0, 0.0)],
        );
        let mut c = GainSchedule::new(s, 0.01);
        for k in 0..500 {
            c.update(0.0, 0.01 * k as f64); // 1 unit/s
        }
        let sig = c.signals();
        assert!((sig[0].value - 1.0).abs() < 1e-9, "{sig:?}");
        assert!((sig[1].value - 3.0).abs() < 1e-8, "{sig:?}");
    }

    #[test]
    fn unvalidated_tables_and_limits_do_not_panic() {
        let mut s = spec(
            ScheduleVariable::Position,
            vec![
                point(0.0, 1.0, 0.0, 0.0),
                point(5.0, 2.0, 0.0, 0.0),
                point(1.0, 3.0, 0.0, 0.0),
            ],
        );
        s.output_limit = f64::NAN;
        assert!(s
            .validate(
                &Check {
                    path: std::path::Path::new("x"),
                    text: None
                },
                "c"
            )
            .is_err());
        let mut c = GainSchedule::new(s, 0.01);
        for y in [0.5, 2.0, 4.0, f64::NAN] {
            let _ = c.update(1.0, y);
        }
    }
}
