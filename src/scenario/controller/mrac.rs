//! The `mrac_mit` controller entry, and the adapted gains shared with `mrac_lyapunov`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::pid::default_filter;
use crate::config::Check;
use crate::error::Result;

/// One adapted gain: start value, adaptation gain and the interval it is kept in.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct AdaptiveGainSpec {
    /// Gain at start.
    pub initial: f64,
    /// Adaptation gain (>= 0; 0 keeps the gain fixed). Unit: gain / (s * e_m * psi).
    pub gamma: f64,
    /// Lower bound of the gain (may be -inf).
    pub min: f64,
    /// Upper bound of the gain (may be inf).
    pub max: f64,
}

impl AdaptiveGainSpec {
    /// Check that `initial` is finite and in `[min, max]`, `gamma >= 0` and the bounds are
    /// ordered and not NaN; `key` is the gain's path, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        check.finite(&format!("{key}.initial"), self.initial)?;
        check.non_negative(&format!("{key}.gamma"), self.gamma)?;
        for (name, v) in [("min", self.min), ("max", self.max)] {
            if v.is_nan() {
                return Err(check.error(&format!("{key}.{name}"), "NaN is not a bound"));
            }
        }
        if self.min > self.max {
            return Err(check.error(
                &format!("{key}.min"),
                format!("min {} must not exceed max {}", self.min, self.max),
            ));
        }
        if !(self.min..=self.max).contains(&self.initial) {
            return Err(check.error(
                &format!("{key}.initial"),
                format!(
                    "{} must lie in [min, max] = [{}, {}]",
                    self.initial, self.min, self.max
                ),
            ));
        }
        Ok(())
    }
}

/// MIT-rule adaptive PID.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct MitMracSpec {
    /// Natural frequency of the reference model [rad/s].
    pub wn_rad_s: f64,
    /// Damping ratio of the reference model.
    pub zeta: f64,
    /// Adapted proportional gain [actuator unit / output unit].
    pub kp: AdaptiveGainSpec,
    /// Adapted integral gain [actuator unit / (output unit * s)].
    pub ki: AdaptiveGainSpec,
    /// Adapted derivative gain [actuator unit * s / output unit].
    pub kd: AdaptiveGainSpec,
    /// Divide the step by `alpha + psi' psi`, which bounds it whatever the signal amplitude.
    #[serde(default)]
    pub normalised: bool,
    /// Regularisation of the normalised rule (> 0), in psi units squared.
    #[serde(default = "default_alpha")]
    pub alpha: f64,
    /// Time constant of the derivative filter [s].
    #[serde(default = "default_filter")]
    pub derivative_filter_secs: f64,
    /// Symmetric actuator limit.
    pub output_limit: f64,
}

fn default_alpha() -> f64 {
    1.0
}

impl MitMracSpec {
    /// Check the reference model, gains, `alpha`, filter and limit; `key` is the entry's
    /// path, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        check.positive(&k("wn_rad_s"), self.wn_rad_s)?;
        check.positive(&k("zeta"), self.zeta)?;
        self.kp.validate(check, &k("kp"))?;
        self.ki.validate(check, &k("ki"))?;
        self.kd.validate(check, &k("kd"))?;
        check.positive(&k("alpha"), self.alpha)?;
        check.positive(&k("derivative_filter_secs"), self.derivative_filter_secs)?;
        check.positive(&k("output_limit"), self.output_limit)
    }
}
