//! Running controllers built from their validated scenario specs.

use std::path::Path;

use super::{Controller, FeedForward, GainSchedule, LyapunovMrac, MitMrac, Pid};
use crate::config::Check;
use crate::error::Result;
use crate::scenario::controller::ControllerSpec;

/// Builds the running controller a spec describes.
pub trait ControllerBuild {
    /// A running controller at sample time `ts_secs`. Validates first (errors name the key
    /// `controller`), so a spec that did not come through a scenario cannot build a
    /// controller that divides by zero.
    fn build(&self, ts_secs: f64) -> Result<Box<dyn Controller + Send>>;
}

impl ControllerBuild for ControllerSpec {
    fn build(&self, ts_secs: f64) -> Result<Box<dyn Controller + Send>> {
        let check = Check {
            path: Path::new("controller"),
            text: None,
        };
        check.positive("ts_secs", ts_secs)?;
        self.validate(&check, "controller")?;
        Ok(match self {
            ControllerSpec::Pid(s) => Box::new(Pid::new(s.clone(), ts_secs)),
            ControllerSpec::GainScheduled(s) => Box::new(GainSchedule::new(s.clone(), ts_secs)),
            ControllerSpec::MracMit(s) => Box::new(MitMrac::new(s.clone(), ts_secs)?),
            ControllerSpec::MracLyapunov(s) => Box::new(LyapunovMrac::new(s.clone(), ts_secs)?),
            ControllerSpec::FeedForward(s) => Box::new(FeedForward::new(s.clone(), ts_secs)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::controller::tests::{
        check, FEED_FORWARD, GAIN_SCHEDULED, MRAC_LYAPUNOV, MRAC_MIT, PID,
    };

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
}
