//! SCARA physics throughput at dt = 1 ms with 1, 2 and 4 solver iterations, read beside the
//! accuracy each setting buys (max joint error against the closed-form two-link RK4 over 1 s).
//! Speed is also given as a ratio to a baseline measured in the same run (the closed-form
//! RK4 two-link step), since absolute numbers on shared machines are noisy.
//!
//!   cargo bench --bench scara_physics

use std::hint::black_box;
use std::time::Instant;

use criterion::{BenchmarkId, Criterion, Throughput};
use plantbench::plant::Plant;
use plantbench::scenario::robot::RobotDescription;
use plantbench::sim::{ArmOptions, ArmPlant, Drive};

#[path = "../tests/common/two_link.rs"]
mod two_link;

fn robot() -> RobotDescription {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scara/scara.toml");
    match RobotDescription::load(&path) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

fn plant(iterations: usize, planar: bool) -> ArmPlant {
    let mut options = ArmOptions {
        physics_dt_secs: 1e-3,
        sample_time_secs: 1e-3,
        solver_iterations: iterations,
        ..ArmOptions::default()
    };
    if planar {
        options.drive = Drive::Torque;
        options.locked_joints = ["joint3", "joint4", "joint5", "joint6"]
            .map(String::from)
            .to_vec();
    }
    match ArmPlant::new(robot(), options) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

fn torques(t: f64) -> [f64; 2] {
    [0.4 * (3.0 * t).cos(), 0.15 * (5.0 * t).sin()]
}

/// Max joint error of the planar arm against RK4 (10 substeps per ms) over 1 s.
fn accuracy(iterations: usize) -> f64 {
    let mut p = plant(iterations, true);
    let reference = two_link::TwoLink::from_model(&robot().model);
    let mut x = [0.0; 4];
    let mut worst: f64 = 0.0;
    for k in 0..1000 {
        let tau = torques(k as f64 * 1e-3);
        if let Err(e) = p.step(&[tau[0], tau[1], 0.0, 0.0, 0.0, 0.0]) {
            panic!("{e}");
        }
        for s in 0..10 {
            x = reference.rk4(x, (k * 10 + s) as f64 * 1e-4, 1e-4, &|_| tau);
        }
        let (q, _) = p.joint_state();
        worst = worst.max((q[0] - x[0]).abs()).max((q[1] - x[1]).abs());
    }
    worst
}

/// Best-of-five steps per second of `f`, each run `n` steps.
fn rate(n: usize, mut f: impl FnMut()) -> f64 {
    (0..5)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            n as f64 / t.elapsed().as_secs_f64()
        })
        .fold(0.0, f64::max)
}

fn actuated_step(p: &mut ArmPlant, k: &mut usize) {
    *k += 1;
    let v = if (*k / 200).is_multiple_of(2) {
        4.0
    } else {
        -4.0
    };
    if let Err(e) = p.step(black_box(&[v, -v, 0.0, 0.1, 0.0, 0.0])) {
        panic!("{e}");
    }
}

fn main() {
    let reference = two_link::TwoLink::from_model(&robot().model);
    let mut x = [0.0; 4];
    let baseline = rate(20_000, || {
        x = reference.rk4(black_box(x), 0.0, 1e-3, &|_| [0.1, 0.05]);
    });
    println!("baseline: closed-form two-link RK4 step {baseline:.0} steps/s");
    println!(
        "{:>10} {:>14} {:>14} {:>12} {:>16}",
        "iterations", "6-DOF steps/s", "vs baseline", "planar st/s", "max err vs RK4"
    );
    for it in [1, 2, 4] {
        let mut full = plant(it, false);
        let mut k = 0;
        let full_rate = rate(5_000, || actuated_step(&mut full, &mut k));
        let mut planar = plant(it, true);
        let planar_rate = rate(5_000, || {
            if let Err(e) = planar.step(black_box(&[0.01, 0.0, 0.0, 0.0, 0.0, 0.0])) {
                panic!("{e}");
            }
        });
        println!(
            "{it:>10} {full_rate:>14.0} {:>14.4} {planar_rate:>12.0} {:>13.3e} rad",
            full_rate / baseline,
            accuracy(it)
        );
    }

    let mut c = Criterion::default().configure_from_args();
    let mut group = c.benchmark_group("scara_6dof_step_dt_1ms");
    group.throughput(Throughput::Elements(1));
    for it in [1usize, 2, 4] {
        let mut p = plant(it, false);
        let mut k = 0;
        group.bench_with_input(BenchmarkId::from_parameter(it), &it, |b, _| {
            b.iter(|| actuated_step(&mut p, &mut k))
        });
    }
    group.finish();
    c.final_summary();
}
