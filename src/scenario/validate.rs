//! The checks of a scenario file that need nothing but the file and its robot file: names,
//! datasets and identifications declared, the robot read, the simulation settings. What needs
//! the plant (its channels) is resolved in `experiment` and `control`; building the plant and
//! loading data is the runner's (`run::prepare`).

use std::path::Path;

use super::access::Access;
use super::robot::Robot;
use super::schema::{DriveSpec, ScenarioFile};
use super::sweep::{Overrides, Target};
use crate::config::{parse_toml, valid_name, Check};
use crate::error::{Error, Result};

/// The scenario file at `path` with `overrides` applied to its text, parsed: the text (for
/// locating keys) and the file.
pub fn read_scenario(path: &Path, overrides: &Overrides) -> Result<(String, ScenarioFile)> {
    let raw = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
    let text = overrides.apply(Target::Scenario, &raw, path)?;
    let file: ScenarioFile = parse_toml(&text, path)?;
    Ok((text, file))
}

/// The scenario's name and that it has something to run.
pub fn check_top(check: &Check, file: &ScenarioFile) -> Result<()> {
    if !valid_name(&file.name) {
        return Err(check.error(
            "name",
            "use letters, digits, `-` and `_` only (it names a folder)",
        ));
    }
    if file.experiments.is_empty() && file.datasets.is_empty() {
        return Err(check.error(
            "experiments",
            "add at least one [[experiments]] or [[datasets]] table",
        ));
    }
    Ok(())
}

/// `datasets[i]`: its values, and a name no earlier dataset and no experiment has.
pub fn check_dataset_entry(check: &Check, file: &ScenarioFile, i: usize) -> Result<()> {
    let key = format!("datasets[{i}]");
    let spec = &file.datasets[i];
    spec.validate(check, &key)?;
    if file.datasets[..i].iter().any(|d| d.name == spec.name)
        || file.experiments.iter().any(|e| e.name == spec.name)
    {
        return Err(check.error(
            &format!("{key}.name"),
            format!("`{}` names another dataset or experiment", spec.name),
        ));
    }
    Ok(())
}

/// Every `[[identify]]` entry, each naming records of the scenario, no name used twice.
pub fn check_identify(check: &Check, file: &ScenarioFile) -> Result<()> {
    let records: Vec<&str> = file
        .experiments
        .iter()
        .map(|e| e.name.as_str())
        .chain(file.datasets.iter().map(|d| d.name.as_str()))
        .collect();
    for (i, spec) in file.identify.iter().enumerate() {
        spec.validate(check, &format!("identify[{i}]"), &records)?;
        if file.identify[..i].iter().any(|o| o.name == spec.name) {
            return Err(check.error(
                &format!("identify[{i}].name"),
                format!("`{}` is used twice", spec.name),
            ));
        }
    }
    Ok(())
}

/// A scenario without a robot runs neither experiments nor control runs.
pub fn check_without_robot(check: &Check, file: &ScenarioFile) -> Result<()> {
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
    Ok(())
}

/// The robot file at `robot_path` (the scenario's `robot` key, resolved), with `overrides`
/// applied to its text.
pub fn read_robot(
    check: &Check,
    robot_path: &Path,
    overrides: &Overrides,
    access: &Access,
) -> Result<Robot> {
    confine(check, "robot", robot_path, access)?;
    let robot_text = std::fs::read_to_string(robot_path).map_err(|e| {
        check.unreadable(
            "robot",
            "robot description",
            robot_path,
            " (paths are relative to the scenario file)",
            e,
        )
    })?;
    let robot_text = overrides.apply(Target::Robot, &robot_text, check.path)?;
    Robot::from_text_within(robot_path, robot_text, access)
}

/// `path` (named by `key`) if `access` allows it: else an error naming the key, the resolved
/// path and the rule.
pub fn confine(check: &Check, key: &str, path: &Path, access: &Access) -> Result<()> {
    access
        .confine(path)
        .map(|_| ())
        .map_err(|o| check.error(key, format!("`{}` {o}", path.display())))
}

/// `[simulation]`: steps, sample time, iterations, gravity, and the keys that apply to arms.
pub fn check_simulation(check: &Check, file: &ScenarioFile, robot: &Robot) -> Result<()> {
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
    match robot {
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
    Ok(())
}
