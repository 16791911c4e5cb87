//! The scenario file schema (TOML). The same types derive the JSON Schema that
//! `plantbench schema` prints, so editors validate and complete scenario files.

use std::collections::BTreeMap;
use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::control::{ControlSpec, ControllerSetSpec};
use super::controller::PidSpec;
use super::dataset::DatasetFileSpec;
use super::identify::IdentifySpec;
use super::sweep::SweepSpec;
pub use super::units::ValueUnit;
use crate::config::{DEFAULT_GRAVITY_M_S2, DEFAULT_PHYSICS_DT_SECS, DEFAULT_SAMPLE_TIME_SECS};
use crate::scenario::signal::SignalSpec;

/// A scenario: one robot, its simulation settings and a list of experiments.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ScenarioFile {
    /// Name; results go to `results/<name>/`. Letters, digits, `-` and `_`.
    pub name: String,
    /// Free-text description, printed by `plantbench list` and in the run summary.
    #[serde(default)]
    pub description: String,
    /// Seed of every random signal, sensor noise and Hammerstein-Wiener restart. Each draws
    /// from its own stream, keyed by (seed, record, purpose): the record is an experiment's
    /// name, `control/<name>` or `identify/<name>`, the purpose what the numbers are for
    /// (`excitation/<input>`, `sensor_noise/<output>`, `hw_restarts`, ...); see
    /// `engine::streams`. Adding or reordering records never changes another's numbers.
    #[serde(default)]
    pub seed: u64,
    /// Robot file, relative to this file; needed by experiments.
    #[serde(default)]
    pub robot: Option<PathBuf>,
    /// Physics and sampling settings; defaults when omitted.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Simulated experiments, each giving a dataset.
    #[serde(default)]
    pub experiments: Vec<ExperimentSpec>,
    /// Measured datasets loaded from files (CSV or whitespace columns).
    #[serde(default)]
    pub datasets: Vec<DatasetFileSpec>,
    /// Identification searches over the experiments' and datasets' records.
    #[serde(default)]
    pub identify: Vec<IdentifySpec>,
    /// Controller sets, one controller per loop, evaluated by `[[control]]`.
    #[serde(default)]
    pub controllers: Vec<ControllerSetSpec>,
    /// Controller evaluations on the robot or on identified models.
    #[serde(default)]
    pub control: Vec<ControlSpec>,
    /// Cases for `plantbench sweep`: seeds and overrides by key path.
    #[serde(default)]
    pub sweep: Option<SweepSpec>,
}

/// Physics and sampling settings (defaults: 1 ms physics step, 10 ms samples).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Physics step [s].
    #[serde(default = "physics_dt")]
    pub physics_dt_secs: f64,
    /// Substeps per physics step (error ~ dt / substeps). For an arm each substep is its own
    /// Rapier step that recomputes the motor, servo and friction torques; for a tendon chain
    /// they are Rapier solver iterations (multibody substeps).
    #[serde(default = "one")]
    pub solver_iterations: usize,
    /// Sample time of the datasets and controllers [s]; a multiple of `physics_dt_secs`.
    #[serde(default = "sample_time")]
    pub sample_time_secs: f64,
    /// Gravity in the world frame [m/s^2].
    #[serde(default = "earth")]
    pub gravity_m_s2: [f64; 3],
    /// `actuators` (volts and servo set-points) or `torque` (joint torques, no motors or friction).
    #[serde(default)]
    pub drive: DriveSpec,
    /// URDF joints held fixed.
    #[serde(default)]
    pub locked_joints: Vec<String>,
    /// Also record joint velocities as outputs (`<output>_dot`).
    #[serde(default)]
    pub output_velocities: bool,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            physics_dt_secs: physics_dt(),
            solver_iterations: one(),
            sample_time_secs: sample_time(),
            gravity_m_s2: earth(),
            drive: DriveSpec::default(),
            locked_joints: Vec::new(),
            output_velocities: false,
        }
    }
}

fn physics_dt() -> f64 {
    DEFAULT_PHYSICS_DT_SECS
}

fn sample_time() -> f64 {
    DEFAULT_SAMPLE_TIME_SECS
}

fn one() -> usize {
    1
}

fn earth() -> [f64; 3] {
    DEFAULT_GRAVITY_M_S2
}

/// How inputs reach the joints.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DriveSpec {
    /// Voltages and servo set-points go through the robot's actuator models (motors, friction).
    #[default]
    Actuators,
    /// Inputs are joint torques [N m] applied directly, without motors or friction.
    Torque,
}

/// One experiment: a record of `duration_secs` from given initial positions.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// Name; the dataset is `<name>.csv`. Letters, digits, `-` and `_`.
    pub name: String,
    /// Free-text description of the experiment.
    #[serde(default)]
    pub description: String,
    /// Length of the record [s]; at least two samples.
    pub duration_secs: f64,
    /// Initial joint positions by URDF joint name [rad or m].
    #[serde(default)]
    pub initial_positions: BTreeMap<String, f64>,
    /// Initial positions of revolute joints [deg].
    #[serde(default)]
    pub initial_positions_deg: BTreeMap<String, f64>,
    /// What drives each input; inputs not named here are held at 0.
    #[serde(default)]
    pub channels: Vec<ChannelSpec>,
}

/// Drive of one input: open loop (`signal` is the input) or closed loop (`signal` is the
/// reference of output `track`, followed by `pid`, whose actuation is recorded as the input).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ChannelSpec {
    /// Input channel of the robot (e.g. `v1`).
    pub input: String,
    /// Output channel to track in closed loop (e.g. `q1`).
    #[serde(default)]
    pub track: Option<String>,
    /// Unit of the signal's values.
    #[serde(default)]
    pub unit: ValueUnit,
    /// Signal on the input, or the reference of `track` in closed loop.
    pub signal: SignalSpec,
    /// Controller, required with `track`.
    #[serde(default)]
    pub pid: Option<PidSpec>,
}
