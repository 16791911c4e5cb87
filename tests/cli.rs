//! The binary on bad input: every case exits non-zero with a clear message, never a panic,
//! and never damages results already written.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::Path;
use std::process::{Command, Output};

fn plantbench(args: &[&str], cwd: &Path) -> Output {
    // The temporary scenarios name the project's robots: allow them (the project is not an
    // ancestor of the temporary folder the binary runs in).
    let root = common::root().to_string_lossy().into_owned();
    let allow: &[&str] = match args.first() {
        Some(&("run" | "check" | "sweep")) => &["--allow-path", &root],
        _ => &[],
    };
    Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(args)
        .args(allow)
        .current_dir(cwd)
        .output()
        .expect("binary runs")
}

/// Run and expect a clean failure whose stderr contains every `needle`.
fn fails_with(args: &[&str], cwd: &Path, needles: &[&str]) -> String {
    let out = plantbench(args, cwd);
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(
        out.status.code(),
        Some(1),
        "expected exit 1 for {args:?}; stderr:\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "panic on {args:?}:\n{stderr}");
    for n in needles {
        assert!(
            stderr.contains(n),
            "stderr for {args:?} lacks `{n}`:\n{stderr}"
        );
    }
    stderr
}

const ROBOT: &str = "robot = \"ROBOT\"\n";

/// A small valid scenario; `extra` is appended to the experiment, `sim` replaces the simulation table.
fn scenario(dir: &Path, name: &str, sim: &str, experiment: &str) -> String {
    let robot = common::root().join("robots/scara/scara.toml");
    let text = format!(
        "name = \"{name}\"\nseed = 1\n{}\n[simulation]\n{sim}\n\n[[experiments]]\nname = \"e\"\nduration_secs = 0.2\n{experiment}\n",
        ROBOT.replace("ROBOT", &robot.to_string_lossy())
    );
    common::write(dir, &format!("{name}.toml"), &text)
        .to_string_lossy()
        .into_owned()
}

const SIM: &str = "physics_dt_secs = 0.001\nsample_time_secs = 0.01";
const V1_STEP: &str = "[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"step\", at_secs = 0.05, to = 3.0 }";

#[test]
fn valid_scenario_checks_and_runs() {
    let dir = common::tempdir();
    let s = scenario(dir.path(), "ok", SIM, V1_STEP);
    let out = plantbench(&["check", &s], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("v1 <- step"));
    let out = plantbench(&["run", &s, "--no-rrd"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(dir.path().join("results/ok/e.csv").is_file());
}

#[test]
fn malformed_toml_names_file_and_line() {
    let dir = common::tempdir();
    let p = common::write(dir.path(), "bad.toml", "name = \"x\"\nseed = = 3\n");
    fails_with(
        &["check", &p.to_string_lossy()],
        dir.path(),
        &["bad.toml", "line 2"],
    );
}

#[test]
fn unknown_key_names_the_key_and_line() {
    let dir = common::tempdir();
    let s = scenario(
        dir.path(),
        "unknown",
        &format!("{SIM}\nphysics_dt = 0.002"),
        V1_STEP,
    );
    fails_with(
        &["check", &s],
        dir.path(),
        &["unknown.toml", "unknown field `physics_dt`", "line 8"],
    );
}

#[test]
fn unknown_signal_kind_lists_the_expected_ones() {
    let dir = common::tempdir();
    let s = scenario(
        dir.path(),
        "kind",
        SIM,
        "[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"sawtooth\" }",
    );
    fails_with(
        &["check", &s],
        dir.path(),
        &["kind.toml", "sawtooth", "rbs"],
    );
}

#[test]
fn missing_files_are_named() {
    let dir = common::tempdir();
    fails_with(
        &["check", "nope.toml"],
        dir.path(),
        &["nope.toml", "reading"],
    );
    let p = common::write(
        dir.path(),
        "norobot.toml",
        &format!("name = \"n\"\nrobot = \"missing/robot.toml\"\n[simulation]\n{SIM}\n[[experiments]]\nname = \"e\"\nduration_secs = 1\n"),
    );
    fails_with(
        &["check", &p.to_string_lossy()],
        dir.path(),
        &["norobot.toml", "robot", "does not exist"],
    );
}

#[test]
fn broken_urdf_is_reported_with_its_path() {
    let dir = common::tempdir();
    let sidecar =
        std::fs::read_to_string(common::root().join("robots/scara/scara.toml")).expect("sidecar");
    common::write(dir.path(), "scara.toml", &sidecar);
    common::write(
        dir.path(),
        "scara.urdf",
        "<robot name=\"scara\"><link name=\"a\"><inertial><mass value=\"1\"/></link></robot>",
    );
    let p = common::write(
        dir.path(),
        "s.toml",
        &format!("name = \"u\"\nrobot = \"scara.toml\"\n[simulation]\n{SIM}\n[[experiments]]\nname = \"e\"\nduration_secs = 1\n"),
    );
    fails_with(
        &["check", &p.to_string_lossy()],
        dir.path(),
        &["scara.urdf", "URDF"],
    );
}

#[test]
fn nan_parameter_is_rejected_with_key_and_line() {
    let dir = common::tempdir();
    let s = scenario(
        dir.path(),
        "nan",
        "physics_dt_secs = nan\nsample_time_secs = 0.01",
        V1_STEP,
    );
    fails_with(
        &["check", &s],
        dir.path(),
        &[
            "nan.toml:6:19",
            "simulation.physics_dt_secs",
            "not a finite number",
        ],
    );
    let s = scenario(dir.path(), "nan2", SIM, "[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"rbs\", low = -1.0, high = inf, switch_probability = 0.1 }");
    fails_with(
        &["check", &s],
        dir.path(),
        &[
            "experiments[0].channels[0].signal.high",
            "not a finite number",
        ],
    );
}

#[test]
fn inconsistent_values_are_explained() {
    let dir = common::tempdir();
    let s = scenario(
        dir.path(),
        "ratio",
        "physics_dt_secs = 0.003\nsample_time_secs = 0.01",
        V1_STEP,
    );
    fails_with(
        &["check", &s],
        dir.path(),
        &["simulation.sample_time_secs", "whole multiple"],
    );
    let s = scenario(
        dir.path(),
        "chan",
        SIM,
        "[[experiments.channels]]\ninput = \"v9\"\nsignal = { kind = \"constant\", value = 1.0 }",
    );
    fails_with(
        &["check", &s],
        dir.path(),
        &["experiments[0].channels[0].input", "v9", "inputs are"],
    );
    let s = scenario(dir.path(), "deg", SIM, "[[experiments.channels]]\ninput = \"v1\"\nunit = \"deg\"\nsignal = { kind = \"constant\", value = 1.0 }");
    fails_with(
        &["check", &s],
        dir.path(),
        &["channels[0].unit", "angle channels"],
    );
    let s = scenario(dir.path(), "pid", SIM, "[[experiments.channels]]\ninput = \"v1\"\ntrack = \"q1\"\nsignal = { kind = \"constant\", value = 1.0 }");
    fails_with(&["check", &s], dir.path(), &["channels[0].track", "pid"]);
}

#[test]
fn diverging_simulation_fails_cleanly_and_keeps_earlier_results() {
    let dir = common::tempdir();
    let good = scenario(dir.path(), "div", SIM, V1_STEP);
    assert!(plantbench(&["run", &good, "--no-rrd"], dir.path())
        .status
        .success());
    let before = std::fs::read(dir.path().join("results/div/summary.json")).expect("summary");
    let bad = scenario(
        dir.path(),
        "div",
        &format!("{SIM}\ndrive = \"torque\""),
        "[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"constant\", value = 1e12 }",
    );
    fails_with(
        &["run", &bad],
        dir.path(),
        &["diverged", "joint1", "physics_dt_secs", "div.failed"],
    );
    let after = std::fs::read(dir.path().join("results/div/summary.json")).expect("summary kept");
    assert_eq!(
        before, after,
        "a failed run must not touch the last good results"
    );
    let failed_rrd = dir.path().join("results/div.failed/div.rrd");
    let bytes = std::fs::read(&failed_rrd).expect("the partial recording is kept for diagnosis");
    use re_log_encoding::Decodable as _;
    let footer = &bytes[bytes.len() - re_log_encoding::StreamFooter::ENCODED_SIZE_BYTES..];
    assert!(
        re_log_encoding::StreamFooter::from_rrd_bytes(footer).is_ok(),
        "the failed run's recording is complete"
    );
}

#[test]
fn schema_list_and_help_work() {
    let root = common::root();
    let out = plantbench(&["schema"], &root);
    assert!(out.status.success());
    let schema: serde_json::Value = serde_json::from_slice(&out.stdout).expect("schema is JSON");
    assert_eq!(
        schema["additionalProperties"],
        serde_json::Value::Bool(false)
    );
    assert!(schema["properties"]["experiments"].is_object());
    let out = plantbench(&["list"], &root);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success()
            && stdout.contains("scara_quickstart.toml")
            && stdout.contains("robots/scara/scara.toml"),
        "{stdout}"
    );
    assert!(!stdout.contains("invalid"), "{stdout}");
    for sub in ["run", "check", "list", "schema"] {
        assert!(plantbench(&[sub, "--help"], &root).status.success());
    }
}

#[test]
fn a_broken_data_file_is_named_with_line_and_column() {
    let dir = common::tempdir();
    common::write(dir.path(), "data.csv", "u,y\n1.0,2.0\n1.5,abc\n");
    let p = common::write(
        dir.path(),
        "d.toml",
        "name = \"d\"\n[[datasets]]\nname = \"m\"\nfile = \"data.csv\"\ninputs = [\"u\"]\noutputs = [\"y\"]\nsample_time_secs = 0.1\n",
    );
    fails_with(
        &["check", &p.to_string_lossy()],
        dir.path(),
        &["data.csv:3:2", "`y`", "abc", "not a number"],
    );
    common::write(dir.path(), "data.csv", "u,y\n1.0,2.0\n1.5,2.5\n");
    let out = plantbench(&["run", &p.to_string_lossy(), "--no-rrd"], dir.path());
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // Measured data is summarised, not copied into the results.
    assert!(!dir.path().join("results/d/m.csv").exists());
    let summary =
        std::fs::read_to_string(dir.path().join("results/d/summary.json")).expect("summary");
    assert!(
        summary.contains("\"source\": \"file data.csv\"") && summary.contains("\"samples\": 2"),
        "{summary}"
    );
}

#[test]
fn connecting_to_a_missing_viewer_fails_fast() {
    let dir = common::tempdir();
    let s = scenario(dir.path(), "conn", SIM, V1_STEP);
    // Port 9 (discard) has no Rerun viewer on it.
    let started = std::time::Instant::now();
    fails_with(
        &["run", &s, "--connect", "rerun+http://127.0.0.1:9/proxy"],
        dir.path(),
        &["no Rerun viewer", "--rrd"],
    );
    assert!(started.elapsed().as_secs() < 30);
}
