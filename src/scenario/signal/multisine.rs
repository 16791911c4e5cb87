//! The `multisine` signal entry. Generation is in `excite::multisine`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// What `amplitude` fixes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Normalize {
    /// Largest `|x - offset|` (over one period with `period_samples`, else over the record).
    #[default]
    Peak,
    /// Root mean square of `x - offset` (exact for harmonics below Nyquist).
    Rms,
}

/// `x(t) = offset + c * sum_k a_k cos(2 pi h_k t / T + phi_k)` with Schroeder phases
/// `phi_k = -pi k (k - 1) / K` (k = 1..K the position in the harmonic list), relative
/// amplitudes `a_k` (1 by default) and `c` chosen so the peak or RMS equals `amplitude`.
/// Give exactly one of `period_samples` / `base_frequency_hz` and one of `harmonics` /
/// `odd_up_to` / `up_to`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Multisine {
    /// Peak or RMS of `x - offset` (per `normalize`), in the channel's unit.
    pub amplitude: f64,
    /// Constant added to the sum (default 0).
    #[serde(default)]
    pub offset: f64,
    /// Whether `amplitude` fixes the peak or the RMS (default `peak`).
    #[serde(default)]
    pub normalize: Normalize,
    /// Base period T in samples; harmonics must lie below period_samples / 2.
    #[serde(default)]
    pub period_samples: Option<usize>,
    /// Base frequency 1 / T [Hz]; harmonics should lie below Nyquist (not checkable here).
    #[serde(default)]
    pub base_frequency_hz: Option<f64>,
    /// Harmonic numbers, strictly increasing, >= 1.
    #[serde(default)]
    pub harmonics: Option<Vec<u32>>,
    /// Preset: odd harmonics 1, 3, ..., up to this number.
    #[serde(default)]
    pub odd_up_to: Option<u32>,
    /// Preset: all harmonics 1, 2, ..., up to this number.
    #[serde(default)]
    pub up_to: Option<u32>,
    /// Relative amplitude per harmonic (same length as the harmonic list); equal by default.
    #[serde(default)]
    pub amplitudes: Option<Vec<f64>>,
}

impl Multisine {
    /// The harmonic numbers in use.
    pub fn harmonic_list(&self) -> Vec<u32> {
        match (&self.harmonics, self.odd_up_to, self.up_to) {
            (Some(h), _, _) => h.clone(),
            (None, Some(m), _) => (1..=m).step_by(2).collect(),
            (None, None, Some(m)) => (1..=m).collect(),
            (None, None, None) => Vec::new(),
        }
    }

    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        check.finite(&k("amplitude"), self.amplitude)?;
        check.finite(&k("offset"), self.offset)?;
        let given = [
            self.harmonics.is_some(),
            self.odd_up_to.is_some(),
            self.up_to.is_some(),
        ];
        if given.iter().filter(|&&g| g).count() != 1 {
            return Err(check.error(key, "give exactly one of `harmonics`, `odd_up_to`, `up_to`"));
        }
        let h = self.harmonic_list();
        if h.is_empty() || h[0] == 0 {
            return Err(check.error(&k("harmonics"), "needs at least one harmonic, all >= 1"));
        }
        if h.windows(2).any(|w| w[1] <= w[0]) {
            return Err(check.error(&k("harmonics"), "must increase strictly"));
        }
        match (self.period_samples, self.base_frequency_hz) {
            (Some(p), None) => {
                let top = h[h.len() - 1] as usize;
                if 2 * top >= p {
                    return Err(check.error(
                        &k("period_samples"),
                        format!(
                            "{p} samples cannot carry harmonic {top}: need > {}",
                            2 * top
                        ),
                    ));
                }
            }
            (None, Some(f)) => check.positive(&k("base_frequency_hz"), f)?,
            _ => {
                return Err(check.error(
                    key,
                    "give exactly one of `period_samples`, `base_frequency_hz`",
                ))
            }
        }
        if let Some(a) = &self.amplitudes {
            if a.len() != h.len() {
                return Err(check.error(
                    &k("amplitudes"),
                    format!("has {} entries for {} harmonics", a.len(), h.len()),
                ));
            }
            for (i, v) in a.iter().enumerate() {
                check.non_negative(&k(&format!("amplitudes[{i}]")), *v)?;
            }
        }
        Ok(())
    }
}
