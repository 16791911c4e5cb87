//! Gain-scheduled PID: gains interpolated from a table over a scheduling variable, applied
//! bumplessly each sample (the integral absorbs gain changes, see `Pid::set_gains`).

use super::pid::Pid;
use super::{Controller, ControllerSignal, SignalKind, SignalUnit};
use crate::scenario::controller::gain_schedule::{GainPoint, GainScheduleSpec, ScheduleVariable};
use crate::scenario::controller::pid::PidSpec;

impl GainScheduleSpec {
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
    use crate::config::Check;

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
