//! The `aprbs` signal entry: amplitude-modulated PRBS. Generation is in `excite::aprbs`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::prbs::one;
use super::prbs::validate_clocking;
use crate::config::Check;
use crate::error::Result;

/// A new level, uniform in `[low, high]`, at the first sample and at every sample where the
/// PRBS of the same `order`, `clock_samples` and `shift_clocks` switches; held in between.
///
/// Without `shift_clocks` the register start is drawn from the signal's random stream
/// (uniform over the register period) before the levels, so two records get different
/// switching instants as well as different levels. An explicit `shift_clocks` fixes the
/// start, as MATLAB's `idinput` does: then only the levels depend on the stream.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Aprbs {
    /// Register order n (2..=24) of the underlying PRBS.
    pub order: u32,
    /// Samples per PRBS clock (>= 1).
    #[serde(default = "one")]
    pub clock_samples: usize,
    /// PRBS clocks to skip at the start. Leave it out to draw the start from the signal's
    /// random stream (different switching instants per record); set it for a fixed start.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shift_clocks: Option<u64>,
    /// Lower bound of the levels, in the channel's unit (finite).
    pub low: f64,
    /// Upper bound of the levels, in the channel's unit (>= `low`).
    pub high: f64,
}

impl Aprbs {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        validate_clocking(check, key, self.order, self.clock_samples)?;
        check.finite(&format!("{key}.low"), self.low)?;
        check.finite(&format!("{key}.high"), self.high)?;
        if self.high < self.low {
            return Err(check.error(
                &format!("{key}.high"),
                format!("{} must be >= low = {}", self.high, self.low),
            ));
        }
        Ok(())
    }
}
