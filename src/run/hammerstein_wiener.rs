//! The Hammerstein-Wiener stage of an identification: start from the selected linear model
//! with identity-like nonlinearities sized to the excited ranges, estimate, then score the
//! linear start and the estimate side by side on every validation record.

use rand::RngCore;

use crate::engine::streams::HW_RESTARTS;
use crate::engine::RandomStreams;
use crate::error::{Error, Result};
use crate::ident::hw::{estimate, HwModel, HwReport, NonlinearityGrid};
use crate::ident::integrate::{integrated, integrated_hw};
use crate::ident::{fit_percent, HwStageOptions, IdData, NonlinearityStart, PolyModel};
use crate::record::hw_summary::{HwStart, HwSummary, HwValidationScore};
use crate::record::ResultsDir;
use crate::report::traces::Curve;
use crate::scenario::hammerstein_wiener::HwStageSpec;

fn range(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(*x), hi.max(*x))
        })
}

fn roots(r: Vec<Vec<nalgebra::Complex<f64>>>) -> Vec<Vec<[f64; 2]>> {
    r.into_iter()
        .map(|v| v.into_iter().map(|z| [z.re, z.im]).collect())
        .collect()
}

/// The series the stage produced beside its summary.
pub(super) struct HwTraces {
    /// The nonlinearities on their grids.
    pub curves: Vec<Curve>,
    /// Per validation record (in order): the model's free run and its fit %.
    pub simulated: FreeRuns,
}

/// Per validation record (in order): a model's free run and its fit %.
pub(super) type FreeRuns = Vec<(Vec<f64>, f64)>;

/// `estimation` is what the model is fitted on (the difference of an integrating output),
/// `estimation_scored` and `validation` (named) what the final models are scored on. The
/// perturbed restarts draw from the stream (`scenario_seed`, `identify/<name>`,
/// `hw_restarts`), so no other identification changes them.
pub(super) fn run_hammerstein_wiener(
    (name, stage): (&str, &HwStageSpec),
    linear: &PolyModel,
    (estimation, estimation_scored): (&IdData, &IdData),
    validation: &[(String, IdData)],
    integrating: bool,
    scenario_seed: u64,
    results: &ResultsDir,
) -> Result<(HwSummary, HwModel, HwTraces)> {
    let linear_hw = HwModel::from_linear(linear)?;
    let start = start_model(stage, &linear_hw, estimation)?;
    let selection = selection_record(name, stage, validation)?;
    // The estimator seeds its own ChaCha8 from a u64: the stream's first draw.
    let restarts_seed = RandomStreams::new(scenario_seed)
        .identify(name)
        .rng(HW_RESTARTS)
        .next_u64();
    let report = estimate(&start, estimation, selection, &stage.options(restarts_seed))?;
    let (model, linear_hw) = if integrating {
        (integrated_hw(&report.model)?, integrated_hw(&linear_hw)?)
    } else {
        (report.model.clone(), linear_hw)
    };
    let model = &model;
    let model_file = format!("models/{name}_hw.json");
    results.write(&model_file, model.to_json()?.as_bytes())?;
    let grid = model.nonlinearity_grid_for(stage.grid_points, &estimation.inputs)?;
    let nonlinearity_file = format!("models/{name}_hw_nonlinearities.csv");
    results.write(&nonlinearity_file, grid.to_csv()?.as_bytes())?;
    let (scores, simulated) = score_validation(model, &linear_hw, validation)?;
    let traces = HwTraces {
        curves: curves(&grid),
        simulated,
    };
    let summary = HwSummary {
        label: model.label(),
        start: if integrating {
            format!("{} (with the integrator)", integrated(linear)?.label())
        } else {
            linear.label()
        },
        model_file,
        nonlinearity_file,
        normalisation: report.fixed.clone(),
        selected_on: stage.select_on.clone(),
        iterations: report.iterations,
        converged: report.converged,
        reason: report.reason.clone(),
        cost_history: report.cost_history.clone(),
        estimation_fit_before: fit_percent(
            &estimation_scored.output,
            &linear_hw.simulate(&estimation_scored.inputs)?,
        ),
        estimation_fit_after: fit_percent(
            &estimation_scored.output,
            &model.simulate(&estimation_scored.inputs)?,
        ),
        validation: scores,
        starts: starts(&report),
        chosen_start: report.chosen_start,
        poles: roots(model.poles()?),
        zeros: roots(model.zeros()?),
        truth_frf_error: Vec::new(),
        spa_frf_error: Vec::new(),
    };
    Ok((summary, model.clone(), traces))
}

/// The linear model with identity-like nonlinearities sized to the excited ranges.
fn start_model(stage: &HwStageSpec, linear_hw: &HwModel, estimation: &IdData) -> Result<HwModel> {
    let input_nl = estimation
        .inputs
        .iter()
        .enumerate()
        .map(|(i, u)| {
            let (lo, hi) = range(u);
            stage.input(i).start(lo, hi)
        })
        .collect();
    let (lo, hi) = range(&linear_hw.simulate(&estimation.inputs)?);
    linear_hw
        .clone()
        .with_nonlinearities(input_nl, stage.output_nonlinearity.start(lo, hi))
}

/// The validation record the restarts are chosen on (`select_on`), if any.
fn selection_record<'a>(
    name: &str,
    stage: &HwStageSpec,
    validation: &'a [(String, IdData)],
) -> Result<Option<&'a IdData>> {
    let Some(r) = &stage.select_on else {
        return Ok(None);
    };
    validation
        .iter()
        .find(|(n, _)| n == r)
        .map(|(_, d)| Some(d))
        .ok_or_else(|| Error::ident(name, format!("no validation record `{r}`")))
}

/// Per validation record: the linear start's and the model's fit, and the model's free run.
fn score_validation(
    model: &HwModel,
    linear_hw: &HwModel,
    validation: &[(String, IdData)],
) -> Result<(Vec<HwValidationScore>, FreeRuns)> {
    let mut scores = Vec::with_capacity(validation.len());
    let mut simulated = Vec::with_capacity(validation.len());
    for (record, d) in validation {
        let hw = model.simulate(&d.inputs)?;
        let hw_fit_percent = fit_percent(&d.output, &hw);
        scores.push(HwValidationScore {
            record: record.clone(),
            linear_fit_percent: fit_percent(&d.output, &linear_hw.simulate(&d.inputs)?),
            hw_fit_percent,
            residuals: None,
        });
        simulated.push((hw, hw_fit_percent));
    }
    Ok((scores, simulated))
}

/// The nonlinearities on their grids.
fn curves(grid: &NonlinearityGrid) -> Vec<Curve> {
    grid.tables
        .iter()
        .map(|t| Curve {
            block: t.block.clone(),
            signal: t.signal.clone(),
            x: t.x.clone(),
            value: t.value.clone(),
        })
        .collect()
}

/// Each restart's outcome.
fn starts(report: &HwReport) -> Vec<HwStart> {
    report
        .starts
        .iter()
        .map(|s| HwStart {
            iterations: s.iterations,
            final_cost: s.final_cost,
            fit_percent: s.fit_percent,
            selection_fit_percent: s.validation_fit_percent,
        })
        .collect()
}
