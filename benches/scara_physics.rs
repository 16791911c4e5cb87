//! SCARA accuracy per cost: every integration setting (physics dt, substeps, when torques are
//! refreshed, Rapier solver tuning) with its cost (6-DOF arm, actuated and torque-driven) and
//! the accuracy it buys (max joint error of the planar arm against the closed-form two-link
//! RK4 over 1 s). Speed is also given as a ratio to a baseline measured in the same run (the
//! closed-form RK4 two-link step), since absolute numbers on shared machines are noisy.
//! Writes `results/physics/scara_accuracy_per_cost.{csv,svg}`.
//!
//!   cargo bench --bench scara_physics
//!   cargo bench --bench scara_physics -- --table-only   (no criterion group)
//!   cargo bench --bench scara_physics -- --profile SECS (step the shipped default only)
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use std::fmt::Write as _;
use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, Throughput};
use plantbench::plant::Plant;
use plantbench::report::plots::{log_scatter, LogPanel, LogSeries};
use plantbench::scenario::robot::RobotDescription;
use plantbench::sim::{ArmOptions, ArmPlant, Drive, SolverTuning, TorqueRefresh};

#[path = "../tests/common/two_link.rs"]
mod two_link;

fn robot() -> RobotDescription {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/scara/scara.toml");
    match RobotDescription::load(&path) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    }
}

/// One integration setting.
#[derive(Clone, Debug)]
struct Setting {
    family: &'static str,
    dt_secs: f64,
    iterations: usize,
    refresh: TorqueRefresh,
    tuning: SolverTuning,
    note: &'static str,
}

impl Setting {
    /// Samples are 1 ms, or one physics step when that is longer.
    fn sample_secs(&self) -> f64 {
        self.dt_secs.max(1e-3)
    }

    fn options(&self) -> ArmOptions {
        ArmOptions {
            physics_dt_secs: self.dt_secs,
            sample_time_secs: self.sample_secs(),
            solver_iterations: self.iterations,
            torque_refresh: self.refresh,
            solver_tuning: self.tuning,
            ..ArmOptions::default()
        }
    }

    fn refresh_name(&self) -> &'static str {
        match self.refresh {
            TorqueRefresh::EverySubstep => "every_substep",
            TorqueRefresh::EveryPhysicsStep => "every_physics_step",
        }
    }

    fn label(&self) -> String {
        let r = match self.refresh {
            TorqueRefresh::EverySubstep => "steps",
            TorqueRefresh::EveryPhysicsStep => "iters",
        };
        let mut s = format!("dt {} ms x{} {r}", self.dt_secs * 1e3, self.iterations);
        if !self.note.is_empty() {
            s.push(' ');
            s.push_str(self.note);
        }
        s
    }
}

const PLANAR_LOCKED: [&str; 4] = ["joint3", "joint4", "joint5", "joint6"];

fn plant(options: ArmOptions) -> ArmPlant {
    match ArmPlant::new(robot(), options) {
        Ok(p) => p,
        Err(e) => panic!("{e}"),
    }
}

fn planar(s: &Setting) -> ArmPlant {
    plant(ArmOptions {
        drive: Drive::Torque,
        locked_joints: PLANAR_LOCKED.map(String::from).to_vec(),
        ..s.options()
    })
}

fn torques(t: f64) -> [f64; 2] {
    [0.4 * (3.0 * t).cos(), 0.15 * (5.0 * t).sin()]
}

/// Max joint error of the planar arm against RK4 (0.1 ms steps) over 1 s, torques held over
/// each sample.
fn accuracy(s: &Setting) -> f64 {
    let mut p = planar(s);
    let reference = two_link::TwoLink::from_model(&robot().model);
    let h = s.sample_secs();
    let fine = (h / 1e-4).round() as usize;
    let mut x = [0.0; 4];
    let mut worst: f64 = 0.0;
    for k in 0..(1.0 / h).round() as usize {
        let tau = torques(k as f64 * h);
        if let Err(e) = p.step(&[tau[0], tau[1], 0.0, 0.0, 0.0, 0.0]) {
            panic!("{e}");
        }
        for f in 0..fine {
            x = reference.rk4(x, (k * fine + f) as f64 * 1e-4, 1e-4, &|_| tau);
        }
        let (q, _) = p.joint_state();
        worst = worst.max((q[0] - x[0]).abs()).max((q[1] - x[1]).abs());
    }
    worst
}

/// Joint 1-2 positions of the 6-DOF actuated arm over 1 s of `actuated_step` inputs.
fn actuated_run(options: ArmOptions) -> Vec<[f64; 2]> {
    let n = (1.0 / options.sample_time_secs).round() as usize;
    let mut p = plant(options);
    let mut k = 0;
    (0..n)
        .map(|_| {
            actuated_step(&mut p, &mut k);
            let (q, _) = p.joint_state();
            [q[0], q[1]]
        })
        .collect()
}

/// The actuated run converged in the substep: 1/64 of the sample, torques every substep.
fn actuated_reference(sample_secs: f64) -> Vec<[f64; 2]> {
    actuated_run(ArmOptions {
        physics_dt_secs: sample_secs,
        sample_time_secs: sample_secs,
        solver_iterations: 64,
        torque_refresh: TorqueRefresh::EverySubstep,
        ..ArmOptions::default()
    })
}

/// Max joint 1-2 deviation of the actuated arm (motors, gears, friction) at `s` from the
/// converged run of the same sample time.
fn actuated_accuracy(s: &Setting, reference: &[[f64; 2]]) -> f64 {
    actuated_run(s.options())
        .iter()
        .zip(reference)
        .map(|(a, b)| (a[0] - b[0]).abs().max((a[1] - b[1]).abs()))
        .fold(0.0, f64::max)
}

/// CPU time this thread has run [s] (Linux schedstat, ns resolution), so that a machine
/// shared with other jobs charges us only for the time we were scheduled; wall time where
/// it is unavailable.
fn cpu_secs(wall: Instant) -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or_else(|| wall.elapsed().as_secs_f64(), |ns| ns * 1e-9)
}

/// Best of five calls per CPU second of `f`, each run for at least `min` of wall time.
fn rate(min: Duration, mut f: impl FnMut()) -> f64 {
    let epoch = Instant::now();
    (0..5)
        .map(|_| {
            let t = Instant::now();
            let c = cpu_secs(epoch);
            let mut n = 0usize;
            while t.elapsed() < min {
                for _ in 0..16 {
                    f();
                }
                n += 16;
            }
            n as f64 / (cpu_secs(epoch) - c)
        })
        .fold(0.0, f64::max)
}

/// Square-wave voltages on joints 1-2 (4 V, reversed every 200 samples), 0.1 V on the wrist.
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

/// The peer's torque pattern: +-0.5 N m on joints 1-2 (reversed every 200 samples), 0.01 on
/// the wrist, every joint free.
fn torque_step(p: &mut ArmPlant, k: &mut usize) {
    *k += 1;
    let v = if (*k / 200).is_multiple_of(2) {
        0.5
    } else {
        -0.5
    };
    if let Err(e) = p.step(black_box(&[v, -v, 0.0, 0.01, 0.0, 0.0])) {
        panic!("{e}");
    }
}

/// Cost [us per simulated ms] of the 6-DOF arm, actuated and torque-driven.
fn costs(s: &Setting, min: Duration) -> (f64, f64) {
    let per_ms = s.sample_secs() * 1e3;
    let mut full = plant(s.options());
    let mut k = 0;
    let actuated = rate(min, || actuated_step(&mut full, &mut k));
    let mut free = plant(ArmOptions {
        drive: Drive::Torque,
        ..s.options()
    });
    let mut k = 0;
    let torque = rate(min, || torque_step(&mut free, &mut k));
    (1e6 / actuated / per_ms, 1e6 / torque / per_ms)
}

fn settings() -> Vec<Setting> {
    let base = Setting {
        family: "",
        dt_secs: 1e-3,
        iterations: 1,
        refresh: TorqueRefresh::EverySubstep,
        tuning: SolverTuning::default(),
        note: "",
    };
    let mut out = Vec::new();
    for (family, refresh) in [
        ("rapier_iterations", TorqueRefresh::EveryPhysicsStep),
        ("rapier_steps", TorqueRefresh::EverySubstep),
    ] {
        for dt in [2e-3, 1e-3, 0.5e-3, 0.25e-3] {
            for iterations in [1, 2, 4, 8] {
                out.push(Setting {
                    family,
                    dt_secs: dt,
                    iterations,
                    refresh,
                    ..base.clone()
                });
            }
        }
    }
    let tuned = |note, tuning| Setting {
        family: "solver_tuning",
        tuning,
        note,
        ..base.clone()
    };
    let d = SolverTuning::default();
    out.extend([
        tuned(
            "pgs 2",
            SolverTuning {
                internal_pgs_iterations: 2,
                ..d
            },
        ),
        tuned(
            "stab 0",
            SolverTuning {
                internal_stabilization_iterations: 0,
                ..d
            },
        ),
        tuned(
            "stab 2",
            SolverTuning {
                internal_stabilization_iterations: 2,
                ..d
            },
        ),
        tuned(
            "warmstart 0",
            SolverTuning {
                warmstart_coefficient: 0.0,
                ..d
            },
        ),
    ]);
    out
}

struct Row {
    setting: Setting,
    actuated_us: f64,
    torque_us: f64,
    error_rad: f64,
    actuated_error_rad: f64,
}

fn write_results(rows: &[Row], baseline_us: f64) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("results/physics");
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("{}: {e}", dir.display());
    }
    let mut csv = String::from(
        "family,torque_refresh,physics_dt_ms,substeps,pgs_iterations,stabilization_iterations,\
         warmstart_coefficient,substep_us,cost_actuated_us_per_ms,cost_torque_us_per_ms,\
         ratio_actuated_to_baseline,ratio_torque_to_baseline,planar_max_error_rad,\
         actuated_max_deviation_rad\n",
    );
    for r in rows {
        let s = &r.setting;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{:.2},{:.3},{:.3},{:.5},{:.5},{:.4e},{:.4e}",
            s.family,
            s.refresh_name(),
            s.dt_secs * 1e3,
            s.iterations,
            s.tuning.internal_pgs_iterations,
            s.tuning.internal_stabilization_iterations,
            s.tuning.warmstart_coefficient,
            s.dt_secs * 1e6 / s.iterations as f64,
            r.actuated_us,
            r.torque_us,
            baseline_us / r.actuated_us,
            baseline_us / r.torque_us,
            r.error_rad,
            r.actuated_error_rad,
        );
    }
    let panel = |title: &str, cost: fn(&Row) -> f64, error: fn(&Row) -> f64, what: &str| {
        let mut series = Vec::new();
        for (i, (family, name)) in [
            (
                "rapier_iterations",
                "torques per physics step (Rapier iterations)",
            ),
            ("rapier_steps", "torques every substep (Rapier steps)"),
            ("solver_tuning", "solver tuning at dt 1 ms x1"),
        ]
        .into_iter()
        .enumerate()
        {
            let mut family_rows: Vec<&Row> =
                rows.iter().filter(|r| r.setting.family == family).collect();
            family_rows.sort_by(|a, b| cost(a).total_cmp(&cost(b)));
            series.push(LogSeries {
                label: name.into(),
                colour: i,
                points: family_rows
                    .iter()
                    .map(|r| (cost(r), error(r), String::new()))
                    .collect(),
                joined: false,
            });
            if family == "solver_tuning" {
                continue;
            }
            // The cheapest setting for each error reached: the family's front, labelled.
            let mut best = f64::INFINITY;
            let front = family_rows
                .iter()
                .filter(|r| {
                    let keep = error(r) < best;
                    best = best.min(error(r));
                    keep
                })
                .map(|r| {
                    let s = &r.setting;
                    (
                        cost(r),
                        error(r),
                        format!("{}x{}", s.dt_secs * 1e3, s.iterations),
                    )
                })
                .collect();
            series.push(LogSeries {
                label: String::new(),
                colour: i,
                points: front,
                joined: true,
            });
        }
        LogPanel {
            title: title.into(),
            x_label: format!("cost (CPU us per simulated ms, {what})"),
            y_label: "max joint 1-2 error (rad)".into(),
            series,
        }
    };
    let svg = match log_scatter(
        "SCARA accuracy per cost",
        &[
            panel(
                "torque drive vs closed-form RK4 (labels: dt ms x substeps)",
                |r| r.torque_us,
                |r| r.error_rad,
                "6-DOF torque drive",
            ),
            panel(
                "motors and friction vs the converged run",
                |r| r.actuated_us,
                |r| r.actuated_error_rad,
                "6-DOF actuated",
            ),
        ],
    ) {
        Ok(s) => s,
        Err(e) => panic!("{e}"),
    };
    for (name, text) in [
        ("scara_accuracy_per_cost.csv", csv),
        ("scara_accuracy_per_cost.svg", svg),
    ] {
        if let Err(e) = std::fs::write(dir.join(name), text) {
            panic!("{name}: {e}");
        }
    }
}

fn table() {
    let reference = two_link::TwoLink::from_model(&robot().model);
    let mut x = [0.0; 4];
    let baseline = rate(Duration::from_millis(20), || {
        x = reference.rk4(black_box(x), 0.0, 1e-3, &|_| [0.1, 0.05]);
    });
    let baseline_us = 1e6 / baseline;
    println!("baseline: closed-form two-link RK4 step {baseline:.0} steps/s ({baseline_us:.4} us)");
    println!(
        "{:<44} {:>9} {:>9} {:>9} {:>9} {:>9} {:>10} {:>10}",
        "setting (family)",
        "act st/s",
        "act us/ms",
        "trq st/s",
        "trq us/ms",
        "trq ratio",
        "err (rad)",
        "act dev"
    );
    let references = [1e-3, 2e-3].map(|h| (h, actuated_reference(h)));
    let mut rows = Vec::new();
    for s in settings() {
        let (actuated_us, torque_us) = costs(&s, Duration::from_millis(40));
        let error_rad = accuracy(&s);
        let reference = references
            .iter()
            .find(|r| r.0 == s.sample_secs())
            .map_or(&[][..], |r| &r.1[..]);
        let actuated_error_rad = actuated_accuracy(&s, reference);
        println!(
            "{:<44} {:>8.1}k {:>9.2} {:>8.1}k {:>9.2} {:>9.5} {:>10.3e} {:>10.3e}",
            format!("{} ({})", s.label(), s.family),
            1e3 / actuated_us,
            actuated_us,
            1e3 / torque_us,
            torque_us,
            baseline_us / torque_us,
            error_rad,
            actuated_error_rad
        );
        rows.push(Row {
            setting: s,
            actuated_us,
            torque_us,
            error_rad,
            actuated_error_rad,
        });
    }
    write_results(&rows, baseline_us);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--profile") {
        let secs: f64 = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(10.0);
        let mut p = plant(ArmOptions {
            sample_time_secs: 1e-3,
            ..ArmOptions::default()
        });
        let mut k = 0;
        let t = Instant::now();
        let c = cpu_secs(t);
        while t.elapsed().as_secs_f64() < secs {
            actuated_step(&mut p, &mut k);
        }
        let cpu = cpu_secs(t) - c;
        println!(
            "{:.0} steps per CPU second ({k} steps, {cpu:.3} s)",
            k as f64 / cpu
        );
        return;
    }
    table();
    if args.iter().any(|a| a == "--table-only") {
        return;
    }

    let mut c = Criterion::default().configure_from_args();
    let mut group = c.benchmark_group("scara_6dof_step_dt_1ms");
    group.throughput(Throughput::Elements(1));
    for it in [1usize, 2, 4] {
        let mut p = plant(ArmOptions {
            sample_time_secs: 1e-3,
            solver_iterations: it,
            ..ArmOptions::default()
        });
        let mut k = 0;
        group.bench_with_input(BenchmarkId::from_parameter(it), &it, |b, _| {
            b.iter(|| actuated_step(&mut p, &mut k))
        });
    }
    group.finish();
    c.final_summary();
}
