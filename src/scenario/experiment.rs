//! Experiments resolved against the plant's channels: inputs and tracked outputs by index,
//! signals validated, values in SI. The channels are given by the caller (they come from the
//! plant itself), so this stays a pure check of the file.

use std::collections::BTreeMap;

use super::control::Channels;
use super::controller::PidSpec;
use super::robot::urdf::JointKind;
use super::robot::Robot;
use super::schema::{ChannelSpec, ScenarioFile};
use super::signal::ValidSignal;
use super::units::deg_to_rad;
use crate::channel::{Channel, Unit};
use crate::config::{valid_name, Check};
use crate::error::Result;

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

/// Resolve `experiments[ei]` of `file` against the plant's channels.
pub fn resolve_experiment(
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
    let mut drives: Vec<InputDrive> = Vec::new();
    for (ci, c) in e.channels.iter().enumerate() {
        let drive = resolve_drive(
            check,
            &key(&format!("channels[{ci}].")),
            c,
            (inputs, outputs),
        )?;
        if drives.iter().any(|d| d.input == drive.input) {
            return Err(check.error(
                &key(&format!("channels[{ci}].input")),
                format!("`{}` is driven twice", c.input),
            ));
        }
        drives.push(drive);
    }
    Ok(Experiment {
        name: e.name.clone(),
        samples,
        initial_positions,
        drives,
    })
}

/// One `channels` entry: its input, tracked output and controller, signal and unit scale;
/// `prefix` is the entry's key path ending in `.`.
fn resolve_drive(
    check: &Check,
    prefix: &str,
    c: &ChannelSpec,
    (inputs, outputs): (&[Channel], &[Channel]),
) -> Result<InputDrive> {
    let ck = |k: &str| format!("{prefix}{k}");
    let names = |chs: &[Channel]| chs.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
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
    let Some(scale) = c.unit.to_si(unit) else {
        return Err(check.error(
            &ck("unit"),
            "degrees apply only to angle channels (revolute outputs or servo set-points)",
        ));
    };
    Ok(InputDrive {
        input,
        track,
        signal,
        scale,
    })
}

/// Initial joint positions by name, in SI; `prefix` is the table's key path ending in `.`.
pub fn resolve_initial_positions(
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
pub fn model_channels(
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
