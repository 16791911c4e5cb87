//! The controller entry of a scenario: one tagged enum over all controllers, with validation
//! and construction.

use std::path::Path;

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
use crate::control::{Controller, FeedForward, GainSchedule, LyapunovMrac, MitMrac, Pid};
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

    /// A running controller at sample time `ts_secs`. Validates first (errors name the key
    /// `controller`), so a spec that did not come through a scenario cannot build a
    /// controller that divides by zero.
    pub fn build(&self, ts_secs: f64) -> Result<Box<dyn Controller + Send>> {
        let check = Check {
            path: Path::new("controller"),
            text: None,
        };
        check.positive("ts_secs", ts_secs)?;
        self.validate(&check, "controller")?;
        Ok(match self {
            Self::Pid(s) => Box::new(Pid::new(s.clone(), ts_secs)),
            Self::GainScheduled(s) => Box::new(GainSchedule::new(s.clone(), ts_secs)),
            Self::MracMit(s) => Box::new(MitMrac::new(s.clone(), ts_secs)?),
            Self::MracLyapunov(s) => Box::new(LyapunovMrac::new(s.clone(), ts_secs)?),
            Self::FeedForward(s) => Box::new(FeedForward::new(s.clone(), ts_secs)),
        })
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
mod tests {
    use super::*;

    const PID: &str = r#"
kind = "pid"
kp = 2.0
ki = 1.0
kd = 0.1
output_limit = 12.0
"#;

    const GAIN_SCHEDULED: &str = r#"
kind = "gain_scheduled"
variable = "direction"
output_limit = 5.0
points = [
  { at = -1.0, kp = 3.0, ki = 1.0 },
  { at = 1.0, kp = 4.0, ki = 2.0, kd = 0.2 },
]
"#;

    const MRAC_MIT: &str = r#"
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

    const MRAC_LYAPUNOV: &str = r#"
kind = "mrac_lyapunov"
wn_rad_s = 4.0
zeta = 0.8
plant_sign = "negative"
output_limit = 10.0
k_x1 = { initial = -8.0, gamma = 100.0, min = -100.0, max = 0.0 }
k_x2 = { initial = -2.2, gamma = 100.0, min = -100.0, max = 100.0 }
k_r = { initial = 8.0, gamma = 100.0, min = 0.0, max = 100.0 }
"#;

    const FEED_FORWARD: &str = r#"
kind = "feed_forward"
kv = 2.0
kc = 0.5
pid = { kp = 20.0, output_limit = 12.0, anti_windup = false }
"#;

    fn check() -> Check<'static> {
        Check {
            path: Path::new("s.toml"),
            text: None,
        }
    }

    #[test]
    fn every_kind_round_trips_through_toml_and_builds() {
        for (text, label) in [
            (PID, "pid"),
            (GAIN_SCHEDULED, "gain_scheduled"),
            (MRAC_MIT, "mrac_mit"),
            (MRAC_LYAPUNOV, "mrac_lyapunov"),
            (FEED_FORWARD, "feed_forward"),
        ] {
            let spec: ControllerSpec = toml::from_str(text).unwrap();
            assert_eq!(spec.label(), label);
            let again: ControllerSpec = toml::from_str(&toml::to_string(&spec).unwrap()).unwrap();
            assert_eq!(again, spec, "{label}");
            spec.validate(&check(), "controller").unwrap();
            let mut c = spec.build(0.01).unwrap();
            let u = c.update(0.1, 0.0);
            assert!(u.is_finite() && u.abs() <= c.output_limit(), "{label}: {u}");
        }
        let ControllerSpec::FeedForward(ff) =
            toml::from_str::<ControllerSpec>(FEED_FORWARD).unwrap()
        else {
            panic!("feed_forward")
        };
        assert!(!ff.pid.anti_windup);
        let ControllerSpec::Pid(pid) = toml::from_str::<ControllerSpec>(PID).unwrap() else {
            panic!("pid")
        };
        assert!(pid.anti_windup, "anti-windup defaults to on");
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
    fn build_rejects_bad_specs_and_sample_times_without_panicking() {
        let spec: ControllerSpec = toml::from_str(&PID.replace("kp = 2.0", "kp = nan")).unwrap();
        assert!(spec.build(0.01).is_err());
        let spec: ControllerSpec = toml::from_str(PID).unwrap();
        assert!(spec.build(0.0).is_err());
        assert!(spec.build(f64::NAN).is_err());
    }

    #[test]
    fn gain_names_are_the_gains_the_controllers_report_and_start_from() {
        for text in [PID, GAIN_SCHEDULED, MRAC_MIT, MRAC_LYAPUNOV, FEED_FORWARD] {
            let spec: ControllerSpec = toml::from_str(text).unwrap();
            let mut c = spec.build(0.01).unwrap();
            c.update(0.1, 0.0);
            let reported: Vec<&str> = c
                .signals()
                .iter()
                .filter(|s| s.kind == crate::control::SignalKind::Gain)
                .map(|s| s.name)
                .collect();
            assert_eq!(reported, spec.gain_names(), "{}", spec.label());
            let start: Vec<(String, f64)> = spec
                .startable_gain_names()
                .iter()
                .map(|n| (n.to_string(), 0.0))
                .collect();
            let mut c = spec.with_initial_gains(&start).build(0.01).unwrap();
            c.update(0.0, 0.0);
            for s in c.signals() {
                if spec.startable_gain_names().contains(&s.name) {
                    // 0 lies in every fixture's bounds and is no fixture's start value.
                    assert_eq!(s.value, 0.0, "{} {}", spec.label(), s.name);
                }
            }
        }
        // Adapted gains stay in their bounds: kp's lower bound is 0.
        let spec: ControllerSpec = toml::from_str(MRAC_MIT).unwrap();
        let ControllerSpec::MracMit(m) = spec.with_initial_gains(&[("kp".into(), -3.0)]) else {
            panic!("mrac_mit")
        };
        assert_eq!((m.kp.initial, m.ki.initial), (0.0, 0.5));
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
