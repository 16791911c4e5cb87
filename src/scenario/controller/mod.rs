//! The controller entry of a scenario: one tagged enum over all controllers, with its
//! validation. Building the running controller is `control::ControllerBuild`.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

pub mod feed_forward;
pub mod gain_schedule;
pub mod lyapunov;
pub mod mrac;
pub mod pid;

pub use feed_forward::FeedForwardSpec;
pub use gain_schedule::{GainPoint, GainScheduleSpec, ScheduleVariable};
pub use lyapunov::{LyapunovMracSpec, PlantSign};
pub use mrac::{AdaptiveGainSpec, MitMracSpec};
pub use pid::PidSpec;

use crate::config::Check;
use crate::error::Result;

/// A controller, selected by `kind`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ControllerSpec {
    /// Fixed-gain PID.
    Pid(PidSpec),
    /// PID with gains interpolated over a scheduling variable.
    GainScheduled(GainScheduleSpec),
    /// PID whose gains adapt by the MIT rule towards a reference model.
    MracMit(MitMracSpec),
    /// State-feedback MRAC with Lyapunov adaptation laws.
    MracLyapunov(LyapunovMracSpec),
    /// PID plus velocity and Coulomb feed-forward from the reference.
    FeedForward(FeedForwardSpec),
}

impl ControllerSpec {
    /// The `kind` tag, for labels and file names.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Pid(_) => "pid",
            Self::GainScheduled(_) => "gain_scheduled",
            Self::MracMit(_) => "mrac_mit",
            Self::MracLyapunov(_) => "mrac_lyapunov",
            Self::FeedForward(_) => "feed_forward",
        }
    }

    /// Check values; `key` is the controller's path in the scenario, for messages.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        match self {
            Self::Pid(s) => s.validate(check, key),
            Self::GainScheduled(s) => s.validate(check, key),
            Self::MracMit(s) => s.validate(check, key),
            Self::MracLyapunov(s) => s.validate(check, key),
            Self::FeedForward(s) => s.validate(check, key),
        }
    }

    /// The gains the running controller reports (its signals of kind `Gain`), in order.
    pub fn gain_names(&self) -> &'static [&'static str] {
        match self {
            Self::Pid(_) | Self::GainScheduled(_) | Self::MracMit(_) => &PID_GAINS,
            Self::MracLyapunov(_) => &LYAPUNOV_GAINS,
            Self::FeedForward(_) => &[],
        }
    }

    /// The gains a run can start this controller from (`initial_gains_from`): an MRAC's
    /// adapted gains and a PID's fixed ones; none for a gain table or a feed-forward PID.
    pub fn startable_gain_names(&self) -> &'static [&'static str] {
        match self {
            Self::Pid(_) | Self::MracMit(_) => &PID_GAINS,
            Self::MracLyapunov(_) => &LYAPUNOV_GAINS,
            Self::GainScheduled(_) | Self::FeedForward(_) => &[],
        }
    }

    /// This spec with its startable gains set from `gains` (by name; a gain not given keeps
    /// its value). Adapted gains are kept within their bounds.
    pub fn with_initial_gains(&self, gains: &[(String, f64)]) -> Self {
        let value = |name: &str| gains.iter().find(|(n, _)| n == name).map(|(_, v)| *v);
        let set = |g: &mut AdaptiveGainSpec, name: &str| {
            if let Some(v) = value(name) {
                g.initial = g.clamp(v);
            }
        };
        let mut spec = self.clone();
        match &mut spec {
            Self::Pid(s) => {
                s.kp = value("kp").unwrap_or(s.kp);
                s.ki = value("ki").unwrap_or(s.ki);
                s.kd = value("kd").unwrap_or(s.kd);
            }
            Self::MracMit(s) => {
                set(&mut s.kp, "kp");
                set(&mut s.ki, "ki");
                set(&mut s.kd, "kd");
            }
            Self::MracLyapunov(s) => {
                set(&mut s.k_x1, "k_x1");
                set(&mut s.k_x2, "k_x2");
                set(&mut s.k_r, "k_r");
            }
            Self::GainScheduled(_) | Self::FeedForward(_) => {}
        }
        spec
    }
}

const PID_GAINS: [&str; 3] = ["kp", "ki", "kd"];
const LYAPUNOV_GAINS: [&str; 3] = ["k_x1", "k_x2", "k_r"];

#[cfg(test)]
pub(crate) mod tests {
    use std::path::Path;

    use super::*;

    pub(crate) const PID: &str = r#"
kind = "pid"
kp = 2.0
ki = 1.0
kd = 0.1
output_limit = 12.0
"#;

    pub(crate) const GAIN_SCHEDULED: &str = r#"
kind = "gain_scheduled"
variable = "direction"
output_limit = 5.0
points = [
  { at = -1.0, kp = 3.0, ki = 1.0 },
  { at = 1.0, kp = 4.0, ki = 2.0, kd = 0.2 },
]
"#;

    pub(crate) const MRAC_MIT: &str = r#"
kind = "mrac_mit"
wn_rad_s = 4.0
zeta = 0.8
normalised = true
alpha = 0.5
output_limit = 10.0
kp = { initial = 8.0, gamma = 2.0, min = 0.0, max = 50.0 }
ki = { initial = 0.5, gamma = 1.0, min = 0.0, max = 10.0 }
kd = { initial = 2.2, gamma = 2.0, min = 0.0, max = inf }
"#;

    pub(crate) const MRAC_LYAPUNOV: &str = r#"
kind = "mrac_lyapunov"
wn_rad_s = 4.0
zeta = 0.8
plant_sign = "negative"
output_limit = 10.0
k_x1 = { initial = -8.0, gamma = 100.0, min = -100.0, max = 0.0 }
k_x2 = { initial = -2.2, gamma = 100.0, min = -100.0, max = 100.0 }
k_r = { initial = 8.0, gamma = 100.0, min = 0.0, max = 100.0 }
"#;

    pub(crate) const FEED_FORWARD: &str = r#"
kind = "feed_forward"
kv = 2.0
kc = 0.5
pid = { kp = 20.0, output_limit = 12.0, anti_windup = false }
"#;

    pub(crate) fn check() -> Check<'static> {
        Check {
            path: Path::new("s.toml"),
            text: None,
        }
    }

    #[test]
    fn unknown_fields_and_kinds_are_rejected() {
        assert!(toml::from_str::<ControllerSpec>(&format!("{PID}\nkq = 1.0")).is_err());
        assert!(toml::from_str::<ControllerSpec>("kind = \"lqr\"\nk = 1.0").is_err());
        let typo = MRAC_MIT.replace("gamma = 1.0", "gama = 1.0");
        assert!(toml::from_str::<ControllerSpec>(&typo).is_err());
    }

    fn message(text: &str) -> String {
        let spec: ControllerSpec = toml::from_str(text).unwrap();
        match spec.validate(&check(), "controller") {
            Ok(()) => String::new(),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn validation_names_the_offending_key() {
        let m = message(&PID.replace("kd = 0.1", "kd = nan"));
        assert!(m.contains("controller.kd") && m.contains("finite"), "{m}");

        let m = message(&MRAC_MIT.replace("ki = { initial = 0.5", "ki = { initial = nan"));
        assert!(m.contains("controller.ki.initial"), "{m}");

        let m = message(&MRAC_MIT.replace("min = 0.0, max = 50.0", "min = 60.0, max = 50.0"));
        assert!(
            m.contains("controller.kp.min") && m.contains("must not exceed"),
            "{m}"
        );

        let m = message(&MRAC_LYAPUNOV.replace("k_r = { initial = 8.0", "k_r = { initial = 800.0"));
        assert!(m.contains("controller.k_r.initial"), "{m}");

        let unordered = GAIN_SCHEDULED
            .replace("variable = \"direction\"", "variable = \"position\"")
            .replace("at = 1.0", "at = -2.0");
        let m = message(&unordered);
        assert!(
            m.contains("controller.points[1].at") && m.contains("increase"),
            "{m}"
        );

        let m = message(&GAIN_SCHEDULED.replace("at = 1.0", "at = 0.5"));
        assert!(
            m.contains("controller.points") && m.contains("direction"),
            "{m}"
        );

        let m = message(&FEED_FORWARD.replace("kp = 20.0", "kp = inf"));
        assert!(m.contains("controller.pid.kp"), "{m}");

        let m = message(&MRAC_MIT.replace("zeta = 0.8", "zeta = -0.8"));
        assert!(m.contains("controller.zeta"), "{m}");
    }

    #[test]
    fn json_schema_lists_every_kind() {
        let schema = serde_json::to_string(&schemars::schema_for!(ControllerSpec)).unwrap();
        for kind in [
            "pid",
            "gain_scheduled",
            "mrac_mit",
            "mrac_lyapunov",
            "feed_forward",
        ] {
            assert!(schema.contains(&format!("\"{kind}\"")), "{kind} missing");
        }
        assert!(schema.contains("anti_windup") && schema.contains("normalised"));
    }
}
