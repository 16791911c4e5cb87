//! The `filtered_noise` signal entry. Generation is in `excite::noise`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// `offset + sum_j h[j] w[k - j]` with `w` white Gaussian of standard deviation `std`,
/// applied causally; `taps - 1` extra white samples are drawn first so the output is
/// stationary from sample 0. `h` is a Blackman-windowed sinc with cut-off `cutoff_hz`
/// (clamped to Nyquist), normalised to unit DC gain, so the output standard deviation is
/// `std * sqrt(sum h^2)`, about `std * sqrt(2 cutoff_hz * ts)`. Delay: (taps - 1) / 2 samples.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FilteredNoise {
    /// Standard deviation of the white noise before filtering.
    pub std: f64,
    /// Cut-off frequency of the low-pass FIR [Hz], > 0; clamped to Nyquist.
    pub cutoff_hz: f64,
    /// FIR length, odd, >= 3; transition width about 5.5 / taps of the sample rate.
    #[serde(default = "default_taps")]
    pub taps: usize,
    /// Constant added to the filtered noise (default 0).
    #[serde(default)]
    pub offset: f64,
}

fn default_taps() -> usize {
    101
}

impl FilteredNoise {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.non_negative(&format!("{key}.std"), self.std)?;
        check.positive(&format!("{key}.cutoff_hz"), self.cutoff_hz)?;
        check.finite(&format!("{key}.offset"), self.offset)?;
        if self.taps < 3 || self.taps.is_multiple_of(2) {
            return Err(check.error(
                &format!("{key}.taps"),
                format!("{} must be odd and >= 3", self.taps),
            ));
        }
        Ok(())
    }
}
