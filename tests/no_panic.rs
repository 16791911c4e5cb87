//! The inputs that used to panic (empty levels, a probability of 1.5, NaN bounds, min > max)
//! are errors or bounded values through the public API, never panics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use std::panic::catch_unwind;
use std::path::Path;

use plantbench::bounded::{clamp, saturate, Probability};
use plantbench::config::Check;
use plantbench::control::ReferenceModel;
use plantbench::robot::actuator::ServoState;
use plantbench::scenario::robot::actuator::{DcMotor, Servo};
use plantbench::scenario::signal::SignalSpec;

fn check() -> Check<'static> {
    Check {
        path: Path::new("scenario.toml"),
        text: None,
    }
}

#[test]
fn former_panic_signals_are_check_errors() {
    let bad = [
        SignalSpec::Levels { levels: vec![] },
        SignalSpec::Cubic { points: vec![] },
        SignalSpec::Rbs {
            low: 0.0,
            high: 1.0,
            switch_probability: 1.5,
        },
        SignalSpec::Rbs {
            low: 0.0,
            high: 1.0,
            switch_probability: f64::NAN,
        },
    ];
    for s in bad {
        let r = catch_unwind(|| s.check(&check(), "signal").is_err());
        assert_eq!(r.ok(), Some(true), "{s:?}");
    }
}

#[test]
fn probabilities_outside_the_unit_interval_do_not_exist() {
    for p in [1.5, -0.5, f64::NAN] {
        assert!(Probability::new(p).is_none(), "{p}");
    }
}

#[test]
fn reference_model_with_bad_parameters_is_an_error() {
    for (wn, zeta, ts) in [(f64::NAN, 0.7, 0.01), (-1.0, 0.7, 0.01), (3.0, 0.7, 0.0)] {
        let r = catch_unwind(|| ReferenceModel::new(wn, zeta, ts).is_err());
        assert_eq!(r.ok(), Some(true), "({wn}, {zeta}, {ts})");
    }
}

#[test]
fn nan_and_crossed_bounds_do_not_panic() {
    let r = catch_unwind(|| {
        let _ = clamp(0.5, 1.0, -1.0);
        let _ = clamp(0.5, f64::NAN, 1.0);
        let _ = saturate(0.5, f64::NAN);
        let _ = saturate(0.5, -1.0);
    });
    assert!(r.is_ok());
}

#[test]
fn actuator_torque_laws_with_bad_limits_do_not_panic() {
    for supply in [-12.0, f64::NAN] {
        let motor = DcMotor {
            supply_voltage_v: supply,
            resistance_ohm: 1.0,
            torque_constant_nm_per_a: 0.05,
            back_emf_v_s_per_rad: 0.05,
            rotor_inertia_kg_m2: 1e-5,
            gear_ratio: 50.0,
            efficiency_positive: 0.8,
            efficiency_negative: 0.8,
            backdrive_efficiency_positive: None,
            backdrive_efficiency_negative: None,
        };
        assert!(
            catch_unwind(|| motor.joint_torque(6.0, 0.1)).is_ok(),
            "{supply}"
        );
    }
    for (max_torque, max_speed) in [(-1.0, 1.0), (f64::NAN, 1.0), (1.0, -1.0), (1.0, f64::NAN)] {
        let servo = Servo {
            max_torque,
            max_speed,
            deadband: 0.0,
            stiffness: 10.0,
            damping: 0.1,
            armature: 0.0,
        };
        let r =
            catch_unwind(|| servo.joint_torque(&mut ServoState::default(), 1.0, 0.0, 0.0, 0.001));
        assert!(r.is_ok(), "({max_torque}, {max_speed})");
    }
}
