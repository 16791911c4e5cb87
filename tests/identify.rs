//! The identify stage end to end, through scenario files: measured data with its golden ARX
//! value, ARMAX never worse than ARX, failing candidates kept in the table, bad requests.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::ident::PolyModel;
use plantbench::record::Sink;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions};

/// The shipped hair-dryer record; its absence is a failure, never a skip.
fn dryer() -> std::path::PathBuf {
    let p = common::root().join("scenarios/data/dryer/dryer.dat");
    assert!(p.is_file(), "measured data file {} is missing", p.display());
    p
}

fn run(dir: &std::path::Path, text: &str) -> plantbench::run::RunOutcome {
    let path = common::write(dir, "s.toml", text);
    let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
    run_scenario(
        &s,
        &RunOptions {
            out_dir: dir.join("results"),
            sink: Some(Sink::None),
            progress: false,
        },
    )
    .unwrap_or_else(|e| panic!("{e}"))
}

fn scenario(file: &std::path::Path, identify: &str) -> String {
    format!(
        r#"name = "dryer"
[[datasets]]
name = "est"
file = "{f}"
columns = ["u", "y"]
inputs = ["u"]
outputs = ["y"]
sample_time_secs = 0.08
rows = [0, 300]
[[datasets]]
name = "val"
file = "{f}"
columns = ["u", "y"]
inputs = ["u"]
outputs = ["y"]
sample_time_secs = 0.08
rows = [799, 900]
{identify}"#,
        f = file.display()
    )
}

#[test]
fn dryer_arx_through_a_scenario_reproduces_the_golden_value_and_armax_is_not_worse() {
    let file = dryer();
    let dir = common::tempdir();
    let ident = r#"
[[identify]]
name = "arx"
dataset = "est"
validation = ["val"]
output = "y"
inputs = ["u"]
structures = ["arx"]
na = [2, 2]
nb = [2, 2]
nk = [3, 3]
[[identify]]
name = "armax"
dataset = "est"
validation = ["val"]
output = "y"
inputs = ["u"]
structures = ["armax"]
na = [2, 2]
nb = [2, 2]
nc = [1, 2]
nk = [3, 3]
"#;
    let outcome = run(dir.path(), &scenario(&file, ident));
    let models = dir.path().join("results/dryer/models");
    let arx = PolyModel::load(&models.join("arx.json")).expect("model saved");
    let (a, b) = (arx.a(), &arx.b()[0]);
    for (got, want) in a
        .iter()
        .zip([1.0, -1.2737387, 0.3935461])
        .chain(b.iter().zip([0.0, 0.0, 0.0, 0.0666179, 0.0444819]))
    {
        assert!((got - want).abs() < 1e-6, "{got} vs {want}");
    }
    let arx_sel = outcome.summary.identify[0]
        .selected
        .as_ref()
        .expect("selected");
    assert!(
        (arx_sel.loss_v - 0.00168531).abs() < 1e-8 && (arx_sel.fpe - 0.00173148).abs() < 1e-8,
        "V {} FPE {}",
        arx_sel.loss_v,
        arx_sel.fpe
    );
    let armax_sel = outcome.summary.identify[1]
        .selected
        .as_ref()
        .expect("selected");
    let (fa, fm) = (
        arx_sel.validation[0].fit_percent,
        armax_sel.validation[0].fit_percent,
    );
    println!(
        "dryer validation fit: ARX {fa:.3} %, {} {fm:.3} %",
        armax_sel.label
    );
    assert!(fm >= fa - 1e-9, "ARMAX {fm} worse than ARX {fa}");
    let table = std::fs::read_to_string(models.join("armax_search.csv")).expect("table");
    assert_eq!(
        table.lines().count(),
        3,
        "header and two candidates:\n{table}"
    );
    let report =
        std::fs::read_to_string(dir.path().join("results/dryer/report.md")).expect("report");
    assert!(
        report.contains("A(q) = 1 - 1.274 q^-1 + 0.3935 q^-2"),
        "{report}"
    );
}

#[test]
fn a_failing_candidate_is_reported_and_does_not_stop_the_search() {
    let dir = common::tempdir();
    // 40 samples of a first-order system: orders up to 20 leave too few rows for the largest.
    let mut csv = String::from("u,y\n");
    let mut x = 0.0;
    for k in 0..40 {
        let u = if (k / 3) % 2 == 0 { 1.0 } else { -1.0 } * (1.0 + 0.1 * (k % 5) as f64);
        // A little deterministic measurement noise keeps the criteria finite.
        let noise = 0.01 * (((k * 7919) % 13) as f64 / 6.0 - 1.0);
        csv.push_str(&format!("{u},{}\n", x + noise));
        x = 0.7 * x + 0.5 * u;
    }
    common::write(dir.path(), "d.csv", &csv);
    let text = r#"name = "small"
[[datasets]]
name = "d"
file = "d.csv"
inputs = ["u"]
outputs = ["y"]
sample_time_secs = 1.0
[[identify]]
name = "arx"
dataset = "d"
output = "y"
inputs = ["u"]
structures = ["arx", "armax"]
na = [1, 20]
nb = [1, 1]
nc = [1, 1]
nk = [1, 1]
select = "aic"
"#;
    let outcome = run(dir.path(), text);
    let id = &outcome.summary.identify[0];
    println!(
        "{} candidates, {} failed, selected {:?}",
        id.candidates,
        id.failed,
        id.selected.as_ref().map(|s| &s.label)
    );
    assert_eq!(id.candidates, 40);
    assert!(id.failed > 0 && id.failed < id.candidates);
    let table = std::fs::read_to_string(dir.path().join("results/small/models/arx_search.csv"))
        .expect("table");
    assert!(table.contains("failed:") && table.contains(",ok,"));
    let sel = id.selected.as_ref().expect("a model is selected");
    assert!(
        sel.estimation_fit_percent > 95.0,
        "the first-order system fits: {}",
        sel.estimation_fit_percent
    );
}

#[test]
fn bad_identify_requests_are_errors_naming_the_key() {
    let dir = common::tempdir();
    common::write(dir.path(), "d.csv", "u,y\n1,0\n2,1\n1,2\n0,1\n");
    let base = "name = \"b\"\n[[datasets]]\nname = \"d\"\nfile = \"d.csv\"\ninputs = [\"u\"]\noutputs = [\"y\"]\nsample_time_secs = 1.0\n[[identify]]\nname = \"m\"\noutput = \"y\"\ninputs = [\"u\"]\nstructures = [\"arx\"]\n";
    for (extra, needle) in [
        (
            "dataset = \"nope\"\nselect = \"aic\"\n",
            "identify[0].dataset",
        ),
        (
            "dataset = \"d\"\nna = [3, 1]\nselect = \"aic\"\n",
            "identify[0].na",
        ),
        ("dataset = \"d\"\n", "identify[0].select"),
        (
            "dataset = \"d\"\nselect = \"aic\"\nstructures2 = 1\n",
            "unknown field `structures2`",
        ),
        (
            "dataset = \"d\"\nselect = \"aic\"\nresid_lags = 0\n",
            "identify[0].resid_lags",
        ),
        (
            "dataset = \"d\"\nselect = \"aic\"\ntruth = { realisations = 0 }\n",
            "identify[0].truth.realisations",
        ),
        (
            "dataset = \"d\"\nselect = \"aic\"\ntruth = { cost_ratio = nan }\n",
            "identify[0].truth.cost_ratio",
        ),
        (
            "dataset = \"d\"\nselect = \"aic\"\ntruth = { periodz = 2 }\n",
            "unknown field `periodz`",
        ),
    ] {
        let path = common::write(dir.path(), "b.toml", &format!("{base}{extra}"));
        let err = Scenario::load(&path).expect_err("rejected").to_string();
        assert!(err.contains(needle), "{needle}: {err}");
    }
}

#[test]
fn a_held_out_fraction_validates_and_the_correlation_delay_is_reported() {
    let dir = common::tempdir();
    // y follows u by 4 samples through a first-order lag.
    let mut csv = String::from("u,y\n");
    let (mut x, mut hist) = (0.0, vec![0.0; 4]);
    for k in 0..600 {
        let u = if ((k * 37) % 101) < 50 { 1.0 } else { -1.0 };
        hist.insert(0, u);
        let delayed = hist.pop().unwrap_or(0.0);
        x = 0.5 * x + delayed;
        let noise = 0.01 * (((k * 7919) % 13) as f64 / 6.0 - 1.0);
        csv.push_str(&format!("{u},{}\n", x + noise));
    }
    common::write(dir.path(), "d.csv", &csv);
    let text = r#"name = "frac"
[[datasets]]
name = "d"
file = "d.csv"
inputs = ["u"]
outputs = ["y"]
sample_time_secs = 0.5
[[identify]]
name = "arx"
dataset = "d"
estimation_fraction = 0.7
correlation_window_secs = 5.0
output = "y"
inputs = ["u"]
structures = ["arx"]
na = [1, 3]
nb = [1, 3]
nk = [1, 6]
"#;
    let outcome = run(dir.path(), text);
    let id = &outcome.summary.identify[0];
    assert_eq!(id.validation, vec!["d_val".to_string()]);
    let d = &id.correlation_delays[0];
    println!(
        "delay {} samples, r = {:.3}; selected {:?}",
        d.lag_samples,
        d.coefficient,
        id.selected.as_ref().map(|s| &s.label)
    );
    assert_eq!(d.lag_samples, 4);
    let sel = id.selected.as_ref().expect("selected");
    assert!(sel.label.contains("nk=[4]"), "{}", sel.label);
    assert!(id.scoring.contains("free-run simulation"));
    println!("validation fit {:.2} %", sel.validation[0].fit_percent);
    // Free run from zero initial conditions: the first samples of the held-out tail are a transient.
    assert!(sel.validation[0].fit_percent > 80.0);
}

#[test]
fn k_step_prediction_scoring_is_available_and_stated() {
    let file = dryer();
    let dir = common::tempdir();
    let ident = "[[identify]]\nname = \"arx\"\ndataset = \"est\"\nvalidation = [\"val\"]\noutput = \"y\"\ninputs = [\"u\"]\nstructures = [\"arx\"]\nna = [2, 2]\nnb = [2, 2]\nnk = [3, 3]\nprediction_steps = 1\n";
    let outcome = run(dir.path(), &scenario(&file, ident));
    let id = &outcome.summary.identify[0];
    assert!(
        id.scoring.contains("1-step-ahead prediction"),
        "{}",
        id.scoring
    );
    let fit = id.selected.as_ref().expect("selected").validation[0].fit_percent;
    println!("dryer ARX one-step validation fit {fit:.2} %");
    // The same model scores 55.1 % in free-run simulation on this record.
    assert!(
        fit > 75.0,
        "one-step prediction is much easier than simulation: {fit}"
    );
}

#[test]
fn residual_lags_beyond_the_record_are_an_error_naming_the_key_and_entry() {
    let dir = common::tempdir();
    let mut csv = String::from("u,y\n");
    for k in 0..40 {
        let u = if (k * 7) % 5 < 2 { 1.0 } else { -1.0 };
        csv.push_str(&format!("{u},{}\n", 0.5 * u + 0.01 * ((k * 13) % 7) as f64));
    }
    common::write(dir.path(), "d.csv", &csv);
    let text = "name = \"lags\"\n[[datasets]]\nname = \"d\"\nfile = \"d.csv\"\ninputs = [\"u\"]\noutputs = [\"y\"]\nsample_time_secs = 1.0\n[[identify]]\nname = \"m\"\ndataset = \"d\"\nestimation_fraction = 0.5\noutput = \"y\"\ninputs = [\"u\"]\nstructures = [\"arx\"]\nselect = \"aic\"\nresid_lags = 25\n";
    let path = common::write(dir.path(), "lags.toml", text);
    let scenario = Scenario::load(&path).expect("loads");
    let out = common::tempdir();
    let options = plantbench::run::RunOptions {
        out_dir: out.path().to_path_buf(),
        sink: Some(plantbench::record::Sink::None),
        progress: false,
    };
    let err = plantbench::run::run_scenario(&scenario, &options).expect_err("20 samples < 27");
    let mut chain = err.to_string();
    let mut cause = std::error::Error::source(&err);
    while let Some(c) = cause {
        chain.push_str(&format!(": {c}"));
        cause = c.source();
    }
    for needle in ["[[identify]] `m`", "resid_lags", "d_val"] {
        assert!(chain.contains(needle), "{needle}: {chain}");
    }
}
