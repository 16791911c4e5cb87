//! Robot files: URDF arms with their sidecar (actuators, friction, sensors), tendon chains
//! and the servomotor, deserialized and validated into descriptions the plants build from.

pub mod actuator;
pub mod description;
pub mod sensor;
pub mod servomotor;
pub mod tendon;
pub mod tendon_disturbances;
pub mod urdf;

use std::path::Path;

pub use description::{JointSpec, RobotDescription, RobotFile};
pub use servomotor::ServomotorDescription;
pub use tendon::TendonDescription;

use super::access::Access;
use crate::config::parse_toml;
use crate::error::{Error, Result};

/// Any robot a scenario can name.
#[derive(Clone, Debug)]
// Built once per scenario and passed by reference: boxing the tendon file buys nothing.
#[allow(clippy::large_enum_variant)]
pub enum Robot {
    /// A URDF arm with its actuator sidecar (`kind = "arm"`, the default).
    Arm(RobotDescription),
    /// A tendon-driven chain of springs (`kind = "tendon"`).
    Tendon(TendonDescription),
    /// A DC servomotor under a PI position loop (`kind = "servomotor"`).
    Servomotor(ServomotorDescription),
}

/// Just the `kind` key of a robot file.
#[derive(serde::Deserialize)]
struct KindOnly {
    #[serde(default)]
    kind: Option<String>,
}

impl Robot {
    /// Load a robot file, dispatching on its `kind` key.
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        Self::from_text(path, text)
    }

    /// Load a robot file's text (e.g. with sweep overrides applied); `path` names it in
    /// errors and anchors the paths it holds.
    pub fn from_text(path: &Path, text: String) -> Result<Self> {
        Self::from_text_within(path, text, &Access::around(path, &[]))
    }

    /// [`Robot::from_text`] reading only files (a URDF, its meshes) that `access` allows.
    pub fn from_text_within(path: &Path, text: String, access: &Access) -> Result<Self> {
        let table: toml::Table = parse_toml(&text, path)?;
        let kind: KindOnly =
            toml::Value::Table(table)
                .try_into()
                .map_err(|e: toml::de::Error| Error::Toml {
                    path: path.to_path_buf(),
                    error: crate::error::TomlError::new(e, &text),
                })?;
        match kind.kind.as_deref() {
            None | Some("arm") => Ok(Self::Arm(RobotDescription::from_text_within(
                path, text, access,
            )?)),
            Some("tendon") => Ok(Self::Tendon(TendonDescription::from_text(path, text)?)),
            Some("servomotor") => Ok(Self::Servomotor(ServomotorDescription::from_text(
                path, text,
            )?)),
            Some(other) => Err(Error::invalid(
                path,
                "kind",
                format!("unknown robot kind `{other}`; use \"arm\", \"tendon\" or \"servomotor\""),
            )),
        }
    }

    /// Robot name from its file (`name`).
    pub fn name(&self) -> &str {
        match self {
            Self::Arm(r) => &r.file.name,
            Self::Tendon(t) => &t.file.name,
            Self::Servomotor(s) => &s.file.name,
        }
    }

    /// One-line description from its file (`description`), shown by `plantbench list`.
    pub fn description(&self) -> &str {
        match self {
            Self::Arm(r) => &r.file.description,
            Self::Tendon(t) => &t.file.description,
            Self::Servomotor(s) => &s.file.description,
        }
    }
}
