//! The `[[identify]]` stage: order search, the selected model's scores, and the optional
//! Hammerstein-Wiener model started from it.

use crate::data::{dataset_delays, split_fraction, Dataset};
use crate::error::{Error, Result};
use crate::ident::integrate::{difference, integrated};
use crate::ident::search::search;
use crate::ident::{score, Horizon, IdData};
use crate::record::structure_comparison::compare_structures;
use crate::record::summary::{CorrelationDelay, IdentifySummary, SelectedModel, ValidationScore};
use crate::record::ResultsDir;
use crate::scenario::identify::IdentifySpec;

use super::control::IdentifiedModel;
use super::hammerstein_wiener::run_hammerstein_wiener;
use super::progress_bar;

/// Run one `[[identify]]` search: fit every candidate on the estimation record, score it on
/// the validation records, save the selected model and the table of all candidates.
pub(super) fn run_identify(
    spec: &IdentifySpec,
    records: &[&Dataset],
    results: &ResultsDir,
    seed: u64,
    progress: bool,
) -> Result<(IdentifySummary, Option<IdentifiedModel>)> {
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
            }
            let roots =
                |r: Result<Vec<Vec<nalgebra::Complex<f64>>>>| -> Result<Vec<Vec<[f64; 2]>>> {
                    Ok(r?
                        .into_iter()
                        .map(|v| v.into_iter().map(|z| [z.re, z.im]).collect())
                        .collect())
                };
            let c = e.criteria();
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
    let hammerstein_wiener = match (&spec.hammerstein_wiener, result.best()) {
        (Some(stage), Some(best)) => match &best.estimate {
            Ok(e) => {
                let named: Vec<(String, IdData)> =
                    validation_names.iter().cloned().zip(validation).collect();
                let (summary, model) = run_hammerstein_wiener(
                    &spec.name,
                    stage,
                    &e.model,
                    (&fit_estimation, &estimation),
                    &named,
                    spec.integrating_output,
                    seed,
                    results,
                )?;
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
    Ok((summary, identified))
}
