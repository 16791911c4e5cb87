//! Judging identified models as the toolbox does and against the true plant: residual
//! analysis on every validation record, `spa`/`etfe` from the estimation record, and each
//! model's frequency-response error against the truth (simulated robots) and against `spa`.

use crate::error::{Error, Result};
use crate::freq::{self, Frf, FrfError, Periodic, Realisation};
use crate::ident::hw::HwModel;
use crate::ident::resid::{self, ResidOptions, Residuals};
use crate::ident::{IdData, PolyModel};
use crate::record::frequency_summary::FrfSummary;
use crate::report::traces::{BodeCurve, BodeKind};

use super::truth::TruthRun;

/// Points of a model's Bode curve (log-spaced up to the Nyquist frequency).
const BODE_POINTS: usize = 200;
/// Fraction of the estimation input's AC power the `spa` comparison band holds.
const SPA_BAND_FRACTION: f64 = 0.95;

/// One validation record as the residual analysis sees it.
pub(super) struct ValidationRecord<'a> {
    /// Record name.
    pub name: &'a str,
    /// The record as the models are scored on it.
    pub data: &'a IdData,
    /// Taken under feedback (it has a reference series).
    pub closed_loop: bool,
}

/// The truth of one identification: the BLA, the realisations it came from (their inputs
/// centred as the models see them), the scoring band [Hz] and the run that measured it.
pub(super) struct Truth<'a> {
    pub frf: Frf,
    pub realisations: Vec<Realisation>,
    pub band_hz: (f64, f64),
    pub run: &'a TruthRun,
}

/// What every model of one identification is judged against.
pub(super) struct References<'a> {
    /// `spa` on the estimation record.
    pub spa: Frf,
    /// Band [Hz] of the estimation inputs the `spa` comparison covers.
    pub spa_band_hz: (f64, f64),
    /// `etfe` on the estimation record (single input, or a periodic input).
    pub etfe: Option<Frf>,
    /// The truth (simulated robots only).
    pub truth: Option<Truth<'a>>,
    /// Log-spaced frequencies [Hz] for the models' Bode curves.
    pub bode_hz: Vec<f64>,
    /// Residual analysis settings (lags; closed loop is set per record).
    pub resid: ResidOptions,
}

impl<'a> References<'a> {
    /// The data estimates of `estimation`, and the truth's BLA when `truth` is given;
    /// `max_hz` caps the scoring bands (the model's Nyquist frequency, a low-pass cut-off).
    pub fn new(
        estimation: &IdData,
        truth: Option<&'a TruthRun>,
        periodic: Option<Periodic>,
        max_hz: f64,
        (resid, input_offsets): (ResidOptions, &[f64]),
    ) -> Result<Self> {
        let ts = estimation.sample_time_secs;
        let u: Vec<&[f64]> = estimation.inputs.iter().map(Vec::as_slice).collect();
        let spa = freq::spa(&estimation.output, &u, ts, None)?;
        // A constant input has no band (and no say in the comparison).
        let hi = u
            .iter()
            .filter_map(|x| freq::excitation_band(x, ts, SPA_BAND_FRACTION).ok())
            .fold(0.0, |hi: f64, b| hi.max(b.1));
        let etfe = match (periodic, u.len()) {
            (Some(p), _) => Some(freq::etfe(&estimation.output, &u, ts, Some(p))?),
            (None, 1) => Some(freq::etfe(&estimation.output, &u, ts, None)?),
            _ => None,
        };
        let truth = match truth {
            Some(run) => {
                let realisations = run.realisations(
                    &estimation.output_name,
                    &estimation.input_names,
                    input_offsets,
                )?;
                let frf = run.bla(&realisations)?;
                let (lo, hi) = run.band_hz();
                Some(Truth {
                    frf,
                    realisations,
                    band_hz: (lo, hi.min(max_hz)),
                    run,
                })
            }
            None => None,
        };
        let nyquist = 0.5 / ts;
        let lo = spa
            .frequencies_hz
            .first()
            .copied()
            .unwrap_or(nyquist / 128.0);
        let lo = truth
            .as_ref()
            .and_then(|t| t.frf.frequencies_hz.first().copied())
            .map_or(lo, |t| t.min(lo));
        Ok(Self {
            spa_band_hz: (0.0, hi.min(max_hz)),
            spa,
            etfe,
            truth,
            bode_hz: log_grid(lo, nyquist, BODE_POINTS),
            resid,
        })
    }

    /// The data and truth curves of the Bode plot.
    pub fn curves(&self, inputs: &[String]) -> Vec<BodeCurve> {
        let mut out = vec![curve("spa", BodeKind::Spa, &self.spa, inputs)];
        if let Some(e) = &self.etfe {
            out.push(curve("etfe", BodeKind::Etfe, e, inputs));
        }
        if let Some(t) = &self.truth {
            out.push(curve("truth", BodeKind::Truth, &t.frf, inputs));
        }
        out
    }
}

fn curve(label: &str, kind: BodeKind, frf: &Frf, inputs: &[String]) -> BodeCurve {
    BodeCurve {
        label: label.into(),
        kind,
        frf: FrfSummary::from_frf(frf, inputs),
    }
}

/// `n` frequencies from `lo` to `hi` [Hz], evenly spaced on a log axis.
fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (lo.max(1e-9).log10(), hi.max(lo * 1.0001).log10());
    (0..n)
        .map(|i| 10f64.powf(a + (b - a) * i as f64 / (n - 1).max(1) as f64))
        .collect()
}

/// What one model scored against the references.
pub(super) struct Assessment {
    /// Residual analysis per validation record, in order.
    pub residuals: Vec<Residuals>,
    /// Error against the truth per input (empty without a truth).
    pub truth_frf_error: Vec<FrfError>,
    /// Error against `spa` per input.
    pub spa_frf_error: Vec<FrfError>,
    /// The model's Bode curve.
    pub curve: BodeCurve,
}

/// Judge a polynomial model: one-step residuals, its exact frequency response against the
/// truth, and against `spa` its own `spa` on the estimation input (like with like: the lag
/// window smooths both alike).
pub(super) fn assess_linear(
    model: &PolyModel,
    refs: &References<'_>,
    estimation: &IdData,
    validation: &[ValidationRecord<'_>],
) -> Result<Assessment> {
    let names = model.input_names().to_vec();
    let mut residuals = Vec::with_capacity(validation.len());
    for v in validation {
        let options = ResidOptions {
            closed_loop: v.closed_loop,
            ..refs.resid
        };
        residuals.push(resid::residuals(model, v.data, options).map_err(|e| in_record(v.name, e))?);
    }
    let at = |f: &[f64]| freq::model_response(model, f);
    let truth_frf_error = match &refs.truth {
        Some(t) => frf_error(&at(&t.frf.frequencies_hz), &t.frf, t.band_hz, &names),
        None => Vec::new(),
    };
    let simulated = model.simulate(&estimation.inputs, crate::ident::Initial::Zero)?;
    let spa_frf_error = own_spa_error(&simulated, estimation, refs, &names)?;
    let bode = Frf {
        method: "the model's frequency response".into(),
        frequencies_hz: refs.bode_hz.clone(),
        response: at(&refs.bode_hz),
        coherence: Vec::new(),
    };
    Ok(Assessment {
        residuals,
        truth_frf_error,
        spa_frf_error,
        curve: curve(&model.label(), BodeKind::Model, &bode, &names),
    })
}

/// [`freq::frf_error`] without the inputs no reference frequency fell in the band for
/// (a band below the reference's grid): those have no figure, not a NaN one.
fn frf_error(
    model: &[Vec<nalgebra::Complex<f64>>],
    reference: &Frf,
    band_hz: (f64, f64),
    names: &[String],
) -> Vec<FrfError> {
    let mut out = freq::frf_error(model, reference, band_hz, names);
    out.retain(|e| e.frequencies > 0);
    out
}

/// `spa` of a model's free run on the estimation input: the model seen through the same
/// estimator as the data.
fn own_spa(simulated: &[f64], estimation: &IdData) -> Result<Frf> {
    let u: Vec<&[f64]> = estimation.inputs.iter().map(Vec::as_slice).collect();
    freq::spa(simulated, &u, estimation.sample_time_secs, None)
}

/// The error of a model's own `spa` against the data's.
fn own_spa_error(
    simulated: &[f64],
    estimation: &IdData,
    refs: &References<'_>,
    names: &[String],
) -> Result<Vec<FrfError>> {
    let g = own_spa(simulated, estimation)?;
    Ok(frf_error(&g.response, &refs.spa, refs.spa_band_hz, names))
}

fn in_record(record: &str, e: Error) -> Error {
    Error::context(format!("residual analysis on record `{record}`"), e)
}

/// Judge a Hammerstein-Wiener model: its simulation errors (no noise model), and its best
/// linear approximation under the truth's multisines and, against `spa`, its own `spa` on
/// the estimation input.
pub(super) fn assess_hw(
    model: &HwModel,
    refs: &References<'_>,
    estimation: &IdData,
    validation: &[ValidationRecord<'_>],
) -> Result<Assessment> {
    let names = model.input_names.clone();
    let start = model
        .nk
        .iter()
        .zip(&model.b)
        .map(|(nk, b)| b.len().saturating_sub(1).max(*nk))
        .chain(model.f.iter().map(|f| f.len().saturating_sub(1)))
        .max()
        .unwrap_or(0);
    let mut residuals = Vec::with_capacity(validation.len());
    for v in validation {
        let e: Vec<f64> = v
            .data
            .output
            .iter()
            .zip(model.simulate(&v.data.inputs)?)
            .map(|(y, s)| y - s)
            .collect();
        let inputs: Vec<(String, &[f64])> = names
            .iter()
            .cloned()
            .zip(v.data.inputs.iter().map(Vec::as_slice))
            .collect();
        let method = format!("simulation errors from zero initial conditions, first {start} samples (the linear block's start-up) dropped; a Hammerstein-Wiener model has no noise model, so they need not be white");
        let options = ResidOptions {
            closed_loop: v.closed_loop,
            ..refs.resid
        };
        residuals.push(
            resid::analyse(&e, &inputs, start, 0, false, method, options)
                .map_err(|e| in_record(v.name, e))?,
        );
    }
    let bla = match &refs.truth {
        Some(t) => Some(hw_bla(model, t)?),
        None => None,
    };
    let truth_frf_error = match (&refs.truth, &bla) {
        (Some(t), Some(g)) => frf_error(&g.response, &t.frf, t.band_hz, &names),
        _ => Vec::new(),
    };
    let simulated = model.simulate(&estimation.inputs)?;
    let spa_frf_error = own_spa_error(&simulated, estimation, refs, &names)?;
    let label = model.label();
    let curve_frf = match bla {
        Some(g) => g,
        None => own_spa(&simulated, estimation)?,
    };
    Ok(Assessment {
        residuals,
        truth_frf_error,
        spa_frf_error,
        curve: curve(&label, BodeKind::Model, &curve_frf, &names),
    })
}

/// The Hammerstein-Wiener model's BLA: the twin's recorded inputs through the model, the
/// same multisine references.
fn hw_bla(model: &HwModel, truth: &Truth<'_>) -> Result<Frf> {
    let runs = truth
        .realisations
        .iter()
        .map(|r| {
            Ok(Realisation {
                references: r.references.clone(),
                inputs: r.inputs.clone(),
                output: model.simulate(&r.inputs)?,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    truth.run.bla(&runs)
}
