//! The simulated SCARA against independent references: closed-form two-link dynamics
//! integrated by RK4, energy conservation, and the steady states of the motor models.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use common::two_link::TwoLink;
use plantbench::plant::Plant;
use plantbench::sim::{ArmOptions, ArmPlant, TorqueRefresh};

fn torques(t: f64) -> [f64; 2] {
    [0.4 * (3.0 * t).cos(), 0.15 * (5.0 * t).sin()]
}

/// Max |q_sim - q_ref| over 1 s at dt = 1 ms, torques held per step as the plant holds them.
fn two_link_error(iterations: usize) -> f64 {
    two_link_error_with_payload(iterations, None)
}

/// As `two_link_error`, with `(sample, kg)` put on the last link mid-run; the reference then
/// switches to the URDF model with that mass added to the link (same centre of mass).
fn two_link_error_with_payload(iterations: usize, payload: Option<(usize, f64)>) -> f64 {
    let mut plant = planar_plant(iterations);
    let model = common::scara().model;
    let mut reference = TwoLink::from_model(&model);
    let mut x = [0.0; 4];
    let dt = 1e-3;
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let t = k as f64 * dt;
        if let Some((at, kg)) = payload.filter(|p| p.0 == k) {
            plant.set_payload_kg(kg).expect("the arm takes a payload");
            let mut heavier = model.clone();
            let last = heavier.links.len() - 1;
            heavier.links[last].inertial.mass_kg += kg;
            reference = TwoLink::from_model(&heavier);
            assert_eq!(at, k);
        }
        let tau = torques(t);
        plant
            .step(&[tau[0], tau[1], 0.0, 0.0, 0.0, 0.0])
            .expect("step");
        for s in 0..10 {
            x = reference.rk4(x, t + s as f64 * dt / 10.0, dt / 10.0, &|_| tau);
        }
        let (q, _) = plant.joint_state();
        worst = worst.max((q[0] - x[0]).abs()).max((q[1] - x[1]).abs());
    }
    assert!(
        x[0].abs() > 0.05 && x[1].abs() > 0.05,
        "the test must actually move the arm: {x:?}"
    );
    worst
}

fn planar_plant(iterations: usize) -> ArmPlant {
    common::planar_scara(iterations)
}

#[test]
fn joints_1_2_follow_closed_form_two_link_dynamics() {
    let err = two_link_error(4);
    println!("max joint error vs RK4 over 1 s, dt 1 ms, 4 iterations: {err:.3e} rad");
    assert!(err < 1e-3, "joint error {err:.3e} rad exceeds 1e-3 rad");
}

#[test]
fn the_shipped_default_reaches_the_accuracy_the_chart_claims() {
    // The default's physics step and substeps, sampled every 1 ms like the chart's reference
    // (`cargo bench --bench scara_physics`: 1.435e-3 rad at 1 substep, 6.865e-4 at 2).
    let default = ArmOptions::default();
    assert_eq!(
        (default.physics_dt_secs, default.solver_iterations),
        (1e-3, 1)
    );
    assert_eq!(default.torque_refresh, TorqueRefresh::EverySubstep);
    let err = two_link_error(default.solver_iterations);
    println!("shipped default (1 ms, 1 substep): {err:.3e} rad");
    assert!(err < 2e-3, "joint error {err:.3e} rad exceeds 2e-3 rad");
    // The SCARA identification and control scenarios' 2 substeps.
    let err = two_link_error(2);
    println!("scenarios' 2 substeps: {err:.3e} rad");
    assert!(err < 1e-3, "joint error {err:.3e} rad exceeds 1e-3 rad");
}

/// Joint positions of the 6-DOF actuated SCARA (motors, gears, friction, servos) over 1 s of
/// square-wave voltages, sampled every 1 ms.
fn actuated_run(
    physics_dt_secs: f64,
    solver_iterations: usize,
    refresh: TorqueRefresh,
) -> Vec<Vec<f64>> {
    let options = ArmOptions {
        physics_dt_secs,
        sample_time_secs: 1e-3,
        solver_iterations,
        torque_refresh: refresh,
        ..ArmOptions::default()
    };
    let mut plant = ArmPlant::new(common::scara(), options).expect("plant builds");
    (0..1000)
        .map(|k| {
            let v = if (k / 200) % 2 == 0 { 4.0 } else { -4.0 };
            plant.step(&[v, -v, 0.0, 0.1, 0.0, 0.0]).expect("step");
            plant.joint_state().0
        })
        .collect()
}

fn max_deviation(a: &[Vec<f64>], b: &[Vec<f64>]) -> f64 {
    a.iter()
        .zip(b)
        .flat_map(|(x, y)| x.iter().zip(y).map(|(x, y)| (x - y).abs()))
        .fold(0.0, f64::max)
}

#[test]
fn actuator_torques_are_recomputed_every_integration_substep() {
    // Four substeps of a 1 ms step must be exactly four 0.25 ms steps, each of which
    // recomputes the motor, gear, servo and friction torques from its own starting state.
    let substepped = actuated_run(1e-3, 4, TorqueRefresh::EverySubstep);
    let explicit = actuated_run(0.25e-3, 1, TorqueRefresh::EverySubstep);
    let same = max_deviation(&substepped, &explicit);
    println!("4 substeps vs 4 explicit 0.25 ms steps: {same:.3e}");
    assert!(
        same < 1e-12,
        "substeps deviate from explicit steps by {same:.3e}"
    );
    // Held over Rapier's four internal substeps instead, the torques are a step stale and
    // the run measurably leaves the explicit one (3.9e-3 here): the check above can fail.
    let held = actuated_run(1e-3, 4, TorqueRefresh::EveryPhysicsStep);
    let stale = max_deviation(&held, &explicit);
    println!("torques held per 1 ms step vs explicit 0.25 ms steps: {stale:.3e}");
    assert!(stale > 1e-4, "held torques only deviate by {stale:.3e}");
}

#[test]
fn a_payload_mid_run_follows_the_closed_form_of_the_heavier_arm() {
    let err = two_link_error_with_payload(4, Some((300, 0.5)));
    println!("max joint error vs RK4 with 0.5 kg added at 0.3 s: {err:.3e} rad");
    assert!(err < 1e-3, "joint error {err:.3e} rad exceeds 1e-3 rad");
    // The reference without the payload is far off: the payload is really there.
    let model = common::scara().model;
    let light = TwoLink::from_model(&model);
    let mut heavier = model.clone();
    let last = heavier.links.len() - 1;
    heavier.links[last].inertial.mass_kg += 0.5;
    let heavy = TwoLink::from_model(&heavier);
    let (ml, mh) = (light.mass_matrix(0.0), heavy.mass_matrix(0.0));
    assert!(
        mh[0][0] > 1.2 * ml[0][0],
        "0.5 kg at the clamp should raise joint 1's inertia by > 20 %: {} -> {}",
        ml[0][0],
        mh[0][0]
    );
}

#[test]
fn energy_is_conserved_over_ten_seconds_of_free_motion() {
    // Gravity does no work on vertical-axis joints; switching it off keeps the f32 potential
    // energy (about 8 J) from drowning the kinetic energy being checked in rounding.
    let mut plant = common::planar_scara_with(4, [0.0; 3]);
    let reference = TwoLink::from_model(&common::scara().model);
    // Spin up with a torque pulse, then let it move freely (no friction, no motors), slowly
    // enough to stay clear of the joint limits for 10 s.
    for _ in 0..200 {
        plant
            .step(&[0.004, -0.002, 0.0, 0.0, 0.0, 0.0])
            .expect("step");
    }
    // Body velocities lag the joint velocities by a step while torques act: compare free.
    plant.step(&[0.0; 6]).expect("step");
    let (q, qd) = plant.joint_state();
    let kinetic = plant.kinetic_energy();
    let closed_form = reference.kinetic_energy([q[0], q[1], qd[0], qd[1]]);
    println!(
        "kinetic energy Rapier / closed form - 1 = {:.2e}",
        kinetic / closed_form - 1.0
    );
    assert!(
        (kinetic / closed_form - 1.0).abs() < 1e-3,
        "Rapier {kinetic} J vs 1/2 qd'M qd {closed_form} J"
    );
    assert!(
        qd[0].abs() > 0.02 && qd[1].abs() > 0.02,
        "the arm must move: {qd:?}"
    );
    let e0 = plant.mechanical_energy();
    let mut worst: f64 = 0.0;
    for _ in 0..10_000 {
        plant.step(&[0.0; 6]).expect("step");
        worst = worst.max((plant.mechanical_energy() - e0).abs());
    }
    let (q, _) = plant.joint_state();
    assert!(
        q.iter().take(2).all(|q| q.abs() < 2.3),
        "stayed clear of the limits: {q:?}"
    );
    let drift = worst / kinetic;
    println!("kinetic energy {kinetic:.4e} J, max drift over 10 s: {drift:.2e} of it");
    // Measured: 3.5e-5 of the kinetic energy.
    assert!(
        drift < 3e-4,
        "energy drifted by {drift:.2e} of the kinetic energy"
    );
}

/// Joint 1's steady speeds at +-3 V, worked by hand from scara.toml's numbers rather than from
/// the code: the motor's stall torque at the joint n kt V / R = 100 * 0.025 * 3 / 2 = 3.75 N m
/// and no-load speed V / (ke n) = 1.2 rad/s; motoring, the gear passes eta of that torque-speed
/// line and friction b w + Fc takes it:
/// +3 V: 0.85 * 3.75 (1 - w / 1.2) = 0.05 w + 0.4, w = 2.7875 / 2.70625 = 1.03002 rad/s;
/// -3 V: 0.70 * 3.75 (1 - w / 1.2) = 0.05 w + 1.2, w = 1.425 / 2.2375 = 0.63687 rad/s.
const JOINT1_AT_PLUS_3_V: f64 = 1.03002;
const JOINT1_AT_MINUS_3_V: f64 = -0.63687;

fn actuated(initial: &[(&str, f64)]) -> ArmPlant {
    let options = ArmOptions {
        initial_positions: initial.iter().map(|(n, q)| (n.to_string(), *q)).collect(),
        ..ArmOptions::default()
    };
    ArmPlant::new(common::scara(), options).expect("plant builds")
}

/// Mean joint-1 speed over the last 0.2 s of a 1 s run at `volts`.
fn measured_speed(volts: f64) -> f64 {
    let start = if volts > 0.0 { -1.8 } else { 1.8 };
    let mut plant = actuated(&[("joint1", start)]);
    let mut sum = 0.0;
    for k in 0..100 {
        plant.step(&[volts, 0.0, 0.0, 0.0, 0.0, 0.0]).expect("step");
        if k >= 80 {
            sum += plant.joint_state().1[0];
        }
    }
    sum / 20.0
}

#[test]
fn equal_and_opposite_voltages_give_asymmetric_speeds() {
    let (wp, wn) = (measured_speed(3.0), measured_speed(-3.0));
    let (ep, en) = (JOINT1_AT_PLUS_3_V, JOINT1_AT_MINUS_3_V);
    println!(
        "+3 V: {wp:.4} rad/s (closed form {ep:.4}); -3 V: {wn:.4} rad/s (closed form {en:.4})"
    );
    let ratio = wp / -wn;
    let expected = ep / -en;
    println!("speed ratio {ratio:.4}, configured {expected:.4}");
    assert!(
        expected > 1.2,
        "the SCARA must be configured visibly asymmetric"
    );
    // Measured 1e-4 and 6e-4 off (still settling after 1 s), 4e-4 on the ratio: bars 5e-3.
    assert!(
        (ratio / expected - 1.0).abs() < 5e-3,
        "ratio {ratio} vs {expected}"
    );
    assert!((wp / ep - 1.0).abs() < 5e-3 && (wn / en - 1.0).abs() < 5e-3);
}

#[test]
fn joint_limits_hold_under_full_voltage() {
    let mut plant = actuated(&[]);
    let mut peak: f64 = 0.0;
    for _ in 0..300 {
        plant
            .step(&[12.0, -12.0, 0.0, 0.0, 0.0, 0.0])
            .expect("step");
        let (q, _) = plant.joint_state();
        peak = peak.max(q[0]).max(-q[1]);
    }
    let limit = 135f64.to_radians();
    println!("peak |q| {peak:.4} rad against the {limit:.4} rad limit");
    assert!(peak > limit - 0.05, "the joints should reach the limit");
    assert!(peak < limit + 0.02, "limit violated: {peak}");
}

#[test]
fn the_self_locking_quill_holds_against_gravity_and_joints_1_2_stay() {
    // Joint 3's 50 % lead screw cannot be back-driven (scara.toml): unpowered, the quill's
    // 5.1 N only creeps at 5.1 N * STICK_EFFICIENCY / (n^2 kt ke / R) = 1.5 um/s. Through the
    // motoring law on every torque it fell at 18 mm/s.
    let mut plant = actuated(&[("joint3", -0.05)]);
    let (q_start, _) = plant.joint_state();
    let mut speed = 0.0;
    for k in 0..100 {
        plant.step(&[0.0; 6]).expect("step");
        if k >= 80 {
            speed += plant.joint_state().1[2] / 20.0;
        }
    }
    let (q, _) = plant.joint_state();
    let sunk = q_start[2] - q[2];
    println!(
        "joint 3 creeps at {speed:.3e} m/s, sank {sunk:.3e} m in 1 s; q1, q2 moved {:.2e}, \
         {:.2e} rad",
        q[0] - q_start[0],
        q[1] - q_start[1]
    );
    // Measured -1.55e-6 m/s, and q3 does not change at all (each step's 1.5 nm is below half an
    // f32 ulp at 0.05 m); bars 1.5e-5 m/s and 1.5e-5 m.
    assert!(speed.abs() < 1.5e-5, "joint 3 should hold: {speed} m/s");
    assert!(sunk.abs() < 1.5e-5, "joint 3 sank {sunk} m");
    assert!((q[0] - q_start[0]).abs() < 1e-4 && (q[1] - q_start[1]).abs() < 1e-4);
}

#[test]
fn encoder_quantises_to_its_resolution() {
    let mut plant = actuated(&[("joint1", 0.3)]);
    let y = plant.observe();
    let res = 1.5339808e-3;
    assert!(((y[0] / res) - (y[0] / res).round()).abs() < 1e-6);
    assert!((y[0] - 0.3).abs() <= res / 2.0 + 1e-9);
}
