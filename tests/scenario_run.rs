//! Scenarios end to end: closed-loop step, the recording decoded back, determinism.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::data::Role;
use plantbench::record::Sink;
use plantbench::run::Scenario;
use plantbench::run::{run_experiment, run_scenario, RunOptions};

fn quickstart() -> Scenario {
    Scenario::load(&common::root().join("scenarios/scara_quickstart.toml"))
        .expect("quickstart loads")
}

#[test]
fn closed_loop_step_settles_within_two_degrees() {
    let s = quickstart();
    let e = s
        .experiments
        .iter()
        .find(|e| e.name == "step_50deg")
        .expect("step experiment");
    let mut plant = s.build_plant(e).expect("plant");
    let ds = run_experiment(plant.as_mut(), e, s.file.seed, |_, _| Ok(())).expect("runs");
    for (out, target) in [("q1", 50.0f64), ("q2", -50.0)] {
        let y = &ds.get(out, Role::Output).expect("output").values;
        let r = &ds.get(out, Role::Reference).expect("reference").values;
        assert!(
            (r[r.len() - 1] - target.to_radians()).abs() < 1e-12,
            "reference converted from degrees"
        );
        let last_second = &y[y.len() - 100..];
        let worst = last_second
            .iter()
            .map(|v| (v - target.to_radians()).abs())
            .fold(0.0, f64::max);
        println!(
            "{out}: worst error over the last second {:.3} deg",
            worst.to_degrees()
        );
        assert!(
            worst.to_degrees() < 2.0,
            "{out} not settled within 2 deg: {:.3}",
            worst.to_degrees()
        );
    }
    // The recorded inputs are the PID's saturated actuation, not the reference.
    let v1 = &ds.get("v1", Role::Input).expect("v1").values;
    assert!(v1.iter().all(|v| v.abs() <= 12.0) && v1.iter().any(|v| v.abs() > 11.9));
}

#[test]
fn recording_holds_the_expected_entities_and_samples() {
    let s = quickstart();
    let out = common::tempdir();
    let outcome = run_scenario(
        &s,
        &RunOptions {
            out_dir: out.path().to_path_buf(),
            sink: None,
            progress: false,
        },
    )
    .expect("runs");
    let rrd = outcome.recording.expect("a recording");
    assert_eq!(
        rrd,
        out.path().join("scara_quickstart/scara_quickstart.rrd")
    );
    let bytes = std::fs::read(&rrd).expect("rrd exists");
    use re_log_encoding::Decodable as _;
    let footer = &bytes[bytes.len() - re_log_encoding::StreamFooter::ENCODED_SIZE_BYTES..];
    assert!(
        re_log_encoding::StreamFooter::from_rrd_bytes(footer).is_ok(),
        "the file has its footer"
    );

    let (rows, timelines) = common::recording_rows(&bytes);
    let total: usize = s.experiments.iter().map(|e| e.samples).sum();
    let n = |p: &str| rows.get(p).copied().unwrap_or(0);
    // One static row for the shapes plus one transform per sample.
    assert_eq!(n("/world/scara/link1"), total + 1, "rows: {rows:#?}");
    assert_eq!(n("/world/scara/link6"), total + 1);
    assert_eq!(n("/world/scara/base_link"), total + 1);
    for e in &s.experiments {
        // Series name (static) plus one scalar per sample.
        assert_eq!(n(&format!("/outputs/{}/q1", e.name)), e.samples + 1);
        assert_eq!(n(&format!("/inputs/{}/v1", e.name)), e.samples + 1);
    }
    assert_eq!(n("/references/step_50deg/q1"), 401);
    assert_eq!(n("/scenario"), 1);
    assert!(timelines.contains("sim_time"));
    assert!(
        !timelines.contains("log_time"),
        "no wall-clock timeline: {timelines:?}"
    );
    assert!(out.path().join("scara_quickstart/summary.json").is_file());
    assert!(out.path().join("scara_quickstart/report.md").is_file());
}

#[test]
fn tendon_recording_draws_disks_tendons_and_the_pcc_arc() {
    let s = Scenario::load(&common::root().join("scenarios/tendon1_aprbs.toml")).expect("loads");
    let out = common::tempdir();
    let outcome = run_scenario(
        &s,
        &RunOptions {
            out_dir: out.path().to_path_buf(),
            sink: None,
            progress: false,
        },
    )
    .expect("runs");
    let bytes = std::fs::read(outcome.recording.expect("recording")).expect("rrd");
    let (rows, _) = common::recording_rows(&bytes);
    // The scene is drawn every sample of every experiment; series are per experiment.
    let n: usize = s.experiments.iter().map(|e| e.samples).sum();
    let get = |p: &str| rows.get(p).copied().unwrap_or(0);
    for p in [
        "/world/tendon1/tendon1",
        "/world/tendon1/tendon2",
        "/world/tendon1/tendon3",
        "/world/tendon1/pcc_arc",
        "/world/tendon1/springs",
    ] {
        assert_eq!(get(p), n, "{p}: {rows:#?}");
    }
    // The tip link carries its disk (static) and a pose per sample.
    assert_eq!(get("/world/tendon1/link4"), n + 1);
    for e in &s.experiments {
        for c in ["theta", "phi", "tension1"] {
            assert_eq!(get(&format!("/outputs/{}/{c}", e.name)), e.samples + 1);
        }
        assert_eq!(get(&format!("/inputs/{}/l1", e.name)), e.samples + 1);
    }
}

#[test]
fn same_seed_gives_byte_identical_results() {
    let s = quickstart();
    let run = || {
        let out = common::tempdir();
        run_scenario(
            &s,
            &RunOptions {
                out_dir: out.path().to_path_buf(),
                sink: Some(Sink::None),
                progress: false,
            },
        )
        .expect("runs");
        out
    };
    let (a, b) = (run(), run());
    for f in [
        "summary.json",
        "rbs_open_loop.csv",
        "step_50deg.csv",
        "cubic_tracking.csv",
        "cubic_tracking.json",
    ] {
        let fa = std::fs::read(a.path().join("scara_quickstart").join(f)).expect("file a");
        let fb = std::fs::read(b.path().join("scara_quickstart").join(f)).expect("file b");
        assert!(fa == fb, "{f} differs between runs");
    }
    let csv =
        std::fs::read_to_string(a.path().join("scara_quickstart/step_50deg.csv")).expect("csv");
    let header = csv.lines().next().expect("header");
    assert_eq!(header, "t [s],v1 [V],v2 [V],v3 [V],s4 [rad],s5 [rad],s6 [rad],q1 [rad],q2 [rad],q3 [m],q4 [rad],q5 [rad],q6 [rad],q1_ref [rad],q2_ref [rad]");
    assert_eq!(csv.lines().count(), 401);
}

/// Every file below `dir` (recordings left out), by path relative to it, with its bytes.
fn result_files(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut out = std::collections::BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).expect("read_dir") {
            let path = entry.expect("entry").path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_none_or(|x| x != "rrd") {
                let rel = path.strip_prefix(dir).expect("below").display().to_string();
                out.insert(rel, std::fs::read(&path).expect("read"));
            }
        }
    }
    out
}

/// Without a recording the experiments run in parallel; with one they run in order (the
/// recording logs poses sample by sample). Both must write the same files byte for byte.
#[test]
fn parallel_experiments_equal_serial_ones_byte_for_byte() {
    let s =
        Scenario::load(&common::root().join("scenarios/scara_identification.toml")).expect("loads");
    assert!(
        s.experiments.len() >= 4,
        "several experiments to run at once"
    );
    let run = |sink: Sink, out: &std::path::Path| {
        run_scenario(
            &s,
            &RunOptions {
                out_dir: out.to_path_buf(),
                sink: Some(sink),
                progress: false,
            },
        )
        .expect("runs")
        .results_dir
    };
    let (a, b) = (common::tempdir(), common::tempdir());
    let parallel = result_files(&run(Sink::None, a.path()));
    let serial = result_files(&run(Sink::File(b.path().join("x.rrd")), b.path()));
    assert!(parallel.len() > 20, "{} files", parallel.len());
    assert_eq!(
        parallel.keys().collect::<Vec<_>>(),
        serial.keys().collect::<Vec<_>>()
    );
    for (name, bytes) in &parallel {
        assert!(
            bytes == &serial[name],
            "{name} differs between parallel and serial runs"
        );
    }
}
