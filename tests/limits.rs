//! Bounded resources: a scenario asking for an absurd duration, sample time, filter length,
//! search grid or network fails when it loads (library, `plantbench check` and `run`), fast,
//! with an error naming the key, and without allocating what it asks for; the shipped
//! scenarios' estimates are printed and within the limits.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use plantbench::run::{Limits, Scenario};
use plantbench::scenario::sweep::Overrides;

/// Each refusal must take well under a second (the binary's includes starting the process).
const QUICK: Duration = Duration::from_millis(500);

/// Peak resident memory of this test process [bytes], where the OS reports it.
fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

fn scenario(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let robot = common::root().join("robots/scara/scara.toml");
    let text = format!(
        "name = \"{name}\"\nseed = 1\nrobot = \"{}\"\n{body}",
        robot.display()
    );
    common::write(dir, &format!("{name}.toml"), &text)
}

fn servomotor_scenario(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let robot = common::root().join("robots/servomotor/servomotor.toml");
    let text = format!(
        "name = \"{name}\"\nseed = 1\nrobot = \"{}\"\n[simulation]\nphysics_dt_secs = 0.01\nsample_time_secs = 0.01\n{body}",
        robot.display()
    );
    common::write(dir, &format!("{name}.toml"), &text)
}

/// `path` fails to load, through the library and the binary's `check` and `run`, each
/// quickly, with a message naming `key`.
fn refused(path: &Path, key: &str) {
    let start = Instant::now();
    let err = Scenario::load(path).err().map(|e| e.report());
    let took = start.elapsed();
    let err = err.unwrap_or_else(|| panic!("{} loaded", path.display()));
    println!("{key}: Scenario::load refused in {took:?}: {err}");
    assert!(err.contains(&format!("key `{key}`")), "{err}");
    assert!(took < QUICK, "{key}: the library took {took:?}");
    let out_dir = path.with_extension("out");
    for args in [
        vec!["check", path.to_str().unwrap_or_default()],
        vec![
            "run",
            path.to_str().unwrap_or_default(),
            "--no-rrd",
            "--out",
            out_dir.to_str().unwrap_or_default(),
        ],
    ] {
        let start = Instant::now();
        let out = Command::new(env!("CARGO_BIN_EXE_plantbench"))
            .args(&args)
            .output()
            .expect("binary runs");
        let took = start.elapsed();
        let stderr = String::from_utf8_lossy(&out.stderr);
        println!("{key}: plantbench {} refused in {took:?}", args[0]);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
        assert!(
            stderr.contains(&format!("key `{key}`")),
            "{args:?}: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
        assert!(took < QUICK, "{key}: plantbench {} took {took:?}", args[0]);
    }
    assert!(!out_dir.join(path.file_stem().unwrap_or_default()).exists());
    if let Some(peak) = peak_rss_bytes() {
        assert!(peak < 1 << 30, "the test process peaked at {peak} bytes");
    }
}

const V1_STEP: &str =
    "[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"step\", at_secs = 0.5, to = 3.0 }\n";

#[test]
fn an_absurd_duration_is_refused() {
    let dir = common::tempdir();
    let p = scenario(
        dir.path(),
        "long",
        &format!("[[experiments]]\nname = \"e\"\nduration_secs = 1e12\n{V1_STEP}"),
    );
    refused(&p, "experiments[0].duration_secs");
    let p = scenario(
        dir.path(),
        "long_control",
        "[[controllers]]\nname = \"pid\"\n[[controllers.loops]]\ninput = \"v1\"\noutput = \"q1\"\n\
         controller = { kind = \"pid\", kp = 40.0, ki = 30.0, kd = 1.5, derivative_filter_secs = 0.02, output_limit = 12.0 }\n\
         [[experiments]]\nname = \"e\"\nduration_secs = 1.0\n\
         [[control]]\nname = \"c\"\nduration_secs = 1e9\ncontrollers = [\"pid\"]\n\
         [[control.references]]\noutput = \"q1\"\nsignal = { kind = \"step\", at_secs = 0.5, to = 0.5 }\n",
    );
    refused(&p, "control[0].duration_secs");
}

#[test]
fn an_absurd_sample_time_is_refused() {
    let dir = common::tempdir();
    let p = scenario(
        dir.path(),
        "fine",
        &format!(
            "[simulation]\nphysics_dt_secs = 1e-9\nsample_time_secs = 1e-9\n\
             [[experiments]]\nname = \"e\"\nduration_secs = 10.0\n{V1_STEP}"
        ),
    );
    refused(&p, "simulation.sample_time_secs");
    // A fine physics step at a normal sample time: too many physics steps.
    let p = scenario(
        dir.path(),
        "fine_physics",
        &format!(
            "[simulation]\nphysics_dt_secs = 1e-8\nsample_time_secs = 0.01\n\
             [[experiments]]\nname = \"e\"\nduration_secs = 100.0\n{V1_STEP}"
        ),
    );
    refused(&p, "simulation.physics_dt_secs");
}

#[test]
fn an_absurd_filter_length_is_refused() {
    let dir = common::tempdir();
    let p = scenario(
        dir.path(),
        "taps",
        "[[experiments]]\nname = \"e\"\nduration_secs = 10.0\n[[experiments.channels]]\ninput = \"v1\"\n\
         signal = { kind = \"filtered_noise\", std = 1.0, cutoff_hz = 5.0, taps = 1000000001 }\n",
    );
    refused(&p, "experiments[0].channels[0].signal.taps");
    let p = servomotor_scenario(
        dir.path(),
        "lowpass",
        "[[experiments]]\nname = \"e\"\nduration_secs = 100.0\n[[experiments.channels]]\ninput = \"r\"\n\
         signal = { kind = \"prbs\", order = 7, low = -0.5, high = 0.5 }\n\
         [[identify]]\nname = \"m\"\ndataset = \"e\"\noutput = \"theta\"\ninputs = [\"r\"]\n\
         structures = [\"arx\"]\nselect = \"aic\"\n\
         preprocess = { lowpass = { cutoff_hz = 1.0, taps = 1000000001 } }\n",
    );
    refused(&p, "identify[0].preprocess.lowpass.taps");
}

const IDENTIFY: &str = "[[experiments]]\nname = \"e\"\nduration_secs = 20.0\n[[experiments.channels]]\ninput = \"r\"\n\
     signal = { kind = \"prbs\", order = 7, low = -0.5, high = 0.5 }\n\
     [[identify]]\nname = \"m\"\ndataset = \"e\"\noutput = \"theta\"\ninputs = [\"r\"]\nselect = \"aic\"\n";

#[test]
fn an_absurd_search_grid_is_refused() {
    let dir = common::tempdir();
    let p = servomotor_scenario(
        dir.path(),
        "grid",
        &format!("{IDENTIFY}structures = [\"arx\"]\nna = [1, 100000]\n"),
    );
    refused(&p, "identify[0].na");
    let p = servomotor_scenario(
        dir.path(),
        "candidates",
        &format!(
            "{IDENTIFY}structures = [\"armax\"]\nnc = [1, 1000]\nnb = [1, 1000]\nna = [1, 3]\n"
        ),
    );
    refused(&p, "identify[0].nc");
}

#[test]
fn an_absurd_network_is_refused() {
    let dir = common::tempdir();
    let p = servomotor_scenario(
        dir.path(),
        "units",
        &format!(
            "{IDENTIFY}structures = [\"oe\"]\n[identify.hammerstein_wiener]\n\
             input_nonlinearity = [{{ kind = \"network\", units = 100000000 }}]\n"
        ),
    );
    refused(
        &p,
        "identify[0].hammerstein_wiener.input_nonlinearity[0].units",
    );
    // Within the per-network bound, but a long record, many iterations and restarts.
    let long = IDENTIFY.replace("duration_secs = 20.0", "duration_secs = 2000.0");
    let p = servomotor_scenario(
        dir.path(),
        "fit",
        &format!(
            "{long}structures = [\"oe\"]\n[identify.hammerstein_wiener]\n\
             input_nonlinearity = [{{ kind = \"network\", units = 200 }}]\nmax_iterations = 10000\nrestarts = 100\n"
        ),
    );
    refused(
        &p,
        "identify[0].hammerstein_wiener.input_nonlinearity[0].units",
    );
}

#[test]
fn limits_can_be_raised_or_lifted() {
    let dir = common::tempdir();
    let p = scenario(
        dir.path(),
        "medium",
        &format!("[[experiments]]\nname = \"e\"\nduration_secs = 100.0\n{V1_STEP}"),
    );
    let tight = Limits::default().with_max_memory_bytes(1024);
    let err = Scenario::load_with_limits(&p, &Overrides::default(), &tight)
        .err()
        .map(|e| e.report())
        .unwrap_or_default();
    assert!(
        err.contains("key `experiments[0].duration_secs`") && err.contains("--max-memory"),
        "{err}"
    );
    let s = Scenario::load_with_limits(&p, &Overrides::default(), &Limits::unlimited())
        .unwrap_or_else(|e| panic!("{}", e.report()));
    assert_eq!(s.resources.records[0].samples, 10_000);
    assert!(Scenario::load(&p).is_ok());
    // A data file over the memory limit is refused before it is read.
    let data = common::root().join("scenarios/data/dryer/dryer.dat");
    let p = common::write(
        dir.path(),
        "data.toml",
        &format!(
            "name = \"d\"\n[[datasets]]\nname = \"dryer\"\nfile = \"{}\"\ncolumns = [\"u\", \"y\"]\n\
             inputs = [\"u\"]\noutputs = [\"y\"]\nsample_time_secs = 0.08\n",
            data.display()
        ),
    );
    let err = Scenario::load_with_limits(&p, &Overrides::default(), &tight)
        .err()
        .map(|e| e.report())
        .unwrap_or_default();
    assert!(err.contains("key `datasets[0].file`"), "{err}");
    assert!(Scenario::load(&p).is_ok());
}

#[test]
fn shipped_scenarios_are_estimated_within_the_limits() {
    let limits = Limits::default();
    let mut files: Vec<_> = std::fs::read_dir(common::root().join("scenarios"))
        .expect("scenarios folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 8);
    let mut failures = Vec::new();
    for f in files {
        let start = Instant::now();
        // Loaded without limits so the estimate prints even where it would be refused.
        let s = Scenario::load_with_limits(&f, &Overrides::default(), &Limits::unlimited())
            .unwrap_or_else(|e| panic!("{}: {}", f.display(), e.report()));
        println!(
            "{} (loaded in {:?})\n{}\n",
            f.display(),
            start.elapsed(),
            s.resources.display_with(&limits)
        );
        if let Err(e) = Scenario::load(&f) {
            failures.push(e.report());
        }
        let r = &s.resources;
        if r.peak_memory_bytes > limits.max_memory_bytes / 2 {
            failures.push(format!(
                "{}: peak_memory_bytes within half its limit",
                f.display()
            ));
        }
        if r.physics_steps > limits.max_physics_steps / 2 {
            failures.push(format!(
                "{}: physics_steps within half its limit",
                f.display()
            ));
        }
        if r.max_candidates > limits.max_candidates / 2 {
            failures.push(format!(
                "{}: max_candidates within half its limit",
                f.display()
            ));
        }
        if r.signal_operations > limits.max_signal_operations / 2 {
            failures.push(format!(
                "{}: signal_operations within half its limit",
                f.display()
            ));
        }
        if r.identify_operations > limits.max_identify_operations / 2 {
            failures.push(format!(
                "{}: identify_operations within half its limit",
                f.display()
            ));
        }
        if r.recording_bytes > limits.max_recording_bytes / 2 {
            failures.push(format!(
                "{}: recording_bytes within half its limit",
                f.display()
            ));
        }
        assert!(r.peak_memory_bytes >= r.kept_series_bytes && r.kept_series_bytes > 0);
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
