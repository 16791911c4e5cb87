//! A robot description: a URDF for the mechanism plus a TOML sidecar for what URDF cannot
//! say (actuators, friction, sensors, channel names).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::actuator::{ActuatorSpec, Friction};
use super::sensor::SensorSpec;
use super::urdf::RobotModel;
use crate::config::{parse_toml, Check};
use crate::error::{Error, Result};
use crate::scenario::access::Access;

/// The sidecar file (`robots/<name>/<name>.toml`).
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct RobotFile {
    /// `"arm"` (may be left out).
    #[serde(default)]
    pub kind: Option<String>,
    /// Robot name, used in entity paths (`/world/<name>/...`).
    pub name: String,
    /// The URDF, relative to this file.
    pub urdf: PathBuf,
    /// One line for `plantbench list`.
    #[serde(default)]
    pub description: String,
    /// Actuated joints, in the order of the plant's channels.
    pub joints: Vec<JointSpec>,
}

/// Actuation and sensing of one URDF joint.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JointSpec {
    /// Joint name in the URDF.
    pub joint: String,
    /// Input channel name (V for motors, rad for servos).
    pub input: String,
    /// Output channel name (rad or m).
    pub output: String,
    /// How the joint is driven (`kind = "dc_motor"` or `"servo"`).
    pub actuator: ActuatorSpec,
    /// Joint friction; none when left out.
    #[serde(default)]
    pub friction: Option<Friction>,
    /// Position sensor of the output channel; ideal and noise-free when left out.
    #[serde(default)]
    pub sensor: SensorSpec,
}

/// A loaded, validated robot.
#[derive(Clone, Debug)]
pub struct RobotDescription {
    /// Path of the sidecar file.
    pub path: PathBuf,
    /// The sidecar as read and validated.
    pub file: RobotFile,
    /// The mechanism parsed from the URDF.
    pub model: RobotModel,
    /// For each entry of `file.joints`, the index of its joint in `model.joints`.
    pub joint_index: Vec<usize>,
}

impl RobotDescription {
    /// Load the sidecar and its URDF.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        Self::from_text(path, text)
    }

    /// Validate a robot file's text; `path` names it in errors and anchors relative paths.
    pub fn from_text(path: &Path, text: String) -> Result<Self> {
        Self::from_text_within(path, text, &Access::around(path, &[]))
    }

    /// [`RobotDescription::from_text`] reading only the URDF and meshes `access` allows.
    pub fn from_text_within(path: &Path, text: String, access: &Access) -> Result<Self> {
        let file: RobotFile = parse_toml(&text, path)?;
        let check = Check {
            path,
            text: Some(&text),
        };
        let base = path.parent().unwrap_or(Path::new("."));
        let urdf_path = base.join(&file.urdf);
        access
            .confine(&urdf_path)
            .map_err(|o| check.error("urdf", format!("`{}` {o}", file.urdf.display())))?;
        let urdf_text = std::fs::read_to_string(&urdf_path)
            .map_err(|e| check.unreadable("urdf", "URDF file", &urdf_path, "", e))?;
        let model = RobotModel::from_urdf_str_within(&urdf_text, &urdf_path, access)?;
        let mut joint_index = Vec::with_capacity(file.joints.len());
        let mut names = HashSet::new();
        for (i, j) in file.joints.iter().enumerate() {
            let key = |k: &str| format!("joints[{i}].{k}");
            let Some(idx) = model.joint_index(&j.joint) else {
                return Err(check.error(
                    &key("joint"),
                    format!("`{}` is not a joint of {}", j.joint, urdf_path.display()),
                ));
            };
            if !model.joints[idx].kind.is_actuable() {
                return Err(check.error(&key("joint"), format!("`{}` is a fixed joint", j.joint)));
            }
            for name in [&j.input, &j.output] {
                if !names.insert(name.clone()) {
                    return Err(
                        check.error(&key("output"), format!("channel `{name}` is used twice"))
                    );
                }
            }
            validate_joint(&check, j, &key)?;
            joint_index.push(idx);
        }
        Ok(Self {
            path: path.to_path_buf(),
            file,
            model,
            joint_index,
        })
    }
}

fn validate_joint(check: &Check, j: &JointSpec, key: &dyn Fn(&str) -> String) -> Result<()> {
    match &j.actuator {
        ActuatorSpec::DcMotor(m) => {
            let k = |f: &str| key(&format!("actuator.{f}"));
            check.positive(&k("supply_voltage_v"), m.supply_voltage_v)?;
            check.positive(&k("resistance_ohm"), m.resistance_ohm)?;
            check.positive(&k("torque_constant_nm_per_a"), m.torque_constant_nm_per_a)?;
            // The back-drive and stick branches brake through the back-EMF.
            check.positive(&k("back_emf_v_s_per_rad"), m.back_emf_v_s_per_rad)?;
            check.non_negative(&k("rotor_inertia_kg_m2"), m.rotor_inertia_kg_m2)?;
            check.positive(&k("gear_ratio"), m.gear_ratio)?;
            check.in_range(&k("efficiency_positive"), m.efficiency_positive, 1e-3, 1.0)?;
            check.in_range(&k("efficiency_negative"), m.efficiency_negative, 1e-3, 1.0)?;
            for (name, eta_b) in [
                (
                    "backdrive_efficiency_positive",
                    m.backdrive_efficiency_positive,
                ),
                (
                    "backdrive_efficiency_negative",
                    m.backdrive_efficiency_negative,
                ),
            ] {
                if let Some(eta_b) = eta_b {
                    check.in_range(&k(name), eta_b, 0.0, 1.0)?;
                }
            }
        }
        ActuatorSpec::Servo(s) => {
            let k = |f: &str| key(&format!("actuator.{f}"));
            check.positive(&k("max_torque"), s.max_torque)?;
            check.positive(&k("max_speed"), s.max_speed)?;
            check.non_negative(&k("deadband"), s.deadband)?;
            check.positive(&k("stiffness"), s.stiffness)?;
            check.non_negative(&k("damping"), s.damping)?;
            check.non_negative(&k("armature"), s.armature)?;
        }
    }
    if let Some(f) = &j.friction {
        let k = |f: &str| key(&format!("friction.{f}"));
        check.non_negative(&k("viscous"), f.viscous)?;
        check.non_negative(&k("coulomb_positive"), f.coulomb_positive)?;
        check.non_negative(&k("coulomb_negative"), f.coulomb_negative)?;
        check.positive(&k("smoothing_velocity"), f.smoothing_velocity)?;
    }
    match j.sensor {
        SensorSpec::Encoder {
            resolution,
            noise_std,
        } => {
            check.positive(&key("sensor.resolution"), resolution)?;
            check.non_negative(&key("sensor.noise_std"), noise_std)?;
        }
        SensorSpec::Ideal { noise_std } => {
            check.non_negative(&key("sensor.noise_std"), noise_std)?
        }
    }
    Ok(())
}
