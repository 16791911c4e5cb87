//! `plantbench compare` on hand-made result folders with known fits (means, t intervals and
//! paired differences computed here independently), and `--baseline` regression checks.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::Path;
use std::process::Command;

use plantbench::compare::{Comparison, Figure, Format, Verdict};
use plantbench::record::control_summary::LoopMetrics;
use plantbench::record::summary::{IdentifySummary, SelectedModel, ValidationScore};
use plantbench::record::Summary;

/// Student t, two-sided 95 %, 3 degrees of freedom, from the printed tables.
const T_975_3: f64 = 3.182_446_305;

fn identify(name: &str, output: &str, label: &str, fits: &[f64]) -> IdentifySummary {
    IdentifySummary {
        name: name.into(),
        dataset: "estimation".into(),
        validation: (0..fits.len()).map(|i| format!("v{i}")).collect(),
        output: output.into(),
        inputs: vec!["u".into()],
        candidates: 1,
        failed: 0,
        selection: "validation_fit".into(),
        scoring: "free-run simulation".into(),
        search_table: String::new(),
        correlation_delays: Vec::new(),
        selected: Some(SelectedModel {
            label: label.into(),
            model_file: String::new(),
            estimation_fit_percent: 80.0,
            validation: fits
                .iter()
                .enumerate()
                .map(|(i, f)| ValidationScore {
                    record: format!("v{i}"),
                    fit_percent: *f,
                    error_percent: 100.0 - f,
                })
                .collect(),
            loss_v: 1.0,
            fpe: 1.0,
            aic: 1.0,
            bic: 1.0,
            method: String::new(),
            polynomials: String::new(),
            poles: Vec::new(),
            zeros: Vec::new(),
        }),
        hammerstein_wiener: None,
        structure_bests: Vec::new(),
        equal_orders: None,
    }
}

fn control(set: &str, iae: f64, tv: f64) -> LoopMetrics {
    LoopMetrics {
        run: format!("step-{set}"),
        control: "step".into(),
        set: set.into(),
        controller: set.into(),
        plant: "robot".into(),
        input: "v1".into(),
        output: "q1".into(),
        unit: "rad".into(),
        rise_time_secs: None,
        settling_time_secs: None,
        overshoot_percent: None,
        steady_state_error: None,
        iae,
        ise: 0.0,
        itae: 0.0,
        rmse: 0.0,
        effort: 0.0,
        peak_abs_u: 0.0,
        saturated_fraction: 0.0,
        total_variation: tv,
        model_following_iae: None,
        final_gains: Vec::new(),
    }
}

fn summary(seed: u64, identify: Vec<IdentifySummary>, control: Vec<LoopMetrics>) -> Summary {
    Summary {
        scenario: "handmade".into(),
        description: String::new(),
        scenario_file: "handmade.toml".into(),
        seed,
        robot: "arm".into(),
        plantbench_version: "0".into(),
        rapier_version: "0".into(),
        rerun_version: "0".into(),
        physics_dt_secs: 1e-3,
        solver_iterations: 1,
        sample_time_secs: 1e-2,
        experiments: Vec::new(),
        identify,
        control,
    }
}

/// A sweep's case folder: `case.json` and `summary.json`.
fn write_case(root: &Path, seed: u64, s: &Summary) {
    let id = format!("seed={seed}");
    let dir = root.join("handmade/cases").join(&id);
    std::fs::create_dir_all(&dir).unwrap();
    let case = serde_json::json!({
        "scenario": "handmade", "case": id, "overrides": [["seed", seed]],
        "status": "ok", "error": null,
    });
    std::fs::write(dir.join("case.json"), case.to_string()).unwrap();
    std::fs::write(dir.join("summary.json"), serde_json::to_string(s).unwrap()).unwrap();
}

fn mean_sd(v: &[f64]) -> (f64, f64) {
    let m = v.iter().sum::<f64>() / v.len() as f64;
    let var = v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (v.len() - 1) as f64;
    (m, var.sqrt())
}

#[test]
fn compare_reproduces_means_t_intervals_and_paired_differences() {
    let dir = common::tempdir();
    // Per case, each model's figure is the mean of its two validation records.
    let arx = [70.0, 72.0, 71.0, 75.0];
    let armax = [71.0, 73.5, 71.5, 76.0];
    let iae_gs = [1.0, 1.2, 0.9, 1.1];
    let iae_mrac = [0.8, 1.1, 0.9, 0.9];
    for i in 0..4 {
        let arx_orders = if i == 3 {
            "na=3 nb=[2] nk=[1]"
        } else {
            "na=2 nb=[2] nk=[1]"
        };
        let s = summary(
            i as u64 + 1,
            vec![
                identify(
                    "q1_arx",
                    "q1",
                    &format!("ARX {arx_orders}"),
                    &[arx[i] - 1.0, arx[i] + 1.0],
                ),
                identify(
                    "q1_armax",
                    "q1",
                    "ARMAX na=2 nb=[2] nc=1 nk=[1]",
                    &[armax[i] + 0.5, armax[i] - 0.5],
                ),
            ],
            vec![
                control("gs", iae_gs[i], 10.0),
                control("mrac", iae_mrac[i], 5.0 + i as f64),
            ],
        );
        write_case(dir.path(), i as u64 + 1, &s);
    }
    let c = Comparison::from_dirs(&[dir.path().to_path_buf()]).unwrap();
    assert_eq!(c.cases, 4);
    assert_eq!(c.fit.rows, ["arm q1"]);
    assert_eq!(c.fit.columns, ["ARX", "ARMAX"]);
    let cell = |col: &str| c.fit.cells.iter().find(|x| x.column == col).unwrap();
    for (col, values) in [("ARX", &arx), ("ARMAX", &armax)] {
        let (m, sd) = mean_sd(values);
        let got = &cell(col).stats;
        assert_eq!(got.n, 4);
        assert!((got.mean - m).abs() < 1e-12, "{col}: {} vs {m}", got.mean);
        let hw = T_975_3 * sd / 2.0;
        assert!(
            (got.half_width.unwrap() - hw).abs() < 1e-8,
            "{col}: {got:?} vs {hw}"
        );
    }
    assert_eq!(cell("ARX").orders, "na=2 nb=[2] nk=[1]");
    assert_eq!(cell("ARX").orders_count, 3);
    assert_eq!((cell("ARMAX").best_count, cell("ARX").best_count), (4, 0));
    // ARMAX - ARX, case by case: 1, 1.5, 0.5, 1.
    let d: Vec<f64> = armax.iter().zip(&arx).map(|(a, b)| a - b).collect();
    let (m, sd) = mean_sd(&d);
    let p = &c.fit.pairs[0];
    assert_eq!(
        (p.minuend.as_str(), p.subtrahend.as_str()),
        ("ARMAX", "ARX")
    );
    assert!((p.stats.mean - m).abs() < 1e-12);
    assert!((p.stats.half_width.unwrap() - T_975_3 * sd / 2.0).abs() < 1e-8);
    assert_eq!(p.verdict, Verdict::AboveZero);
    // The unpaired intervals overlap although every case favours ARMAX: why pairing matters.
    assert!(cell("ARX").stats.high() > cell("ARMAX").stats.low());
    // Error % is 100 - fit in these folders: its means mirror the fits.
    let e = c.error.cells.iter().find(|x| x.column == "ARX").unwrap();
    assert_eq!(e.stats.mean, 100.0 - mean_sd(&arx).0);
    assert_eq!(c.error.figure, Figure::ErrorPercent);
    // Controllers: mrac - gs on IAE, paired by case.
    let row = c.controllers.iter().find(|r| r.set == "mrac").unwrap();
    assert!((row.metrics["iae"].mean - mean_sd(&iae_mrac).0).abs() < 1e-12);
    let pair = c
        .controller_pairs
        .iter()
        .find(|p| p.metric == "iae")
        .unwrap();
    let d: Vec<f64> = iae_mrac.iter().zip(&iae_gs).map(|(a, b)| a - b).collect();
    let (m, sd) = mean_sd(&d);
    assert!((pair.stats.mean - m).abs() < 1e-12);
    assert!((pair.stats.half_width.unwrap() - T_975_3 * sd / 2.0).abs() < 1e-8);
    // Every format renders; JSON and CSV read back.
    let md = c.render(Format::Md).unwrap();
    assert!(
        md.contains("| arm q1 |") && md.contains("ARMAX − ARX"),
        "{md}"
    );
    let json: serde_json::Value = serde_json::from_str(&c.render(Format::Json).unwrap()).unwrap();
    assert_eq!(json["fit"]["cells"][0]["stats"]["n"], 4);
    let csv = c.render(Format::Csv).unwrap();
    let rows = csv::Reader::from_reader(csv.as_bytes()).records().count();
    assert_eq!(
        rows,
        c.fit.cells.len() + c.fit.pairs.len() + c.error.cells.len() + c.error.pairs.len() + 8 + 2
    );
}

fn plantbench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(args)
        .current_dir(common::root())
        .output()
        .expect("binary runs")
}

#[test]
fn baseline_passes_unchanged_and_names_a_fit_that_moved() {
    let dir = common::tempdir();
    let (base, fresh) = (dir.path().join("base"), dir.path().join("fresh"));
    for out in [&base, &fresh] {
        let o = plantbench(&[
            "run",
            "scenarios/servomotor_excitation.toml",
            "--no-rrd",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let junit = dir.path().join("junit.xml");
    let md = dir.path().join("summary.md");
    let args = |j: &Path| {
        vec![
            "compare".to_string(),
            fresh.display().to_string(),
            "--baseline".into(),
            base.display().to_string(),
            "--junit".into(),
            j.display().to_string(),
            "--summary".into(),
            md.display().to_string(),
        ]
    };
    let run = |a: Vec<String>| plantbench(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let o = run(args(&junit));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(std::fs::read_to_string(&md).unwrap().contains("passed"));
    // Move one validation fit by 2 points (the default tolerance is 0.5).
    let path = fresh.join("servomotor_excitation/summary.json");
    let mut s: Summary = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    let sel = s.identify[1].selected.as_mut().unwrap();
    sel.validation[0].fit_percent += 2.0;
    std::fs::write(&path, serde_json::to_string(&s).unwrap()).unwrap();
    let o = run(args(&junit));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("identify/arx31_rbs/fit_percent/smooth_validation"),
        "{err}"
    );
    let summary = std::fs::read_to_string(&md).unwrap();
    assert!(
        summary.contains("FAILED") && summary.contains("+2.000000"),
        "{summary}"
    );
    // The JUnit XML parses and counts exactly one failure.
    let xml = std::fs::read_to_string(&junit).unwrap();
    let mut reader = quick_xml::Reader::from_str(&xml);
    let (mut cases, mut failures) = (0, 0);
    loop {
        match reader.read_event().expect("well-formed XML") {
            quick_xml::events::Event::Eof => break,
            quick_xml::events::Event::Start(e) | quick_xml::events::Event::Empty(e) => {
                match e.name().as_ref() {
                    b"testcase" => cases += 1,
                    b"failure" => failures += 1,
                    _ => {}
                }
            }
            _ => {}
        }
    }
    assert_eq!(failures, 1, "{xml}");
    assert!(cases > 10, "{cases} test cases");
    // A wider tolerance for fits lets the same change pass.
    let tol = common::write(dir.path(), "tol.toml", "[fit_percent]\nabs = 3.0\n");
    let mut a = args(&junit);
    a.extend(["--tolerance".into(), tol.display().to_string()]);
    assert!(run(a).status.success());
    let bad = common::write(dir.path(), "bad.toml", "[fit_precent]\nabs = 3.0\n");
    let mut a = args(&junit);
    a.extend(["--tolerance".into(), bad.display().to_string()]);
    let o = run(a);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("fit_precent"));
}
