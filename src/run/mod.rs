//! The experiment runner: scenario -> plant (+ controllers) -> datasets -> recording + results.

mod assess;
pub mod budget;
mod control;
mod hammerstein_wiener;
mod identify;
pub mod prepare;
pub mod report;
pub mod truth;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use crate::data::Dataset;
use crate::engine::{self, Plan, RandomStreams};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::record::control_summary::{metrics_csv, LoopMetrics};
use crate::record::summary::IdentifySummary;
use crate::record::summary::{CONTROL_METRICS_FILE, RAPIER_VERSION, RERUN_VERSION};
use crate::record::{ExperimentSummary, Recorder, ResultsDir, Sink, Summary};
use crate::report::traces::ControlTraces;
use crate::report::StudyTraces;
use crate::scenario::control::ControlPlantSpec;
use crate::scenario::Experiment;
pub use budget::{IdentifyEstimate, Limits, RecordEstimate, ResourceEstimate};
use control::{model_plant, run_control, FinalGains, IdentifiedModel};
use identify::run_identify;
pub use prepare::Scenario;

/// How a run reports and where it writes.
#[derive(Clone, Debug)]
pub struct RunOptions {
    /// Results go to `<out_dir>/<scenario name>/`.
    pub out_dir: PathBuf,
    /// Rerun sink; `None` means `<results>/<scenario name>.rrd`.
    pub sink: Option<Sink>,
    /// Show a progress bar (only drawn when stdout is a terminal).
    pub progress: bool,
}

/// What a successful run produced.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Folder the results were written to, `<out_dir>/<scenario name>/`.
    pub results_dir: PathBuf,
    /// The `.rrd` recording file, or `None` when the sink was not a file (e.g. a live viewer).
    pub recording: Option<PathBuf>,
    /// What ran and its figures, as written to `summary.json`.
    pub summary: Summary,
    /// The series the identification and control stages produced.
    pub traces: StudyTraces,
    /// What the run noticed without failing (e.g. a robot mesh file that is missing); also
    /// printed to standard error as they happen.
    pub warnings: Vec<String>,
}

/// Run one experiment on a plant; returns the dataset (inputs = applied actuation). Each
/// input's signal draws from the stream (`seed`, experiment name, `excitation/<input>`);
/// `_experiment_index` is not used (records are keyed by name, not position) and stays for
/// existing callers.
pub fn run_experiment(
    plant: &mut dyn Plant,
    experiment: &Experiment,
    seed: u64,
    on_sample: impl FnMut(usize, &dyn Plant) -> Result<()>,
) -> Result<Dataset> {
    let streams = RandomStreams::new(seed).experiment(&experiment.name);
    let ts = plant.sample_time_secs();
    let plan = Plan::experiment(experiment, &streams, plant.inputs(), ts)?;
    let trace = engine::run(plant, plan, on_sample, |_, e| e)?;
    let mut series = trace.io_series(plant);
    series.extend(trace.reference_series(plant));
    Ok(Dataset {
        name: experiment.name.clone(),
        sample_time_secs: ts,
        series,
    })
}

fn progress_bar(total: u64, show: bool) -> ProgressBar {
    use std::io::IsTerminal;
    let bar = ProgressBar::new(total);
    if show && std::io::stdout().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template("{msg:>16} [{bar:40}] {pos}/{len} samples ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar
}

/// Run every experiment of a scenario, record it, and write `results/<name>/`.
pub fn run_scenario(scenario: &Scenario, options: &RunOptions) -> Result<RunOutcome> {
    let name = &scenario.file.name;
    let results = ResultsDir::create(&options.out_dir, name)?;
    let rrd_name = format!("{name}.rrd");
    let sink = options
        .sink
        .clone()
        .unwrap_or_else(|| Sink::File(results.staged(&rrd_name)));
    // Show "up" against gravity: a robot hanging along +z is drawn hanging.
    let z_up = scenario.file.simulation.gravity_m_s2[2] <= 0.0;
    let recorder = match Recorder::new(
        "plantbench",
        &format!("{name}-seed{}", scenario.file.seed),
        &sink,
        (name, scenario.file.seed, &scenario.text),
        z_up,
    ) {
        Ok(r) => r,
        Err(e) => {
            results.discard();
            return Err(e);
        }
    };
    match run_into(scenario, options, &results, recorder) {
        Ok((summary, traces, warnings)) => {
            let dir = results.commit()?;
            let recording = match (sink, options.sink.is_none()) {
                // The default recording was staged with the results and moved with them.
                (Sink::File(_), true) => Some(dir.join(&rrd_name)),
                (Sink::File(p), false) => Some(p),
                _ => None,
            };
            Ok(RunOutcome {
                results_dir: dir,
                recording,
                summary,
                traces,
                warnings,
            })
        }
        Err(e) => Err(match results.abandon() {
            Some(kept) => Error::RunFailed {
                source: Box::new(e),
                kept,
            },
            None => e,
        }),
    }
}

fn run_into(
    scenario: &Scenario,
    options: &RunOptions,
    results: &ResultsDir,
    mut recorder: Recorder,
) -> Result<(Summary, StudyTraces, Vec<String>)> {
    let file = &scenario.file;
    let robot_name = scenario
        .robot
        .as_ref()
        .map_or("none", |r| r.name())
        .to_string();
    // Only arms and tendon chains have a scene to draw.
    let drawn = scenario
        .robot
        .as_ref()
        .filter(|r| !matches!(r, crate::scenario::robot::Robot::Servomotor(_)))
        .map(|_| robot_name.as_str());
    recorder.send_planned_layout(&crate::record::plan::planned(
        scenario,
        drawn,
        file.simulation.gravity_m_s2[2] <= 0.0,
    ))?;
    let mut warnings: Vec<String> = match &scenario.robot {
        Some(crate::scenario::robot::Robot::Arm(d)) => d.model.warnings.clone(),
        _ => Vec::new(),
    };
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    let mut kept = Kept::default();
    let stage = Stage {
        scenario,
        results,
        robot_name: &robot_name,
    };
    stage.simulate(options.progress, &mut recorder, &mut kept, &mut warnings)?;
    let records: Vec<&Dataset> = kept.simulated.iter().chain(&scenario.datasets).collect();
    let (identify, identified, mut traces) =
        identify_all(scenario, &records, results, &mut recorder, options.progress)?;
    let (control, control_traces) =
        run_controls(scenario, &identified, results, &mut recorder, &robot_name)?;
    traces.control = control_traces;
    if !control.is_empty() {
        results.write(CONTROL_METRICS_FILE, &metrics_csv(&control)?)?;
    }
    recorder.finish()?;
    let summary = Summary {
        scenario: file.name.clone(),
        description: file.description.clone(),
        scenario_file: scenario
            .path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        seed: file.seed,
        robot: robot_name,
        plantbench_version: crate::record::summary::PLANTBENCH_VERSION.to_string(),
        rapier_version: RAPIER_VERSION.to_string(),
        rerun_version: RERUN_VERSION.to_string(),
        physics_dt_secs: file.simulation.physics_dt_secs,
        solver_iterations: file.simulation.solver_iterations,
        sample_time_secs: file.simulation.sample_time_secs,
        experiments: kept.experiments,
        identify,
        control,
    };
    write_summary_and_report(results, &summary, &traces)?;
    Ok((summary, traces, warnings))
}

/// The records a run kept, in scenario order: their summaries and the simulated datasets.
#[derive(Default)]
struct Kept {
    experiments: Vec<ExperimentSummary>,
    simulated: Vec<Dataset>,
}

/// What the simulation stage works on.
struct Stage<'a> {
    scenario: &'a Scenario,
    results: &'a ResultsDir,
    robot_name: &'a str,
}

impl Stage<'_> {
    /// Simulate every experiment, then record the measured datasets; each record is written
    /// (and logged) as soon as it is kept.
    fn simulate(
        &self,
        progress: bool,
        recorder: &mut Recorder,
        kept: &mut Kept,
        warnings: &mut Vec<String>,
    ) -> Result<()> {
        let scenario = self.scenario;
        let total: u64 = scenario.experiments.iter().map(|e| e.samples as u64).sum();
        let bar = progress_bar(total, progress);
        if recorder.is_enabled() {
            self.simulate_recorded(&bar, recorder, kept, warnings)?;
        } else {
            self.simulate_parallel(&bar, recorder, kept)?;
        }
        for (dataset, spec) in scenario.datasets.iter().zip(&scenario.file.datasets) {
            kept.experiments.push(record_dataset(
                dataset,
                Some(&spec.file),
                self.results,
                recorder,
                false,
            )?);
        }
        recorder.stage_done()?;
        bar.finish_and_clear();
        Ok(())
    }

    /// Keep a simulated record: write it, log it, remember it.
    fn keep(&self, dataset: Dataset, recorder: &mut Recorder, kept: &mut Kept) -> Result<()> {
        let summary = record_dataset(&dataset, None, self.results, recorder, false)?;
        kept.experiments.push(summary);
        kept.simulated.push(dataset);
        Ok(())
    }

    /// The recording logs the robot's pose every sample, on one timeline that runs the
    /// experiments one after the other: so they run in order.
    fn simulate_recorded(
        &self,
        bar: &ProgressBar,
        recorder: &mut Recorder,
        kept: &mut Kept,
        warnings: &mut Vec<String>,
    ) -> Result<()> {
        let scenario = self.scenario;
        let file = &scenario.file;
        let robot_name = self.robot_name;
        let mut scene_logged = false;
        for experiment in &scenario.experiments {
            bar.set_message(experiment.name.clone());
            let mut plant = scenario.build_plant(experiment)?;
            if !scene_logged {
                if let Some(scene) = plant.scene() {
                    for w in recorder.log_scene(robot_name, scene)? {
                        eprintln!("warning: {w}");
                        warnings.push(w);
                    }
                }
                scene_logged = true;
            }
            let ts = plant.sample_time_secs();
            let dataset = run_experiment(plant.as_mut(), experiment, file.seed, |k, p| {
                bar.inc(1);
                match p.scene() {
                    Some(scene) => recorder.log_scene_state(robot_name, k as f64 * ts, scene),
                    None => Ok(()),
                }
            })
            .map_err(|e| failed(bar, experiment, e))?;
            self.keep(dataset, recorder, kept)?;
        }
        Ok(())
    }

    /// Experiments are independent (each its own plant and random streams), so without a
    /// recording they run in parallel; results are kept in scenario order and equal a
    /// serial run's byte for byte.
    fn simulate_parallel(
        &self,
        bar: &ProgressBar,
        recorder: &mut Recorder,
        kept: &mut Kept,
    ) -> Result<()> {
        let scenario = self.scenario;
        let file = &scenario.file;
        let datasets: Vec<Result<Dataset>> = scenario
            .experiments
            .par_iter()
            .map(|experiment| {
                let mut plant = scenario.build_plant(experiment)?;
                run_experiment(plant.as_mut(), experiment, file.seed, |_, _| {
                    bar.inc(1);
                    Ok(())
                })
                .map_err(|e| failed(bar, experiment, e))
            })
            .collect();
        for dataset in datasets {
            self.keep(dataset?, recorder, kept)?;
        }
        Ok(())
    }
}

/// An experiment's failure, with the progress bar left where it stopped.
fn failed(bar: &ProgressBar, experiment: &Experiment, e: Error) -> Error {
    bar.abandon();
    Error::Experiment {
        name: experiment.name.clone(),
        source: Box::new(e),
    }
}

/// Run every `[[identify]]` entry in order on the kept records, logging each.
fn identify_all(
    scenario: &Scenario,
    records: &[&Dataset],
    results: &ResultsDir,
    recorder: &mut Recorder,
    progress: bool,
) -> Result<(
    Vec<IdentifySummary>,
    BTreeMap<String, IdentifiedModel>,
    StudyTraces,
)> {
    let file = &scenario.file;
    let mut identify = Vec::with_capacity(file.identify.len());
    let mut identified = BTreeMap::new();
    let mut traces = StudyTraces::default();
    let mut twins = truth::TwinRuns::default();
    for spec in &file.identify {
        let context = identify::Context {
            truth: twins.measure(scenario, spec, records)?,
            periodic: truth::periodic_input(scenario, spec),
        };
        let (summary, model, t) =
            run_identify(spec, records, &context, results, file.seed, progress)?;
        if let Some(m) = model {
            identified.insert(spec.name.clone(), m);
        }
        identify.push(summary);
        recorder.log_identify(&t)?;
        recorder.stage_done()?;
        traces.identify.push(t);
    }
    Ok((identify, identified, traces))
}

/// Write `summary.json`, the plots `report.md` links (drawn from the same series, each
/// written atomically) and `report.md`.
fn write_summary_and_report(
    results: &ResultsDir,
    summary: &Summary,
    traces: &StudyTraces,
) -> Result<()> {
    let json = serde_json::to_vec_pretty(summary).map_err(|e| encode_err("summary", e))?;
    results.write("summary.json", &json)?;
    for (file, svg) in crate::report::figures::Figures::plan(traces).render(traces)? {
        results.write(&file, svg.as_bytes())?;
    }
    results.write(
        "report.md",
        crate::report::report_markdown(summary, traces).as_bytes(),
    )?;
    Ok(())
}

/// Run every control run of the scenario in order (a run may start from the gains an
/// earlier one reached), recording each as an experiment.
fn run_controls(
    scenario: &Scenario,
    identified: &BTreeMap<String, IdentifiedModel>,
    results: &ResultsDir,
    recorder: &mut Recorder,
    robot_name: &str,
) -> Result<(Vec<LoopMetrics>, Vec<ControlTraces>)> {
    let mut rows = Vec::new();
    let mut traces = Vec::with_capacity(scenario.controls.len());
    let mut gains: FinalGains = BTreeMap::new();
    for run in &scenario.controls {
        // Scoped by the [[control]] name, not the set: every set sees the same noise.
        let streams = scenario.streams().control(&run.control);
        let mut plant: Box<dyn Plant> = match run.plant {
            ControlPlantSpec::Robot => scenario.build_robot(&run.initial_positions, &streams)?,
            ControlPlantSpec::Model => Box::new(model_plant(
                run,
                identified,
                &scenario.inputs,
                &scenario.outputs,
            )?),
        };
        let ts = plant.sample_time_secs();
        let start = run
            .initial_gains_from
            .as_ref()
            .and_then(|from| gains.get(&format!("{from}-{}", run.gains_set)));
        let outcome = run_control(run, plant.as_mut(), &streams, start, |k, p| {
            match p.scene() {
                Some(scene) if recorder.is_enabled() => {
                    recorder.log_scene_state(robot_name, k as f64 * ts, scene)
                }
                _ => Ok(()),
            }
        })?;
        recorder.log_control(&outcome.traces);
        record_dataset(&outcome.dataset, None, results, recorder, true)?;
        gains.insert(run.name.clone(), outcome.final_gains);
        rows.extend(outcome.metrics);
        traces.push(outcome.traces);
    }
    Ok((rows, traces))
}

/// Record a dataset's time series and summarise it; a simulated one is also written (CSV +
/// JSON), while measured data stays where it is (`file`, as the scenario names it).
fn record_dataset(
    dataset: &Dataset,
    file: Option<&Path>,
    results: &ResultsDir,
    recorder: &mut Recorder,
    is_control: bool,
) -> Result<ExperimentSummary> {
    recorder.log_dataset(dataset, is_control)?;
    recorder.end_experiment(dataset.len() as f64 * dataset.sample_time_secs);
    let Some(file) = file else {
        results.write(&format!("{}.csv", dataset.name), &dataset.to_csv()?)?;
        let meta =
            serde_json::to_vec_pretty(&dataset.meta()).map_err(|e| encode_err(&dataset.name, e))?;
        results.write(&format!("{}.json", dataset.name), &meta)?;
        return Ok(ExperimentSummary::from_dataset(dataset, "simulated"));
    };
    let mut summary = ExperimentSummary::from_dataset(dataset, &format!("file {}", file.display()));
    summary.dataset_csv = file.display().to_string();
    summary.dataset_json = String::new();
    Ok(summary)
}

fn encode_err(name: &str, e: serde_json::Error) -> Error {
    Error::encode(Path::new(name).with_extension("json"), e)
}
