//! Frequency responses: non-parametric estimates from data (`spa`, `etfe`), the best linear
//! approximation of a plant from periodic multisine experiments (and the random-phase
//! multisines and excited bands those need), the response of a parametric model, and the
//! error of one response against another.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

mod bla;
mod dft;
mod error;
mod etfe;
mod multisine;
mod spa;

pub use bla::{bla, Realisation};
pub use error::{frf_error, model_response};
pub use etfe::{etfe, Periodic};
pub use multisine::{excitation_band, multisine_bins, random_phase_multisine};
pub use spa::spa;

/// A frequency response estimate of a MISO system (one output, one response per input).
#[derive(Clone, Debug, PartialEq)]
pub struct Frf {
    /// How the estimate was computed, in words.
    pub method: String,
    /// Frequencies [Hz], increasing.
    pub frequencies_hz: Vec<f64>,
    /// `G_i(f)` per input, one value per frequency.
    pub response: Vec<Vec<Complex<f64>>>,
    /// Squared coherence in 0..=1 per input and frequency; empty where not defined.
    pub coherence: Vec<Vec<f64>>,
}

impl Frf {
    /// The response to input `input`, one value per frequency (`None` past the last input).
    pub fn at(&self, input: usize) -> Option<&[Complex<f64>]> {
        self.response.get(input).map(Vec::as_slice)
    }
}

/// One model's frequency-response error against a reference response, for one input, over
/// a band.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrfError {
    /// Input channel name.
    pub input: String,
    /// `mean |G_model - G_ref| / |G_ref|` over the band's frequencies.
    pub mean_relative_error: f64,
    /// Largest `|20 log10 |G_model| - 20 log10 |G_ref||` over the band [dB].
    pub worst_gain_error_db: f64,
    /// Frequencies the figures are taken over.
    pub frequencies: usize,
}
