//! Residual analysis as MATLAB's `resid` plots it: the normalised autocorrelation of a model's
//! one-step prediction errors and their cross-correlation with each input, 99 % bands, and
//! the Ljung-Box whiteness test.

use std::collections::BTreeMap;
use std::ops::Range;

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
    reproduced_to_round_off(&errors, &data.output, start).map_err(fail)?;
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

/// Refuses errors at round-off level of the output after the start-up (a model simulated
/// without noise, predicted by another code path): their correlations would be noise of the
/// arithmetic, not of the model.
fn reproduced_to_round_off(
    errors: &[f64],
    output: &[f64],
    start: usize,
) -> std::result::Result<(), String> {
    let energy = |v: &[f64]| v.get(start..).map_or(0.0, |w| dot(w, w));
    let (e, y) = (energy(errors), energy(output));
    if e > 0.0 && e <= ROUND_OFF_RMS * ROUND_OFF_RMS * y {
        return Err(format!(
            "the model reproduces the record exactly (residual RMS {:.1e} times the output's, \
             round-off); residual analysis needs a record with noise",
            (e / y).sqrt()
        ));
    }
    Ok(())
}

/// Residuals below this fraction of the output (RMS) are round-off.
const ROUND_OFF_RMS: f64 = 1e-12;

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
            return Err(format!(
                "input `{name}` is given twice; give each input once"
            ));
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
    // Raw sums `N R_e(k)`, normalised below by `N R_e(0)`.
    let mut autocorrelation = vec![0.0; lags + 1];
    correlate(e, e, 0, 0, &mut autocorrelation);
    let e_energy = autocorrelation[0];
    if e_energy == 0.0 {
        return Err(format!(
            "all {samples} residuals are zero: the model reproduces the record exactly, so there \
             is nothing to analyse (add noise to a simulated record)"
        ));
    }
    if !e_energy.is_finite() {
        return Err("the residuals are too large to square (overflow); rescale the record".into());
    }
    autocorrelation.iter_mut().for_each(|r| *r /= e_energy);
    let band_99 = Z_99 / (samples as f64).sqrt();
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
    let mut scratch = vec![0.0; lags + 1];
    for (name, u) in inputs {
        let energies = (e_energy, &result.autocorrelation[..]);
        let (cross, band) = input_correlation(errors, u, start, energies, &mut scratch)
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
/// and its 99 % band `2.576 sqrt(P / N)`, `P = sum_{k=-M..M} r_e(k) r_u(k)`; `e` holds
/// `N R_e(0)` and `r_e`, `r_u` receives the input's raw autocorrelation sums. A truncated P
/// can come out non-positive (never in the limit); the white-noise band (P = 1) is used then.
fn input_correlation(
    errors: &[f64],
    u: &[f64],
    start: usize,
    (e_energy, r_e): (f64, &[f64]),
    r_u: &mut [f64],
) -> std::result::Result<(Vec<f64>, f64), String> {
    let lags = r_e.len().saturating_sub(1);
    let window = &u[start..];
    let n = window.len() as f64;
    correlate(window, window, 0, 0, r_u);
    let u_energy = r_u[0];
    if u_energy == 0.0 {
        return Err(format!(
            "is zero over samples {start}..{}; a zero input has no cross-correlation, drop it",
            errors.len()
        ));
    }
    if !u_energy.is_finite() {
        return Err("is too large to square (overflow); rescale it".into());
    }
    let mut cross = vec![0.0; 2 * lags + 1];
    correlate(errors, u, start, -(lags as isize), &mut cross);
    let scale = 1.0 / (e_energy * u_energy).sqrt();
    cross.iter_mut().for_each(|r| *r *= scale);
    let coloured: f64 = r_e[1..].iter().zip(&r_u[1..]).map(|(e, u)| e * u).sum();
    let p = 1.0 + 2.0 * coloured / u_energy;
    let p = if p > 0.0 { p } else { 1.0 };
    Ok((cross, Z_99 * (p / n).sqrt()))
}

/// Values whose magnitude exceeds `band`.
fn count_outside(values: &[f64], band: f64) -> usize {
    values.iter().filter(|r| r.abs() > band).count()
}

/// Lags the correlation kernel sums together, sharing the loads of `a`.
const BLOCK_LAGS: usize = 4;
/// Samples the kernel takes per step.
const BLOCK_STEP: usize = 4;

/// The samples t in `from..a_len` with `0 <= t - lag < b_len` (empty ranges start at their
/// start, so start and end never decrease as the lag grows).
fn window(from: usize, a_len: usize, b_len: usize, lag: isize) -> Range<usize> {
    let shift = lag.unsigned_abs();
    let (lo, hi) = if lag >= 0 {
        (from.max(shift), a_len.min(b_len + shift))
    } else {
        (from, a_len.min(b_len.saturating_sub(shift)))
    };
    lo..hi.max(lo)
}

/// `out[j] = sum_t a(t) b(t - lag)` with `lag = first_lag + j`, over the samples
/// `window(from, ..)` of each lag. Blocks of four lags are summed together over the samples
/// they share (O(N M) either way, but a quarter less time than lag by lag); each lag's
/// remaining samples are summed alone.
fn correlate(a: &[f64], b: &[f64], from: usize, first_lag: isize, out: &mut [f64]) {
    let samples = |lag: isize| window(from, a.len(), b.len(), lag);
    for (i, block) in out.chunks_mut(BLOCK_LAGS).enumerate() {
        let first = first_lag + (i * BLOCK_LAGS) as isize;
        let shared = samples(first + block.len() as isize - 1).start..samples(first).end;
        let done = match <&mut [f64; BLOCK_LAGS]>::try_from(&mut *block) {
            Ok(four) if shared.len() >= BLOCK_STEP => Some(block_sums(a, b, shared, first, four)),
            _ => {
                block.fill(0.0);
                None
            }
        };
        for (j, o) in block.iter_mut().enumerate() {
            let lag = first + j as isize;
            let all = samples(lag);
            *o += match &done {
                Some(d) => {
                    dot_over(a, b, all.start..d.start, lag) + dot_over(a, b, d.end..all.end, lag)
                }
                None => dot_over(a, b, all, lag),
            };
        }
    }
}

/// Sums `a(t) b(t - first - j)` for the block's lags j = 0..4 into `out`, over whole steps
/// from the start of `shared` (samples where every lag of the block has its `b` sample);
/// returns the samples summed.
fn block_sums(
    a: &[f64],
    b: &[f64],
    shared: Range<usize>,
    first: isize,
    out: &mut [f64; BLOCK_LAGS],
) -> Range<usize> {
    let steps = shared.len() / BLOCK_STEP;
    let end = shared.start + steps * BLOCK_STEP;
    let last = BLOCK_LAGS - 1;
    // b(t - first - last) of the block's largest lag at the first sample, then onwards.
    let base = shared.start.wrapping_add_signed(-first - last as isize);
    let w = &b[base..base + steps * BLOCK_STEP + last];
    let mut acc = [[0.0; BLOCK_STEP]; BLOCK_LAGS];
    for (i, xs) in a[shared.start..end].chunks_exact(BLOCK_STEP).enumerate() {
        let ws = &w[i * BLOCK_STEP..(i + 1) * BLOCK_STEP + last];
        for (j, lanes) in acc.iter_mut().enumerate() {
            for (l, (s, x)) in lanes.iter_mut().zip(xs).enumerate() {
                *s += x * ws[last - j + l];
            }
        }
    }
    for (o, lanes) in out.iter_mut().zip(&acc) {
        *o = lanes.iter().sum();
    }
    shared.start..end
}

/// `sum_t a(t) b(t - lag)` over `samples`, all of which have their `b` sample.
fn dot_over(a: &[f64], b: &[f64], samples: Range<usize>, lag: isize) -> f64 {
    if samples.is_empty() {
        return 0.0;
    }
    let first_b = samples.start.wrapping_add_signed(-lag);
    dot(
        &a[samples.start..samples.end],
        &b[first_b..first_b + samples.len()],
    )
}

/// Dot product with eight partial sums, so the additions pipeline (and vectorise).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut acc = [0.0; 8];
    let (xc, yc) = (x.chunks_exact(8), y.chunks_exact(8));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(p, q)| p * q)
        .sum();
    for (p, q) in xc.zip(yc) {
        for ((s, a), b) in acc.iter_mut().zip(p).zip(q) {
            *s += a * b;
        }
    }
    acc.iter().sum::<f64>() + tail
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ident::{Initial, PolyParts};
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
    }

    /// `x(t) = pole x(t-1) + w(t)`.
    fn ar1(n: usize, pole: f64, seed: u64) -> Vec<f64> {
        let mut x = white(n, seed);
        for t in 1..n {
            x[t] += pole * x[t - 1];
        }
        x
    }

    fn options(lags: usize) -> ResidOptions {
        ResidOptions {
            lags,
            ..ResidOptions::default()
        }
    }

    fn run(e: &[f64], u: &[f64], start: usize, o: ResidOptions) -> Result<Residuals> {
        analyse(e, &[("u".into(), u)], start, 0, true, "test".into(), o)
    }

    fn message<T: std::fmt::Debug>(r: Result<T>) -> String {
        r.map(|v| format!("unexpectedly Ok: {v:?}"))
            .unwrap_or_else(|e| e.to_string())
    }

    /// The definitions written out as plain sums, index checks and all.
    #[test]
    fn correlations_match_direct_sums_and_positive_lags_mean_the_input_leads() {
        let (n_total, start, m) = (300, 10, 8);
        let u: Vec<f64> = ar1(n_total, 0.6, 1).iter().map(|x| 1.0 + x).collect();
        let w = white(n_total, 2);
        let e: Vec<f64> = (0..n_total)
            .map(|t| if t >= 2 { u[t - 2] } else { 0.0 } + 0.5 * w[t])
            .collect();
        let r = run(&e, &u, start, options(m)).unwrap();
        let n = (n_total - start) as f64;
        let sum = |f: &dyn Fn(usize) -> Option<f64>| (start..n_total).filter_map(f).sum::<f64>();
        let re = |k: usize| sum(&|t| (t >= start + k).then(|| e[t] * e[t - k])) / n;
        let ru = |k: usize| sum(&|t| (t >= start + k).then(|| u[t] * u[t - k])) / n;
        let reu = |tau: i64| {
            sum(&|t| {
                let s = t as i64 - tau;
                (0..n_total as i64)
                    .contains(&s)
                    .then(|| e[t] * u[s as usize])
            }) / n
        };
        let mut p = 0.0;
        for k in 0..=m {
            assert!(
                (r.autocorrelation[k] - re(k) / re(0)).abs() < 1e-12,
                "k={k}"
            );
            p += if k == 0 { 1.0 } else { 2.0 } * re(k) / re(0) * ru(k) / ru(0);
        }
        let cross = &r.cross_correlation["u"];
        for (i, tau) in (-(m as i64)..=m as i64).enumerate() {
            let direct = reu(tau) / (re(0) * ru(0)).sqrt();
            assert!((cross[i] - direct).abs() < 1e-12, "tau={tau}");
        }
        assert!((r.cross_band_99["u"] - 2.576 * (p / n).sqrt()).abs() < 1e-12);
        // e(t) = u(t-2) + w: the input leads by two samples, the peak is at tau = +2.
        let peak = (0..cross.len()).max_by(|a, b| cross[*a].total_cmp(&cross[*b]));
        assert_eq!(peak, Some(m + 2));
        assert_eq!((r.samples, r.dropped_samples, r.lags), (290, 10, 8));
    }

    #[test]
    fn bands_are_the_white_noise_band_and_widen_for_coloured_signals() {
        let (e, u) = (white(500, 3), white(500, 4));
        let r = run(&e, &u, 100, options(25)).unwrap();
        assert_eq!(r.samples, 400);
        assert!((r.band_99 - 2.576 / 20.0).abs() < 1e-15, "{}", r.band_99);
        // Both white: P is near 1, the cross band near the white band (ratio measured 0.994).
        let white_ratio = r.cross_band_99["u"] / r.band_99;
        assert!((white_ratio - 1.0).abs() < 0.06, "{white_ratio}");
        // Both AR(1) with pole 0.9: P = (1 + 0.81) / (1 - 0.81) = 9.5 in the limit, so the
        // band widens about sqrt(9.5) = 3.1 times (measured 3.07).
        let (e, u) = (ar1(4000, 0.9, 5), ar1(4000, 0.9, 6));
        let r = run(&e, &u, 0, options(25)).unwrap();
        let ratio = r.cross_band_99["u"] / r.band_99;
        assert!((2.0..4.5).contains(&ratio), "{ratio}");
        assert!(
            r.independence_passed,
            "{:?}",
            r.cross_correlation_outside_band
        );
        // With the white band instead, the independent coloured pair would look dependent.
        let outside_white = count_outside(&r.cross_correlation["u"], r.band_99);
        assert!(outside_white > 0, "{outside_white}");
    }

    /// Feedback: the input responds to the residual three samples later.
    #[test]
    fn closed_loop_judging_ignores_negative_lags() {
        let (n, m) = (1000, 25);
        let u = white(n, 7);
        let w = white(n, 8);
        let e: Vec<f64> = (0..n)
            .map(|t| u.get(t + 3).copied().unwrap_or(0.0) + w[t])
            .collect();
        let open = run(&e, &u, 0, options(m)).unwrap();
        assert!(!open.independence_passed);
        // 1/sqrt(2) in the limit, measured 0.69.
        assert!(
            open.cross_correlation["u"][m - 3] > 0.5,
            "tau = -3 dominates"
        );
        assert!(open.cross_correlation_outside_band["u"] >= 1);
        let closed_options = ResidOptions {
            closed_loop: true,
            ..options(m)
        };
        let closed = run(&e, &u, 0, closed_options).unwrap();
        assert!(closed.closed_loop && closed.independence_passed);
        // Largest |r_eu| at lags >= 0 measured 0.079, inside the band 0.082.
        assert_eq!(closed.cross_correlation_outside_band["u"], 0);
        assert_eq!(closed.cross_correlation["u"], open.cross_correlation["u"]);
    }

    #[test]
    fn the_structure_sets_the_degrees_of_freedom_and_whether_whiteness_is_expected() {
        let n = 600;
        let u = white(n, 9);
        let armax = PolyModel::new(PolyParts {
            structure: Structure::Armax,
            c: vec![1.0, 0.4],
            ..PolyParts::arx(vec![1.0, -0.7, 0.1], vec![vec![0.0, 1.0]], vec![1], 1.0)
        })
        .unwrap();
        let mut y = armax
            .simulate(std::slice::from_ref(&u), Initial::Zero)
            .unwrap();
        for (yt, w) in y.iter_mut().zip(white(n, 10)) {
            *yt += 0.1 * w;
        }
        let data = IdData::new("y", y, vec![("u".into(), u)], 1.0);
        let r = residuals(&armax, &data, ResidOptions::default()).unwrap();
        assert_eq!(r.ljung_box_dof, 25 - 2 - 1);
        assert!(r.whiteness_expected);
        assert_eq!(r.dropped_samples, 2);
        assert!(r.method.contains("first 2 samples"), "{}", r.method);
        let oe = PolyModel::new(PolyParts {
            structure: Structure::Oe,
            f: vec![vec![1.0, -0.7]],
            ..PolyParts::arx(vec![1.0], vec![vec![0.0, 0.0, 1.0, 0.5]], vec![2], 1.0)
        })
        .unwrap();
        let r = residuals(&oe, &data, ResidOptions::default()).unwrap();
        assert_eq!((r.ljung_box_dof, r.dropped_samples), (25, 3));
        assert!(!r.whiteness_expected);
        // Many noise parameters: the degrees of freedom stay at 1.
        let e = white(100, 11);
        let r = analyse(&e, &[], 0, 40, true, "t".into(), options(10)).unwrap();
        assert_eq!(r.ljung_box_dof, 1);
        assert!(r.cross_correlation.is_empty() && r.independence_passed);
    }

    #[test]
    fn unusable_requests_are_errors_that_say_what_to_change() {
        let (e, u) = (white(200, 12), white(200, 13));
        let m = message(run(&e[..30], &u[..30], 4, options(25)));
        assert!(
            m.contains("at least 27") && m.contains("leaves 26") && m.contains("at most 24"),
            "{m}"
        );
        assert!(message(run(&e, &u, 250, options(25))).contains("leaves 0"));
        let m = message(run(&vec![0.0; 200], &u, 0, options(25)));
        assert!(m.contains("reproduces the record exactly"), "{m}");
        let m = message(run(&e, &vec![0.0; 200], 0, options(25)));
        assert!(m.contains("input `u` is zero"), "{m}");
        let mut bad = e.clone();
        bad[50] = f64::NAN;
        let m = message(run(&bad, &u, 0, options(25)));
        assert!(m.contains("not finite at sample 50"), "{m}");
        // A non-finite start-up sample is dropped, never used.
        assert!(run(&bad, &u, 51, options(25)).is_ok());
        let mut bad_u = u.clone();
        bad_u[7] = f64::INFINITY;
        let m = message(run(&e, &bad_u, 0, options(25)));
        assert!(m.contains("input `u` is not finite at sample 7"), "{m}");
        let m = message(run(&e, &u[..199], 0, options(25)));
        assert!(m.contains("199 samples") && m.contains("200"), "{m}");
        assert!(message(run(&e, &u, 0, options(0))).contains("at least 1"));
        let level = ResidOptions {
            significance: 1.5,
            ..ResidOptions::default()
        };
        assert!(message(run(&e, &u, 0, level)).contains("(0, 1)"));
        let twice = [("u".to_string(), &u[..]), ("u".to_string(), &u[..])];
        let m = message(analyse(&e, &twice, 0, 0, true, "t".into(), options(5)));
        assert!(m.contains("given twice"), "{m}");
    }

    #[test]
    fn residuals_refuse_records_they_cannot_use_and_name_the_model() {
        let model = PolyModel::arx(vec![1.0, -0.5], vec![vec![0.0, 1.0]], vec![1], 1.0).unwrap();
        let u = white(300, 14);
        let y = model
            .simulate(std::slice::from_ref(&u), Initial::Zero)
            .unwrap();
        let exact = IdData::new("y", y.clone(), vec![("u".into(), u.clone())], 1.0);
        let m = message(residuals(&model, &exact, ResidOptions::default()));
        assert!(
            m.contains("ARX na=1 nb=[1] nk=[1]") && m.contains("reproduces the record exactly"),
            "{m}"
        );
        // A model reproducing its record up to round-off is refused the same way.
        let mut nearly = exact.clone();
        nearly.output[100] += 1e-15;
        let m = message(residuals(&model, &nearly, ResidOptions::default()));
        assert!(
            m.contains("reproduces the record exactly") && m.contains("round-off"),
            "{m}"
        );
        let mut nan = exact.clone();
        nan.output[3] = f64::NAN;
        let m = message(residuals(&model, &nan, ResidOptions::default()));
        assert!(m.contains("`y` is not finite at sample 3"), "{m}");
        let two = IdData::new("y", y, vec![("u".into(), u.clone()), ("v".into(), u)], 1.0);
        assert!(residuals(&model, &two, ResidOptions::default()).is_err());
    }

    /// The kernel against the plain definition, for every lag, start and length, edges and
    /// blocks, lags beyond the data, negative lags and unequal lengths included.
    #[test]
    fn correlate_sums_exactly_the_samples_that_exist() {
        let a = white(40, 15);
        let b = white(37, 16);
        let naive = |from: usize, lag: isize, n_a: usize| -> f64 {
            (from..n_a)
                .filter(|t| (0..37).contains(&(*t as isize - lag)))
                .map(|t| a[t] * b[(t as isize - lag) as usize])
                .sum()
        };
        for n_a in [0, 3, 9, 40] {
            for from in [0, 1, 5, 38] {
                for first in [-45, -11, -3, 0, 2, 30] {
                    for count in [1, 4, 7, 13, 51] {
                        let mut out = vec![f64::NAN; count];
                        correlate(&a[..n_a], &b, from, first, &mut out);
                        for (j, o) in out.iter().enumerate() {
                            let exact = naive(from, first + j as isize, n_a);
                            assert!((o - exact).abs() < 1e-12, "{n_a} {from} {first} {j}");
                        }
                    }
                }
            }
        }
        // t = 2, 3, 4 with lag 2 from sample 1: 3*1 + 4*10 + 5*100.
        let x = [1.0, 2.0, 3.0, 4.0, 5.0];
        let y = [1.0, 10.0, 100.0, 1000.0, 10000.0];
        let mut out = [0.0];
        correlate(&x, &y, 1, 2, &mut out);
        assert_eq!(out, [543.0]);
    }
}
