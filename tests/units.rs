//! Degrees in files become radians through one conversion: `scenario::units::deg_to_rad`.
//! A `_deg` key of a scenario and of a robot file must arrive in the built experiment and
//! plant as exactly `value * (PI / 180)`, the same bits as `f64::to_radians`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::f64::consts::PI;

use plantbench::run::Scenario;
use plantbench::scenario::robot::tendon::TendonDescription;
use plantbench::scenario::units::deg_to_rad;
use plantbench::sim::{TendonOptions, TendonPlant};

fn same_bits(got: f64, deg: f64) {
    let want = deg * (PI / 180.0);
    assert_eq!(got.to_bits(), want.to_bits(), "{deg} deg: {got} vs {want}");
    assert_eq!(got.to_bits(), deg.to_radians().to_bits());
    assert_eq!(got.to_bits(), deg_to_rad(deg).to_bits());
}

#[test]
fn initial_positions_deg_reach_the_experiment_as_radians() {
    let s = Scenario::load(&common::root().join("scenarios/scara_quickstart.toml"))
        .expect("quickstart loads");
    let e = s
        .experiments
        .iter()
        .find(|e| e.name == "cubic_tracking")
        .expect("cubic_tracking");
    assert_eq!(e.initial_positions.len(), 1);
    let (name, q) = &e.initial_positions[0];
    assert_eq!(name, "joint1");
    same_bits(*q, -60.0);
    // The plant builds from it (the joint exists and is revolute).
    let plant = s.build_plant(e).expect("plant");
    assert_eq!(plant.outputs()[0].name, "q1");
}

#[test]
fn tendon_azimuths_deg_reach_the_plant_as_radians() {
    let mut d =
        TendonDescription::load(&common::root().join("robots/tendon/tendon1.toml")).expect("loads");
    let deg = [7.0, 131.5, 250.125];
    d.file.tendons.azimuths_deg = deg.to_vec();
    let plant = TendonPlant::new(d, TendonOptions::default()).expect("builds");
    for (got, deg) in plant.azimuths_rad().into_iter().zip(deg) {
        same_bits(got, deg);
    }
}

#[test]
fn tendon_plant_rejects_an_unknown_output_at_build() {
    let mut d =
        TendonDescription::load(&common::root().join("robots/tendon/tendon1.toml")).expect("loads");
    d.file.outputs = vec!["theta".into(), "theta_s2".into()];
    let Err(err) = TendonPlant::new(d, TendonOptions::default()) else {
        panic!("a one-spring chain has no spring 2");
    };
    let err = err.to_string();
    assert!(
        err.contains("outputs[1]") && err.contains("`theta_s2`"),
        "{err}"
    );
}
