//! A scenario file made ready to run: validated by `scenario`, its datasets loaded, its
//! plant's channels read off a probe plant, and what running it would take checked against
//! the limits. This is where the spec layer meets the runtime.

mod excitation;
mod plant;

use std::path::{Path, PathBuf};

use super::budget::{check_data_file, Limits, ResourceEstimate};
use crate::channel::Channel;
use crate::config::Check;
use crate::data::{load_dataset, Dataset};
use crate::engine::streams::{RandomStreams, RecordStreams};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::scenario::access::Access;
use crate::scenario::control::{resolve_controls, ControlPlantSpec, ControlRun};
use crate::scenario::experiment::{
    model_channels, resolve_experiment, resolve_initial_positions, Experiment,
};
use crate::scenario::robot::Robot;
use crate::scenario::sweep::Overrides;
use crate::scenario::validate::{
    check_dataset_entry, check_identify, check_simulation, check_top, check_without_robot, confine,
    read_robot, read_scenario,
};
use crate::scenario::ScenarioFile;

/// A validated scenario, ready to run.
#[derive(Clone, Debug)]
pub struct Scenario {
    /// The scenario file as given.
    pub path: PathBuf,
    /// The file's text, recorded as a document.
    pub text: String,
    /// The parsed file, after any sweep overrides.
    pub file: ScenarioFile,
    /// The robot the experiments run on (none for a scenario of measured data only).
    pub robot: Option<Robot>,
    /// Simulated experiments, in file order.
    pub experiments: Vec<Experiment>,
    /// Controller evaluations, one per `[[control]]` and controller set.
    pub controls: Vec<ControlRun>,
    /// Measured datasets, loaded and checked.
    pub datasets: Vec<Dataset>,
    /// The plant's input and output channels.
    pub inputs: Vec<Channel>,
    /// The plant's output channels.
    pub outputs: Vec<Channel>,
    /// What running it would take, checked against the limits it was loaded with.
    pub resources: ResourceEstimate,
}

impl Scenario {
    /// Load and validate a scenario file.
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with(path, &Overrides::default())
    }

    /// Load a scenario with one sweep case's overrides applied to the scenario's and the
    /// robot's TOML text before validation.
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<Self> {
        Self::load_with_limits(path, overrides, &Limits::default())
    }

    /// [`Scenario::load_with`] refusing what would exceed `limits` (estimated from the file
    /// before anything per sample is allocated), with an error naming the key at fault.
    pub fn load_with_limits(path: &Path, overrides: &Overrides, limits: &Limits) -> Result<Self> {
        Self::load_with_access(path, overrides, limits, &[])
    }

    /// [`Scenario::load_with_limits`] also reading files in the `allowed` folders (as
    /// `--allow-path` gives them); see `scenario::access` for the rule.
    pub fn load_with_access(
        path: &Path,
        overrides: &Overrides,
        limits: &Limits,
        allowed: &[PathBuf],
    ) -> Result<Self> {
        let access = Access::around(path, allowed);
        let (text, file) = read_scenario(path, overrides)?;
        let check = Check {
            path,
            text: Some(&text),
        };
        check_top(&check, &file)?;
        let base = path.parent().unwrap_or(Path::new("."));
        let datasets = load_datasets(&check, &file, base, limits, &access)?;
        check_identify(&check, &file)?;
        let Some(robot_file) = &file.robot else {
            check_without_robot(&check, &file)?;
            let resources = ResourceEstimate::of(&file, None, &datasets);
            resources.check(limits, &check)?;
            return Ok(Self {
                path: path.to_path_buf(),
                experiments: Vec::new(),
                controls: Vec::new(),
                inputs: Vec::new(),
                outputs: Vec::new(),
                robot: None,
                text,
                file,
                datasets,
                resources,
            });
        };
        let robot = read_robot(&check, &base.join(robot_file), overrides, &access)?;
        check_simulation(&check, &file, &robot)?;
        // The channels come from the plant itself, so scenarios and plants cannot disagree.
        let probe = plant::build(&robot, &file, &[], &RecordStreams::default())?;
        let (inputs, outputs) = (probe.inputs().to_vec(), probe.outputs().to_vec());
        // Before any experiment or control run is resolved (signals validated): nothing so
        // far allocated per sample, and nothing will beyond the limits.
        let shape = plant::plant_shape(&robot, &file.simulation, probe.as_ref());
        let resources = ResourceEstimate::of(&file, Some(&shape), &datasets);
        resources.check(limits, &check)?;
        let experiments = resolve_experiments(&check, &file, &robot, (&inputs, &outputs))?;
        let controls = resolve_controls(
            &check,
            &file.controllers,
            &file.control,
            |plant, models| match plant {
                ControlPlantSpec::Robot => Ok((inputs.clone(), outputs.clone())),
                ControlPlantSpec::Model => model_channels(&file, models, &inputs, &outputs),
            },
            file.simulation.sample_time_secs,
            |prefix, c| {
                resolve_initial_positions(
                    &check,
                    &robot,
                    prefix,
                    &c.initial_positions,
                    &c.initial_positions_deg,
                )
            },
        )?;
        Ok(Self {
            path: path.to_path_buf(),
            text,
            file,
            robot: Some(robot),
            experiments,
            controls,
            datasets,
            inputs,
            outputs,
            resources,
        })
    }

    /// The random streams of the scenario's seed.
    pub fn streams(&self) -> RandomStreams {
        RandomStreams::new(self.file.seed)
    }

    /// A fresh plant for one experiment, its sensor noise drawn from the experiment's
    /// streams.
    pub fn build_plant(&self, experiment: &Experiment) -> Result<Box<dyn Plant>> {
        self.build_robot(
            &experiment.initial_positions,
            &self.streams().experiment(&experiment.name),
        )
    }

    /// The experiment's plant with its noise off (the truth measurement's twin): same
    /// mechanics and initial state, sensor, camera and random disturbance noise off.
    pub fn build_twin(&self, experiment: &Experiment) -> Result<Box<dyn Plant>> {
        let robot = self
            .robot
            .as_ref()
            .ok_or_else(|| Error::invalid(&self.path, "robot", "the scenario names no robot"))?;
        plant::build(
            &super::truth::noise_free(robot),
            &self.file,
            &experiment.initial_positions,
            &self.streams().experiment(&experiment.name),
        )
    }

    /// A fresh robot plant from initial joint positions [rad or m], its sensor noise drawn
    /// from `streams` (those of the record it runs).
    pub fn build_robot(
        &self,
        initial_positions: &[(String, f64)],
        streams: &RecordStreams,
    ) -> Result<Box<dyn Plant>> {
        let robot = self
            .robot
            .as_ref()
            .ok_or_else(|| Error::invalid(&self.path, "robot", "the scenario names no robot"))?;
        plant::build(robot, &self.file, initial_positions, streams)
    }
}

/// Every `[[datasets]]` entry checked, its file confined and within the limits, and loaded.
fn load_datasets(
    check: &Check,
    file: &ScenarioFile,
    base: &Path,
    limits: &Limits,
    access: &Access,
) -> Result<Vec<Dataset>> {
    let mut datasets: Vec<Dataset> = Vec::with_capacity(file.datasets.len());
    for (i, spec) in file.datasets.iter().enumerate() {
        check_dataset_entry(check, file, i)?;
        let key = format!("datasets[{i}].file");
        confine(check, &key, &base.join(&spec.file), access)?;
        check_data_file(check, &key, &base.join(&spec.file), limits)?;
        datasets.push(load_dataset(spec, base)?);
    }
    Ok(datasets)
}

/// Every experiment of `file`, resolved against the plant's channels; no name used twice.
fn resolve_experiments(
    check: &Check,
    file: &ScenarioFile,
    robot: &Robot,
    channels: (&[Channel], &[Channel]),
) -> Result<Vec<Experiment>> {
    let mut experiments = Vec::with_capacity(file.experiments.len());
    for (ei, e) in file.experiments.iter().enumerate() {
        experiments.push(resolve_experiment(check, file, robot, channels, ei)?);
        if file.experiments[..ei].iter().any(|o| o.name == e.name) {
            return Err(check.error(
                &format!("experiments[{ei}].name"),
                format!("`{}` is used twice", e.name),
            ));
        }
    }
    Ok(experiments)
}
