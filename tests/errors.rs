//! Errors keep their causes as `source` and say each once: a missing scenario, robot file,
//! URDF or data file names the file and the OS error exactly once, through the library's
//! report and the binary's message.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::error::Error as _;
use std::path::Path;
use std::process::Command;

use plantbench::error::Error;
use plantbench::run::Scenario;

const NOT_FOUND: &str = "No such file";

/// The error of loading `scenario`, its report and the binary's `check` message each say
/// the OS error once and name `names`; the error's chain holds the OS error itself.
fn missing(scenario: &Path, names: &[&str]) {
    let err = Scenario::load(scenario).expect_err("a missing file fails the load");
    let report = err.report();
    println!("{report}");
    assert_eq!(report.matches(NOT_FOUND).count(), 1, "{report}");
    assert_eq!(err.to_string().matches(NOT_FOUND).count(), 0, "{err}");
    for n in names {
        assert!(report.contains(n), "{report} lacks {n}");
    }
    let mut cause = err.source();
    let mut os = None;
    while let Some(c) = cause {
        os = os.or(c.downcast_ref::<std::io::Error>());
        cause = c.source();
    }
    assert_eq!(
        os.map(std::io::Error::kind),
        Some(std::io::ErrorKind::NotFound),
        "{err:?}"
    );
    let out = Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(["check", &scenario.to_string_lossy()])
        .output()
        .expect("binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert_eq!(stderr.matches(NOT_FOUND).count(), 1, "{stderr}");
    for n in names {
        assert!(stderr.contains(n), "{stderr} lacks {n}");
    }
}

#[test]
fn a_missing_scenario_says_the_os_error_once() {
    let dir = common::tempdir();
    missing(&dir.path().join("nope.toml"), &["nope.toml", "reading"]);
}

#[test]
fn a_missing_robot_file_says_the_os_error_once() {
    let dir = common::tempdir();
    let p = common::write(
        dir.path(),
        "norobot.toml",
        "name = \"n\"\nrobot = \"missing/robot.toml\"\n[[experiments]]\nname = \"e\"\nduration_secs = 1\n",
    );
    missing(
        &p,
        &[
            "norobot.toml",
            "key `robot`",
            "missing/robot.toml",
            "does not exist",
        ],
    );
}

#[test]
fn a_missing_urdf_says_the_os_error_once() {
    let dir = common::tempdir();
    let sidecar =
        std::fs::read_to_string(common::root().join("robots/scara/scara.toml")).expect("sidecar");
    let sidecar: String = sidecar
        .lines()
        .map(|l| {
            if l.starts_with("urdf") {
                "urdf = \"gone.urdf\"".to_string()
            } else {
                l.to_string()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    common::write(dir.path(), "arm.toml", &sidecar);
    let p = common::write(
        dir.path(),
        "nourdf.toml",
        "name = \"n\"\nrobot = \"arm.toml\"\n[[experiments]]\nname = \"e\"\nduration_secs = 1\n",
    );
    missing(&p, &["arm.toml", "key `urdf`", "gone.urdf"]);
}

#[test]
fn a_missing_data_file_says_the_os_error_once() {
    let dir = common::tempdir();
    let p = common::write(
        dir.path(),
        "nodata.toml",
        "name = \"d\"\n[[datasets]]\nname = \"x\"\nfile = \"gone.csv\"\ninputs = [\"u\"]\noutputs = [\"y\"]\nsample_time_secs = 0.1\n",
    );
    missing(&p, &["gone.csv"]);
}

#[test]
fn wrapped_errors_print_their_cause_once() {
    let diverged = Error::Diverged {
        time_secs: 0.5,
        what: "joint `j` reached q = NaN".into(),
    };
    let err = Error::RunFailed {
        source: Box::new(Error::Experiment {
            name: "e".into(),
            source: Box::new(diverged),
        }),
        kept: "out/x.failed".into(),
    };
    let report = err.report();
    assert_eq!(report.matches("diverged").count(), 1, "{report}");
    assert_eq!(report.matches("experiment `e`").count(), 1, "{report}");
    assert!(report.contains("x.failed"), "{report}");
    // The TOML parser's error is the message (file, line), said once.
    let dir = common::tempdir();
    let p = common::write(dir.path(), "bad.toml", "name = \"x\"\nseed = = 3\n");
    let err = Scenario::load(&p).expect_err("bad TOML fails");
    let report = err.report();
    assert!(
        report.contains("bad.toml") && report.contains("line 2"),
        "{report}"
    );
    assert_eq!(report.matches("TOML parse error").count(), 1, "{report}");
    assert!(!report.ends_with('\n'), "{report:?}");
    assert!(matches!(err, Error::Toml { .. }), "{err:?}");
}
