//! Named, unit-carrying signal channels shared by plants, datasets and recordings.

use serde::{Deserialize, Serialize};

/// Physical unit of a channel. Everything inside plantbench is SI; degrees exist only in
/// scenario files and are converted at load.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// Radians.
    Rad,
    /// Metres.
    M,
    /// Volts.
    V,
    /// Newton metres.
    Nm,
    /// Newtons.
    N,
    /// Radians per second.
    RadPerS,
    /// Metres per second.
    MPerS,
    /// Per metre (curvature).
    PerM,
    /// No unit.
    One,
}

impl Unit {
    /// The unit as written in CSV headers and plots.
    pub fn symbol(self) -> &'static str {
        match self {
            Self::Rad => "rad",
            Self::M => "m",
            Self::V => "V",
            Self::Nm => "N m",
            Self::N => "N",
            Self::RadPerS => "rad/s",
            Self::MPerS => "m/s",
            Self::PerM => "1/m",
            Self::One => "1",
        }
    }

    /// The rate unit of a position unit (for velocity outputs).
    pub fn per_second(self) -> Self {
        match self {
            Self::Rad => Self::RadPerS,
            Self::M => Self::MPerS,
            other => other,
        }
    }
}

/// A named channel with its unit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Channel {
    /// Channel name, as in CSV headers and entity paths.
    pub name: String,
    /// Physical unit of the values.
    pub unit: Unit,
    /// What a reader of the data must know about the values beyond name and unit, such as
    /// how an undefined value is filled; carried into the dataset metadata.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub note: Option<String>,
}

impl Channel {
    /// A channel with no note.
    pub fn new(name: impl Into<String>, unit: Unit) -> Self {
        Self {
            name: name.into(),
            unit,
            note: None,
        }
    }

    /// This channel with `note` attached.
    pub fn with_note(self, note: impl Into<String>) -> Self {
        Self {
            note: Some(note.into()),
            ..self
        }
    }
}
