//! The `preprocess` table of a scenario file: which steps to apply to every series of a
//! dataset before identification, always in the order detrend -> low-pass -> decimate
//! (trends first so the filter's edge reflection sees no offset jump; filtering before
//! decimation is what the anti-aliasing filter does anyway). Example:
//!
//! ```toml
//! [preprocess]
//! detrend = "linear"
//! lowpass = { cutoff_hz = 0.2, transition_hz = 0.2, zero_phase = true }
//! decimate = 2
//! ```
//!
//! Applying the steps is in `data::preprocess`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// What to remove.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TrendKind {
    /// The sample mean (MATLAB `detrend(x, 0)`).
    Mean,
    /// The least-squares straight line over the sample index (MATLAB `detrend(x, 1)`).
    Linear,
}

/// Window of a [`LowpassSpec`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum WindowKind {
    /// Hamming window (default): 46 dB stop-band attenuation promised (53 typical).
    #[default]
    Hamming,
    /// Blackman window: 67 dB promised (74 typical), transition 5/3 as wide as Hamming's.
    Blackman,
    /// Uses `attenuation_db` (default 60).
    Kaiser,
}

/// A low-pass step: give `taps` or `transition_hz` (neither: a transition as wide as the
/// cut-off, see [`LowPass::hamming`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LowpassSpec {
    /// Cut-off frequency [Hz], > 0 and below Nyquist.
    pub cutoff_hz: f64,
    /// FIR length, odd and >= 3 (linear phase); excludes `transition_hz`.
    #[serde(default)]
    pub taps: Option<usize>,
    /// Transition width [Hz], > 0, from which the length is chosen; excludes `taps`.
    #[serde(default)]
    pub transition_hz: Option<f64>,
    /// Window of the windowed-sinc design; default `hamming`.
    #[serde(default)]
    pub window: WindowKind,
    /// Kaiser only: promised stop-band attenuation.
    #[serde(default)]
    pub attenuation_db: Option<f64>,
    /// Forward-backward (no delay, the default) or causal (delay `(taps - 1) / 2` samples).
    #[serde(default = "yes")]
    pub zero_phase: bool,
}

fn yes() -> bool {
    true
}

/// Preprocessing of a dataset; every field optional.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PreprocessSpec {
    /// Trend removed first: `"mean"` or `"linear"`; none by default.
    #[serde(default)]
    pub detrend: Option<TrendKind>,
    /// FIR low-pass applied after detrending; none by default.
    #[serde(default)]
    pub lowpass: Option<LowpassSpec>,
    /// Integer decimation factor (>= 1) with FIR anti-aliasing.
    #[serde(default)]
    pub decimate: Option<usize>,
}

impl PreprocessSpec {
    /// Checks that need no sample time; the cut-off against Nyquist is checked by `apply`.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if let Some(lp) = &self.lowpass {
            let k = |f: &str| format!("{key}.lowpass.{f}");
            check.positive(&k("cutoff_hz"), lp.cutoff_hz)?;
            if let Some(taps) = lp.taps {
                if taps < 3 || taps % 2 == 0 {
                    return Err(check.error(
                        &k("taps"),
                        format!("{taps} must be odd and >= 3 (linear phase)"),
                    ));
                }
                if lp.transition_hz.is_some() {
                    return Err(check.error(
                        &k("transition_hz"),
                        "give either `taps` or `transition_hz`, not both",
                    ));
                }
            }
            if let Some(df) = lp.transition_hz {
                check.positive(&k("transition_hz"), df)?;
            }
            match (lp.window, lp.attenuation_db) {
                (WindowKind::Kaiser, Some(a)) => check.positive(&k("attenuation_db"), a)?,
                (WindowKind::Kaiser, None) => {}
                (_, Some(_)) => {
                    return Err(check.error(&k("attenuation_db"), "only the `kaiser` window takes an attenuation; remove it or set window = \"kaiser\""))
                }
                (_, None) => {}
            }
        }
        if self.decimate == Some(0) {
            return Err(check.error(&format!("{key}.decimate"), "0 must be an integer >= 1"));
        }
        Ok(())
    }
}
