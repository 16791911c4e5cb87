//! `plantbench compare` on hand-made result folders with known fits (means, t intervals and
//! paired differences computed here independently), and `--baseline` regression checks.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::Path;
use std::process::Command;

use common::summaries::{self, frf, hammerstein_wiener, identify, residuals};
use plantbench::compare::{Comparison, Figure, Format, Verdict};
use plantbench::record::control_summary::LoopMetrics;
use plantbench::record::summary::IdentifySummary;
use plantbench::record::Summary;

/// Student t, two-sided 95 %, 3 degrees of freedom, from the printed tables.
const T_975_3: f64 = 3.182_446_305;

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
    summaries::summary("handmade", "arm", seed, identify, control)
}

/// A sweep's case folder: `case.json` and `summary.json`.
fn write_case(root: &Path, seed: u64, s: &Summary) {
    let dir = root.join(&s.scenario).join("cases");
    summaries::write_case(&dir, &format!("seed={seed}"), seed, s);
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
    // Folders without residuals or frequency-response errors (older versions) add nothing.
    assert!(c.truth_frf.is_empty() && c.spa_frf.is_empty() && c.residuals.is_empty());
    assert!(c.rankings.is_empty());
    for absent in ["true plant", "`spa`", "Residual tests", "ranks"] {
        assert!(!md.contains(absent), "{absent} in {md}");
    }
    for key in ["truth_frf", "spa_frf", "rankings", "residuals"] {
        assert!(json.get(key).is_none(), "{key} in the JSON");
    }
    assert!(
        !csv.contains("residuals,") && !csv.contains("frf_error"),
        "{csv}"
    );
}

/// Student t, two-sided 95 %, 1 degree of freedom, from the printed tables.
const T_975_1: f64 = 12.706_204_736;

/// Mean and Student-t half-width of `v`.
fn mean_hw(v: &[f64], t: f64) -> (f64, f64) {
    let (m, sd) = mean_sd(v);
    (m, t * sd / (v.len() as f64).sqrt())
}

fn close(got: f64, want: f64, what: &str) {
    assert!((got - want).abs() < 1e-9, "{what}: {got} vs {want}");
}

/// The selection `label` on records v0, v1 with fits `fit -+ 1`, residual verdicts
/// (whiteness, independence) per record, and a truth error of `truth` (a fraction, the mean
/// of its two inputs' `truth -+ 0.01`) and a spa error of `spa`.
fn scored(
    name: &str,
    label: &str,
    fit: f64,
    verdicts: [(bool, bool); 2],
    expected: bool,
    truth: Option<f64>,
    spa: f64,
) -> IdentifySummary {
    let mut id = identify(name, "q1", label, &[fit - 1.0, fit + 1.0]);
    id.inputs = vec!["u1".into(), "u2".into()];
    let m = id.selected.as_mut().unwrap();
    for (v, (white, independent)) in m.validation.iter_mut().zip(verdicts) {
        v.residuals = Some(residuals(white, expected, independent, 0.5));
    }
    if let Some(t) = truth {
        m.truth_frf_error = vec![frf("u1", t - 0.01, 1.0), frf("u2", t + 0.01, 2.0)];
    }
    m.spa_frf_error = vec![frf("u1", spa, 1.5), frf("u2", spa, 2.5)];
    id
}

#[test]
fn compare_tables_truth_errors_residual_pass_rates_and_ranking_disagreements() {
    let dir = common::tempdir();
    // Simulated arm, 4 seeds: OE fits better than ARX, the HW model best of all, but ARX is
    // closest to the true plant in every case.
    let (t, f) = (true, false);
    let arx_fit = [70.0, 72.0, 71.0, 75.0];
    let arx_truth = [0.10, 0.12, 0.11, 0.13];
    let arx_white = [[t, t], [t, f], [t, t], [f, t]];
    let arx_indep = [[t, t], [t, t], [t, f], [t, t]];
    let oe_fit = [74.0, 76.0, 75.0, 78.0];
    let oe_truth = [0.15, 0.16, 0.14, 0.17];
    let oe_white = [[t, f], [f, t], [f, f], [f, f]];
    let hw_fit = [80.0, 81.0, 79.0, 82.0];
    let hw_truth = [0.20, 0.22, 0.18, 0.24];
    let hw_label = "HW nb=[1, 1] nf=[2, 2] nk=[1, 1] in=[dead_zone, identity] out=identity";
    for i in 0..4 {
        let arx_verdicts = [
            (arx_white[i][0], arx_indep[i][0]),
            (arx_white[i][1], arx_indep[i][1]),
        ];
        let arx = scored(
            "q1_arx",
            "ARX na=2 nb=[2 2] nk=[1 1]",
            arx_fit[i],
            arx_verdicts,
            true,
            Some(arx_truth[i]),
            0.5,
        );
        let mut oe = scored(
            "q1_oe",
            "OE nb=[2 2] nf=[2 2] nk=[1 1]",
            oe_fit[i],
            [(oe_white[i][0], true), (oe_white[i][1], true)],
            false,
            Some(oe_truth[i]),
            0.6,
        );
        oe.hammerstein_wiener = Some(hammerstein_wiener(
            hw_label,
            &[hw_fit[i], hw_fit[i]],
            vec![residuals(f, f, t, 1e-4), residuals(f, f, t, 1e-5)],
            vec![frf("u1", hw_truth[i], 3.0), frf("u2", hw_truth[i], 3.0)],
        ));
        write_case(
            dir.path(),
            i as u64 + 1,
            &summary(i as u64 + 1, vec![arx, oe], Vec::new()),
        );
    }
    // Measured data, 2 seeds: no truth, so the spa table; OE fits better, ARX agrees better.
    let (arx_spa, oe_spa) = ([0.20, 0.30], [0.25, 0.40]);
    for i in 0..2 {
        let mut ids = vec![
            scored(
                "y_arx",
                "ARX na=1 nb=[1 1] nk=[1 1]",
                60.0 + i as f64,
                [(t, t); 2],
                true,
                None,
                arx_spa[i],
            ),
            scored(
                "y_oe",
                "OE nb=[1 1] nf=[1 1] nk=[1 1]",
                65.0 + i as f64,
                [(t, t); 2],
                false,
                None,
                oe_spa[i],
            ),
        ];
        for id in &mut ids {
            id.dataset = "dryer".into();
            id.output = "y".into();
            for v in &mut id.selected.as_mut().unwrap().validation {
                v.residuals = None;
            }
        }
        let s = summaries::summary("dryer_data", "none", i as u64 + 1, ids, Vec::new());
        write_case(dir.path(), i as u64 + 1, &s);
    }
    let c = Comparison::from_dirs(&[dir.path().to_path_buf()]).unwrap();
    assert_eq!(c.cases, 6);
    assert_eq!(c.fit.rows, ["arm q1", "dryer y"]);

    // Truth table: 100 x the mean over inputs, per case; means and t intervals over seeds.
    let truth = &c.truth_frf;
    assert_eq!(truth.figure, Figure::TruthFrfError);
    assert_eq!(truth.rows, ["arm q1"], "no truth for the measured data");
    assert_eq!(truth.columns, ["ARX", "OE", "HW dead_zone/identity"]);
    let pct = |v: &[f64]| v.iter().map(|x| 100.0 * x).collect::<Vec<f64>>();
    let cell = |col: &str| truth.cells.iter().find(|x| x.column == col).unwrap();
    for (col, values) in [
        ("ARX", &arx_truth),
        ("OE", &oe_truth),
        ("HW dead_zone/identity", &hw_truth),
    ] {
        let (m, hw) = mean_hw(&pct(values), T_975_3);
        let s = &cell(col).stats;
        assert_eq!(s.n, 4, "{col}");
        close(s.mean, m, col);
        close(s.half_width.unwrap(), hw, col);
    }
    // ARX: 11.5 [9.446, 13.554]; the lowest error is the best in every case.
    close(cell("ARX").stats.mean, 11.5, "ARX truth mean");
    close(
        cell("ARX").stats.half_width.unwrap(),
        T_975_3 * (5.0f64 / 3.0).sqrt() / 2.0,
        "ARX hw",
    );
    assert_eq!((cell("ARX").best_count, cell("OE").best_count), (4, 0));
    // OE - ARX, paired by case: 5, 4, 3, 4 points; mean 4, sd sqrt(2/3).
    let p = truth
        .pairs
        .iter()
        .find(|p| p.minuend == "OE" && p.subtrahend == "ARX")
        .unwrap();
    assert_eq!(p.figure, Figure::TruthFrfError);
    close(p.stats.mean, 4.0, "OE - ARX");
    close(
        p.stats.half_width.unwrap(),
        T_975_3 * (2.0f64 / 3.0).sqrt() / 2.0,
        "OE - ARX hw",
    );
    assert_eq!(p.verdict, Verdict::AboveZero);
    assert_eq!(truth.pairs.len(), 3);

    // Spa table: only the row without a truth; 2 seeds, t with 1 degree of freedom.
    let spa = &c.spa_frf;
    assert_eq!(spa.rows, ["dryer y"]);
    let arx = spa.cells.iter().find(|x| x.column == "ARX").unwrap();
    close(arx.stats.mean, 25.0, "spa ARX mean");
    close(arx.stats.half_width.unwrap(), T_975_1 * 5.0, "spa ARX hw");
    let d = &spa.pairs[0];
    assert_eq!((d.minuend.as_str(), d.subtrahend.as_str()), ("OE", "ARX"));
    close(d.stats.mean, 7.5, "spa OE - ARX");
    close(
        d.stats.half_width.unwrap(),
        T_975_1 * 2.5,
        "spa OE - ARX hw",
    );
    assert_eq!(d.verdict, Verdict::ContainsZero);

    // Residual pass rates over (case, record) pairs.
    let r = &c.residuals;
    assert_eq!(r.rows, ["arm q1"]);
    assert_eq!(r.columns, ["ARX", "OE", "HW dead_zone/identity"]);
    let rc = |col: &str| r.cells.iter().find(|x| x.column == col).unwrap();
    let counts = |col: &str| {
        let x = rc(col);
        (
            x.records,
            x.cases,
            x.whiteness_expected,
            x.whiteness_passed,
            x.independence_passed,
        )
    };
    assert_eq!(counts("ARX"), (8, 4, true, 6, 7));
    assert_eq!(counts("OE"), (8, 4, false, 2, 8));
    assert_eq!(counts("HW dead_zone/identity"), (8, 4, false, 0, 8));
    assert_eq!(rc("ARX").whiteness_rate(), 0.75);

    // Rankings: the fit and the error disagree on both rows.
    let sentences: Vec<String> = c.rankings.iter().map(|d| d.sentence()).collect();
    assert_eq!(
        sentences,
        [
            "arm q1: fit ranks HW dead_zone/identity first, the truth error ranks ARX first.",
            "dryer y: fit ranks OE first, the spa error ranks ARX first.",
        ]
    );

    // Markdown: the tables, the sentences under them, the pass rates.
    let md = c.render(Format::Md).unwrap();
    for want in [
        "## Frequency-response error against the true plant %",
        "| arm q1 | 11.50 [9.45, 13.55] n=4",
        "- arm q1: fit ranks HW dead_zone/identity first, the truth error ranks ARX first.",
        "| arm q1 | OE − ARX | 4 | 4.00 |",
        "There is no true plant for these rows",
        "| dryer y | 25.00 [-38.53, 88.53] n=2",
        "- dryer y: fit ranks OE first, the spa error ranks ARX first.",
        "| arm q1 | 6/8 (75 %)<br>4 cases | not expected (2/8 (25 %) white)<br>4 cases | not expected (0/8 (0 %) white)<br>4 cases |",
        "| arm q1 | 7/8 (88 %)<br>4 cases | 8/8 (100 %)<br>4 cases | 8/8 (100 %)<br>4 cases |",
    ] {
        assert!(md.contains(want), "{want} not in
{md}");
    }
    let truth_at = md.find("against the true plant").unwrap();
    assert!(md.find("- arm q1: fit ranks").unwrap() > truth_at);

    // JSON and CSV carry the new tables.
    let json: serde_json::Value = serde_json::from_str(&c.render(Format::Json).unwrap()).unwrap();
    assert_eq!(json["truth_frf"]["figure"], "truth_frf_error");
    assert_eq!(json["spa_frf"]["rows"][0], "dryer y");
    assert_eq!(json["rankings"][1]["figure_best"], "ARX");
    assert_eq!(json["residuals"]["cells"][0]["whiteness_passed"], 6);
    let csv = c.render(Format::Csv).unwrap();
    let mut reader = csv::Reader::from_reader(csv.as_bytes());
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let find = |table: &str, row: &str, column: &str, figure: &str| {
        rows.iter()
            .find(|r| &r[0] == table && &r[1] == row && &r[2] == column && &r[3] == figure)
            .unwrap_or_else(|| {
                panic!(
                    "no {table} {row} {column} {figure} in
{csv}"
                )
            })
            .iter()
            .zip(header.iter())
            .map(|(v, h)| (h.to_string(), v.to_string()))
            .collect::<std::collections::BTreeMap<String, String>>()
    };
    let t = find("structures", "arm q1", "ARX", "truth_frf_error_percent");
    assert_eq!((t["n"].as_str(), t["best_count"].as_str()), ("4", "4"));
    close(t["mean"].parse().unwrap(), 11.5, "CSV truth mean");
    find(
        "structure_pairs",
        "arm q1",
        "OE - ARX",
        "truth_frf_error_percent",
    );
    find("structures", "dryer y", "OE", "spa_frf_error_percent");
    let w = find("residuals", "arm q1", "OE", "whiteness_pass_rate");
    assert_eq!(
        (
            w["n"].as_str(),
            w["mean"].as_str(),
            w["std"].as_str(),
            w["verdict"].as_str()
        ),
        ("8", "0.25", "", "whiteness not expected")
    );
    let i = find("residuals", "arm q1", "ARX", "independence_pass_rate");
    assert_eq!((i["mean"].as_str(), i["verdict"].as_str()), ("0.875", ""));
    let structure_rows: usize = [&c.fit, &c.error, &c.truth_frf, &c.spa_frf]
        .iter()
        .map(|t| t.cells.len() + t.pairs.len())
        .sum();
    assert_eq!(rows.len(), structure_rows + 2 * r.cells.len());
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
