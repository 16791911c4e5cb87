//! The `[[controllers]]` and `[[control]]` stages: named controller sets (one controller per
//! loop) evaluated against a plant — the simulated robot or the identified
//! Hammerstein-Wiener models — on references, with optional payload changes.

use std::collections::BTreeMap;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::controller::{ControllerSpec, PidSpec};
use super::units::ValueUnit;
use crate::channel::Channel;
use crate::config::Check;
use crate::error::Result;
use crate::scenario::signal::{SignalSpec, ValidSignal};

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
pub(super) type Channels = (Vec<Channel>, Vec<Channel>);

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

/// Check the controller sets and resolve every control run against the channels of its
/// plant (`robot` or `model`: inputs, outputs).
pub fn resolve_controls(
    check: &Check,
    sets: &[ControllerSetSpec],
    controls: &[ControlSpec],
    channels: impl Fn(ControlPlantSpec, &[String]) -> std::result::Result<Channels, String>,
    sample_time_secs: f64,
    initial_positions: impl Fn(&str, &ControlSpec) -> Result<Vec<(String, f64)>>,
) -> Result<Vec<ControlRun>> {
    for (i, s) in sets.iter().enumerate() {
        let key = format!("controllers[{i}]");
        if !crate::config::valid_name(&s.name) || sets[..i].iter().any(|o| o.name == s.name) {
            return Err(check.error(
                &format!("{key}.name"),
                "use a unique name of letters, digits, `-` and `_`",
            ));
        }
        if s.loops.is_empty() {
            return Err(check.error(&format!("{key}.loops"), "add at least one loop"));
        }
        for (j, l) in s.loops.iter().enumerate() {
            l.controller
                .validate(check, &format!("{key}.loops[{j}].controller"))?;
        }
    }
    for (i, s) in sets.iter().enumerate() {
        if let Some(from) = &s.gains_from {
            check_gains_from(
                check,
                &format!("controllers[{i}].gains_from"),
                s,
                from,
                sets,
            )?;
        }
    }
    let mut runs = Vec::new();
    for (ci, c) in controls.iter().enumerate() {
        let key = |k: &str| format!("control[{ci}].{k}");
        if !crate::config::valid_name(&c.name) || controls[..ci].iter().any(|o| o.name == c.name) {
            return Err(check.error(
                &key("name"),
                "use a unique name of letters, digits, `-` and `_`",
            ));
        }
        check.positive(&key("duration_secs"), c.duration_secs)?;
        let samples = (c.duration_secs / sample_time_secs).round() as usize;
        if samples < 2 {
            return Err(check.error(&key("duration_secs"), "shorter than two samples"));
        }
        if let Some(from) = &c.initial_gains_from {
            let Some(earlier) = controls[..ci].iter().find(|o| &o.name == from) else {
                return Err(check.error(
                    &key("initial_gains_from"),
                    format!("`{from}` is no earlier [[control]] run"),
                ));
            };
            for name in &c.controllers {
                let source = gains_set(sets, name);
                if !earlier.controllers.contains(source) {
                    let whose = if source == name {
                        String::new()
                    } else {
                        format!(" (whose gains `{name}` starts from)")
                    };
                    return Err(check.error(
                        &key("initial_gains_from"),
                        format!("`{from}` does not run the controller set `{source}`{whose}"),
                    ));
                }
            }
        }
        let (inputs, outputs) =
            channels(c.plant, &c.models).map_err(|e| check.error(&key("models"), e))?;
        let initial = initial_positions(&key(""), c)?;
        let payload = match c.payload {
            None => None,
            Some(p) if c.plant == ControlPlantSpec::Robot => {
                check.non_negative(&key("payload.at_secs"), p.at_secs)?;
                check.non_negative(&key("payload.mass_kg"), p.mass_kg)?;
                Some(((p.at_secs / sample_time_secs).round() as usize, p.mass_kg))
            }
            Some(_) => {
                return Err(check.error(
                    &key("payload"),
                    "a payload change needs `plant = \"robot\"`",
                ))
            }
        };
        let mut disturbances = Vec::with_capacity(c.disturbances.len());
        for (di, d) in c.disturbances.iter().enumerate() {
            let dk = key(&format!("disturbances[{di}]"));
            let signal = d.signal.check(check, &format!("{dk}.signal"))?;
            let Some(i) = inputs.iter().position(|ch| ch.name == d.input) else {
                return Err(check.error(
                    &format!("{dk}.input"),
                    format!("`{}` is not an input of the plant", d.input),
                ));
            };
            disturbances.push((i, signal));
        }
        let mut references = Vec::with_capacity(c.references.len());
        for (ri, r) in c.references.iter().enumerate() {
            references.push(
                r.signal
                    .check(check, &key(&format!("references[{ri}].signal")))?,
            );
            if !outputs.iter().any(|o| o.name == r.output) {
                return Err(check.error(
                    &key(&format!("references[{ri}].output")),
                    format!("`{}` is not an output of the plant", r.output),
                ));
            }
        }
        if c.controllers.is_empty() {
            return Err(check.error(&key("controllers"), "name at least one [[controllers]] set"));
        }
        for name in &c.controllers {
            let Some(set) = sets.iter().find(|s| &s.name == name) else {
                let known: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
                return Err(check.error(
                    &key("controllers"),
                    format!("`{name}` is no [[controllers]] set; they are {known:?}"),
                ));
            };
            let mut loops = Vec::with_capacity(set.loops.len());
            for l in &set.loops {
                let (Some(input), Some(output)) = (
                    inputs.iter().position(|ch| ch.name == l.input),
                    outputs.iter().position(|ch| ch.name == l.output),
                ) else {
                    return Err(check.error(
                        &key("controllers"),
                        format!(
                            "set `{name}` drives `{}` from `{}`, which the plant lacks (inputs {:?}, outputs {:?})",
                            l.input,
                            l.output,
                            inputs.iter().map(|c| &c.name).collect::<Vec<_>>(),
                            outputs.iter().map(|c| &c.name).collect::<Vec<_>>()
                        ),
                    ));
                };
                if loops.iter().any(|o: &ControlLoop| o.input == input) {
                    return Err(check.error(
                        &key("controllers"),
                        format!("set `{name}` drives `{}` twice", l.input),
                    ));
                }
                let Some(ri) = c.references.iter().position(|r| r.output == l.output) else {
                    return Err(check.error(
                        &key("references"),
                        format!("no reference for output `{}`", l.output),
                    ));
                };
                let r = &c.references[ri];
                let Some(scale) = r.unit.to_si(outputs[output].unit) else {
                    return Err(check.error(
                        &key("references"),
                        format!("`{}` is not an angle: write it in SI", r.output),
                    ));
                };
                loops.push(ControlLoop {
                    input,
                    output,
                    input_name: l.input.clone(),
                    output_name: l.output.clone(),
                    controller: l.controller.clone(),
                    reference: references[ri].clone(),
                    scale,
                    scored: true,
                });
            }
            for (hi, h) in c.hold.iter().enumerate() {
                let hk = key(&format!("hold[{hi}]"));
                let (Some(input), Some(output)) = (
                    inputs.iter().position(|ch| ch.name == h.input),
                    outputs.iter().position(|ch| ch.name == h.output),
                ) else {
                    return Err(check.error(
                        &hk,
                        format!(
                            "`{}` -> `{}`: the plant lacks one of them",
                            h.input, h.output
                        ),
                    ));
                };
                // Checks `{hk}.value` as before, and yields the signal to hold.
                let held = SignalSpec::Constant { value: h.value }.check(check, &hk)?;
                h.pid.validate(check, &format!("{hk}.pid"))?;
                if loops
                    .iter()
                    .any(|l: &ControlLoop| l.input == input || l.output == output)
                {
                    return Err(check.error(
                        &hk,
                        format!(
                            "set `{name}` already drives `{}` or `{}`",
                            h.input, h.output
                        ),
                    ));
                }
                loops.push(ControlLoop {
                    input,
                    output,
                    input_name: h.input.clone(),
                    output_name: h.output.clone(),
                    controller: ControllerSpec::Pid(h.pid.clone()),
                    reference: held,
                    scale: 1.0,
                    scored: false,
                });
            }
            runs.push(ControlRun {
                name: format!("{}-{}", c.name, name),
                control: c.name.clone(),
                set: name.clone(),
                plant: c.plant,
                models: c.models.clone(),
                samples,
                initial_positions: initial.clone(),
                loops,
                payload,
                disturbances: disturbances.clone(),
                initial_gains_from: c.initial_gains_from.clone(),
                gains_set: gains_set(sets, name).clone(),
            });
        }
    }
    Ok(runs)
}

/// The set whose final gains set `name` starts from: its `gains_from`, else itself.
fn gains_set<'a>(sets: &'a [ControllerSetSpec], name: &'a String) -> &'a String {
    sets.iter()
        .find(|s| &s.name == name)
        .and_then(|s| s.gains_from.as_ref())
        .unwrap_or(name)
}

/// `set` may start from the gains of set `from`: it exists, is another set, and has the
/// same loops, each reporting every gain `set`'s controller starts from.
fn check_gains_from(
    check: &Check,
    key: &str,
    set: &ControllerSetSpec,
    from: &str,
    sets: &[ControllerSetSpec],
) -> Result<()> {
    let Some(source) = sets.iter().find(|o| o.name == from) else {
        let known: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
        return Err(check.error(
            key,
            format!("`{from}` is no [[controllers]] set; they are {known:?}"),
        ));
    };
    if source.name == set.name {
        return Err(check.error(
            key,
            "a set starts from its own gains anyway: name another set or leave it out",
        ));
    }
    let pairs = |s: &ControllerSetSpec| -> Vec<(String, String)> {
        s.loops
            .iter()
            .map(|l| (l.input.clone(), l.output.clone()))
            .collect()
    };
    if pairs(source) != pairs(set) {
        return Err(check.error(
            key,
            format!(
                "`{from}` has the loops (input, output) {:?}, this set {:?}: they must be the same, in order",
                pairs(source),
                pairs(set)
            ),
        ));
    }
    for (j, (l, o)) in set.loops.iter().zip(&source.loops).enumerate() {
        let wanted = l.controller.startable_gain_names();
        if wanted.is_empty() {
            return Err(check.error(
                key,
                format!(
                    "loop {j}'s `{}` cannot start from given gains (pid, mrac_mit and mrac_lyapunov can)",
                    l.controller.label()
                ),
            ));
        }
        let have = o.controller.gain_names();
        if let Some(missing) = wanted.iter().find(|g| !have.contains(g)) {
            return Err(check.error(
                key,
                format!(
                    "loop {j}'s `{}` starts from {wanted:?}, but `{from}`'s `{}` reports {have:?} (no `{missing}`)",
                    l.controller.label(),
                    o.controller.label()
                ),
            ));
        }
    }
    Ok(())
}
