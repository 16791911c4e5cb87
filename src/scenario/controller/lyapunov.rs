//! The `mrac_lyapunov` controller entry.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::mrac::AdaptiveGainSpec;
use super::pid::default_filter;
use crate::config::Check;
use crate::error::Result;

/// Sign of the plant's input gain (does more actuation move the joint forward?).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlantSign {
    /// More actuation moves the joint forward (default).
    #[default]
    Positive,
    /// More actuation moves the joint backward.
    Negative,
}

/// Lyapunov MRAC of one joint.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct LyapunovMracSpec {
    /// Natural frequency of the reference model [rad/s].
    pub wn_rad_s: f64,
    /// Damping ratio of the reference model.
    pub zeta: f64,
    /// Position feedback gain [actuator unit / rad].
    pub k_x1: AdaptiveGainSpec,
    /// Velocity feedback gain [actuator unit / (rad/s)].
    pub k_x2: AdaptiveGainSpec,
    /// Reference gain [actuator unit / rad].
    pub k_r: AdaptiveGainSpec,
    /// Sign of the plant's input gain, which sets the direction of adaptation.
    #[serde(default)]
    pub plant_sign: PlantSign,
    /// Weight of the position error in Q = diag(q_position, q_velocity).
    #[serde(default = "one")]
    pub q_position: f64,
    /// Weight of the velocity error in Q.
    #[serde(default = "one")]
    pub q_velocity: f64,
    /// Time constant of the velocity filter [s].
    #[serde(default = "default_filter")]
    pub derivative_filter_secs: f64,
    /// Symmetric actuator limit.
    pub output_limit: f64,
}

fn one() -> f64 {
    1.0
}

impl LyapunovMracSpec {
    /// Check the reference model, gains, weights, filter and limit; `key` is the entry's
    /// path, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        check.positive(&k("wn_rad_s"), self.wn_rad_s)?;
        check.positive(&k("zeta"), self.zeta)?;
        self.k_x1.validate(check, &k("k_x1"))?;
        self.k_x2.validate(check, &k("k_x2"))?;
        self.k_r.validate(check, &k("k_r"))?;
        check.positive(&k("q_position"), self.q_position)?;
        check.positive(&k("q_velocity"), self.q_velocity)?;
        check.positive(&k("derivative_filter_secs"), self.derivative_filter_secs)?;
        check.positive(&k("output_limit"), self.output_limit)
    }
}
