//! The `pid` controller entry: gains and limits.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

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
    /// Stop integrating while the output saturates and the error pushes further into it.
    /// Off only to show what windup does.
    #[serde(default = "default_true")]
    pub anti_windup: bool,
}

pub(crate) fn default_filter() -> f64 {
    0.01
}

pub(crate) fn default_true() -> bool {
    true
}

impl PidSpec {
    /// Check that the gains are finite and the filter and limit positive; `key` is the
    /// entry's path, for messages.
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
