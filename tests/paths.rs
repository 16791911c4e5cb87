//! Path confinement: a scenario reads only files inside its project, its own folder and the
//! folders allowed with `--allow-path` / `PLANTBENCH_ALLOW_PATH`, judged on the resolved
//! path (absolute, `..`, symlinks), with errors naming the key, the resolved path and the
//! rule; and errors about a file's content quote at most the offending cell.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use plantbench::run::Scenario;
use plantbench::scenario::sweep::{KeyPath, Overrides};

/// A project (with its `Cargo.toml`) holding `scenarios/`, beside an `outside/` folder with
/// a dataset in it.
struct Tree {
    _dir: tempfile::TempDir,
    project: PathBuf,
    outside: PathBuf,
}

const DATA: &str = "u,y\n0,0\n1,0.5\n0,0.75\n1,0.8\n0,0.9\n1,0.95\n";

fn tree() -> Tree {
    let dir = common::tempdir();
    let project = dir.path().join("project");
    let outside = dir.path().join("outside");
    std::fs::create_dir_all(project.join("scenarios")).expect("mkdir");
    std::fs::create_dir_all(&outside).expect("mkdir");
    std::fs::write(project.join("Cargo.toml"), "[package]\nname = \"x\"\n").expect("write");
    std::fs::write(outside.join("data.csv"), DATA).expect("write");
    std::fs::write(project.join("data.csv"), DATA).expect("write");
    Tree {
        _dir: dir,
        project,
        outside,
    }
}

fn scenario_reading(t: &Tree, file: &str) -> PathBuf {
    let text = format!(
        "name = \"s\"\n\n[[datasets]]\nname = \"d\"\nfile = \"{file}\"\ninputs = [\"u\"]\n\
         outputs = [\"y\"]\nsample_time_secs = 0.1\n"
    );
    common::write(&t.project.join("scenarios"), "s.toml", &text)
}

fn refused(path: &Path, allowed: &[PathBuf], key: &str, resolved: &Path) -> String {
    let err = Scenario::load_with_access(path, &Overrides::default(), &Default::default(), allowed)
        .expect_err("a file outside the allowed folders is refused");
    let msg = err.to_string();
    assert!(msg.contains(&format!("key `{key}`")), "{msg}");
    let shown = resolved
        .canonicalize()
        .unwrap_or_else(|_| resolved.to_path_buf());
    assert!(msg.contains(&shown.display().to_string()), "{msg}");
    assert!(msg.contains("--allow-path"), "the rule is named: {msg}");
    msg
}

#[test]
fn absolute_dotdot_and_symlinked_paths_out_of_the_tree_are_refused() {
    let t = tree();
    let data = t.outside.join("data.csv");
    // Absolute.
    let s = scenario_reading(&t, &data.display().to_string());
    let msg = refused(&s, &[], "datasets[0].file", &data);
    assert!(
        !msg.contains("0.75"),
        "nothing of the file is quoted: {msg}"
    );
    // `..` out of the project.
    let s = scenario_reading(&t, "../../outside/data.csv");
    refused(&s, &[], "datasets[0].file", &data);
    // A symlink inside the project pointing out of it.
    #[cfg(unix)]
    {
        std::os::unix::fs::symlink(&data, t.project.join("link.csv")).expect("symlink");
        let s = scenario_reading(&t, "../link.csv");
        refused(&s, &[], "datasets[0].file", &data);
    }
    // Inside the project: fine, through `..` too.
    let s = scenario_reading(&t, "../data.csv");
    Scenario::load(&s).expect("a file of the project loads");
}

#[test]
fn the_same_paths_pass_when_allowed() {
    let t = tree();
    let s = scenario_reading(&t, "../../outside/data.csv");
    let loaded = Scenario::load_with_access(
        &s,
        &Overrides::default(),
        &Default::default(),
        std::slice::from_ref(&t.outside),
    )
    .expect("an allowed folder is read");
    assert_eq!(loaded.datasets[0].len(), 6);
    // The command line: refused, then allowed with --allow-path.
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_plantbench"))
            .arg("check")
            .arg(&s)
            .args(extra)
            .output()
            .expect("runs")
    };
    let out = run(&[]);
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("datasets[0].file") && stderr.contains("--allow-path"),
        "{stderr}"
    );
    let outside = t.outside.display().to_string();
    let out = run(&["--allow-path", &outside]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn a_sweep_override_cannot_escape() {
    let t = tree();
    let s = scenario_reading(&t, "../data.csv");
    let outside = t.outside.join("data.csv");
    let path = KeyPath::parse("datasets[0].file").expect("a key path");
    let overrides = Overrides {
        entries: vec![(path, serde_json::json!(outside.display().to_string()))],
    };
    let err = Scenario::load_with(&s, &overrides).expect_err("the override is confined too");
    assert!(err.to_string().contains("datasets[0].file"), "{err}");
}

#[test]
fn a_robot_file_and_its_urdf_are_confined() {
    let t = tree();
    let robot = common::root().join("robots/scara/scara.toml");
    // The shipped SCARA lies outside this project: refused, then allowed.
    let text = format!(
        "name = \"s\"\nrobot = {:?}\n\n[[experiments]]\nname = \"e\"\nduration_secs = 0.1\n",
        robot.display().to_string()
    );
    let s = common::write(&t.project.join("scenarios"), "arm.toml", &text);
    refused(&s, &[], "robot", &robot);
    let robots = common::root().join("robots");
    Scenario::load_with_access(
        &s,
        &Overrides::default(),
        &Default::default(),
        std::slice::from_ref(&robots),
    )
    .expect("allowed");
    // A sidecar inside the project whose URDF lies outside it.
    let sidecar = std::fs::read_to_string(&robot).expect("reads");
    let urdf = robots.join("scara/scara.urdf");
    let sidecar = sidecar.replace(
        "urdf = \"scara.urdf\"",
        &format!("urdf = {:?}", urdf.display().to_string()),
    );
    assert!(
        sidecar.contains(&urdf.display().to_string()),
        "the fixture names the URDF"
    );
    common::write(&t.project, "arm.toml", &sidecar);
    let text = "name = \"s\"\nrobot = \"../arm.toml\"\n\n[[experiments]]\nname = \"e\"\nduration_secs = 0.1\n";
    let s = common::write(&t.project.join("scenarios"), "arm2.toml", text);
    let err = Scenario::load(&s).expect_err("the URDF is outside");
    let msg = err.to_string();
    assert!(
        msg.contains("key `urdf`") && msg.contains("--allow-path"),
        "{msg}"
    );
}

#[test]
fn toml_errors_quote_the_cell_not_the_line() {
    let t = tree();
    let line = "seed = 3 secret-words-of-a-file-that-should-never-be-printed-whole";
    let s = common::write(
        &t.project.join("scenarios"),
        "bad.toml",
        &format!("name = \"s\"\n{line}\n"),
    );
    let err = Scenario::load(&s).expect_err("bad TOML");
    let msg = err.to_string();
    assert!(msg.contains("line 2"), "{msg}");
    assert!(!msg.contains(line), "the whole line is not quoted: {msg}");
    assert!(!msg.contains('\n'), "one line: {msg:?}");
}
