//! The `[[controllers]]` and `[[control]]` stages: named controller sets (one controller per
//! loop) evaluated against a plant — the simulated robot or the identified
//! Hammerstein-Wiener models — on references, with optional payload changes.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::controller::{ControllerSpec, PidSpec};
use super::units::ValueUnit;
use crate::channel::Channel;
use crate::scenario::signal::{SignalSpec, ValidSignal};

mod resolve;
pub use resolve::resolve_controls;

/// A named set of controllers, one per loop.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControllerSetSpec {
    /// Names the set in tables and files. Letters, digits, `-` and `_`.
    pub name: String,
    /// Free-text note for readers of the scenario; not used.
    #[serde(default)]
    pub description: String,
    /// The loops, one controller each; at least one, no plant input driven twice.
    pub loops: Vec<LoopSpec>,
    /// In a run with `initial_gains_from`, start from the gains the set named here reached
    /// in that earlier run, instead of this set's own. With the MIT MRAC's loops and every
    /// `gamma = 0`, `gains_from = "mrac"` is the MRAC at its designed gains without
    /// adaptation. The named set must have the same loops (inputs and outputs, in order),
    /// each reporting the gains this set's controller starts from.
    #[serde(default)]
    pub gains_from: Option<String>,
}

/// One loop: `controller` drives `input` so that `output` follows its reference.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LoopSpec {
    /// Plant input channel the controller drives (e.g. a motor voltage).
    pub input: String,
    /// Plant output channel that must follow the reference of the same name.
    pub output: String,
    /// The controller of this loop, selected by its `kind`.
    pub controller: ControllerSpec,
}

/// What a control run drives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ControlPlantSpec {
    /// The scenario's simulated robot.
    #[default]
    Robot,
    /// The Hammerstein-Wiener models of the identifications named in `models`.
    Model,
}

/// One evaluation: every controller set in `controllers` runs on the same plant, references
/// and events; results are `<name>-<set>.csv` and one row per set and loop in the table.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ControlSpec {
    /// Letters, digits, `-` and `_`.
    pub name: String,
    /// Free-text note for readers of the scenario; not used.
    #[serde(default)]
    pub description: String,
    /// What the controllers drive: `"robot"` (default) or `"model"`.
    #[serde(default)]
    pub plant: ControlPlantSpec,
    /// With `plant = "model"`: identifications (with a `hammerstein_wiener` stage) whose
    /// models form the plant, one per output.
    #[serde(default)]
    pub models: Vec<String>,
    /// Length of the run [s]; at least two samples.
    pub duration_secs: f64,
    /// Names of `[[controllers]]` sets to evaluate.
    pub controllers: Vec<String>,
    /// Initial joint positions of the robot [rad or m] / [deg].
    #[serde(default)]
    pub initial_positions: BTreeMap<String, f64>,
    /// Initial joint positions of angular joints [deg], converted to radians at load.
    #[serde(default)]
    pub initial_positions_deg: BTreeMap<String, f64>,
    /// One reference per loop output; outputs without one hold their initial value.
    pub references: Vec<ReferenceSpec>,
    /// PID loops holding other outputs at a constant (e.g. joint 3 against gravity), the
    /// same for every set and not scored.
    #[serde(default)]
    pub hold: Vec<HoldSpec>,
    /// Change the payload mid-run (robot plants only).
    #[serde(default)]
    pub payload: Option<PayloadSpec>,
    /// Load disturbances added to plant inputs after the controllers (e.g. a voltage step
    /// standing for a load torque). The recorded input is what the plant received.
    #[serde(default)]
    pub disturbances: Vec<DisturbanceSpec>,
    /// Start each set's PID and MRAC controllers from the gains the set (or its
    /// `gains_from`) reached at the end of this earlier control run (e.g. one on the
    /// identified model: design there, evaluate here). Gain tables and feed-forward PIDs
    /// keep their own gains.
    #[serde(default)]
    pub initial_gains_from: Option<String>,
}

/// The reference of one output.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ReferenceSpec {
    /// Plant output channel this reference is for.
    pub output: String,
    /// Unit the signal is written in: `"si"` (default) or `"deg"` (angle outputs only).
    #[serde(default)]
    pub unit: ValueUnit,
    /// The reference signal, in `unit`.
    pub signal: SignalSpec,
}

/// A loop that holds `output` at `value` [SI] through `input`.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HoldSpec {
    /// Plant input channel the PID drives; no controller set may drive it too.
    pub input: String,
    /// Plant output channel held; no controller set may control it too.
    pub output: String,
    /// Constant the output is held at [the output's SI unit]; default 0.
    #[serde(default)]
    pub value: f64,
    /// The holding PID.
    pub pid: PidSpec,
}

/// A signal added to one plant input [the input's SI unit].
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DisturbanceSpec {
    /// Plant input channel the signal is added to.
    pub input: String,
    /// The disturbance signal [the input's SI unit].
    pub signal: SignalSpec,
}

/// A mass added to the robot's payload link at `at_secs`.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PayloadSpec {
    /// Time of the change from the start of the run [s], >= 0.
    pub at_secs: f64,
    /// Mass added to the payload link [kg], >= 0.
    pub mass_kg: f64,
}

/// A plant's (inputs, outputs).
pub type Channels = (Vec<Channel>, Vec<Channel>);

/// A loop with its channels resolved to plant indices.
#[derive(Clone, Debug)]
pub struct ControlLoop {
    /// Index of the driven input in the plant's input channels.
    pub input: usize,
    /// Index of the controlled output in the plant's output channels.
    pub output: usize,
    /// Name of the driven input channel.
    pub input_name: String,
    /// Name of the controlled output channel.
    pub output_name: String,
    /// The loop's controller (a `Pid` for `hold` loops).
    pub controller: ControllerSpec,
    /// Reference in SI (scaled at generation).
    pub reference: ValidSignal,
    /// Factor applied to the reference at generation: `RAD_PER_DEG` for `unit = "deg"`,
    /// else 1.
    pub scale: f64,
    /// False for `hold` loops: run, recorded, but not in the metrics table.
    pub scored: bool,
}

/// One (control, controller set) pair, ready to run.
#[derive(Clone, Debug)]
pub struct ControlRun {
    /// `<control>-<set>`.
    pub name: String,
    /// Name of the `[[control]]` entry.
    pub control: String,
    /// Name of the `[[controllers]]` set.
    pub set: String,
    /// What the run drives.
    pub plant: ControlPlantSpec,
    /// Identifications whose models form the plant (`plant = "model"`).
    pub models: Vec<String>,
    /// Run length in samples: `duration_secs / sample time`, rounded.
    pub samples: usize,
    /// Initial joint positions [SI: rad or m], by joint name.
    pub initial_positions: Vec<(String, f64)>,
    /// The set's loops, then the `hold` loops (unscored).
    pub loops: Vec<ControlLoop>,
    /// Sample index and mass [kg].
    pub payload: Option<(usize, f64)>,
    /// Plant input index and the signal added to it.
    pub disturbances: Vec<(usize, ValidSignal)>,
    /// Earlier control run whose final gains the PID and MRAC controllers start from.
    pub initial_gains_from: Option<String>,
    /// The set whose gains at the end of `initial_gains_from` this run starts from: `set`
    /// or its `gains_from`.
    pub gains_set: String,
}
