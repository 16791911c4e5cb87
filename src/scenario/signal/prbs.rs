//! The `prbs` signal entry and the register checks it shares with `aprbs`. The shift
//! register and generation are in `excite::prbs`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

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

/// Lowest supported register order (period 3 clocks).
pub const MIN_ORDER: u32 = 2;
/// Highest supported register order (period 2^24 - 1 clocks).
pub const MAX_ORDER: u32 = 24;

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

/// The register order and clock of a `prbs` or `aprbs` entry.
pub(crate) fn validate_clocking(
    check: &Check,
    key: &str,
    order: u32,
    clock_samples: usize,
) -> Result<()> {
    if !(MIN_ORDER..=MAX_ORDER).contains(&order) {
        return Err(check.error(
            &format!("{key}.order"),
            format!("{order} must lie in [{MIN_ORDER}, {MAX_ORDER}]"),
        ));
    }
    if clock_samples == 0 {
        return Err(check.error(&format!("{key}.clock_samples"), "must be >= 1"));
    }
    Ok(())
}
