//! The `gain_scheduled` controller entry: PID gains at breakpoints of a scheduling variable.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pid::{default_filter, default_true};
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
    /// Proportional gain at this breakpoint [actuator unit / output unit].
    pub kp: f64,
    /// Integral gain at this breakpoint [actuator unit / (output unit * s)]; default 0.
    #[serde(default)]
    pub ki: f64,
    /// Derivative gain at this breakpoint [actuator unit * s / output unit]; default 0.
    #[serde(default)]
    pub kd: f64,
}

/// Gain-scheduled PID. Gains are linear between breakpoints and held beyond the ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct GainScheduleSpec {
    /// What the gains are scheduled on.
    pub variable: ScheduleVariable,
    /// Breakpoints in strictly increasing `at`.
    pub points: Vec<GainPoint>,
    /// Time constant of the derivative (and velocity) filter [s].
    #[serde(default = "default_filter")]
    pub derivative_filter_secs: f64,
    /// Symmetric actuator limit.
    pub output_limit: f64,
    /// Stop integrating while the output saturates and the error pushes further into it
    /// (default on).
    #[serde(default = "default_true")]
    pub anti_windup: bool,
}

impl GainScheduleSpec {
    /// Check the breakpoints (non-empty, finite, strictly increasing, `[-1, 1]` for
    /// `direction`), filter and limit; `key` is the entry's path, for messages.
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
}
