//! The shipped excitation experiments do what the studies prescribe.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::data::Role;
use plantbench::run::run_experiment;
use plantbench::run::Scenario;

/// Segments (spans between zero-velocity knots) and reversals of a sampled trajectory.
fn segments_and_reversals(x: &[f64]) -> (usize, usize) {
    let v: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
    let eps = 1e-12;
    let mut moves: Vec<f64> = Vec::new(); // signed displacement of each segment
    let mut current = 0.0;
    for dv in v {
        if dv.abs() <= eps {
            if current != 0.0 {
                moves.push(current);
                current = 0.0;
            }
        } else if current != 0.0 && dv.signum() != current.signum() {
            moves.push(current);
            current = dv;
        } else {
            current += dv;
        }
    }
    if current != 0.0 {
        moves.push(current);
    }
    let reversals = moves
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    (moves.len(), reversals)
}

#[test]
fn scara_estimation_chains_at_least_ten_cubic_segments_with_reversals_within_range() {
    let s =
        Scenario::load(&common::root().join("scenarios/scara_identification.toml")).expect("loads");
    let e = s
        .experiments
        .iter()
        .find(|e| e.name == "estimation")
        .expect("estimation");
    let mut plant = s.build_plant(e).expect("plant");
    let ds = run_experiment(plant.as_mut(), e, s.file.seed, |_, _| Ok(())).expect("runs");
    let limit = 135f64.to_radians();
    for q in ["q1", "q2"] {
        let r = &ds.get(q, Role::Reference).expect("reference").values;
        let (segments, reversals) = segments_and_reversals(r);
        let (lo, hi) = r
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        println!(
            "{q}: {segments} segments, {reversals} reversals, range {:.1}..{:.1} deg",
            lo.to_degrees(),
            hi.to_degrees()
        );
        assert!(segments >= 10 && reversals >= 4);
        assert!(
            lo >= -limit && hi <= limit,
            "the reference stays inside the joint range"
        );
        // Most of the chain's own -125..125 deg, whatever its stream draws.
        assert!(hi - lo > 0.7 * 250f64.to_radians(), "and covers most of it");
        // The actuator signal is the recorded input, and it moves.
        let input = if q == "q1" { "v1" } else { "v2" };
        let u = &ds.get(input, Role::Input).expect("input").values;
        assert!(u.iter().any(|v| v.abs() > 1.0));
    }
}
