//! Resolving `[[controllers]]` sets and `[[control]]` runs against the channels of their
//! plants: every name, channel, reference and loop checked, values in SI.

use super::{Channels, ControlLoop, ControlPlantSpec, ControlRun, ControlSpec, ControllerSetSpec};
use crate::channel::Channel;
use crate::config::Check;
use crate::error::Result;
use crate::scenario::controller::ControllerSpec;
use crate::scenario::signal::{SignalSpec, ValidSignal};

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
    check_sets(check, sets)?;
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
        check_initial_gains_from(check, &key("initial_gains_from"), c, &controls[..ci], sets)?;
        let plant = channels(c.plant, &c.models).map_err(|e| check.error(&key("models"), e))?;
        let shared = RunParts {
            samples,
            initial: initial_positions(&key(""), c)?,
            payload: resolve_payload(check, &key("payload"), c, sample_time_secs)?,
            disturbances: resolve_disturbances(check, &key, c, &plant.0)?,
            references: resolve_references(check, &key, c, &plant.1)?,
        };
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
            let mut loops = set_loops(check, &key, c, set, &plant, &shared.references)?;
            hold_loops(check, &key, c, name, &plant, &mut loops)?;
            runs.push(ControlRun {
                name: format!("{}-{}", c.name, name),
                control: c.name.clone(),
                set: name.clone(),
                plant: c.plant,
                models: c.models.clone(),
                samples: shared.samples,
                initial_positions: shared.initial.clone(),
                loops,
                payload: shared.payload,
                disturbances: shared.disturbances.clone(),
                initial_gains_from: c.initial_gains_from.clone(),
                gains_set: gains_set(sets, name).clone(),
            });
        }
    }
    Ok(runs)
}

/// What every controller set of one `[[control]]` entry shares.
struct RunParts {
    samples: usize,
    initial: Vec<(String, f64)>,
    payload: Option<(usize, f64)>,
    disturbances: Vec<(usize, ValidSignal)>,
    references: Vec<ValidSignal>,
}

/// The `[[controllers]]` sets: unique names, at least one loop each, valid controllers and
/// `gains_from`.
fn check_sets(check: &Check, sets: &[ControllerSetSpec]) -> Result<()> {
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
    Ok(())
}

/// `initial_gains_from` names an earlier run that ran every set (or its gains source).
fn check_initial_gains_from(
    check: &Check,
    key: &str,
    c: &ControlSpec,
    earlier_runs: &[ControlSpec],
    sets: &[ControllerSetSpec],
) -> Result<()> {
    let Some(from) = &c.initial_gains_from else {
        return Ok(());
    };
    let Some(earlier) = earlier_runs.iter().find(|o| &o.name == from) else {
        return Err(check.error(key, format!("`{from}` is no earlier [[control]] run")));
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
                key,
                format!("`{from}` does not run the controller set `{source}`{whose}"),
            ));
        }
    }
    Ok(())
}

/// The payload change as (sample, mass [kg]); robots only.
fn resolve_payload(
    check: &Check,
    key: &str,
    c: &ControlSpec,
    sample_time_secs: f64,
) -> Result<Option<(usize, f64)>> {
    match c.payload {
        None => Ok(None),
        Some(p) if c.plant == ControlPlantSpec::Robot => {
            check.non_negative(&format!("{key}.at_secs"), p.at_secs)?;
            check.non_negative(&format!("{key}.mass_kg"), p.mass_kg)?;
            Ok(Some((
                (p.at_secs / sample_time_secs).round() as usize,
                p.mass_kg,
            )))
        }
        Some(_) => Err(check.error(key, "a payload change needs `plant = \"robot\"`")),
    }
}

/// Each disturbance as (plant input, signal).
fn resolve_disturbances(
    check: &Check,
    key: &dyn Fn(&str) -> String,
    c: &ControlSpec,
    inputs: &[Channel],
) -> Result<Vec<(usize, ValidSignal)>> {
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
    Ok(disturbances)
}

/// Each reference's signal, in `references` order; its output must be the plant's.
fn resolve_references(
    check: &Check,
    key: &dyn Fn(&str) -> String,
    c: &ControlSpec,
    outputs: &[Channel],
) -> Result<Vec<ValidSignal>> {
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
    Ok(references)
}

/// The loops of controller set `set` in run `c`, each on its reference.
fn set_loops(
    check: &Check,
    key: &dyn Fn(&str) -> String,
    c: &ControlSpec,
    set: &ControllerSetSpec,
    (inputs, outputs): &Channels,
    references: &[ValidSignal],
) -> Result<Vec<ControlLoop>> {
    let name = &set.name;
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
    Ok(loops)
}

/// Adds run `c`'s `hold` loops (unscored PIDs) to set `name`'s `loops`.
fn hold_loops(
    check: &Check,
    key: &dyn Fn(&str) -> String,
    c: &ControlSpec,
    name: &str,
    (inputs, outputs): &Channels,
    loops: &mut Vec<ControlLoop>,
) -> Result<()> {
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
    Ok(())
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
