//! The `[[identify]]` stage: order search, the selected model's scores, and the optional
//! Hammerstein-Wiener model started from it.

use crate::data::correlation::causal_cross_correlation;
use crate::data::{dataset_delays, split_fraction, Dataset};
use crate::error::{Error, Result};
use crate::ident::integrate::{difference, integrated};
use crate::ident::search::{search, SearchResult};
use crate::ident::{fit_percent, score, Horizon, IdData, IdentifyPlan, Initial, PolyModel};
use crate::record::hw_summary::HwSummary;
use crate::record::structure_comparison::compare_structures;
use crate::record::summary::{CorrelationDelay, IdentifySummary, SelectedModel, ValidationScore};
use crate::record::ResultsDir;
use crate::report::traces::{
    CorrelationTrace, Curve, IdentifyTraces, LandscapePoint, PoleZero, Prediction, ValidationTrace,
};
use crate::scenario::identify::IdentifySpec;

use super::control::IdentifiedModel;
use super::truth::TruthRun;
use judge::Judged;

mod judge;
use super::hammerstein_wiener::run_hammerstein_wiener;
use super::progress_bar;

/// What an identification is judged against beyond its records.
pub(super) struct Context<'a> {
    /// The truth measurement of the estimation experiment (simulated records only).
    pub truth: Option<&'a TruthRun>,
    /// The estimation input's period, when it is periodic (for `etfe`).
    pub periodic: Option<crate::freq::Periodic>,
}

/// Run one `[[identify]]` search: fit every candidate on the estimation record, score it on
/// the validation records, save the selected model and the table of all candidates, and
/// judge the selected model and each structure's best (residuals, frequency responses,
/// the truth). Returns the summary, the Hammerstein-Wiener model (if any) and the series
/// the stage produced.
pub(super) fn run_identify(
    spec: &IdentifySpec,
    records: &[&Dataset],
    context: &Context<'_>,
    results: &ResultsDir,
    seed: u64,
    progress: bool,
) -> Result<(IdentifySummary, Option<IdentifiedModel>, IdentifyTraces)> {
    let sets = Records::prepare(spec, records)?;
    let delays = correlation_delays(spec, &sets.fitted_on)?;
    let correlation = correlation_traces(spec, &sets.fitted_on, &delays)?;
    let data = FitData::new(spec, &sets)?;
    let horizon = spec.horizon();
    let result = search_orders(spec, &data, progress)?;
    let table = format!("models/{}_search.csv", spec.name);
    results.write(&table, result.to_csv(&sets.validation_names)?.as_bytes())?;
    let mut chosen = select(spec, &result, &data, &sets.validation_names, results)?;
    let mut hw = hw_stage(spec, &result, &data, &sets.validation_names, seed, results)?;
    if let Some(hw) = &hw {
        hw.annotate(spec, &mut chosen);
    }
    let (mut structure_bests, equal_orders) = compare_structures(&result);
    let in_entry = |e| Error::context(format!("[[identify]] `{}`", spec.name), e);
    let judged = Judged::new(spec, &sets, &data, context).map_err(in_entry)?;
    let (residuals, bode) = judged
        .apply(
            spec,
            &result,
            &mut chosen,
            &mut structure_bests,
            hw.as_mut(),
        )
        .map_err(in_entry)?;
    let (spa, etfe, truth) = (
        Some(judged.spa_summary(&spec.inputs)),
        judged.etfe_summary(&spec.inputs),
        judged.truth_summary(&spec.inputs),
    );
    let traces = IdentifyTraces {
        name: spec.name.clone(),
        output: spec.output.clone(),
        unit: output_unit(spec, &sets.fitted_on),
        inputs: spec.inputs.clone(),
        sample_time_secs: sets.fitted_on.sample_time_secs,
        selected: chosen.label,
        hw_label: hw.as_ref().map(|h| h.summary.label.clone()),
        validations: chosen.validation_traces,
        landscape: landscape(&result),
        pole_zero: chosen.pole_zero,
        hw_curves: hw.as_ref().map_or_else(Vec::new, |h| h.curves.clone()),
        correlation,
        residuals,
        bode: Some(bode),
    };
    let (hammerstein_wiener, identified) = match hw {
        Some(h) => (Some(h.summary), Some(h.identified)),
        None => (None, None),
    };
    let summary = IdentifySummary {
        hammerstein_wiener,
        structure_bests,
        equal_orders,
        name: spec.name.clone(),
        dataset: spec.dataset.clone(),
        validation: sets.validation_names.clone(),
        output: spec.output.clone(),
        inputs: spec.inputs.clone(),
        candidates: result.candidates.len(),
        failed: result.failed_count(),
        selection: selection_name(spec),
        scoring: scoring(spec, horizon),
        search_table: table,
        correlation_delays: delays,
        selected: chosen.summary,
        spa,
        etfe,
        truth,
    };
    Ok((summary, identified, traces))
}

/// The selection rule as the scenario file spells it.
fn selection_name(spec: &IdentifySpec) -> String {
    serde_json::to_value(spec.select)
        .ok()
        .and_then(|v| v.as_str().map(String::from))
        .unwrap_or_default()
}

/// The records an identification fits and validates on, after preprocessing.
struct Records {
    /// The estimation record, without its held-out tail.
    fitted_on: Dataset,
    /// The validation records' names, the held-out tail last.
    validation_names: Vec<String>,
    /// The validation records, in the same order.
    validation_sets: Vec<Dataset>,
}

impl Records {
    /// Per validation record: whether it was taken under feedback (has a reference).
    fn closed_loop(&self) -> Vec<bool> {
        self.validation_sets
            .iter()
            .map(|d| {
                d.series
                    .iter()
                    .any(|s| s.role == crate::data::Role::Reference)
            })
            .collect()
    }
}

impl Records {
    fn prepare(spec: &IdentifySpec, records: &[&Dataset]) -> Result<Self> {
        let find = |name: &str| {
            records
                .iter()
                .find(|d| d.name == name)
                .copied()
                .ok_or_else(|| Error::Ident {
                    candidate: spec.name.clone(),
                    message: format!("no record `{name}`"),
                })
        };
        let prepared = |d: &Dataset| -> Result<Dataset> {
            match &spec.preprocess {
                Some(p) => p.apply(d),
                None => Ok(d.clone()),
            }
        };
        let whole = prepared(find(&spec.dataset)?)?;
        let mut validation_names = spec.validation.clone();
        let mut validation_sets = Vec::with_capacity(spec.validation.len() + 1);
        for v in &spec.validation {
            validation_sets.push(prepared(find(v)?)?);
        }
        // A held-out tail of the estimation record validates last.
        let fitted_on = match spec.estimation_fraction {
            Some(f) => {
                let split = split_fraction(&whole, f)?;
                validation_names.push(format!("{}_val", spec.dataset));
                validation_sets.push(split.validation);
                split.estimation
            }
            None => whole,
        };
        Ok(Self {
            fitted_on,
            validation_names,
            validation_sets,
        })
    }
}

/// The input -> output delays read from the cross-correlation, when a window is set.
fn correlation_delays(spec: &IdentifySpec, fitted_on: &Dataset) -> Result<Vec<CorrelationDelay>> {
    Ok(match spec.correlation_window_secs {
        Some(w) => dataset_delays(fitted_on, w)?
            .into_iter()
            .filter(|d| d.output == spec.output && spec.inputs.contains(&d.input))
            .map(|d| CorrelationDelay {
                input: d.input,
                delay_secs: d.delay_secs,
                lag_samples: d.lag_samples,
                coefficient: d.coefficient,
            })
            .collect(),
        None => Vec::new(),
    })
}

/// The records as identification data: centred as the entry asks, and what the search fits.
struct FitData {
    /// The estimation record before centring (its means centre every record).
    raw: IdData,
    /// The estimation record the final models are scored on.
    estimation: IdData,
    /// The validation records the final models are scored on.
    validation: Vec<IdData>,
    /// What the search fits: the difference of an integrating output.
    fit_estimation: IdData,
    /// What the search scores on, likewise.
    fit_validation: Vec<IdData>,
}

impl FitData {
    fn new(spec: &IdentifySpec, sets: &Records) -> Result<Self> {
        let inputs: Vec<&str> = spec.inputs.iter().map(String::as_str).collect();
        let view = |d: &Dataset| IdData::from_dataset(d, &spec.output, &inputs);
        let raw = view(&sets.fitted_on)?;
        // An integrating output keeps its level: records start at rest, so zero initial
        // conditions hold exactly, which a shifted integral would break.
        let centre = |d: IdData| {
            if !spec.remove_means {
                return d;
            }
            let mut c = d.minus_means_of(&raw);
            if spec.integrating_output {
                c.output = d.output;
            }
            c
        };
        let estimation = centre(raw.clone());
        let mut validation = Vec::with_capacity(sets.validation_sets.len());
        for d in &sets.validation_sets {
            validation.push(centre(view(d)?));
        }
        let (fit_estimation, fit_validation) = if spec.integrating_output {
            (
                difference(&estimation),
                validation.iter().map(difference).collect(),
            )
        } else {
            (estimation.clone(), validation.clone())
        };
        Ok(Self {
            raw,
            estimation,
            validation,
            fit_estimation,
            fit_validation,
        })
    }
}

/// Fit and score every candidate of the entry's search space, with a progress bar.
fn search_orders(spec: &IdentifySpec, data: &FitData, progress: bool) -> Result<SearchResult> {
    let space = spec.space();
    let bar = progress_bar(space.candidate_count(spec.inputs.len()) as u64, progress);
    bar.set_message(spec.name.clone());
    let result = search(
        &space,
        &data.fit_estimation,
        &data.fit_validation,
        spec.select,
        spec.horizon(),
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    Ok(result)
}

/// Roots as `[re, im]` pairs, one list per input.
fn roots(r: Result<Vec<Vec<nalgebra::Complex<f64>>>>) -> Result<Vec<Vec<[f64; 2]>>> {
    Ok(r?
        .into_iter()
        .map(|v| v.into_iter().map(|z| [z.re, z.im]).collect())
        .collect())
}

/// The selected linear model's summary and series (all empty when every candidate failed).
#[derive(Default)]
struct Selection {
    summary: Option<SelectedModel>,
    /// The selected model as scored (with the integrator of an integrating output).
    model: Option<PolyModel>,
    label: Option<String>,
    validation_traces: Vec<ValidationTrace>,
    pole_zero: Vec<PoleZero>,
}

/// Save the search's best model (integrated back for an integrating output) and score it
/// on every validation record.
fn select(
    spec: &IdentifySpec,
    result: &SearchResult,
    data: &FitData,
    validation_names: &[String],
    results: &ResultsDir,
) -> Result<Selection> {
    let Some((best, e)) = result
        .best()
        .and_then(|b| b.estimate.as_ref().ok().map(|e| (b, e)))
    else {
        return Ok(Selection::default());
    };
    let horizon = spec.horizon();
    let model = if spec.integrating_output {
        integrated(&e.model)?
    } else {
        e.model.clone()
    };
    let model_file = format!("models/{}.json", spec.name);
    results.write(&model_file, model.to_json()?.as_bytes())?;
    let mut chosen = Selection::default();
    let mut scores = Vec::with_capacity(data.validation.len());
    for (name, d) in validation_names.iter().zip(&data.validation) {
        let s = score(&model, d, horizon)?;
        scores.push(ValidationScore {
            record: name.clone(),
            fit_percent: s.fit_percent,
            error_percent: s.error_percent,
            residuals: None,
        });
        let trace = validation_trace(name, &model, d, horizon, s.fit_percent)?;
        chosen.validation_traces.push(trace);
    }
    chosen.pole_zero = linear_pole_zero(spec, &model)?;
    chosen.model = Some(model.clone());
    let c = e.criteria();
    chosen.label = Some(e.label());
    chosen.summary = Some(SelectedModel {
        label: e.label(),
        model_file,
        estimation_fit_percent: if spec.integrating_output {
            score(&model, &data.estimation, horizon)?.fit_percent
        } else {
            best.estimation_fit
        },
        validation: scores,
        loss_v: c.v,
        fpe: c.fpe,
        aic: c.aic,
        bic: c.bic,
        method: format!(
            "{}, {} iterations, converged: {}",
            e.method.name, e.method.iterations, e.method.converged
        ),
        polynomials: model.to_string(),
        poles: roots(model.poles())?,
        zeros: roots(model.zeros())?,
        truth_frf_error: Vec::new(),
        spa_frf_error: Vec::new(),
    });
    Ok(chosen)
}

/// The linear model's poles and zeros, one entry per input (the noise model last).
fn linear_pole_zero(spec: &IdentifySpec, model: &PolyModel) -> Result<Vec<PoleZero>> {
    let input_name = |i: usize| {
        spec.inputs
            .get(i)
            .cloned()
            .unwrap_or_else(|| "noise".into())
    };
    Ok(roots(model.poles())?
        .into_iter()
        .zip(roots(model.zeros())?)
        .enumerate()
        .map(|(i, (p, z))| PoleZero {
            model: "linear".into(),
            input: input_name(i),
            poles: p,
            zeros: z,
        })
        .collect())
}

/// What the Hammerstein-Wiener stage produced.
struct HwOutcome {
    summary: HwSummary,
    identified: IdentifiedModel,
    simulated: Vec<(Vec<f64>, f64)>,
    curves: Vec<Curve>,
}

impl HwOutcome {
    /// Add the model's free runs to the validation traces and its roots to the pole-zero map.
    fn annotate(&self, spec: &IdentifySpec, chosen: &mut Selection) {
        for (t, (sim, fit)) in chosen.validation_traces.iter_mut().zip(&self.simulated) {
            t.hw_simulated = Some(sim.clone());
            t.hw_fit_percent = Some(*fit);
        }
        let roots = self.summary.poles.iter().zip(&self.summary.zeros);
        for (i, (p, z)) in roots.enumerate() {
            chosen.pole_zero.push(PoleZero {
                model: "hw".into(),
                input: spec.inputs.get(i).cloned().unwrap_or_default(),
                poles: p.clone(),
                zeros: z.clone(),
            });
        }
    }
}

/// The Hammerstein-Wiener model started from the search's best, when the entry asks for
/// one and the best candidate fitted.
fn hw_stage(
    spec: &IdentifySpec,
    result: &SearchResult,
    data: &FitData,
    validation_names: &[String],
    seed: u64,
    results: &ResultsDir,
) -> Result<Option<HwOutcome>> {
    let (Some(stage), Some(best)) = (&spec.hammerstein_wiener, result.best()) else {
        return Ok(None);
    };
    let Ok(e) = &best.estimate else {
        return Ok(None);
    };
    let named: Vec<(String, IdData)> = validation_names
        .iter()
        .cloned()
        .zip(data.validation.iter().cloned())
        .collect();
    let (summary, model, hw) = run_hammerstein_wiener(
        (&spec.name, stage),
        &e.model,
        (&data.fit_estimation, &data.estimation),
        &named,
        spec.integrating_output,
        seed,
        results,
    )?;
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let centred = spec.remove_means;
    let identified = IdentifiedModel {
        model,
        input_means: data
            .raw
            .inputs
            .iter()
            .map(|u| if centred { mean(u) } else { 0.0 })
            .collect(),
    };
    Ok(Some(HwOutcome {
        summary,
        identified,
        simulated: hw.simulated,
        curves: hw.curves,
    }))
}

/// Every fitted candidate's order and fit, for the order landscape.
fn landscape(result: &SearchResult) -> Vec<LandscapePoint> {
    result
        .candidates
        .iter()
        .enumerate()
        .filter(|(_, c)| c.estimate.is_ok())
        .map(|(i, c)| LandscapePoint {
            structure: c.structure.label().to_string(),
            label: c.orders.label(c.structure),
            total_order: c.orders.n_params(),
            fit_percent: if c.validation_fits.is_empty() {
                c.estimation_fit
            } else {
                c.mean_validation_fit()
            },
            selected: result.best == Some(i),
        })
        .collect()
}

/// The output channel's unit symbol on the estimation record.
fn output_unit(spec: &IdentifySpec, fitted_on: &Dataset) -> String {
    fitted_on
        .series
        .iter()
        .find(|s| s.channel.name == spec.output)
        .map(|s| s.channel.unit.symbol().to_string())
        .unwrap_or_default()
}

/// How the summary's fit figures were scored, in words.
fn scoring(spec: &IdentifySpec, horizon: Horizon) -> String {
    format!(
        "fit % = 100 (1 - |y - yhat| / |y - mean y|) on {} from zero initial conditions{}{}{}",
        match horizon {
            Horizon::Simulation => "free-run simulation".to_string(),
            Horizon::Prediction(k) => format!("{k}-step-ahead prediction"),
        },
        if spec.preprocess.is_some() {
            ", on the preprocessed records"
        } else {
            ""
        },
        match (spec.remove_means, spec.integrating_output) {
            (true, false) => ", estimation means removed from every record",
            (true, true) => ", estimation input means removed from every record",
            _ => "",
        },
        if spec.integrating_output {
            "; the output integrates: candidates are fitted and scored (search table, V, AIC) on its difference y(t) - y(t-1), the selected model and the Hammerstein-Wiener model carry the integrator 1/(1 - q^-1) and are scored on the output itself"
        } else {
            ""
        }
    )
}

/// The selected model on one validation record: free run, and the k-step prediction when
/// the entry scores on one. `fit` is the score the summary reports.
fn validation_trace(
    record: &str,
    model: &PolyModel,
    d: &IdData,
    horizon: Horizon,
    fit: f64,
) -> Result<ValidationTrace> {
    let simulated = model.simulate(&d.inputs, Initial::Zero)?;
    let predicted = match horizon {
        Horizon::Simulation => None,
        Horizon::Prediction(k) => {
            let values = model.predict(&d.output, &d.inputs, k)?;
            Some(Prediction {
                steps: k,
                fit_percent: fit_percent(&d.output, &values),
                values,
            })
        }
    };
    Ok(ValidationTrace {
        record: record.to_string(),
        measured: d.output.clone(),
        simulation_fit_percent: fit_percent(&d.output, &simulated),
        simulated,
        predicted,
        fit_percent: fit,
        hw_simulated: None,
        hw_fit_percent: None,
    })
}

/// The cross-correlation curve behind each detected delay, on the record the delays were
/// read from (same lag window).
fn correlation_traces(
    spec: &IdentifySpec,
    record: &Dataset,
    delays: &[CorrelationDelay],
) -> Result<Vec<CorrelationTrace>> {
    let Some(window_secs) = spec.correlation_window_secs else {
        return Ok(Vec::new());
    };
    let max_lag = (window_secs / record.sample_time_secs + 1e-9).floor() as usize;
    let series = |name: &str| {
        record
            .series
            .iter()
            .find(|s| s.channel.name == name)
            .map(|s| s.values.as_slice())
            .ok_or_else(|| {
                Error::ident(
                    &spec.name,
                    format!("no channel `{name}` in record `{}`", record.name),
                )
            })
    };
    let y = series(&spec.output)?;
    let mut out = Vec::with_capacity(delays.len());
    for d in delays {
        let c = causal_cross_correlation(series(&d.input)?, y, max_lag)?;
        out.push(CorrelationTrace {
            input: d.input.clone(),
            lags: c.lags,
            coefficients: c.coefficients,
            delay_samples: d.lag_samples,
            delay_secs: d.delay_secs,
            coefficient: d.coefficient,
        });
    }
    Ok(out)
}
