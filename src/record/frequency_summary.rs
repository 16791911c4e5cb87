//! The frequency-response part of `summary.json`: the data estimates (`spa`, `etfe`), the
//! true plant's best linear approximation, and how it was measured.

use serde::{Deserialize, Deserializer, Serialize};

use crate::freq::Frf;

/// A frequency response as `summary.json` keeps it: gain and phase per input.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrfSummary {
    /// How it was computed, in words.
    pub method: String,
    /// Frequencies [Hz].
    pub frequencies_hz: Vec<f64>,
    /// Input channel names, in the order of `gain_db` and `phase_deg`.
    pub inputs: Vec<String>,
    /// `20 log10 |G_i|` per input and frequency [dB].
    #[serde(deserialize_with = "nan_for_null")]
    pub gain_db: Vec<Vec<f64>>,
    /// Phase of `G_i`, unwrapped along frequency, per input [deg].
    #[serde(deserialize_with = "nan_for_null")]
    pub phase_deg: Vec<Vec<f64>>,
    /// Squared coherence per input and frequency (empty where not defined).
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "nan_for_null"
    )]
    pub coherence: Vec<Vec<f64>>,
}

/// JSON has no NaN: serde_json writes a non-finite value (an undefined coherence, the gain
/// of a zero response) as `null`; read it back as NaN.
fn nan_for_null<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<Vec<f64>>, D::Error> {
    let rows: Vec<Vec<Option<f64>>> = Deserialize::deserialize(d)?;
    Ok(rows
        .into_iter()
        .map(|r| r.into_iter().map(|x| x.unwrap_or(f64::NAN)).collect())
        .collect())
}

impl FrfSummary {
    /// Gain and phase of `frf` for the named inputs.
    pub fn from_frf(frf: &Frf, inputs: &[String]) -> Self {
        Self {
            method: frf.method.clone(),
            frequencies_hz: frf.frequencies_hz.clone(),
            inputs: inputs.to_vec(),
            gain_db: frf
                .response
                .iter()
                .map(|g| g.iter().map(|z| 20.0 * z.norm().log10()).collect())
                .collect(),
            phase_deg: frf.response.iter().map(|g| unwrapped_deg(g)).collect(),
            coherence: frf.coherence.clone(),
        }
    }
}

/// Phase of each value in degrees, unwrapped along the sequence.
pub fn unwrapped_deg(g: &[nalgebra::Complex<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(g.len());
    for z in g {
        let mut ph = z.arg().to_degrees();
        if let Some(p) = out.last() {
            ph -= 360.0 * ((ph - p) / 360.0).round();
        }
        out.push(ph);
    }
    out
}

/// One signal the truth measurement excited.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ExcitedSignal {
    /// Channel name: a plant input (open loop) or the output whose reference was excited.
    pub channel: String,
    /// `input` (open loop) or `reference` (the estimation record's loop kept closed).
    pub kind: String,
    /// RMS of the multisine about its offset, the estimation signal's [channel unit].
    pub rms: f64,
    /// Offset, the estimation signal's mean [channel unit].
    pub offset: f64,
}

/// The true plant's frequency response: its best linear approximation (Pintelon and
/// Schoukens) at the estimation experiment's excitation, measured on a noise-free twin.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TruthSummary {
    /// The response at the excited frequencies, from every identification input.
    pub frf: FrfSummary,
    /// Excited band [Hz]: the lowest and highest excited frequency.
    pub band_hz: [f64; 2],
    /// What was excited, at which level.
    pub excited: Vec<ExcitedSignal>,
    /// Multisine realisations (independent random phases).
    pub realisations: usize,
    /// Periods averaged per realisation.
    pub periods: usize,
    /// Periods run first and discarded so transients settle.
    pub settling_periods: usize,
    /// Samples per period.
    pub period_samples: usize,
    /// Simulated time of the whole measurement [s].
    pub simulated_secs: f64,
    /// Why this is the truth at this level, in words (a nonlinear plant has a best linear
    /// approximation at every level).
    pub note: String,
}
