//! The `[[control]]` and Hammerstein-Wiener stages of scenarios: metrics recomputed from the
//! recorded data by their definitions, payload changes, the HW stage's files, and bad input
//! that names its key.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::ident::hw::HwModel;
use plantbench::ident::{fit_percent, IdData};
use plantbench::record::summary::Summary;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions};

fn scara_path() -> String {
    common::root()
        .join("robots/scara/scara.toml")
        .display()
        .to_string()
}

const PID: &str = "{ kind = \"pid\", kp = 40.0, ki = 30.0, kd = 1.5, derivative_filter_secs = 0.02, output_limit = 12.0 }";
const MRAC: &str = "{ kind = \"mrac_mit\", wn_rad_s = 5.0, zeta = 1.0, normalised = true, alpha = 0.01, output_limit = 12.0, kp = { initial = 30.0, gamma = 50.0, min = 1.0, max = 200.0 }, ki = { initial = 5.0, gamma = 5.0, min = 0.0, max = 100.0 }, kd = { initial = 1.0, gamma = 2.0, min = 0.0, max = 10.0 } }";

/// A SCARA scenario with a PID and an MRAC set stepping joint 1 by 50 deg (joint 2 held by
/// its own loop in each set), with `extra` appended to the control table.
fn control_scenario(extra: &str) -> String {
    format!(
        r#"name = "control_fixture"
seed = 5
robot = "{robot}"
[simulation]
solver_iterations = 2
[[experiments]]
name = "idle"
duration_secs = 0.1

[[controllers]]
name = "pid"
[[controllers.loops]]
input = "v1"
output = "q1"
controller = {PID}
[[controllers]]
name = "mrac"
[[controllers.loops]]
input = "v1"
output = "q1"
controller = {MRAC}

[[control]]
name = "step"
duration_secs = 3.0
controllers = ["pid", "mrac"]
{extra}
[[control.references]]
output = "q1"
unit = "deg"
signal = {{ kind = "step", at_secs = 0.5, to = 50.0 }}
[[control.hold]]
input = "v2"
output = "q2"
pid = {{ kp = 40.0, ki = 30.0, kd = 1.0, output_limit = 12.0 }}
[[control.hold]]
input = "v3"
output = "q3"
pid = {{ kp = 2000.0, ki = 2000.0, kd = 20.0, output_limit = 12.0 }}
"#,
        robot = scara_path()
    )
}

fn run(text: &str) -> (Summary, std::path::PathBuf, tempfile::TempDir) {
    let dir = common::tempdir();
    let path = common::write(dir.path(), "s.toml", text);
    let s = Scenario::load(&path).expect("scenario loads");
    let outcome = run_scenario(
        &s,
        &RunOptions {
            out_dir: dir.path().join("results"),
            sink: Some(plantbench::record::Sink::None),
            progress: false,
        },
    )
    .expect("scenario runs");
    (outcome.summary, outcome.results_dir, dir)
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let i = header
        .iter()
        .position(|h| h.split(' ').next() == Some(name))
        .unwrap_or_else(|| panic!("no column {name} in {header:?}"));
    lines
        .map(|l| l.split(',').nth(i).expect("cell").parse().expect("number"))
        .collect()
}

#[test]
fn control_metrics_follow_their_definitions_on_the_recorded_data() {
    let (summary, dir, _tmp) = run(&control_scenario(""));
    assert_eq!(summary.control.len(), 2, "one scored loop per set");
    for m in &summary.control {
        let csv = std::fs::read_to_string(dir.join(format!("{}.csv", m.run))).expect("csv");
        let (r, y, u) = (
            column(&csv, "q1_ref"),
            column(&csv, "q1"),
            column(&csv, "v1"),
        );
        let ts = 0.01;
        let iae: f64 = r.iter().zip(&y).map(|(r, y)| (r - y).abs()).sum::<f64>() * ts;
        let tv: f64 = u.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        let effort: f64 = u.iter().map(|u| u * u).sum::<f64>() * ts;
        println!(
            "{}: IAE {:.4} TV {:.3} rise {:?} settling {:?} overshoot {:?}",
            m.run,
            m.iae,
            m.total_variation,
            m.rise_time_secs,
            m.settling_time_secs,
            m.overshoot_percent
        );
        // CSV numbers round-trip exactly, so the sums agree to rounding of the sum order.
        assert!(
            (iae - m.iae).abs() < 1e-9 * iae.max(1.0),
            "IAE {iae} vs {}",
            m.iae
        );
        assert!((tv - m.total_variation).abs() < 1e-9 * tv.max(1.0));
        assert!((effort - m.effort).abs() < 1e-9 * effort.max(1.0));
        assert!(u.iter().all(|v| v.abs() <= 12.0));
        // A 50 deg step that the loop tracks: rise time well under the window, settled.
        let rise = m.rise_time_secs.expect("the step rises");
        assert!(rise > 0.02 && rise < 1.5, "rise time {rise}");
        assert!(m.settling_time_secs.is_some(), "{} does not settle", m.run);
    }
    let mrac = summary
        .control
        .iter()
        .find(|m| m.set == "mrac")
        .expect("mrac row");
    assert!(mrac.model_following_iae.is_some());
    let csv = std::fs::read_to_string(dir.join("step-mrac.csv")).expect("csv");
    let kp = column(&csv, "q1_kp");
    assert!(
        (kp[kp.len() - 1] - kp[0]).abs() > 1e-3,
        "the MIT rule moved kp: {} -> {}",
        kp[0],
        kp[kp.len() - 1]
    );
    // The reference model's output depends on the reference only: a unit-DC-gain model
    // that ends near the 50 deg target.
    let ym = column(&csv, "q1_y_model");
    assert!((ym[ym.len() - 1] - 50f64.to_radians()).abs() < 1e-3);
}

#[test]
fn a_heavier_clamp_load_slows_the_step() {
    let light = run(&control_scenario(""));
    let heavy = run(&control_scenario(
        "payload = { at_secs = 0.0, mass_kg = 1.5 }",
    ));
    let rise = |s: &Summary| {
        s.control
            .iter()
            .find(|m| m.set == "pid")
            .and_then(|m| m.rise_time_secs)
            .expect("rise time")
    };
    println!(
        "rise time {:.3} s light, {:.3} s with 1.5 kg",
        rise(&light.0),
        rise(&heavy.0)
    );
    assert!(rise(&heavy.0) > rise(&light.0) * 1.05);
}

#[test]
fn integral_action_rejects_a_load_disturbance() {
    let extra = "[[control.disturbances]]\ninput = \"v1\"\nsignal = { kind = \"step\", at_secs = 2.5, to = -3.0 }";
    let (summary, dir, _tmp) =
        run(&control_scenario(extra).replace("duration_secs = 3.0", "duration_secs = 5.0"));
    let m = summary
        .control
        .iter()
        .find(|m| m.set == "pid")
        .expect("pid row");
    let csv = std::fs::read_to_string(dir.join("step-pid.csv")).expect("csv");
    let (y, v1) = (column(&csv, "q1"), column(&csv, "v1"));
    let target = 50f64.to_radians();
    let k_dist = 250;
    let dip = y[k_dist..]
        .iter()
        .map(|y| (target - y).abs())
        .fold(0.0, f64::max);
    let last = (target - y[y.len() - 1]).abs();
    println!(
        "load disturbance: worst {:.3} deg, final {:.3} deg",
        dip.to_degrees(),
        last.to_degrees()
    );
    assert!(dip.to_degrees() > 0.5, "the disturbance must be felt");
    assert!(last < 0.5 * dip, "the integral recovers: {last} vs {dip}");
    // The recorded input is what the plant got (command plus disturbance): back near the
    // small holding voltage of the undisturbed loop, while the command carries the +3 V.
    assert!(v1[v1.len() - 1].abs() < 1.5, "applied {}", v1[v1.len() - 1]);
    // Step metrics stop at the disturbance: settled before it.
    assert!(m.settling_time_secs.is_some_and(|t| t < 2.0));
}

fn load_error(text: &str) -> String {
    let dir = common::tempdir();
    let path = common::write(dir.path(), "s.toml", text);
    match Scenario::load(&path) {
        Ok(_) => panic!("scenario should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_control_tables_name_their_key() {
    let base = control_scenario("");
    for (broken, key) in [
        (
            base.replace(
                "controllers = [\"pid\", \"mrac\"]",
                "controllers = [\"pid\", \"nope\"]",
            ),
            "control[0].controllers",
        ),
        (
            base.replace(
                "controllers = [\"pid\", \"mrac\"]",
                "controllers = [\"pid\"]\nplant = \"model\"\nmodels = [\"nothing\"]",
            ),
            "control[0].models",
        ),
        (
            base.replace(
                "output = \"q1\"\nunit = \"deg\"",
                "output = \"q9\"\nunit = \"deg\"",
            ),
            "control[0].references[0].output",
        ),
        (
            base.replace(
                "kp = 40.0, ki = 30.0, kd = 1.5",
                "kp = nan, ki = 30.0, kd = 1.5",
            ),
            "controllers[0].loops[0].controller.kp",
        ),
        (
            base.replace("min = 1.0, max = 200.0", "min = 300.0, max = 200.0"),
            "controllers[1].loops[0].controller.kp",
        ),
        (
            base.replace(
                "duration_secs = 3.0",
                "duration_secs = 3.0\ninitial_gains_from = \"later\"",
            ),
            "control[0].initial_gains_from",
        ),
        (
            base.replace(
                "duration_secs = 3.0",
                "duration_secs = 3.0\npayload = { at_secs = 1.0, mass_kg = -1.0 }",
            ),
            "control[0].payload.mass_kg",
        ),
        (
            base.replace(
                "kp = 40.0, ki = 30.0, kd = 1.5",
                "kp = 40.0, gain = 2.0, ki = 30.0, kd = 1.5",
            ),
            "unknown field `gain`",
        ),
    ] {
        let msg = load_error(&broken);
        println!("{msg}");
        assert!(msg.contains(key), "`{key}` not named in: {msg}");
        assert!(msg.contains("s.toml"), "file not named in: {msg}");
    }
}

/// The servomotor's PRBS and smooth records with the study's ARX(3,1) and a
/// Hammerstein-Wiener stage (`hw` is the stage table's body).
fn hw_scenario(hw: &str) -> String {
    format!(
        r#"name = "hw_fixture"
seed = 3
robot = "{robot}"
[simulation]
physics_dt_secs = 0.01
sample_time_secs = 0.01
[[experiments]]
name = "prbs"
duration_secs = 20.0
[[experiments.channels]]
input = "r"
signal = {{ kind = "prbs", order = 9, clock_samples = 5, low = -0.5, high = 0.5 }}
[[experiments]]
name = "smooth"
duration_secs = 20.0
[[experiments.channels]]
input = "r"
signal = {{ kind = "cubic_chain", min = -1.0, max = 1.0, segments = 10, min_duration_secs = 1.0, max_duration_secs = 3.0, min_step = 0.3, start = 0.0 }}
[[identify]]
name = "servo"
dataset = "prbs"
validation = ["smooth"]
output = "theta"
inputs = ["r"]
structures = ["arx"]
na = [3, 3]
nb = [1, 1]
nk = [1, 1]
[identify.hammerstein_wiener]
{hw}
"#,
        robot = common::root()
            .join("robots/servomotor/servomotor.toml")
            .display()
    )
}

#[test]
fn hammerstein_wiener_stage_writes_a_model_that_reproduces_its_scores() {
    let (summary, dir, _tmp) = run(&hw_scenario(
        "input_nonlinearity = [{ kind = \"network\", units = 4 }]\nmax_iterations = 30\ngrid_points = 11",
    ));
    let id = &summary.identify[0];
    let hw = id.hammerstein_wiener.as_ref().expect("HW stage ran");
    println!(
        "{}: estimation {:.2} -> {:.2} %, validation {:?}",
        hw.label,
        hw.estimation_fit_before,
        hw.estimation_fit_after,
        hw.validation
            .iter()
            .map(|v| (v.linear_fit_percent, v.hw_fit_percent))
            .collect::<Vec<_>>()
    );
    // Levenberg-Marquardt only accepts cost decreases, from the linear start.
    assert!(hw.cost_history.windows(2).all(|w| w[1] <= w[0]));
    assert!(hw.estimation_fit_after >= hw.estimation_fit_before - 1e-9);
    // The linear column is the selected linear model's own simulation fit.
    let linear = id.selected.as_ref().expect("linear model");
    let lin_fit = linear.validation[0].fit_percent;
    assert!((hw.validation[0].linear_fit_percent - lin_fit).abs() < 1e-6);
    // The saved model reproduces the reported validation fit.
    let text = std::fs::read_to_string(dir.join(&hw.model_file)).expect("model file");
    let model = HwModel::from_json(&text).expect("model loads");
    let csv = std::fs::read_to_string(dir.join("smooth.csv")).expect("record");
    let est = std::fs::read_to_string(dir.join("prbs.csv")).expect("record");
    let (r_est, y_est) = (column(&est, "r"), column(&est, "theta"));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (r, y) = (column(&csv, "r"), column(&csv, "theta"));
    let val = IdData::new(
        "theta",
        y.iter().map(|v| v - mean(&y_est)).collect(),
        vec![(
            "r".to_string(),
            r.iter().map(|v| v - mean(&r_est)).collect(),
        )],
        0.01,
    );
    let fit = fit_percent(
        &val.output,
        &model.simulate(&val.inputs).expect("simulates"),
    );
    assert!(
        (fit - hw.validation[0].hw_fit_percent).abs() < 1e-6,
        "{fit} vs {:?}",
        hw.validation[0]
    );
    // One grid table per nonlinearity (f1 and g), 11 points each.
    let grid = std::fs::read_to_string(dir.join(&hw.nonlinearity_file)).expect("grid");
    assert_eq!(grid.lines().count(), 1 + 2 * 11, "{grid}");
    assert_eq!(hw.poles.len(), 1);
    assert!(hw.poles[0].iter().all(|[re, im]| re.hypot(*im) < 1.0));
}

#[test]
fn bad_hammerstein_wiener_tables_name_their_key() {
    for (hw, key) in [
        (
            "input_nonlinearity = [{ kind = \"network\", units = 0 }]",
            "identify[0].hammerstein_wiener.input_nonlinearity[0].units",
        ),
        (
            "early_stopping = { check_every = 5, patience = 2 }",
            "identify[0].hammerstein_wiener.early_stopping",
        ),
        (
            "select_on = \"prbs\"",
            "identify[0].hammerstein_wiener.select_on",
        ),
        (
            "input_nonlinearity = [{ kind = \"spline\" }]",
            "unknown variant `spline`",
        ),
    ] {
        let msg = load_error(&hw_scenario(hw));
        println!("{msg}");
        assert!(msg.contains(key), "`{key}` not named in: {msg}");
    }
}

#[test]
fn control_recording_keeps_gains_and_reference_model_apart() {
    let dir = common::tempdir();
    let path = common::write(dir.path(), "s.toml", &control_scenario(""));
    let s = Scenario::load(&path).expect("scenario loads");
    let outcome = run_scenario(
        &s,
        &RunOptions {
            out_dir: dir.path().join("results"),
            sink: None,
            progress: false,
        },
    )
    .expect("runs");
    let bytes = std::fs::read(outcome.recording.expect("a recording")).expect("rrd");
    let (rows, _) = common::recording_rows(&bytes);
    let n = |p: &str| rows.get(p).copied().unwrap_or(0);
    // Series name (static) plus one scalar per sample; 300 samples per run.
    assert_eq!(n("/references/step-mrac/q1_y_model"), 301, "{rows:#?}");
    assert_eq!(n("/references/step-mrac/q1"), 301);
    for gain in ["q1_kp", "q1_ki", "q1_kd"] {
        assert_eq!(n(&format!("/controller/step-mrac/{gain}")), 301);
    }
    assert_eq!(n("/outputs/step-pid/q1"), 301);
    assert!(n("/world/scara/link6") > 600, "the arm moves in both runs");
    let csv = std::fs::read_to_string(outcome.results_dir.join("step-mrac.csv")).expect("csv");
    let header = csv.lines().next().expect("header");
    for col in ["q1_y_model [rad]", "q1_e_m [rad]", "q1_kp [1]"] {
        assert!(header.contains(col), "{col} missing from {header}");
    }
}

/// The MIT MRAC of `MRAC` with every gamma 0 (its structure without adaptation).
fn frozen_mrac() -> String {
    MRAC.replace("gamma = 50.0", "gamma = 0.0")
        .replace("gamma = 5.0", "gamma = 0.0")
        .replace("gamma = 2.0", "gamma = 0.0")
}

/// `mrac` adapts on a 50 deg step (`design`); then `small` (a 5 deg step that never
/// saturates) runs it beside `mrac_fixed` (gammas 0) and `pid_at_mrac` (a plain PID), both
/// starting from the gains `mrac` reached. `extra_sets` is appended to the sets.
fn gains_from_scenario(extra_sets: &str) -> String {
    format!(
        r#"name = "gains_from_fixture"
seed = 5
robot = "{robot}"
[simulation]
solver_iterations = 2
[[experiments]]
name = "idle"
duration_secs = 0.1

[[controllers]]
name = "mrac"
[[controllers.loops]]
input = "v1"
output = "q1"
controller = {MRAC}
[[controllers]]
name = "mrac_fixed"
gains_from = "mrac"
[[controllers.loops]]
input = "v1"
output = "q1"
controller = {fixed}
[[controllers]]
name = "pid_at_mrac"
gains_from = "mrac"
[[controllers.loops]]
input = "v1"
output = "q1"
controller = {pid}
{extra_sets}

[[control]]
name = "design"
duration_secs = 3.0
controllers = ["mrac"]
[[control.references]]
output = "q1"
unit = "deg"
signal = {{ kind = "step", at_secs = 0.5, to = 50.0 }}
{hold}

[[control]]
name = "small"
duration_secs = 2.0
controllers = ["mrac", "mrac_fixed", "pid_at_mrac"]
initial_gains_from = "design"
[[control.references]]
output = "q1"
unit = "deg"
signal = {{ kind = "step", at_secs = 0.2, to = 5.0 }}
{hold}
"#,
        robot = scara_path(),
        fixed = frozen_mrac(),
        // The MRAC's derivative filter (its default, 0.01 s).
        pid = PID.replace(
            "derivative_filter_secs = 0.02",
            "derivative_filter_secs = 0.01"
        ),
        hold = r#"[[control.hold]]
input = "v2"
output = "q2"
pid = { kp = 40.0, ki = 30.0, kd = 1.0, output_limit = 12.0 }
[[control.hold]]
input = "v3"
output = "q3"
pid = { kp = 2000.0, ki = 2000.0, kd = 20.0, output_limit = 12.0 }"#,
    )
}

#[test]
fn zero_gammas_hold_the_gains_another_set_reached() {
    let (summary, dir, _tmp) = run(&gains_from_scenario(""));
    let row = |run: &str| {
        summary
            .control
            .iter()
            .find(|m| m.run == run)
            .unwrap_or_else(|| panic!("no row {run}"))
    };
    let designed = row("design-mrac").final_gains.clone();
    println!("design-mrac final gains {designed:?}");
    let names: Vec<&str> = designed.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, ["kp", "ki", "kd"]);
    // The design moved the gains, so starting from them is not starting from the spec.
    assert!((designed[0].1 - 30.0).abs() > 1e-3, "{designed:?}");
    let csv = |run: &str| std::fs::read_to_string(dir.join(format!("{run}.csv"))).expect("csv");
    let (fixed, pid, adapting) = (
        csv("small-mrac_fixed"),
        csv("small-pid_at_mrac"),
        csv("small-mrac"),
    );
    for (name, g) in &designed {
        let col = format!("q1_{name}");
        // Recorded every sample: constant, and the design's final value exactly.
        for text in [&fixed, &pid] {
            assert!(column(text, &col).iter().all(|v| v == g), "{col} moved");
        }
        // The adapting MRAC starts there too (e_m is 0 at the first sample) and then adapts.
        let a = column(&adapting, &col);
        assert!((a[0] - g).abs() < 1e-12, "{col}: {} vs {g}", a[0]);
        if name == "kp" {
            assert!((a[a.len() - 1] - g).abs() > 1e-4, "kp did not adapt");
        }
    }
    assert_eq!(row("small-mrac_fixed").final_gains, designed);
    // Unsaturated, the frozen MRAC is a PID (derivative on the measurement, same filter):
    // actuation and motion agree to rounding.
    assert_eq!(row("small-mrac_fixed").saturated_fraction, 0.0);
    for ch in ["v1", "q1"] {
        let (a, b) = (column(&fixed, ch), column(&pid, ch));
        let worst = a
            .iter()
            .zip(&b)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        println!("{ch}: frozen MRAC vs PID, worst difference {worst:.2e}");
        assert!(worst < 1e-9, "{ch}: {worst}");
    }
    let (f, a) = (row("small-mrac_fixed"), row("small-mrac"));
    println!(
        "small step: fixed IAE {:.5} TV {:.4}, adapting IAE {:.5} TV {:.4}",
        f.iae, f.total_variation, a.iae, a.total_variation
    );
    assert!(f.iae != a.iae, "adapting changed nothing");
}

#[test]
fn bad_gains_from_names_its_key() {
    let base = gains_from_scenario("");
    let lyapunov = "[[controllers]]\nname = \"lyap\"\ngains_from = \"mrac\"\n[[controllers.loops]]\ninput = \"v1\"\noutput = \"q1\"\ncontroller = { kind = \"mrac_lyapunov\", wn_rad_s = 5.0, zeta = 1.0, output_limit = 12.0, k_x1 = { initial = -30.0, gamma = 1.0, min = -100.0, max = 0.0 }, k_x2 = { initial = -1.0, gamma = 1.0, min = -10.0, max = 0.0 }, k_r = { initial = 30.0, gamma = 1.0, min = 0.0, max = 100.0 } }";
    let scheduled = "[[controllers]]\nname = \"gs\"\ngains_from = \"mrac\"\n[[controllers.loops]]\ninput = \"v1\"\noutput = \"q1\"\ncontroller = { kind = \"gain_scheduled\", variable = \"direction\", points = [{ at = -1.0, kp = 40.0 }, { at = 1.0, kp = 30.0 }], output_limit = 12.0 }";
    let other_loop = "[[controllers]]\nname = \"q2_pid\"\ngains_from = \"mrac\"\n[[controllers.loops]]\ninput = \"v2\"\noutput = \"q2\"\ncontroller = { kind = \"pid\", kp = 40.0, output_limit = 12.0 }";
    for (broken, key, what) in [
        (
            base.replacen("gains_from = \"mrac\"", "gains_from = \"nope\"", 1),
            "controllers[1].gains_from",
            "is no [[controllers]] set",
        ),
        (
            base.replacen("gains_from = \"mrac\"", "gains_from = \"mrac_fixed\"", 1),
            "controllers[1].gains_from",
            "its own gains",
        ),
        (
            gains_from_scenario(lyapunov),
            "controllers[3].gains_from",
            "no `k_x1`",
        ),
        (
            gains_from_scenario(scheduled),
            "controllers[3].gains_from",
            "cannot start from given gains",
        ),
        (
            gains_from_scenario(other_loop),
            "controllers[3].gains_from",
            "must be the same",
        ),
        (
            base.replace(
                "controllers = [\"mrac\"]",
                "controllers = [\"pid_at_mrac\"]",
            )
            .replace(
                "controllers = [\"mrac\", \"mrac_fixed\", \"pid_at_mrac\"]",
                "controllers = [\"mrac_fixed\"]",
            ),
            "control[1].initial_gains_from",
            "does not run the controller set `mrac` (whose gains `mrac_fixed` starts from)",
        ),
        (
            // The key and the offending cell are named, never the file's whole line.
            base.replacen("gains_from = \"mrac\"", "gains_from = 3", 1),
            "controllers.gains_from",
            "expected a string, in `controllers.gains_from` (at `3`)",
        ),
    ] {
        let msg = load_error(&broken);
        println!("{msg}");
        assert!(msg.contains(key), "`{key}` not named in: {msg}");
        assert!(msg.contains(what), "`{what}` not in: {msg}");
    }
    let schema = serde_json::to_string(&schemars::schema_for!(plantbench::scenario::ScenarioFile))
        .expect("schema");
    assert!(
        schema.contains("\"gains_from\""),
        "gains_from not in the schema"
    );
}

#[test]
fn hammerstein_wiener_restarts_draw_from_their_own_identifications_stream() {
    let hw = "input_nonlinearity = [{ kind = \"network\", units = 3 }]\nmax_iterations = 5\nrestarts = 2";
    let one = hw_scenario(hw);
    let at = one.find("[[identify]]").expect("identify table");
    // The same search on the same record under another name, placed first.
    let other = one[at..].replace("name = \"servo\"", "name = \"other\"");
    let two = format!("{}{other}{}", &one[..at], &one[at..]);
    let starts = |s: &Summary, name: &str| -> Vec<f64> {
        let id = s
            .identify
            .iter()
            .find(|i| i.name == name)
            .expect("identification");
        let hw = id.hammerstein_wiener.as_ref().expect("HW stage");
        hw.starts.iter().map(|st| st.final_cost).collect()
    };
    let (a, b) = (run(&one).0, run(&two).0);
    let (servo, servo_again, renamed) = (
        starts(&a, "servo"),
        starts(&b, "servo"),
        starts(&b, "other"),
    );
    println!("servo {servo:?}\nwith another first {servo_again:?}\nthe other {renamed:?}");
    assert_eq!(servo.len(), 3);
    assert_eq!(
        servo, servo_again,
        "adding an identification moved another's restarts"
    );
    // The unperturbed start is common; the perturbed ones come from each name's stream.
    assert_eq!(servo[0], renamed[0]);
    assert!(
        servo[1..] != renamed[1..],
        "two identifications share restarts"
    );
}
