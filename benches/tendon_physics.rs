//! Tendon-chain physics throughput: steps per second and real-time factor for 1, 3 and 5
//! springs at 2 and 4 links per spring, at dt = 1 ms with one solver iteration (the shipped
//! setting), under a changing tendon pull so the cables switch between slack and taut, for the
//! shipped ball-joint chain and the revolute-pair chain it replaced. The pair, measured in the
//! same run, is the baseline: the ratio is machine-independent. The accuracy figure beside it
//! is how far the two chains' tips are apart after the same 9 s of input, in % of the section.
//!
//!   cargo bench --bench tendon_physics
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use std::hint::black_box;
use std::time::Instant;

use plantbench::plant::Plant;
use plantbench::scenario::robot::tendon::TendonDescription;
use plantbench::sim::{BendingJoint, TendonOptions, TendonPlant};

fn plant(springs: usize, links: usize, bending_joint: BendingJoint) -> TendonPlant {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(format!("robots/tendon/tendon{springs}.toml"));
    let mut d = match TendonDescription::load(&path) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    d.file.links_per_spring = links;
    let options = TendonOptions {
        physics_dt_secs: 1e-3,
        sample_time_secs: 1e-3,
        gravity_m_s2: [0.0, 0.0, 9.81],
        bending_joint,
        ..TendonOptions::default()
    };
    match TendonPlant::new(d, options) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

/// Best-of-three steps per second over 3000 steps.
fn rate(p: &mut TendonPlant) -> f64 {
    let rest = p.rest_length();
    let n = 3000;
    let mut best: f64 = 0.0;
    for _ in 0..3 {
        let t = Instant::now();
        for k in 0..n {
            let pull = 0.006 * (((k / 250) % 3) as f64);
            let u = [rest - pull, rest - 0.5 * pull, rest];
            if let Err(e) = p.step(black_box(&u)) {
                panic!("{e}");
            }
        }
        best = best.max(n as f64 / t.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    println!(
        "{:>8} {:>6} {:>10} {:>12} {:>10} {:>12} {:>16} {:>10}",
        "springs",
        "links",
        "ball DoFs",
        "ball st/s",
        "pair DoFs",
        "pair st/s",
        "real-time (1 ms)",
        "ball/pair"
    );
    for springs in [1, 3, 5] {
        for links in [2, 4] {
            let mut ball = plant(springs, links, BendingJoint::Ball);
            let mut pair = plant(springs, links, BendingJoint::RevolutePair);
            let (ball_rate, pair_rate) = (rate(&mut ball), rate(&mut pair));
            let tip = |p: &TendonPlant| p.disk_pose(springs).translation.vector;
            let section = ball.description().section_length_m();
            println!(
                "{springs:>8} {links:>6} {:>10} {ball_rate:>12.0} {:>10} {pair_rate:>12.0} {:>16.1} {:>10.2} {:>14.3}",
                ball.ndofs(),
                pair.ndofs(),
                ball_rate * 1e-3,
                ball_rate / pair_rate,
                100.0 * (tip(&ball) - tip(&pair)).norm() / section
            );
        }
    }
}
