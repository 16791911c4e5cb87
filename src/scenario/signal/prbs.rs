//! The `prbs` signal entry. The shift register and generation are in `excite::prbs`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;
use crate::excite::prbs::validate_clocking;

/// PRBS: `high` where the register outputs 1, `low` where it outputs 0. One period is
/// `(2^order - 1) * clock_samples` samples with one more `high` clock than `low` clocks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Prbs {
    /// Register order n (2..=24); period 2^n - 1 clocks.
    pub order: u32,
    /// Samples per clock (>= 1); sets the bandwidth to about 1 / clock_samples of Nyquist.
    #[serde(default = "one")]
    pub clock_samples: usize,
    /// Clocks to skip at the start, for shifted copies on other channels.
    #[serde(default)]
    pub shift_clocks: u64,
    /// Level where the register outputs 0, in the channel's unit.
    pub low: f64,
    /// Level where the register outputs 1, in the channel's unit.
    pub high: f64,
}

pub(crate) fn one() -> usize {
    1
}

impl Prbs {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        validate_clocking(check, key, self.order, self.clock_samples)?;
        check.finite(&format!("{key}.low"), self.low)?;
        check.finite(&format!("{key}.high"), self.high)
    }
}
