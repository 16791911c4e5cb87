//! The `feed_forward` controller entry: a PID plus feed-forward gains.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pid::PidSpec;
use crate::config::Check;
use crate::error::Result;

/// PID plus velocity and Coulomb feed-forward from the reference.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FeedForwardSpec {
    /// The feedback part; its `output_limit` clamps the total.
    pub pid: PidSpec,
    /// Velocity feed-forward [actuator unit / (reference unit / s)].
    #[serde(default)]
    pub kv: f64,
    /// Coulomb feed-forward [actuator unit], applied with the sign of dr/dt.
    #[serde(default)]
    pub kc: f64,
    /// |dr/dt| below this counts as standing still (no Coulomb term) [reference unit / s].
    #[serde(default)]
    pub rate_deadband: f64,
    /// Time constant of the first-order filter on dr/dt [s]; 0 = raw difference.
    #[serde(default)]
    pub rate_filter_secs: f64,
}

impl FeedForwardSpec {
    /// Check the PID and the feed-forward values; `key` is the entry's path, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        self.pid.validate(check, &k("pid"))?;
        check.finite(&k("kv"), self.kv)?;
        check.finite(&k("kc"), self.kc)?;
        check.non_negative(&k("rate_deadband"), self.rate_deadband)?;
        check.non_negative(&k("rate_filter_secs"), self.rate_filter_secs)
    }
}
