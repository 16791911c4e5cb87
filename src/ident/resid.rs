//! Residual analysis as MATLAB's `resid` plots it: the normalised autocorrelation of a model's
//! one-step prediction errors and their cross-correlation with each input, 99 % bands, and
//! the Ljung-Box whiteness test.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use statrs::distribution::{ChiSquared, ContinuousCDF};

use super::data::IdData;
use super::model::PolyModel;
use super::structure::Structure;
use crate::error::{Error, Result};

/// Two-sided 99 % point of the standard normal law.
const Z_99: f64 = 2.576;

/// Default number of lags M (MATLAB `resid`).
pub const DEFAULT_LAGS: usize = crate::config::DEFAULT_RESID_LAGS;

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

/// Residual analysis of a polynomial model on a record: one-step prediction errors
/// `e = y - model.predict(y, u, 1)` from zero initial conditions, with the first
/// `max(na, nk_i + nb_i - 1)` samples (the model's start-up) dropped. The noise-model
/// parameters taken off the Ljung-Box degrees of freedom are `na` (when A is part of the
/// noise model, i.e. [`Structure::uses_a`]) + `nc` + `nd`; white residuals are expected of
/// every structure but OE (FIR, like ARX, claims white equation errors).
pub fn residuals(model: &PolyModel, data: &IdData, options: ResidOptions) -> Result<Residuals> {
    let label = model.label();
    let fail = |message: String| Error::ident(label.clone(), message);
    check_record(data).map_err(fail)?;
    let predicted = model.predict(&data.output, &data.inputs, 1)?;
    let errors: Vec<f64> = data
        .output
        .iter()
        .zip(&predicted)
        .map(|(y, p)| y - p)
        .collect();
    let orders = model.orders();
    let start = orders.max_arx_lag();
    let structure = model.structure();
    let na_in_noise = if structure.uses_a() { orders.na } else { 0 };
    let inputs: Vec<(String, &[f64])> = data
        .input_names
        .iter()
        .cloned()
        .zip(data.inputs.iter().map(Vec::as_slice))
        .collect();
    let method = format!(
        "one-step prediction errors from zero initial conditions, first {start} samples (the \
         model's start-up) dropped; MATLAB's resid estimates the initial state instead"
    );
    let request = Request {
        start,
        noise_parameters: na_in_noise + orders.nc + orders.nd,
        whiteness_expected: structure != Structure::Oe,
        options,
    };
    analysis(&errors, &inputs, &request, method).map_err(fail)
}

/// The same from given errors (e.g. a Hammerstein-Wiener model's simulation errors): errors
/// and inputs are full-length; correlations are taken over samples t in `start..N`, and the
/// cross-correlation uses `u(t - tau)` wherever `0 <= t - tau < N` (so that least-squares
/// orthogonality holds exactly over the rows an ARX fit used). `noise_parameters` are taken
/// off the Ljung-Box degrees of freedom (which stay at least 1).
pub fn analyse(
    errors: &[f64],
    inputs: &[(String, &[f64])],
    start: usize,
    noise_parameters: usize,
    whiteness_expected: bool,
    method: String,
    options: ResidOptions,
) -> Result<Residuals> {
    let request = Request {
        start,
        noise_parameters,
        whiteness_expected,
        options,
    };
    analysis(errors, inputs, &request, method)
        .map_err(|message| Error::signal("residual analysis", message))
}

/// Ljung-Box `Q = N (N + 2) sum_{k=1..M} r(k)^2 / (N - k)` of the normalised
/// autocorrelation `r` (index k is lag k; lag 0 is skipped, as are lags k >= N, which have
/// no samples) and its p-value, chi-squared with `dof` degrees of freedom (0 is taken as 1).
pub fn ljung_box(autocorrelation: &[f64], samples: usize, dof: usize) -> (f64, f64) {
    let n = samples as f64;
    let sum: f64 = autocorrelation
        .iter()
        .enumerate()
        .take(samples)
        .skip(1)
        .map(|(k, r)| r * r / (n - k as f64))
        .sum();
    let q = n * (n + 2.0) * sum;
    let p = ChiSquared::new(dof.max(1) as f64).map_or(f64::NAN, |law| law.sf(q));
    (q, p)
}

/// What `analyse` was asked, apart from the signals.
struct Request {
    start: usize,
    noise_parameters: usize,
    whiteness_expected: bool,
    options: ResidOptions,
}

/// Refuses a record `residuals` cannot predict on: names that do not match the inputs,
/// unequal lengths, non-finite samples (named by channel and sample).
fn check_record(data: &IdData) -> std::result::Result<(), String> {
    if data.input_names.len() != data.inputs.len() {
        return Err(format!(
            "{} input names for {} input signals; give one name per input",
            data.input_names.len(),
            data.inputs.len()
        ));
    }
    let n = data.len();
    let signals = std::iter::once((&data.output_name, &data.output))
        .chain(data.input_names.iter().zip(&data.inputs));
    for (name, v) in signals {
        if v.len() != n {
            return Err(format!(
                "input `{name}` has {} samples but output `{}` has {n}; give equally long signals",
                v.len(),
                data.output_name
            ));
        }
        if let Some(t) = v.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "`{name}` is not finite at sample {t} ({}); remove or interpolate NaN/inf samples",
                v[t]
            ));
        }
    }
    Ok(())
}

/// Refuses requests the analysis cannot answer: no lags, a level outside (0, 1), too few
/// samples after the start-up, unequal lengths, repeated input names, non-finite values.
fn check_request(
    errors: &[f64],
    inputs: &[(String, &[f64])],
    request: &Request,
) -> std::result::Result<(), String> {
    let (total, start, lags) = (errors.len(), request.start, request.options.lags);
    let level = request.options.significance;
    if lags == 0 {
        return Err("`resid_lags` must be at least 1 (MATLAB's default is 25)".into());
    }
    if !(level > 0.0 && level < 1.0) {
        return Err(format!(
            "the whiteness test's significance must lie in (0, 1), got {level}; 0.01 is the 99 % test"
        ));
    }
    let samples = total.saturating_sub(start);
    if samples <= lags + 1 {
        let fix = if samples >= 3 {
            format!("lower `resid_lags` to at most {}", samples - 2)
        } else {
            "lower `resid_lags`".into()
        };
        return Err(format!(
            "{lags} lags need at least {} residual samples after the {start} start-up samples, \
             but the record of {total} samples leaves {samples}; {fix} or use a longer record",
            lags + 2
        ));
    }
    if let Some(t) = (start..total).find(|t| !errors[*t].is_finite()) {
        return Err(format!(
            "the residual is not finite at sample {t} ({}); the model or the record diverges there",
            errors[t]
        ));
    }
    for (i, (name, u)) in inputs.iter().enumerate() {
        if u.len() != total {
            return Err(format!(
                "input `{name}` has {} samples but the residuals have {total}; give full-length signals",
                u.len()
            ));
        }
        if let Some(t) = u.iter().position(|x| !x.is_finite()) {
            return Err(format!(
                "input `{name}` is not finite at sample {t} ({}); remove or interpolate NaN/inf samples",
                u[t]
            ));
        }
        if inputs[..i].iter().any(|(other, _)| other == name) {
            return Err(format!("input `{name}` is given twice; give each input once"));
        }
    }
    Ok(())
}

/// The whole analysis; errors are messages the callers wrap with their own context.
fn analysis(
    errors: &[f64],
    inputs: &[(String, &[f64])],
    request: &Request,
    method: String,
) -> std::result::Result<Residuals, String> {
    check_request(errors, inputs, request)?;
    let (start, options) = (request.start, request.options);
    let lags = options.lags;
    let e = &errors[start..];
    let samples = e.len();
    let n = samples as f64;
    let re0 = lagged_dot(e, e, 0, 0) / n;
    if re0 == 0.0 {
        return Err(format!(
            "all {samples} residuals are zero: the model reproduces the record exactly, so there \
             is nothing to analyse (add noise to a simulated record)"
        ));
    }
    if !re0.is_finite() {
        return Err("the residuals are too large to square (overflow); rescale the record".into());
    }
    let autocorrelation: Vec<f64> = (0..=lags)
        .map(|k| lagged_dot(e, e, 0, k as isize) / (n * re0))
        .collect();
    let band_99 = Z_99 / n.sqrt();
    let dof = lags.saturating_sub(request.noise_parameters).max(1);
    let (q, p) = ljung_box(&autocorrelation, samples, dof);
    let mut result = Residuals {
        method,
        samples,
        dropped_samples: start,
        lags,
        autocorrelation_outside_band: count_outside(&autocorrelation[1..], band_99),
        autocorrelation,
        cross_correlation: BTreeMap::new(),
        band_99,
        cross_band_99: BTreeMap::new(),
        cross_correlation_outside_band: BTreeMap::new(),
        ljung_box_q: q,
        ljung_box_dof: dof,
        ljung_box_p: p,
        whiteness_expected: request.whiteness_expected,
        whiteness_passed: p >= options.significance,
        independence_passed: true,
        closed_loop: options.closed_loop,
    };
    // Under feedback the residual drives later inputs, so only lags >= 0 are judged.
    let first_judged = if options.closed_loop { lags } else { 0 };
    for (name, u) in inputs {
        let (cross, band) = input_correlation(errors, u, start, re0, &result.autocorrelation)
            .map_err(|m| format!("input `{name}` {m}"))?;
        let outside = count_outside(&cross[first_judged..], band);
        result.independence_passed &= outside == 0;
        result.cross_correlation.insert(name.clone(), cross);
        result.cross_band_99.insert(name.clone(), band);
        result
            .cross_correlation_outside_band
            .insert(name.clone(), outside);
    }
    Ok(result)
}

/// The normalised cross-correlation `r_eu(tau)`, tau = -M..=M, of the errors with one input,
/// and its 99 % band `2.576 sqrt(P / N)`, `P = sum_{k=-M..M} r_e(k) r_u(k)`. A truncated P
/// can come out non-positive (never in the limit); the white-noise band (P = 1) is used then.
fn input_correlation(
    errors: &[f64],
    u: &[f64],
    start: usize,
    re0: f64,
    r_e: &[f64],
) -> std::result::Result<(Vec<f64>, f64), String> {
    let lags = r_e.len().saturating_sub(1) as isize;
    let window = &u[start..];
    let n = window.len() as f64;
    let ru0 = lagged_dot(window, window, 0, 0) / n;
    if ru0 == 0.0 {
        return Err(format!(
            "is zero over samples {start}..{}; a zero input has no cross-correlation, drop it",
            errors.len()
        ));
    }
    if !ru0.is_finite() {
        return Err("is too large to square (overflow); rescale it".into());
    }
    let scale = 1.0 / (n * (re0 * ru0).sqrt());
    let cross = (-lags..=lags)
        .map(|tau| lagged_dot(errors, u, start, tau) * scale)
        .collect();
    let coloured: f64 = (1..=lags)
        .zip(r_e.iter().skip(1))
        .map(|(k, re)| re * lagged_dot(window, window, 0, k) / (n * ru0))
        .sum();
    let p = 1.0 + 2.0 * coloured;
    let p = if p > 0.0 { p } else { 1.0 };
    Ok((cross, Z_99 * (p / n).sqrt()))
}

/// Values whose magnitude exceeds `band`.
fn count_outside(values: &[f64], band: f64) -> usize {
    values.iter().filter(|r| r.abs() > band).count()
}

/// `sum_t a(t) b(t - lag)` over t in `from..a.len()` with `0 <= t - lag < b.len()`.
fn lagged_dot(a: &[f64], b: &[f64], from: usize, lag: isize) -> f64 {
    let shift = lag.unsigned_abs();
    let (lo, hi) = if lag >= 0 {
        (from.max(shift), a.len().min(b.len() + shift))
    } else {
        (from, a.len().min(b.len().saturating_sub(shift)))
    };
    if lo >= hi {
        return 0.0;
    }
    let other = if lag >= 0 {
        &b[lo - shift..hi - shift]
    } else {
        &b[lo + shift..hi + shift]
    };
    dot(&a[lo..hi], other)
}

/// Dot product with four partial sums, so the additions pipeline (and vectorise).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(p, q)| p * q)
        .sum();
    for (p, q) in xc.zip(yc) {
        for j in 0..4 {
            acc[j] += p[j] * q[j];
        }
    }
    acc.iter().sum::<f64>() + tail
}
