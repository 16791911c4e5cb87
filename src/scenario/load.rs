//! Loading a scenario file into a validated `Scenario`: paths resolved relative to the file,
//! degrees converted to radians once, every value checked with its key and line.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::budget::{check_data_file, Limits, PlantShape, ResourceEstimate};
use super::control::{resolve_controls, Channels, ControlPlantSpec, ControlRun};
use super::controller::PidSpec;
use super::schema::{DriveSpec, ScenarioFile, ValueUnit};
use super::sweep::{Overrides, Target};
use super::units::{deg_to_rad, RAD_PER_DEG};
use crate::channel::{Channel, Unit};
use crate::config::{parse_toml, valid_name, Check};
use crate::data::{load_dataset, Dataset};
use crate::engine::streams::{RandomStreams, RecordStreams};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::robot::urdf::JointKind;
use crate::scenario::robot::Robot;
use crate::scenario::signal::ValidSignal;
use crate::sim::{ArmOptions, ArmPlant, Drive, ServomotorPlant, TendonOptions, TendonPlant};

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

/// An experiment in SI units with channels resolved to indices.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// Experiment name; its dataset is `<name>.csv`.
    pub name: String,
    /// Record length [samples]: duration over sample time, rounded.
    pub samples: usize,
    /// By URDF joint name [rad or m].
    pub initial_positions: Vec<(String, f64)>,
    /// Drives of the inputs the file's `channels` name; the others are held at 0.
    pub drives: Vec<InputDrive>,
}

/// How one plant input is computed each sample.
#[derive(Clone, Debug)]
pub struct InputDrive {
    /// Index into the plant's inputs.
    pub input: usize,
    /// Output index tracked in closed loop, with its controller.
    pub track: Option<(usize, PidSpec)>,
    /// The input's signal, or the reference of `track`, in the file's unit (see `scale`).
    pub signal: ValidSignal,
    /// Multiplier from the file's unit to SI (pi/180 for degrees).
    pub scale: f64,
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
        let raw = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        let text = overrides.apply(Target::Scenario, &raw, path)?;
        let file: ScenarioFile = parse_toml(&text, path)?;
        let check = Check {
            path,
            text: Some(&text),
        };
        if !valid_name(&file.name) {
            return Err(check.error(
                "name",
                "use letters, digits, `-` and `_` only (it names a folder)",
            ));
        }
        let base = path.parent().unwrap_or(Path::new("."));
        if file.experiments.is_empty() && file.datasets.is_empty() {
            return Err(check.error(
                "experiments",
                "add at least one [[experiments]] or [[datasets]] table",
            ));
        }
        let mut datasets: Vec<Dataset> = Vec::with_capacity(file.datasets.len());
        for (i, spec) in file.datasets.iter().enumerate() {
            let key = format!("datasets[{i}]");
            spec.validate(&check, &key)?;
            if datasets.iter().any(|d| d.name == spec.name)
                || file.experiments.iter().any(|e| e.name == spec.name)
            {
                return Err(check.error(
                    &format!("{key}.name"),
                    format!("`{}` names another dataset or experiment", spec.name),
                ));
            }
            check_data_file(
                &check,
                &format!("{key}.file"),
                &base.join(&spec.file),
                limits,
            )?;
            datasets.push(load_dataset(spec, base)?);
        }
        let records: Vec<&str> = file
            .experiments
            .iter()
            .map(|e| e.name.as_str())
            .chain(file.datasets.iter().map(|d| d.name.as_str()))
            .collect();
        for (i, spec) in file.identify.iter().enumerate() {
            spec.validate(&check, &format!("identify[{i}]"), &records)?;
            if file.identify[..i].iter().any(|o| o.name == spec.name) {
                return Err(check.error(
                    &format!("identify[{i}].name"),
                    format!("`{}` is used twice", spec.name),
                ));
            }
        }
        let Some(robot_file) = &file.robot else {
            if !file.control.is_empty() {
                return Err(check.error(
                    "control",
                    "control runs need `robot = \"<robot file>\"` at the top of the scenario",
                ));
            }
            if !file.experiments.is_empty() {
                return Err(check.error(
                    "experiments",
                    "experiments need `robot = \"<robot file>\"` at the top of the scenario",
                ));
            }
            let resources = ResourceEstimate::of(&file, None, &datasets);
            resources.check(limits, &check)?;
            return Ok(Self {
                path: path.to_path_buf(),
                text,
                file,
                robot: None,
                experiments: Vec::new(),
                controls: Vec::new(),
                datasets,
                inputs: Vec::new(),
                outputs: Vec::new(),
                resources,
            });
        };
        let robot_path = base.join(robot_file);
        let robot_text = std::fs::read_to_string(&robot_path).map_err(|e| {
            check.unreadable(
                "robot",
                "robot description",
                &robot_path,
                " (paths are relative to the scenario file)",
                e,
            )
        })?;
        let robot_text = overrides.apply(Target::Robot, &robot_text, path)?;
        let robot = Robot::from_text(&robot_path, robot_text)?;

        let sim = &file.simulation;
        check.positive("simulation.physics_dt_secs", sim.physics_dt_secs)?;
        check.positive("simulation.sample_time_secs", sim.sample_time_secs)?;
        let ratio = sim.sample_time_secs / sim.physics_dt_secs;
        if ratio < 0.999 || (ratio - ratio.round()).abs() > 1e-6 * ratio {
            return Err(check.error(
                "simulation.sample_time_secs",
                format!(
                    "must be a whole multiple of physics_dt_secs ({}), got {} (ratio {ratio})",
                    sim.physics_dt_secs, sim.sample_time_secs
                ),
            ));
        }
        if !(1..=64).contains(&sim.solver_iterations) {
            return Err(check.error("simulation.solver_iterations", "must lie in 1..=64"));
        }
        for (i, g) in sim.gravity_m_s2.iter().enumerate() {
            check.finite(&format!("simulation.gravity_m_s2[{i}]"), *g)?;
        }
        match &robot {
            Robot::Arm(arm) => {
                for (i, j) in sim.locked_joints.iter().enumerate() {
                    if arm.model.joint_index(j).is_none() {
                        return Err(check.error(
                            &format!("simulation.locked_joints[{i}]"),
                            format!("`{j}` is not a joint of the robot"),
                        ));
                    }
                }
            }
            Robot::Tendon(_) | Robot::Servomotor(_) => {
                for (key, set) in [
                    ("simulation.drive", sim.drive != DriveSpec::Actuators),
                    ("simulation.locked_joints", !sim.locked_joints.is_empty()),
                    ("simulation.output_velocities", sim.output_velocities),
                ] {
                    if set {
                        return Err(check.error(key, "applies to arm robots only (other robots set their inputs and outputs in their own file)"));
                    }
                }
            }
        }
        // The channels come from the plant itself, so scenarios and plants cannot disagree.
        let probe = build(&robot, &file, &[], &RecordStreams::default())?;
        let (inputs, outputs) = (probe.inputs().to_vec(), probe.outputs().to_vec());
        // Before any experiment or control run is resolved (signals validated): nothing so
        // far allocated per sample, and nothing will beyond the limits.
        let resources = ResourceEstimate::of(
            &file,
            Some(&plant_shape(&robot, sim, probe.as_ref())),
            &datasets,
        );
        resources.check(limits, &check)?;
        let mut experiments = Vec::with_capacity(file.experiments.len());
        for (ei, e) in file.experiments.iter().enumerate() {
            experiments.push(resolve_experiment(
                &check,
                &file,
                &robot,
                (&inputs, &outputs),
                ei,
            )?);
            if file.experiments[..ei].iter().any(|o| o.name == e.name) {
                return Err(check.error(
                    &format!("experiments[{ei}].name"),
                    format!("`{}` is used twice", e.name),
                ));
            }
        }
        let controls = resolve_controls(
            &check,
            &file.controllers,
            &file.control,
            |plant, models| match plant {
                ControlPlantSpec::Robot => Ok((inputs.clone(), outputs.clone())),
                ControlPlantSpec::Model => model_channels(&file, models, &inputs, &outputs),
            },
            sim.sample_time_secs,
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
        build(robot, &self.file, initial_positions, streams)
    }
}

/// What the resource estimate needs of the plant: channels, physics steps per sample and
/// what the recording draws each sample.
fn plant_shape(
    robot: &Robot,
    sim: &super::schema::SimulationSpec,
    probe: &dyn Plant,
) -> PlantShape {
    let count = |n: usize| u64::try_from(n).unwrap_or(u64::MAX);
    let steps_per_sample = match robot {
        // Stepped exactly once per sample, no physics engine.
        Robot::Servomotor(_) => 0,
        Robot::Arm(_) | Robot::Tendon(_) => (sim.sample_time_secs / sim.physics_dt_secs)
            .round()
            .max(1.0) as u64,
    };
    let (links, overlays, points) = probe.scene().map_or((0, 0, 0), |s| {
        let overlays = s.overlays();
        (
            s.link_poses().len(),
            overlays.len(),
            overlays.iter().map(|o| o.points.len()).sum(),
        )
    });
    PlantShape {
        inputs: count(probe.inputs().len()),
        outputs: count(probe.outputs().len()),
        steps_per_sample,
        scene_links: count(links),
        scene_overlays: count(overlays),
        scene_points: count(points),
    }
}

fn build(
    robot: &Robot,
    file: &ScenarioFile,
    initial_positions: &[(String, f64)],
    streams: &RecordStreams,
) -> Result<Box<dyn Plant>> {
    let sim = &file.simulation;
    Ok(match robot {
        Robot::Arm(arm) => Box::new(ArmPlant::new(
            arm.clone(),
            arm_options(file, initial_positions).with_streams(streams),
        )?),
        Robot::Tendon(t) => Box::new(TendonPlant::new(
            t.clone(),
            TendonOptions {
                physics_dt_secs: sim.physics_dt_secs,
                solver_iterations: sim.solver_iterations,
                sample_time_secs: sim.sample_time_secs,
                gravity_m_s2: sim.gravity_m_s2,
                ..TendonOptions::default()
            }
            .with_streams(streams),
        )?),
        Robot::Servomotor(s) => Box::new(ServomotorPlant::new(
            s.clone(),
            sim.sample_time_secs,
            streams,
        )?),
    })
}

/// Arm plant options of a scenario.
fn arm_options(file: &ScenarioFile, initial_positions: &[(String, f64)]) -> ArmOptions {
    let sim = &file.simulation;
    {
        ArmOptions {
            physics_dt_secs: sim.physics_dt_secs,
            solver_iterations: sim.solver_iterations,
            sample_time_secs: sim.sample_time_secs,
            gravity_m_s2: sim.gravity_m_s2,
            drive: match sim.drive {
                DriveSpec::Actuators => Drive::Actuators,
                DriveSpec::Torque => Drive::Torque,
            },
            locked_joints: sim.locked_joints.clone(),
            initial_positions: initial_positions.to_vec(),
            output_velocities: sim.output_velocities,
            ..ArmOptions::default()
        }
    }
}

fn resolve_experiment(
    check: &Check,
    file: &ScenarioFile,
    robot: &Robot,
    (inputs, outputs): (&[Channel], &[Channel]),
    ei: usize,
) -> Result<Experiment> {
    let e = &file.experiments[ei];
    let key = |k: &str| format!("experiments[{ei}].{k}");
    if !valid_name(&e.name) {
        return Err(check.error(
            &key("name"),
            "use letters, digits, `-` and `_` only (it names a file)",
        ));
    }
    check.positive(&key("duration_secs"), e.duration_secs)?;
    let samples = (e.duration_secs / file.simulation.sample_time_secs).round() as usize;
    if samples < 2 {
        return Err(check.error(&key("duration_secs"), "shorter than two samples"));
    }
    let initial_positions = resolve_initial_positions(
        check,
        robot,
        &key(""),
        &e.initial_positions,
        &e.initial_positions_deg,
    )?;
    let names = |chs: &[Channel]| chs.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let mut drives: Vec<InputDrive> = Vec::new();
    for (ci, c) in e.channels.iter().enumerate() {
        let ck = |k: &str| key(&format!("channels[{ci}].{k}"));
        let Some(input) = inputs.iter().position(|ch| ch.name == c.input) else {
            return Err(check.error(
                &ck("input"),
                format!(
                    "`{}` is not an input of the robot; inputs are {:?}",
                    c.input,
                    names(inputs)
                ),
            ));
        };
        if drives.iter().any(|d| d.input == input) {
            return Err(check.error(&ck("input"), format!("`{}` is driven twice", c.input)));
        }
        let signal = c.signal.check(check, &ck("signal"))?;
        let track = match (&c.track, &c.pid) {
            (Some(out), Some(pid)) => {
                let Some(o) = outputs.iter().position(|ch| &ch.name == out) else {
                    return Err(check.error(
                        &ck("track"),
                        format!(
                            "`{out}` is not an output of the robot; outputs are {:?}",
                            names(outputs)
                        ),
                    ));
                };
                pid.validate(check, &ck("pid"))?;
                Some((o, pid.clone()))
            }
            (Some(_), None) => {
                return Err(check.error(
                    &ck("track"),
                    "closed loop needs a `pid = { kp = ..., output_limit = ... }`",
                ))
            }
            (None, Some(_)) => {
                return Err(check.error(&ck("pid"), "a pid needs `track = \"<output>\"`"))
            }
            (None, None) => None,
        };
        // The signal's values are in the unit of the tracked output, or of the input itself.
        let unit = match &track {
            Some((o, _)) => outputs[*o].unit,
            None => inputs[input].unit,
        };
        let scale =
            match c.unit {
                ValueUnit::Si => 1.0,
                ValueUnit::Deg if unit == Unit::Rad => RAD_PER_DEG,
                ValueUnit::Deg => return Err(check.error(
                    &ck("unit"),
                    "degrees apply only to angle channels (revolute outputs or servo set-points)",
                )),
            };
        drives.push(InputDrive {
            input,
            track,
            signal,
            scale,
        });
    }
    Ok(Experiment {
        name: e.name.clone(),
        samples,
        initial_positions,
        drives,
    })
}

/// Initial joint positions by name, in SI; `prefix` is the table's key path ending in `.`.
pub(super) fn resolve_initial_positions(
    check: &Check,
    robot: &Robot,
    prefix: &str,
    si: &BTreeMap<String, f64>,
    deg: &BTreeMap<String, f64>,
) -> Result<Vec<(String, f64)>> {
    let key = |k: &str| format!("{prefix}{k}");
    let mut initial_positions = Vec::new();
    let si_identity: fn(f64) -> f64 = |v| v;
    for (map, to_si, in_deg, field) in [
        (si, si_identity, false, "initial_positions"),
        (
            deg,
            deg_to_rad as fn(f64) -> f64,
            true,
            "initial_positions_deg",
        ),
    ] {
        for (name, v) in map {
            let k = key(&format!("{field}.{name}"));
            check.finite(&k, *v)?;
            let Robot::Arm(arm) = robot else {
                return Err(check.error(&k, "initial positions apply to arm robots only"));
            };
            match arm
                .model
                .joint_index(name)
                .map(|i| arm.model.joints[i].kind)
            {
                None => {
                    return Err(check.error(&k, format!("`{name}` is not a joint of the robot")))
                }
                Some(JointKind::Prismatic) if in_deg => {
                    return Err(
                        check.error(&k, "a prismatic joint takes metres: use initial_positions")
                    )
                }
                _ => initial_positions.push((name.clone(), to_si(*v))),
            }
        }
    }
    Ok(initial_positions)
}

/// Channels of a plant made of the Hammerstein-Wiener models of the identifications named
/// in `models`: the union of their inputs, one output each, with the robot's units.
fn model_channels(
    file: &ScenarioFile,
    models: &[String],
    inputs: &[Channel],
    outputs: &[Channel],
) -> std::result::Result<Channels, String> {
    if models.is_empty() {
        return Err("`plant = \"model\"` needs `models = [\"<identify name>\", ...]`".into());
    }
    let unit_of = |chs: &[Channel], name: &str| {
        chs.iter()
            .find(|c| c.name == name)
            .map_or(Unit::One, |c| c.unit)
    };
    let (mut ins, mut outs): Channels = (Vec::new(), Vec::new());
    for m in models {
        let Some(spec) = file.identify.iter().find(|i| &i.name == m) else {
            return Err(format!("`{m}` is no [[identify]] name"));
        };
        if spec.hammerstein_wiener.is_none() {
            return Err(format!(
                "identification `{m}` has no [identify.hammerstein_wiener] stage to give a model"
            ));
        }
        if outs.iter().any(|c: &Channel| c.name == spec.output) {
            return Err(format!("two models give output `{}`", spec.output));
        }
        outs.push(Channel::new(&spec.output, unit_of(outputs, &spec.output)));
        for u in &spec.inputs {
            if !ins.iter().any(|c: &Channel| &c.name == u) {
                ins.push(Channel::new(u, unit_of(inputs, u)));
            }
        }
    }
    Ok((ins, outs))
}
