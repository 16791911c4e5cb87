//! Residual analyses and Bode traces built by hand, with known values, for the plot, report
//! and recording tests.

use std::collections::BTreeMap;

use plantbench::ident::resid::Residuals;
use plantbench::record::frequency_summary::FrfSummary;
use plantbench::report::traces::{BodeCurve, BodeKind, BodeTrace, IdentifyTraces, ResidualTrace};

/// Deterministic values in (-amp, amp).
pub fn wiggle(n: usize, seed: u64, amp: f64) -> Vec<f64> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (0..n)
        .map(|_| {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * amp
        })
        .collect()
}

/// A residual analysis over `lags` lags for `inputs`, N = 400 residuals.
pub fn residuals(lags: usize, inputs: &[&str], closed_loop: bool, seed: u64) -> Residuals {
    let n = 400usize;
    let band = 2.576 / (n as f64).sqrt();
    let mut autocorrelation = vec![1.0];
    autocorrelation.extend(wiggle(lags, seed, 0.8 * band));
    // Two lags outside the band, one of each sign.
    autocorrelation[3] = 1.6 * band;
    autocorrelation[7] = -1.4 * band;
    let mut cross_correlation = BTreeMap::new();
    let mut cross_band_99 = BTreeMap::new();
    let mut outside = BTreeMap::new();
    for (i, u) in inputs.iter().enumerate() {
        let b = band * (1.0 + 0.3 * i as f64);
        let mut r = wiggle(2 * lags + 1, seed + 10 + i as u64, 0.7 * b);
        r[lags + 2] = 1.5 * b;
        cross_correlation.insert(u.to_string(), r);
        cross_band_99.insert(u.to_string(), b);
        outside.insert(u.to_string(), 1);
    }
    Residuals {
        method: "one-step prediction errors from zero initial conditions, start-up dropped".into(),
        samples: n,
        dropped_samples: 3,
        lags,
        autocorrelation,
        cross_correlation,
        band_99: band,
        cross_band_99,
        autocorrelation_outside_band: 2,
        cross_correlation_outside_band: outside,
        ljung_box_q: 31.25,
        ljung_box_dof: lags - 2,
        ljung_box_p: 0.0923,
        whiteness_expected: true,
        whiteness_passed: true,
        independence_passed: false,
        closed_loop,
    }
}

/// Log-spaced frequencies from `lo` to `hi` Hz.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| lo * (hi / lo).powf(k as f64 / (n - 1) as f64))
        .collect()
}

/// Gain [dB] and phase [deg] of `k / (1 + j f / fc)` at `f`.
fn low_pass(k: f64, fc: f64, f: f64) -> (f64, f64) {
    let x = f / fc;
    (
        20.0 * (k / (1.0 + x * x).sqrt()).log10(),
        -x.atan().to_degrees(),
    )
}

/// A curve of first-order low-passes (gain `k * (1 + i / 2)` for input i) at `freqs`,
/// `noise` dB of wiggle added to the gain.
pub fn curve(
    label: &str,
    kind: BodeKind,
    inputs: &[&str],
    freqs: Vec<f64>,
    k: f64,
    noise: f64,
) -> BodeCurve {
    let mut gain_db = Vec::new();
    let mut phase_deg = Vec::new();
    for i in 0..inputs.len() {
        let wig = wiggle(freqs.len(), 99 + i as u64, noise);
        let (g, p): (Vec<f64>, Vec<f64>) = freqs
            .iter()
            .zip(&wig)
            .map(|(f, w)| {
                let (g, p) = low_pass(k * (1.0 + 0.5 * i as f64), 2.0, *f);
                (g + w, p)
            })
            .unzip();
        gain_db.push(g);
        phase_deg.push(p);
    }
    BodeCurve {
        label: label.into(),
        kind,
        frf: FrfSummary {
            method: format!("{label} by hand"),
            frequencies_hz: freqs,
            inputs: inputs.iter().map(|u| u.to_string()).collect(),
            gain_db,
            phase_deg,
            coherence: Vec::new(),
        },
    }
}

/// Number of `etfe` points in [`bode`] and the one placed far off scale.
pub const ETFE_POINTS: usize = 120;

/// A Bode trace: spa, etfe (one point at -200 dB), the truth and two models, 0.05-20 Hz.
pub fn bode(inputs: &[&str]) -> BodeTrace {
    let spa = curve(
        "spa",
        BodeKind::Spa,
        inputs,
        log_grid(0.05, 20.0, 64),
        1.0,
        0.8,
    );
    let linear: Vec<f64> = (1..=ETFE_POINTS)
        .map(|k| k as f64 * 20.0 / ETFE_POINTS as f64)
        .collect();
    let mut etfe = curve("etfe", BodeKind::Etfe, inputs, linear, 1.0, 0.3);
    for g in &mut etfe.frf.gain_db {
        g[5] = -200.0;
    }
    BodeTrace {
        inputs: inputs.iter().map(|u| u.to_string()).collect(),
        band_hz: Some([0.1, 10.0]),
        curves: vec![
            spa,
            etfe,
            curve(
                "truth",
                BodeKind::Truth,
                inputs,
                log_grid(0.1, 10.0, 30),
                1.0,
                0.0,
            ),
            curve(
                "ARX na=1 nb=[1] nk=[1]",
                BodeKind::Model,
                inputs,
                log_grid(0.05, 20.0, 50),
                0.9,
                0.0,
            ),
            curve(
                "ARMAX na=2 nb=[2] nc=1 nk=[1]",
                BodeKind::Model,
                inputs,
                log_grid(0.05, 20.0, 50),
                1.05,
                0.0,
            ),
        ],
    }
}

/// `t` with residual analyses of the selected model (`selected`) and another structure's best
/// on every record in `records`, and the Bode trace.
pub fn fill(t: &mut IdentifyTraces, records: &[&str], selected: &str, closed_loop: bool) {
    let inputs: Vec<&str> = t.inputs.iter().map(String::as_str).collect();
    t.residuals = Vec::new();
    for (k, record) in records.iter().enumerate() {
        for (structure, model, is_selected) in [
            (selected.split(' ').next().unwrap_or("ARX"), selected, true),
            ("ARX", "ARX na=1 nb=[1] nk=[1]", false),
        ] {
            t.residuals.push(ResidualTrace {
                record: record.to_string(),
                structure: structure.into(),
                model: model.into(),
                selected: is_selected,
                residuals: residuals(25, &inputs, closed_loop, 3 * k as u64 + is_selected as u64),
            });
        }
    }
    t.bode = Some(bode(&inputs));
}

/// A bare identification entry of `inputs` with no validation records.
pub fn traces(name: &str, inputs: &[&str]) -> IdentifyTraces {
    IdentifyTraces {
        name: name.into(),
        output: "theta".into(),
        unit: "rad".into(),
        inputs: inputs.iter().map(|u| u.to_string()).collect(),
        sample_time_secs: 0.01,
        selected: Some("ARMAX na=2 nb=[2] nc=1 nk=[1]".into()),
        hw_label: None,
        validations: Vec::new(),
        landscape: Vec::new(),
        pole_zero: Vec::new(),
        hw_curves: Vec::new(),
        correlation: Vec::new(),
        residuals: Vec::new(),
        bode: None,
    }
}
