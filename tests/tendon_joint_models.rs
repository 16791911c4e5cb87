//! The ball-joint chain (one link per bending point, the shipped model) against the
//! revolute-pair chain it replaced (two links per bending point): the same static deflections,
//! cantilever sag, first natural frequency and PCC tendon lengths.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use nalgebra::DMatrix;
use plantbench::plant::Plant;
use plantbench::scenario::robot::tendon::TendonDescription;
use plantbench::sim::{BendingJoint, TendonOptions, TendonPlant};

const MODELS: [BendingJoint; 2] = [BendingJoint::Ball, BendingJoint::RevolutePair];

fn chain(springs: usize) -> TendonDescription {
    let mut d = TendonDescription::load(
        &common::root().join(format!("robots/tendon/tendon{springs}.toml")),
    )
    .expect("loads");
    d.file.camera = Default::default();
    d.file.outputs = ["theta", "phi", "length1", "length2", "length3"]
        .map(String::from)
        .to_vec();
    d
}

fn plant(springs: usize, model: BendingJoint, gravity: [f64; 3], sample: f64) -> TendonPlant {
    TendonPlant::new(
        chain(springs),
        TendonOptions {
            gravity_m_s2: gravity,
            sample_time_secs: sample,
            bending_joint: model,
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

fn hold(p: &mut TendonPlant, l: [f64; 3], secs: f64) -> Vec<f64> {
    let n = (secs / p.sample_time_secs()).round() as usize;
    let mut y = p.observe();
    for _ in 0..n {
        y = p.step(&l).expect("step");
    }
    y
}

#[test]
fn ball_chain_has_one_link_per_bending_point() {
    for springs in [1, 3, 5] {
        let ball = plant(springs, BendingJoint::Ball, [0.0; 3], 0.04);
        let pair = plant(springs, BendingJoint::RevolutePair, [0.0; 3], 0.04);
        let joints = springs * chain(springs).file.links_per_spring;
        // Three angular DoFs per joint, axial once per spring; the pair: two per joint plus
        // axial and torsion per spring.
        assert_eq!(ball.ndofs(), 3 * joints + springs);
        assert_eq!(pair.ndofs(), 2 * joints + 2 * springs);
    }
}

#[test]
fn static_deflection_under_a_tendon_pull_agrees() {
    // Hanging, as every shipped scenario: standing up, the 5-spring section buckles under
    // its own weight.
    for (springs, pull) in [(3, 0.008), (5, 0.008)] {
        let mut tips = Vec::new();
        let mut pccs = Vec::new();
        let mut tensions = Vec::new();
        for model in MODELS {
            let mut p = plant(springs, model, [0.0, 0.0, 9.81], 0.04);
            let rest = p.rest_length();
            hold(&mut p, [rest - pull, rest - pull / 4.0, rest], 6.0);
            tips.push(p.disk_pose(springs).translation.vector);
            pccs.push(p.true_pcc());
            tensions.push(p.tensions());
        }
        let section = chain(springs).section_length_m();
        let tip = (tips[0] - tips[1]).norm() / section;
        let dtheta = (pccs[0].theta - pccs[1].theta).abs() / pccs[1].theta;
        let dphi = (pccs[0].phi - pccs[1].phi).abs().to_degrees();
        let dt = (tensions[0][0] - tensions[1][0]).abs() / tensions[1][0];
        println!(
            "{springs} springs: theta {:.2} vs {:.2} deg ({:.2e} rel), phi diff {dphi:.2e} deg, \
             tip {tip:.2e} of L, tension1 {dt:.2e} rel",
            pccs[0].theta.to_degrees(),
            pccs[1].theta.to_degrees(),
            dtheta
        );
        assert!(pccs[1].theta.to_degrees() > 15.0, "a real bend");
        // Measured (3 / 5 springs): theta 6.4e-4 / 5.3e-4 rel, tip 4.8e-4 / 5.9e-4 of L,
        // tension 3.3e-3 / 4.6e-3 rel, phi 0.053 / 0.043 deg. The pair's tiny links weigh, and its torsion
        // spring holds a twist of zero in X-then-Y angles, which a bend about an oblique axis
        // is not; the ball's holds the rotation vector's.
        assert!(
            dtheta < 5e-3 && tip < 5e-3 && dt < 3e-2,
            "{dtheta} {tip} {dt}"
        );
        assert!(dphi < 0.3, "phi {dphi} deg");
    }
}

/// Heights of the bending joints at rest [m] and the stiffness of each [N m/rad].
fn joints(springs: usize) -> (Vec<f64>, f64) {
    let f = chain(springs).file;
    let m = f.links_per_spring;
    let link = f.spring.free_length_m / m as f64;
    let heights = (0..springs * m).map(|j| (j as f64 + 0.5) * link).collect();
    (heights, f.spring.bending_stiffness() * m as f64)
}

/// Tip sag of the plant's own rigid-link chain under lateral gravity g [m], small angles: each
/// joint turns by the gravity moment of the bodies above it over its stiffness, and moves the
/// tip by that angle times its lever.
fn rigid_link_sag(p: &TendonPlant, springs: usize, g: f64) -> f64 {
    let (heights, k) = joints(springs);
    let tip = chain(springs).section_length_m();
    let bodies = p.link_inertias();
    heights
        .iter()
        .map(|a| {
            let moment: f64 = bodies
                .iter()
                .filter(|b| b.com_world_m.z > a + 1e-9)
                .map(|b| b.mass_kg * g * (b.com_world_m.z - a))
                .sum();
            moment / k * (tip - a)
        })
        .sum()
}

#[test]
fn lateral_gravity_sag_agrees_with_the_rigid_link_closed_form_and_between_models() {
    for springs in [1, 3] {
        let mut sag = Vec::new();
        for model in MODELS {
            let mut p = plant(springs, model, [1.0, 0.0, 0.0], 0.04);
            let expected = rigid_link_sag(&p, springs, 1.0);
            let slack = p.rest_length() + 0.01;
            hold(&mut p, [slack; 3], 8.0);
            let x = p.disk_pose(springs).translation.vector.x;
            let rel = (x / expected - 1.0).abs();
            println!("{springs} springs, {model:?}: sag {x:.4e} m, closed form {expected:.4e} m, {rel:.1e} rel");
            // Measured: ball 2.1e-6 / 9.7e-4, pair 3.3e-6 / 1.0e-3 (1 / 3 springs; the 3-spring
            // sag is 3.5 % of L, past small angles).
            let bar = if springs == 1 { 2e-5 } else { 5e-3 };
            assert!(rel < bar, "{model:?}: {rel}");
            sag.push(x);
        }
        let rel = (sag[0] / sag[1] - 1.0).abs();
        println!(
            "{springs} springs: ball against pair {rel:.2e} rel (the pair's 0.1 g links weigh)"
        );
        // Measured: 1.75e-2 / 2.6e-2: the pair's tiny links add their weight.
        assert!(rel < 0.1);
    }
}

/// First natural frequency of the chain's free bending vibration [Hz]: released from a bend
/// by slackening the tendon, from the tip's zero crossings about its final position.
fn first_frequency_hz(model: BendingJoint) -> f64 {
    let mut p = plant(3, model, [0.0; 3], 1e-3);
    let rest = p.rest_length();
    hold(&mut p, [rest - 0.004, rest, rest], 1.5);
    let slack = [rest + 0.01; 3];
    let x: Vec<f64> = (0..1500)
        .map(|_| {
            p.step(&slack).expect("step");
            p.disk_pose(3).translation.vector.x
        })
        .collect();
    // Skip the release (the motor pays out the cable within a few ms).
    let tail = &x[20..];
    let crossings: Vec<f64> = tail
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0].signum() != w[1].signum())
        .map(|(k, w)| k as f64 + w[0] / (w[0] - w[1]))
        .collect();
    assert!(crossings.len() >= 5, "{} zero crossings", crossings.len());
    let half_periods =
        (crossings[crossings.len() - 1] - crossings[0]) / (crossings.len() - 1) as f64;
    1.0 / (2.0 * half_periods * 1e-3)
}

/// First bending frequency of the ball chain's rigid links on their joint springs [Hz], from
/// the linearised planar equations M q'' + K q = 0: joint j turns every body above it, so
/// M_jk = sum over bodies b beyond joints j and k of m_b (z_b - a_j)(z_b - a_k) + I_b.
fn rigid_link_frequency_hz(p: &TendonPlant, springs: usize) -> f64 {
    let (heights, k) = joints(springs);
    let n = heights.len();
    // Body b >= 1 follows joint b - 1; body 0 is the fixed base.
    let bodies = p.link_inertias();
    let mut mass = DMatrix::<f64>::zeros(n, n);
    for (b, body) in bodies.iter().enumerate().skip(1) {
        let z = body.com_world_m.z;
        for j in 0..b {
            for l in 0..b {
                mass[(j, l)] += body.mass_kg * (z - heights[j]) * (z - heights[l])
                    + body.principal_inertia_kg_m2.x;
            }
        }
    }
    let chol = mass.cholesky().expect("M is positive definite");
    let l_inv = chol.l().try_inverse().expect("invertible");
    let a = &l_inv * DMatrix::<f64>::identity(n, n) * k * l_inv.transpose();
    let w2 = a.symmetric_eigen().eigenvalues.min();
    w2.sqrt() / (2.0 * std::f64::consts::PI)
}

#[test]
fn first_natural_frequency_of_a_3_spring_chain_agrees() {
    let ball = first_frequency_hz(BendingJoint::Ball);
    let pair = first_frequency_hz(BendingJoint::RevolutePair);
    let closed = rigid_link_frequency_hz(&plant(3, BendingJoint::Ball, [0.0; 3], 1e-3), 3);
    let rel = (ball / pair - 1.0).abs();
    let rel_closed = (ball / closed - 1.0).abs();
    println!(
        "3 springs: first bending frequency {ball:.4} Hz (ball), {pair:.4} Hz (pair), \
         {closed:.4} Hz (closed form of the ball chain): ball {rel_closed:.2e} off the closed \
         form, {rel:.2e} off the pair"
    );
    // Measured: 1.2e-2 against the pair, whose tiny links add mass.
    assert!(rel < 0.1);
    // Measured: 4.9e-3 below the closed form (the joint damping and the finite release).
    assert!(rel_closed < 3e-2);
}

#[test]
fn pcc_tendon_lengths_agree() {
    for springs in [3, 5] {
        let lengths: Vec<[f64; 3]> = MODELS
            .iter()
            .map(|&model| {
                let mut p = plant(springs, model, [0.0; 3], 0.04);
                let rest = p.rest_length();
                hold(&mut p, [rest - 0.006, rest - 0.003, rest], 2.0);
                p.tendon_lengths()
            })
            .collect();
        let rest = plant(springs, BendingJoint::Ball, [0.0; 3], 0.04).rest_length();
        let change = lengths[1]
            .iter()
            .map(|l| (rest - l).abs())
            .fold(0.0, f64::max);
        let worst = (0..3)
            .map(|i| (lengths[0][i] - lengths[1][i]).abs() / change)
            .fold(0.0, f64::max);
        println!("{springs} springs: tendon lengths differ by {worst:.2e} of their change");
        // Measured: 1.2e-4 / 8.5e-4 (3 / 5 springs).
        let bar = if springs == 3 { 1e-3 } else { 5e-3 };
        assert!(worst < bar, "{worst}");
    }
}

#[test]
fn a_closed_bending_loop_leaves_no_torsion() {
    // Bending toward each tendon in turn is a non-commuting path of rotations: a spring on the
    // integrated angular velocity would keep a twist after it, one on the rotation none.
    let mut p = plant(3, BendingJoint::Ball, [0.0; 3], 0.04);
    let rest = p.rest_length();
    for _ in 0..3 {
        for pull in [[0.008, 0.0, 0.0], [0.0, 0.008, 0.0], [0.0, 0.0, 0.008]] {
            hold(
                &mut p,
                [rest - pull[0], rest - pull[1], rest - pull[2]],
                0.6,
            );
        }
    }
    hold(&mut p, [rest + 0.01; 3], 4.0);
    let (_, _, twist) = p.disk_pose(3).rotation.euler_angles();
    println!("after three bending loops and release: tip twisted {twist:.2e} rad");
    // Measured: 1.05e-8 rad; 3.4e-2 rad with the spring on the integrated angular velocity.
    assert!(twist.abs() < 1e-7, "tip keeps {twist} rad of twist");
}
