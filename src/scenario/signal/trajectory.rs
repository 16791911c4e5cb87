//! The point-to-point signal entries: `cubic_chain` and `trapezoid`. Generation is in
//! `excite::trajectory`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// Random cubic point-to-point chain in `[min, max]`: from `start` (the range's midpoint by
/// default) each segment moves to a target drawn uniformly from the range points at least
/// `min_step` away, in a duration drawn uniformly from `[min_duration_secs,
/// max_duration_secs]`, with zero velocity at both ends. Segments are added until the chain
/// covers the record and numbers at least `segments`. Values are in the channel's unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CubicChain {
    /// Lower end of the range, in the channel's unit.
    pub min: f64,
    /// Upper end of the range, > `min`.
    pub max: f64,
    /// First value, inside the range; default the midpoint `(min + max) / 2`.
    #[serde(default)]
    pub start: Option<f64>,
    /// Minimum number of segments (>= 1).
    pub segments: usize,
    /// Shortest segment duration [s], > 0.
    pub min_duration_secs: f64,
    /// Longest segment duration [s], >= `min_duration_secs`.
    pub max_duration_secs: f64,
    /// Smallest move per segment, at most (max - min) / 2.
    #[serde(default)]
    pub min_step: f64,
}

impl CubicChain {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        check.finite(&k("min"), self.min)?;
        check.finite(&k("max"), self.max)?;
        if self.max <= self.min {
            return Err(check.error(
                &k("max"),
                format!("{} must be > min = {}", self.max, self.min),
            ));
        }
        if let Some(s) = self.start {
            check.in_range(&k("start"), s, self.min, self.max)?;
        }
        if self.segments == 0 {
            return Err(check.error(&k("segments"), "must be >= 1"));
        }
        check.positive(&k("min_duration_secs"), self.min_duration_secs)?;
        check.positive(&k("max_duration_secs"), self.max_duration_secs)?;
        if self.max_duration_secs < self.min_duration_secs {
            return Err(check.error(&k("max_duration_secs"), "must be >= min_duration_secs"));
        }
        check.in_range(
            &k("min_step"),
            self.min_step,
            0.0,
            (self.max - self.min) / 2.0,
        )
    }
}

/// Point-to-point moves through `points` (values), each from rest to rest with constant
/// acceleration `max_accel_per_sec2` up to `max_velocity_per_sec`, cruise, and symmetric
/// braking; a move too short to reach full speed is triangular (peak speed sqrt(d a)).
/// Each way-point is held for `dwell_secs`; the last value holds afterwards.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Trapezoid {
    /// Way-point values in the channel's unit, visited in order; the signal starts at the
    /// first. At least one.
    pub points: Vec<f64>,
    /// Speed limit in channel units per second.
    pub max_velocity_per_sec: f64,
    /// Acceleration limit in channel units per second squared.
    pub max_accel_per_sec2: f64,
    /// Hold at each way-point before the next move [s], >= 0 (default 0).
    #[serde(default)]
    pub dwell_secs: f64,
}

impl Trapezoid {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        if self.points.is_empty() {
            return Err(check.error(&k("points"), "needs at least one way-point"));
        }
        for (i, p) in self.points.iter().enumerate() {
            check.finite(&k(&format!("points[{i}]")), *p)?;
        }
        check.positive(&k("max_velocity_per_sec"), self.max_velocity_per_sec)?;
        check.positive(&k("max_accel_per_sec2"), self.max_accel_per_sec2)?;
        check.non_negative(&k("dwell_secs"), self.dwell_secs)
    }
}
