//! Residual analysis as MATLAB's `resid` plots it: the normalised autocorrelation of a model's
//! one-step prediction errors and their cross-correlation with each input, 99 % bands, and
//! the Ljung-Box whiteness test.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

/// Default number of lags M (MATLAB `resid`).
pub const DEFAULT_LAGS: usize = 25;

/// How a residual analysis is done.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResidOptions {
    /// Largest lag M: autocorrelation over 0..=M, cross-correlation over -M..=M.
    pub lags: usize,
    /// The record was taken under feedback: independence is judged on lags >= 0 only.
    pub closed_loop: bool,
    /// Level of the whiteness test (0.01: the 99 % test).
    pub significance: f64,
}

impl Default for ResidOptions {
    fn default() -> Self {
        Self {
            lags: DEFAULT_LAGS,
            closed_loop: false,
            significance: 0.01,
        }
    }
}

/// What a residual analysis found on one record (a result object: the figures and how they
/// were computed).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Residuals {
    /// How the residuals were formed, in words (one-step prediction from zero initial
    /// conditions, start-up dropped; MATLAB estimates the initial state instead).
    pub method: String,
    /// Residual samples N the correlations are computed over (after the start-up).
    pub samples: usize,
    /// Start-up samples dropped: `max(na, nk + nb - 1)` for a polynomial model.
    pub dropped_samples: usize,
    /// Largest lag M.
    pub lags: usize,
    /// Normalised biased autocorrelation of the residuals at lags 0..=M (1 at lag 0).
    pub autocorrelation: Vec<f64>,
    /// Per input name: normalised biased cross-correlation `R_eu(tau)` at lags -M..=M
    /// (index M is lag 0; positive lags: the input leads the residual).
    pub cross_correlation: BTreeMap<String, Vec<f64>>,
    /// 99 % band of the autocorrelation for white residuals: 2.576 / sqrt(N).
    pub band_99: f64,
    /// Per input: the 99 % band of the cross-correlation, widened by the input's own
    /// correlation (Ljung: `2.576 sqrt(P / N)`, `P = sum_k r_e(k) r_u(k)`).
    pub cross_band_99: BTreeMap<String, f64>,
    /// Lags 1..=M whose autocorrelation lies outside `band_99`.
    pub autocorrelation_outside_band: usize,
    /// Per input: judged lags whose cross-correlation lies outside its band.
    pub cross_correlation_outside_band: BTreeMap<String, usize>,
    /// Ljung-Box statistic `Q = N (N + 2) sum_{k=1..M} r(k)^2 / (N - k)`.
    pub ljung_box_q: f64,
    /// Degrees of freedom of the chi-squared law of Q: M minus the noise-model parameters.
    pub ljung_box_dof: usize,
    /// P-value of Q.
    pub ljung_box_p: f64,
    /// Whether the structure has a noise model, so white residuals are expected (false for
    /// OE and Hammerstein-Wiener: their residuals need not be white).
    pub whiteness_expected: bool,
    /// Ljung-Box at the chosen level: p >= significance.
    pub whiteness_passed: bool,
    /// No judged cross-correlation lag outside its band.
    pub independence_passed: bool,
    /// Whether the record was taken under feedback (independence judged on lags >= 0).
    pub closed_loop: bool,
}
