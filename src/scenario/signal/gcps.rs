//! The `gcps` signal entry: growing constant pulses. Generation is in `excite::gcps`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// Pulse `k = 0, 1, 2, ...` lasts `width_k = first_width_samples + k * growth_samples`
/// samples (linear growth) at `offset + (-1)^k * amplitude`; pulses follow back to back from
/// sample 0, the first one positive.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Gcps {
    /// Pulse height above and below `offset`, in the channel's unit.
    pub amplitude: f64,
    /// Level the pulses alternate about (default 0).
    #[serde(default)]
    pub offset: f64,
    /// Width of the first pulse, in samples (>= 1).
    pub first_width_samples: usize,
    /// Samples added to each following pulse's width.
    pub growth_samples: usize,
}

impl Gcps {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.finite(&format!("{key}.amplitude"), self.amplitude)?;
        check.finite(&format!("{key}.offset"), self.offset)?;
        if self.first_width_samples == 0 {
            return Err(check.error(&format!("{key}.first_width_samples"), "must be >= 1"));
        }
        Ok(())
    }
}
