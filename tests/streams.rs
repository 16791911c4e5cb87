//! Random streams per (seed, record, purpose): records never share a realisation, adding a
//! record changes nobody else's numbers, control runs give every controller set the same
//! noise, and a validation record that repeats its estimation excitation is flagged.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::Path;

use plantbench::data::{Dataset, Role};
use plantbench::record::Sink;
use plantbench::run::Scenario;
use plantbench::run::{run_experiment, run_scenario, RunOptions};

/// The shipped servomotor with Gaussian output noise of `noise_std_rad`.
fn noisy_servomotor(dir: &Path, noise_std_rad: f64) -> String {
    let text = std::fs::read_to_string(common::root().join("robots/servomotor/servomotor.toml"))
        .expect("servomotor file");
    let text = text.replace(
        "noise_std_rad = 0.0",
        &format!("noise_std_rad = {noise_std_rad}"),
    );
    assert!(text.contains(&format!("noise_std_rad = {noise_std_rad}")));
    common::write(dir, "servomotor.toml", &text)
        .display()
        .to_string()
}

/// The shipped SCARA with noise on every joint sensor (encoders count after the noise).
fn noisy_scara(dir: &Path) -> String {
    let scara = common::root().join("robots/scara");
    let text = std::fs::read_to_string(scara.join("scara.toml")).expect("scara file");
    let urdf = scara.join("scara.urdf");
    let text = text
        .replace(
            "urdf = \"scara.urdf\"",
            &format!("urdf = \"{}\"", urdf.display()),
        )
        .replace(
            "sensor = { kind = \"ideal\" }",
            "sensor = { kind = \"ideal\", noise_std = 0.001 }",
        )
        .replace(
            "sensor = { kind = \"encoder\", resolution = 1.5339808e-3 }",
            "sensor = { kind = \"encoder\", resolution = 1.5339808e-3, noise_std = 0.01 }",
        )
        .replace(
            "sensor = { kind = \"encoder\", resolution = 1.0e-5 }",
            "sensor = { kind = \"encoder\", resolution = 1.0e-5, noise_std = 1.0e-4 }",
        );
    assert_eq!(text.matches("noise_std").count(), 6, "every joint is noisy");
    common::write(dir, "scara.toml", &text)
        .display()
        .to_string()
}

/// The shipped 1-spring tendon chain (camera noise on) with frames dropped at `drop`.
fn tendon_with_drops(dir: &Path, drop: f64) -> String {
    let text = std::fs::read_to_string(common::root().join("robots/tendon/tendon1.toml"))
        .expect("tendon file");
    let text = text.replace(
        "drop_probability = 0.0",
        &format!("drop_probability = {drop}"),
    );
    assert!(text.contains("position_noise_m = 0.0005"));
    common::write(dir, "tendon1.toml", &text)
        .display()
        .to_string()
}

fn load(dir: &Path, text: &str) -> Scenario {
    let path = common::write(dir, "scenario.toml", text);
    Scenario::load(&path).unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// Run experiment `name` of `s` on a fresh plant.
fn run(s: &Scenario, name: &str) -> Dataset {
    let e = s
        .experiments
        .iter()
        .find(|e| e.name == name)
        .expect("experiment");
    let mut plant = s.build_plant(e).expect("plant");
    run_experiment(plant.as_mut(), e, s.file.seed, |_, _| Ok(())).expect("runs")
}

fn values<'a>(d: &'a Dataset, name: &str, role: Role) -> &'a [f64] {
    &d.get(name, role)
        .unwrap_or_else(|| panic!("{name} in {}", d.name))
        .values
}

/// Fraction of samples where `a` and `b` differ.
fn differing(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter().zip(b).filter(|(x, y)| x != y).count() as f64 / a.len() as f64
}

/// One experiment table per name, all with the same body.
fn experiments(names: &[&str], body: &str) -> String {
    names
        .iter()
        .map(|n| format!("[[experiments]]\nname = \"{n}\"\n{body}\n"))
        .collect()
}

#[test]
fn servomotor_records_of_one_spec_differ_in_excitation_and_noise() {
    let dir = common::tempdir();
    let robot = noisy_servomotor(dir.path(), 0.01);
    let random = "duration_secs = 2.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = { kind = \"filtered_noise\", std = 0.5, cutoff_hz = 2.0 }";
    let fixed = "duration_secs = 2.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = { kind = \"step\", at_secs = 0.5, to = 1.0 }";
    let text = format!(
        "name = \"servo_streams\"\nseed = 4\nrobot = \"{robot}\"\n{}{}",
        experiments(&["random_a", "random_b"], random),
        experiments(&["fixed_a", "fixed_b"], fixed),
    );
    let s = load(dir.path(), &text);
    let (a, b) = (run(&s, "random_a"), run(&s, "random_b"));
    let f = differing(values(&a, "r", Role::Input), values(&b, "r", Role::Input));
    assert!(f > 0.99, "excitation differs at {f} of the samples");
    // A deterministic input leaves only the sensor noise to tell the records apart.
    let (a, b) = (run(&s, "fixed_a"), run(&s, "fixed_b"));
    assert_eq!(values(&a, "r", Role::Input), values(&b, "r", Role::Input));
    let f = differing(
        values(&a, "theta", Role::Output),
        values(&b, "theta", Role::Output),
    );
    assert_eq!(f, 1.0, "Gaussian noise never repeats a sample");
    // Same name, same numbers.
    let again = run(&s, "fixed_a");
    assert_eq!(
        values(&a, "theta", Role::Output),
        values(&again, "theta", Role::Output)
    );
}

#[test]
fn arm_records_of_one_spec_differ_in_every_joint_noise_and_joints_do_not_share_one() {
    let dir = common::tempdir();
    let robot = noisy_scara(dir.path());
    let rbs = "duration_secs = 0.5\n[[experiments.channels]]\ninput = \"v1\"\nsignal = { kind = \"rbs\", low = -3.0, high = 3.0, switch_probability = 0.2 }";
    let text = format!(
        "name = \"arm_streams\"\nseed = 9\nrobot = \"{robot}\"\n{}",
        experiments(&["one", "two"], rbs),
    );
    let s = load(dir.path(), &text);
    let (a, b) = (run(&s, "one"), run(&s, "two"));
    let f = differing(values(&a, "v1", Role::Input), values(&b, "v1", Role::Input));
    assert!(f > 0.2, "RBS excitation differs at {f} of the samples");
    // Joints 4-6 are servos held at 0 by set-points held at 0: their readings are noise.
    for q in ["q4", "q5", "q6"] {
        let f = differing(values(&a, q, Role::Output), values(&b, q, Role::Output));
        assert!(f > 0.9, "{q}: noise differs at {f} of the samples");
    }
    let f = differing(
        values(&a, "q5", Role::Output),
        values(&a, "q6", Role::Output),
    );
    assert!(f > 0.9, "q5 and q6 draw from their own streams: {f}");
}

#[test]
fn tendon_records_of_one_spec_differ_in_camera_noise_and_dropped_frames() {
    let dir = common::tempdir();
    let robot = tendon_with_drops(dir.path(), 0.3);
    let mut body = String::from("duration_secs = 2.0\n");
    // A steady bend toward tendon 1, so theta stands clear of the camera noise.
    for (l, length_m) in [("l1", 0.054), ("l2", 0.06), ("l3", 0.06)] {
        body.push_str(&format!(
            "[[experiments.channels]]\ninput = \"{l}\"\nsignal = {{ kind = \"constant\", value = {length_m} }}\n"
        ));
    }
    let text = format!(
        "name = \"tendon_streams\"\nseed = 2\nrobot = \"{robot}\"\n[simulation]\nsample_time_secs = 0.04\ngravity_m_s2 = [0.0, 0.0, 9.81]\n{}",
        experiments(&["left", "right"], &body),
    );
    let s = load(dir.path(), &text);
    let (a, b) = (run(&s, "left"), run(&s, "right"));
    let (ta, tb) = (
        values(&a, "theta", Role::Output),
        values(&b, "theta", Role::Output),
    );
    let held = |t: &[f64]| -> Vec<usize> { (1..t.len()).filter(|&k| t[k] == t[k - 1]).collect() };
    let (ha, hb) = (held(ta), held(tb));
    assert!(
        !ha.is_empty() && !hb.is_empty(),
        "frames are dropped: {ha:?} {hb:?}"
    );
    assert_ne!(ha, hb, "the records drop different frames");
    let f = differing(ta, tb);
    assert!(f > 0.9, "camera noise differs at {f} of the samples");
}

/// Run `text` in `out` (no recording); the results folder.
fn run_all(dir: &Path, out: &Path, text: &str) -> std::path::PathBuf {
    let s = load(dir, text);
    run_scenario(
        &s,
        &RunOptions {
            out_dir: out.to_path_buf(),
            sink: Some(Sink::None),
            progress: false,
        },
    )
    .expect("runs")
    .results_dir
}

#[test]
fn adding_experiments_leaves_the_other_datasets_byte_identical() {
    let dir = common::tempdir();
    let robot = noisy_servomotor(dir.path(), 0.005);
    let head = format!("name = \"grow\"\nseed = 11\nrobot = \"{robot}\"\n");
    let aprbs = "[[experiments]]\nname = \"aprbs\"\nduration_secs = 3.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = { kind = \"aprbs\", order = 7, clock_samples = 4, low = -1.0, high = 1.0 }\n";
    let noise = "[[experiments]]\nname = \"noise\"\nduration_secs = 3.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = { kind = \"filtered_noise\", std = 0.3, cutoff_hz = 3.0 }\n";
    let extra = |n: &str| {
        format!("[[experiments]]\nname = \"{n}\"\nduration_secs = 1.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = {{ kind = \"rbs\", low = -1.0, high = 1.0, switch_probability = 0.1 }}\n")
    };
    let base = format!("{head}{aprbs}{noise}");
    let appended = format!("{base}{}", extra("appended"));
    let prepended = format!("{head}{}{aprbs}{noise}", extra("first"));
    let outs: Vec<_> = (0..3).map(|_| common::tempdir()).collect();
    let dirs: Vec<_> = [&base, &appended, &prepended]
        .iter()
        .zip(&outs)
        .map(|(text, out)| run_all(dir.path(), out.path(), text))
        .collect();
    for f in ["aprbs.csv", "noise.csv", "aprbs.json", "noise.json"] {
        let original = std::fs::read(dirs[0].join(f)).expect("base file");
        for (d, what) in dirs[1..].iter().zip(["appending", "prepending"]) {
            let other = std::fs::read(d.join(f)).expect("file");
            assert!(original == other, "{what} an experiment changed {f}");
        }
    }
    assert!(dirs[1].join("appended.csv").is_file());
}

#[test]
fn control_sets_of_one_run_share_noise_and_disturbance_and_runs_do_not() {
    let dir = common::tempdir();
    let robot = noisy_servomotor(dir.path(), 0.01);
    let pid = "{ kind = \"pid\", kp = 1.0, ki = 0.5, output_limit = 5.0 }";
    let control = |name: &str| {
        format!(
            "[[control]]\nname = \"{name}\"\nduration_secs = 2.0\ncontrollers = [\"p1\", \"p2\"]\n\
             [[control.references]]\noutput = \"theta\"\nsignal = {{ kind = \"step\", at_secs = 0.2, to = 0.5 }}\n\
             [[control.disturbances]]\ninput = \"r\"\nsignal = {{ kind = \"filtered_noise\", std = 0.05, cutoff_hz = 2.0 }}\n"
        )
    };
    let text = format!(
        "name = \"crn\"\nseed = 6\nrobot = \"{robot}\"\n\
         [[experiments]]\nname = \"idle\"\nduration_secs = 0.1\n\
         [[controllers]]\nname = \"p1\"\n[[controllers.loops]]\ninput = \"r\"\noutput = \"theta\"\ncontroller = {pid}\n\
         [[controllers]]\nname = \"p2\"\n[[controllers.loops]]\ninput = \"r\"\noutput = \"theta\"\ncontroller = {pid}\n\
         {}{}",
        control("first"),
        control("second"),
    );
    let out = common::tempdir();
    let results = run_all(dir.path(), out.path(), &text);
    let read = |f: &str| std::fs::read(results.join(f)).expect(f);
    // Identical controllers on one run see one realisation: identical records.
    assert!(read("first-p1.csv") == read("first-p2.csv"));
    assert!(read("second-p1.csv") == read("second-p2.csv"));
    // Another run of the same spec draws its own.
    assert!(read("first-p1.csv") != read("second-p1.csv"));
}

#[test]
fn a_validation_record_repeating_the_estimation_excitation_is_warned_about() {
    let dir = common::tempdir();
    let robot = noisy_servomotor(dir.path(), 0.001);
    let scenario = |est: &str, val: &str| {
        format!(
            "name = \"warn\"\nseed = 1\nrobot = \"{robot}\"\n\
             [[experiments]]\nname = \"estimation\"\nduration_secs = 4.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = {est}\n\
             [[experiments]]\nname = \"validation\"\nduration_secs = 2.0\n[[experiments.channels]]\ninput = \"r\"\nsignal = {val}\n\
             [[identify]]\nname = \"servo\"\ndataset = \"estimation\"\nvalidation = [\"validation\"]\noutput = \"theta\"\ninputs = [\"r\"]\nstructures = [\"arx\"]\n"
        )
    };
    // A chirp sweeps over the record unless given its own duration.
    let chirp =
        "{ kind = \"chirp\", amplitude = 1.0, f0_hz = 0.1, f1_hz = 2.0, duration_secs = 2.0 }";
    let record_chirp = "{ kind = \"chirp\", amplitude = 1.0, f0_hz = 0.1, f1_hz = 2.0 }";
    let prbs = "{ kind = \"prbs\", order = 7, clock_samples = 3, low = -1.0, high = 1.0 }";
    let aprbs = "{ kind = \"aprbs\", order = 7, clock_samples = 3, low = -1.0, high = 1.0 }";
    for (est, val, warned) in [
        (prbs, prbs, true),
        (chirp, chirp, true),
        (prbs, chirp, false),
        (aprbs, aprbs, false),
        (record_chirp, record_chirp, false),
    ] {
        let w = load(dir.path(), &scenario(est, val)).warnings();
        assert_eq!(!w.is_empty(), warned, "{est} / {val}: {w:?}");
        if warned {
            assert!(
                w[0].contains("identify `servo`") && w[0].contains("`validation`"),
                "{}",
                w[0]
            );
        }
    }
}
