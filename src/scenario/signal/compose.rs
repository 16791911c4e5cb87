//! The composed signal entries: `sum`, `concat`, `staircase`, `steps`. Generation is in
//! `excite::compose`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::SignalSpec;
use crate::config::Check;
use crate::error::Result;

/// Sample-wise sum of `signals`, generated in order from the same generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Sum {
    /// Signals to add, at least one; each draws from the shared random stream in turn.
    pub signals: Vec<SignalSpec>,
}

impl Sum {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.signals.is_empty() {
            return Err(check.error(&format!("{key}.signals"), "needs at least one signal"));
        }
        for (i, s) in self.signals.iter().enumerate() {
            s.validate(check, &format!("{key}.signals[{i}]"))?;
        }
        Ok(())
    }
}

/// One piece of a `concat`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// Length of this part [s], > 0.
    pub duration_secs: f64,
    /// Signal of this part, generated with its time origin at the part's first sample.
    pub signal: SignalSpec,
}

/// What a `concat` does after its last part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum After {
    /// Hold the last sample.
    #[default]
    Hold,
    /// Start again with the first part (the same samples, not new random draws).
    Repeat,
}

/// Parts back to back: part i starts at sample `round(T_i / ts)`, `T_i` the sum of the
/// earlier durations, and is generated for its own length with its own time origin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Concat {
    /// Parts in order, at least one.
    pub parts: Vec<Part>,
    /// What follows the last part (default `hold`).
    #[serde(default)]
    pub after: After,
}

impl Concat {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.parts.is_empty() {
            return Err(check.error(&format!("{key}.parts"), "needs at least one part"));
        }
        for (i, p) in self.parts.iter().enumerate() {
            check.positive(&format!("{key}.parts[{i}].duration_secs"), p.duration_secs)?;
            p.signal
                .validate(check, &format!("{key}.parts[{i}].signal"))?;
        }
        Ok(())
    }
}

/// Levels `start + j * step` for `j = 0..count`, each held `step_duration_secs`; the last
/// level then holds, or the staircase starts again with `repeat`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Staircase {
    /// First level, in the channel's unit.
    pub start: f64,
    /// Increment from one level to the next (negative for a descending staircase).
    pub step: f64,
    /// Time each level is held [s], > 0.
    pub step_duration_secs: f64,
    /// Number of levels, >= 1.
    pub count: usize,
    /// Start again from `start` after the last level instead of holding it (default false).
    #[serde(default)]
    pub repeat: bool,
}

impl Staircase {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.finite(&format!("{key}.start"), self.start)?;
        check.finite(&format!("{key}.step"), self.step)?;
        check.positive(
            &format!("{key}.step_duration_secs"),
            self.step_duration_secs,
        )?;
        if self.count == 0 {
            return Err(check.error(&format!("{key}.count"), "must be >= 1"));
        }
        Ok(())
    }
}

/// The given `values`, each held `hold_secs`; the last then holds, or all repeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Steps {
    /// Levels in order, in the channel's unit; at least one.
    pub values: Vec<f64>,
    /// Time each value is held [s], > 0.
    pub hold_secs: f64,
    /// Start again from the first value after the last instead of holding it (default false).
    #[serde(default)]
    pub repeat: bool,
}

impl Steps {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if self.values.is_empty() {
            return Err(check.error(&format!("{key}.values"), "needs at least one value"));
        }
        for (i, v) in self.values.iter().enumerate() {
            check.finite(&format!("{key}.values[{i}]"), *v)?;
        }
        check.positive(&format!("{key}.hold_secs"), self.hold_secs)
    }
}
