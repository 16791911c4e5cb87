//! The `[[identify]]` stage: order search, the selected model's scores, and the optional
//! Hammerstein-Wiener model started from it.

use crate::data::correlation::causal_cross_correlation;
use crate::data::{dataset_delays, split_fraction, Dataset};
use crate::error::{Error, Result};
use crate::ident::integrate::{difference, integrated};
use crate::ident::search::search;
use crate::ident::{fit_percent, score, Horizon, IdData, Initial};
use crate::record::structure_comparison::compare_structures;
use crate::record::summary::{CorrelationDelay, IdentifySummary, SelectedModel, ValidationScore};
use crate::record::ResultsDir;
use crate::report::traces::{
    CorrelationTrace, IdentifyTraces, LandscapePoint, PoleZero, Prediction, ValidationTrace,
};
use crate::scenario::identify::IdentifySpec;

use super::control::IdentifiedModel;
use super::hammerstein_wiener::run_hammerstein_wiener;
use super::progress_bar;

/// Run one `[[identify]]` search: fit every candidate on the estimation record, score it on
/// the validation records, save the selected model and the table of all candidates. Returns
/// the summary, the Hammerstein-Wiener model (if any) and the series the stage produced.
pub(super) fn run_identify(
    spec: &IdentifySpec,
    records: &[&Dataset],
    results: &ResultsDir,
    seed: u64,
    progress: bool,
) -> Result<(IdentifySummary, Option<IdentifiedModel>, IdentifyTraces)> {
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
    let inputs: Vec<&str> = spec.inputs.iter().map(String::as_str).collect();
    let prepared = |d: &Dataset| -> Result<Dataset> {
        match &spec.preprocess {
            Some(p) => p.apply(d),
            None => Ok(d.clone()),
        }
    };
    let view = |d: &Dataset| IdData::from_dataset(d, &spec.output, &inputs);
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
    let delays = match spec.correlation_window_secs {
        Some(w) => dataset_delays(&fitted_on, w)?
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
    };
    let correlation = correlation_traces(spec, &fitted_on, &delays)?;
    let raw = view(&fitted_on)?;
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
    let mut validation = Vec::with_capacity(validation_sets.len());
    for d in &validation_sets {
        validation.push(centre(view(d)?));
    }
    // The search fits (and scores) the difference of an integrating output.
    let (fit_estimation, fit_validation) = if spec.integrating_output {
        (
            difference(&estimation),
            validation.iter().map(difference).collect(),
        )
    } else {
        (estimation.clone(), validation.clone())
    };
    let space = spec.space();
    let bar = progress_bar(space.candidate_count(inputs.len()) as u64, progress);
    bar.set_message(spec.name.clone());
    let horizon = spec.horizon();
    let result = search(
        &space,
        &fit_estimation,
        &fit_validation,
        spec.select,
        horizon,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let table = format!("models/{}_search.csv", spec.name);
    results.write(&table, result.to_csv(&validation_names)?.as_bytes())?;
    let mut validation_traces = Vec::new();
    let mut pole_zero = Vec::new();
    let mut selected_label = None;
    let roots = |r: Result<Vec<Vec<nalgebra::Complex<f64>>>>| -> Result<Vec<Vec<[f64; 2]>>> {
        Ok(r?
            .into_iter()
            .map(|v| v.into_iter().map(|z| [z.re, z.im]).collect())
            .collect())
    };
    let selected = match result
        .best()
        .and_then(|b| b.estimate.as_ref().ok().map(|e| (b, e)))
    {
        None => None,
        Some((best, e)) => {
            let model = if spec.integrating_output {
                integrated(&e.model)?
            } else {
                e.model.clone()
            };
            let model_file = format!("models/{}.json", spec.name);
            results.write(&model_file, model.to_json()?.as_bytes())?;
            let mut scores = Vec::with_capacity(validation.len());
            for (name, d) in validation_names.iter().zip(&validation) {
                let s = score(&model, d, horizon)?;
                scores.push(ValidationScore {
                    record: name.clone(),
                    fit_percent: s.fit_percent,
                    error_percent: s.error_percent,
                });
                validation_traces.push(validation_trace(name, &model, d, horizon, s.fit_percent)?);
            }
            let input_name = |i: usize| {
                spec.inputs
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| "noise".into())
            };
            for (i, (p, z)) in roots(model.poles())?
                .into_iter()
                .zip(roots(model.zeros())?)
                .enumerate()
            {
                pole_zero.push(PoleZero {
                    model: "linear".into(),
                    input: input_name(i),
                    poles: p,
                    zeros: z,
                });
            }
            let c = e.criteria();
            selected_label = Some(e.label());
            Some(SelectedModel {
                label: e.label(),
                model_file,
                estimation_fit_percent: if spec.integrating_output {
                    score(&model, &estimation, horizon)?.fit_percent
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
            })
        }
    };
    let mut identified = None;
    let mut hw_label = None;
    let mut hw_curves = Vec::new();
    let hammerstein_wiener = match (&spec.hammerstein_wiener, result.best()) {
        (Some(stage), Some(best)) => match &best.estimate {
            Ok(e) => {
                let named: Vec<(String, IdData)> =
                    validation_names.iter().cloned().zip(validation).collect();
                let (summary, model, hw) = run_hammerstein_wiener(
                    (&spec.name, stage),
                    &e.model,
                    (&fit_estimation, &estimation),
                    &named,
                    spec.integrating_output,
                    seed,
                    results,
                )?;
                for (t, (sim, fit)) in validation_traces.iter_mut().zip(hw.simulated) {
                    t.hw_simulated = Some(sim);
                    t.hw_fit_percent = Some(fit);
                }
                for (i, (p, z)) in summary.poles.iter().zip(&summary.zeros).enumerate() {
                    pole_zero.push(PoleZero {
                        model: "hw".into(),
                        input: spec.inputs.get(i).cloned().unwrap_or_default(),
                        poles: p.clone(),
                        zeros: z.clone(),
                    });
                }
                hw_label = Some(summary.label.clone());
                hw_curves = hw.curves;
                let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
                let centred = spec.remove_means;
                identified = Some(IdentifiedModel {
                    model,
                    input_means: raw
                        .inputs
                        .iter()
                        .map(|u| if centred { mean(u) } else { 0.0 })
                        .collect(),
                });
                Some(summary)
            }
            Err(_) => None,
        },
        _ => None,
    };
    let (structure_bests, equal_orders) = compare_structures(&result);
    let landscape = result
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
        .collect();
    let traces = IdentifyTraces {
        name: spec.name.clone(),
        output: spec.output.clone(),
        unit: fitted_on
            .series
            .iter()
            .find(|s| s.channel.name == spec.output)
            .map(|s| s.channel.unit.symbol().to_string())
            .unwrap_or_default(),
        inputs: spec.inputs.clone(),
        sample_time_secs: fitted_on.sample_time_secs,
        selected: selected_label,
        hw_label,
        validations: validation_traces,
        landscape,
        pole_zero,
        hw_curves,
        correlation,
    };
    let summary = IdentifySummary {
        hammerstein_wiener,
        structure_bests,
        equal_orders,
        name: spec.name.clone(),
        dataset: spec.dataset.clone(),
        validation: validation_names,
        output: spec.output.clone(),
        inputs: spec.inputs.clone(),
        candidates: result.candidates.len(),
        failed: result
            .candidates
            .iter()
            .filter(|c| c.estimate.is_err())
            .count(),
        selection: serde_json::to_value(spec.select)
            .ok()
            .and_then(|v| v.as_str().map(String::from))
            .unwrap_or_default(),
        scoring: format!(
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
        ),
        search_table: table,
        correlation_delays: delays,
        selected,
    };
    Ok((summary, identified, traces))
}

/// The selected model on one validation record: free run, and the k-step prediction when
/// the entry scores on one. `fit` is the score the summary reports.
fn validation_trace(
    record: &str,
    model: &crate::ident::PolyModel,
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
