//! The `[[control]]` stage: run each controller set against its plant on the references,
//! record everything, and compute the metrics table.

use std::collections::BTreeMap;

use crate::channel::{Channel, Unit};
use crate::control::metrics::{step_info, tracking_metrics};
use crate::control::SignalKind;
use crate::data::Dataset;
use crate::engine::{self, LoopTrace, Plan, RecordStreams, Trace};
use crate::error::{Error, Result};
use crate::ident::hw::{HwModel, HwPlant};
use crate::plant::Plant;
use crate::record::control_summary::LoopMetrics;
use crate::report::traces::{ControlTraces, LoopTraces, NamedSeries};
use crate::scenario::control::{ControlLoop, ControlPlantSpec, ControlRun};
use crate::scenario::controller::ControllerSpec;
use crate::scenario::signal::SignalSpec;

/// A Hammerstein-Wiener model identified in this run, with the input means its data were
/// centred on. As a plant its output starts at 0: the runs measure moves, not positions.
#[derive(Clone, Debug)]
pub(super) struct IdentifiedModel {
    pub model: HwModel,
    pub input_means: Vec<f64>,
}

/// Gains each loop reached at the end of a run, by run name, for `initial_gains_from`.
pub(super) type FinalGains = BTreeMap<String, Vec<Vec<(String, f64)>>>;

/// What one run produced.
pub(super) struct ControlOutcome {
    pub dataset: Dataset,
    pub metrics: Vec<LoopMetrics>,
    pub final_gains: Vec<Vec<(String, f64)>>,
    /// Every loop's series, for the recording and the report.
    pub traces: ControlTraces,
}

/// Run one control run on `plant`, its references and disturbances drawn from `streams` (those
/// of the `[[control]]` entry, shared by its controller sets). `start_gains` are the gains
/// per loop to start the controllers from (see [`ControllerSpec::with_initial_gains`]).
pub(super) fn run_control(
    run: &ControlRun,
    plant: &mut dyn Plant,
    streams: &RecordStreams,
    start_gains: Option<&Vec<Vec<(String, f64)>>>,
    on_sample: impl FnMut(usize, &dyn Plant) -> Result<()>,
) -> Result<ControlOutcome> {
    let ts = plant.sample_time_secs();
    let specs: Vec<ControllerSpec> = run
        .loops
        .iter()
        .enumerate()
        .map(|(i, l)| match start_gains.and_then(|g| g.get(i)) {
            Some(gains) => l.controller.with_initial_gains(gains),
            None => l.controller.clone(),
        })
        .collect();
    let plan = Plan::control(run, &specs, streams, plant.inputs(), ts)
        .map_err(|e| Error::context(format!("control run `{}`", run.name), e))?;
    // Step metrics stop where the run upsets the loop: a payload change or a disturbance.
    let upset_at = plan.upset_at();
    let trace = engine::run(plant, plan, on_sample, |k, e| {
        Error::context(format!("control run `{}`: at sample {k}", run.name), e)
    })?;
    let mut metrics = Vec::with_capacity(run.loops.len());
    let mut final_gains = Vec::with_capacity(run.loops.len());
    for (l, lt) in run.loops.iter().zip(&trace.loops) {
        if !l.scored {
            final_gains.push(Vec::new());
            continue;
        }
        let m = loop_metrics(run, (l, lt), &trace, plant, upset_at)?;
        final_gains.push(m.final_gains.clone());
        metrics.push(m);
    }
    let traces = control_traces(run, &trace, plant);
    let mut series = trace.io_series(plant);
    series.extend(trace.reference_series(plant));
    series.extend(trace.controller_series(plant));
    Ok(ControlOutcome {
        dataset: Dataset {
            name: run.name.clone(),
            sample_time_secs: ts,
            series,
        },
        metrics,
        final_gains,
        traces,
    })
}

/// The plant a run drove, as its metrics and traces name it.
fn plant_label(run: &ControlRun) -> String {
    match run.plant {
        ControlPlantSpec::Robot => "robot".into(),
        ControlPlantSpec::Model => format!("model ({})", run.models.join(", ")),
    }
}

/// One scored loop's tracking and step figures, and the gains it ended on.
fn loop_metrics(
    run: &ControlRun,
    (l, lt): (&ControlLoop, &LoopTrace),
    trace: &Trace,
    plant: &dyn Plant,
    upset_at: Option<usize>,
) -> Result<LoopMetrics> {
    let ts = plant.sample_time_secs();
    let (r, yv, uv) = (&lt.reference, &trace.outputs[l.output], &lt.commanded);
    let t = tracking_metrics(ts, r, yv, uv, lt.output_limit)?;
    let step = step_window(l.reference.spec(), l.scale, run.samples, ts, upset_at)
        .filter(|(k0, k1, _)| (yv[*k1 - 1] - yv[*k0]).abs() > 1e-9)
        .map(|(k0, k1, target)| {
            let times: Vec<f64> = (k0..k1).map(|k| (k - k0) as f64 * ts).collect();
            step_info(&times, &yv[k0..k1], yv[k0], yv[k1 - 1], Some(target))
        })
        .transpose()?;
    let model_iae = lt
        .model_output()
        .map(|ym| yv.iter().zip(ym).map(|(y, m)| (y - m).abs()).sum::<f64>() * ts);
    Ok(LoopMetrics {
        run: run.name.clone(),
        control: run.control.clone(),
        set: run.set.clone(),
        controller: l.controller.label().to_string(),
        plant: plant_label(run),
        input: plant.inputs()[l.input].name.clone(),
        output: plant.outputs()[l.output].name.clone(),
        unit: plant.outputs()[l.output].unit.symbol().to_string(),
        rise_time_secs: step.as_ref().and_then(|s| s.rise_time_secs),
        settling_time_secs: step.as_ref().and_then(|s| s.settling_time_secs),
        overshoot_percent: step.as_ref().map(|s| s.overshoot_percent),
        steady_state_error: step.as_ref().and_then(|s| s.steady_state_error),
        iae: t.iae,
        ise: t.ise,
        itae: t.itae,
        rmse: t.rmse,
        effort: t.effort,
        peak_abs_u: t.peak_abs_u,
        saturated_fraction: t.saturated_fraction,
        total_variation: t.total_variation,
        model_following_iae: model_iae,
        final_gains: lt.final_gains(),
    })
}

/// Every loop's series, for the recording and the report.
fn control_traces(run: &ControlRun, trace: &Trace, plant: &dyn Plant) -> ControlTraces {
    ControlTraces {
        run: run.name.clone(),
        control: run.control.clone(),
        set: run.set.clone(),
        plant: plant_label(run),
        sample_time_secs: plant.sample_time_secs(),
        loops: run
            .loops
            .iter()
            .zip(&trace.loops)
            .map(|(l, lt)| LoopTraces {
                controller: l.controller.label().to_string(),
                input: plant.inputs()[lt.input].name.clone(),
                input_unit: plant.inputs()[lt.input].unit.symbol().to_string(),
                output: plant.outputs()[lt.output].name.clone(),
                unit: plant.outputs()[lt.output].unit.symbol().to_string(),
                reference: lt.reference.clone(),
                output_values: trace.outputs[lt.output].clone(),
                actuation: lt.commanded.clone(),
                gains: lt
                    .signals
                    .iter()
                    .filter(|s| s.kind == SignalKind::Gain)
                    .map(|s| NamedSeries {
                        name: s.name.to_string(),
                        values: s.values.clone(),
                    })
                    .collect(),
                model_output: lt.model_output().map(<[f64]>::to_vec),
            })
            .collect(),
    }
}

/// The samples `[k0, k1)` and target of a single-step reference: from the step to the end of
/// the run or to an upset (payload change, disturbance) after it. Other references have no
/// step metrics.
fn step_window(
    reference: &SignalSpec,
    scale: f64,
    n: usize,
    ts: f64,
    upset_at: Option<usize>,
) -> Option<(usize, usize, f64)> {
    let SignalSpec::Step { at_secs, to, .. } = reference else {
        return None;
    };
    let k0 = ((at_secs / ts).round() as usize).min(n);
    let k1 = upset_at.filter(|p| *p > k0).unwrap_or(n).min(n);
    (k1 > k0 + 1).then_some((k0, k1, to * scale))
}

/// The identified models named by a `plant = "model"` run as one plant, at the operating
/// point their data were centred on.
pub(super) fn model_plant(
    run: &ControlRun,
    identified: &BTreeMap<String, IdentifiedModel>,
    inputs: &[Channel],
    outputs: &[Channel],
) -> Result<HwPlant> {
    let mut models = Vec::with_capacity(run.models.len());
    let mut input_channels: Vec<Channel> = Vec::new();
    let mut output_channels = Vec::new();
    let mut input_offsets: Vec<f64> = Vec::new();
    let mut output_offsets = Vec::new();
    let channel = |chs: &[Channel], name: &str| {
        chs.iter()
            .find(|c| c.name == name)
            .cloned()
            .unwrap_or_else(|| Channel::new(name, Unit::One))
    };
    for name in &run.models {
        let m = identified.get(name).ok_or_else(|| Error::Control {
            run: run.name.clone(),
            message: format!("identification `{name}` gave no Hammerstein-Wiener model"),
        })?;
        for (u, mean) in m.model.input_names.iter().zip(&m.input_means) {
            if !input_channels.iter().any(|c| &c.name == u) {
                input_channels.push(channel(inputs, u));
                input_offsets.push(*mean);
            }
        }
        output_channels.push(channel(outputs, &m.model.output_name));
        output_offsets.push(0.0);
        models.push(m.model.clone());
    }
    HwPlant::new(
        format!("model({})", run.models.join(",")),
        models,
        input_channels,
        output_channels,
    )?
    .with_operating_point(input_offsets, output_offsets)
}
