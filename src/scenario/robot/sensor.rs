//! Joint sensors as the robot file writes them: encoders with finite resolution and optional
//! seeded Gaussian noise. Reading one is in `robot::sensor`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A joint position sensor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum SensorSpec {
    /// Incremental encoder: the reading is rounded to the nearest count.
    Encoder {
        /// One count [rad or m]; 4096 counts per revolution is 1.534e-3 rad.
        resolution: f64,
        /// Standard deviation of Gaussian noise added before counting [rad or m].
        #[serde(default)]
        noise_std: f64,
    },
    /// The true position, with optional Gaussian noise.
    Ideal {
        /// Standard deviation of Gaussian noise [rad or m].
        #[serde(default)]
        noise_std: f64,
    },
}

impl Default for SensorSpec {
    fn default() -> Self {
        Self::Ideal { noise_std: 0.0 }
    }
}

impl SensorSpec {
    /// Noise standard deviation [rad or m].
    pub fn noise_std(&self) -> f64 {
        match *self {
            Self::Encoder { noise_std, .. } | Self::Ideal { noise_std } => noise_std,
        }
    }
}
