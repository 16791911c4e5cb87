//! The `chirp` signal entry: a swept sine. Generation is in `excite::chirp`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// How the instantaneous frequency moves from `f0_hz` to `f1_hz`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Sweep {
    /// `f(t) = f0 + (f1 - f0) t / T`.
    #[default]
    Linear,
    /// `f(t) = f0 (f1 / f0)^(t / T)`; needs `f0_hz, f1_hz > 0`.
    Log,
}

/// `offset + amplitude * sin(phase(t))` with `phase' = 2 pi f(t)`, starting at zero phase.
/// The sweep lasts `duration_secs` and then starts again; without it, one sweep spans the
/// record (`T = (n - 1) * ts`, so the last sample is at `f1_hz`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Chirp {
    /// Sine amplitude about `offset`, in the channel's unit.
    pub amplitude: f64,
    /// Constant added to the sine (default 0).
    #[serde(default)]
    pub offset: f64,
    /// Instantaneous frequency at the start of each sweep [Hz] (> 0 for `log`).
    pub f0_hz: f64,
    /// Instantaneous frequency at the end of each sweep [Hz] (> 0 for `log`).
    pub f1_hz: f64,
    /// Linear or logarithmic frequency law (default `linear`).
    #[serde(default)]
    pub sweep: Sweep,
    /// Length of one sweep [s], > 0, after which it starts again; default one sweep over
    /// the record.
    #[serde(default)]
    pub duration_secs: Option<f64>,
}

impl Chirp {
    /// Check values; `key` is the entry's path in the scenario, named in the error with the
    /// offending field.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        check.finite(&k("amplitude"), self.amplitude)?;
        check.finite(&k("offset"), self.offset)?;
        match self.sweep {
            Sweep::Linear => {
                check.non_negative(&k("f0_hz"), self.f0_hz)?;
                check.non_negative(&k("f1_hz"), self.f1_hz)?;
            }
            Sweep::Log => {
                check.positive(&k("f0_hz"), self.f0_hz)?;
                check.positive(&k("f1_hz"), self.f1_hz)?;
            }
        }
        if let Some(d) = self.duration_secs {
            check.positive(&k("duration_secs"), d)?;
        }
        Ok(())
    }
}
