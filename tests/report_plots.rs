//! The SVG plots of `report.md` and `COMPARISON.md`: every plot parses as XML, every plot the
//! report links exists (and every written plot is linked), the figures the report's tables
//! show equal those in `summary.json`, and equal runs write byte-identical plots.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plantbench::compare::Comparison;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions};

/// The servomotor with a small ARX/ARMAX order search validated on a smooth record, and a
/// step response of two controller sets on the robot.
fn scenario() -> String {
    format!(
        r#"name = "plots_fixture"
seed = 7
robot = "{robot}"
[simulation]
physics_dt_secs = 0.01
sample_time_secs = 0.01
[[experiments]]
name = "prbs"
duration_secs = 15.0
[[experiments.channels]]
input = "r"
signal = {{ kind = "prbs", order = 9, clock_samples = 5, low = -0.5, high = 0.5 }}
[[experiments]]
name = "smooth"
duration_secs = 12.0
[[experiments.channels]]
input = "r"
signal = {{ kind = "cubic_chain", min = -1.0, max = 1.0, segments = 6, min_duration_secs = 1.0, max_duration_secs = 3.0, min_step = 0.3, start = 0.0 }}
[[identify]]
name = "servo"
dataset = "prbs"
validation = ["smooth", "prbs"]
output = "theta"
inputs = ["r"]
structures = ["arx", "armax"]
na = [1, 3]
nb = [1, 2]
nc = [1, 2]
nk = [1, 1]

[[controllers]]
name = "soft"
[[controllers.loops]]
input = "r"
output = "theta"
controller = {{ kind = "pid", kp = 1.0, ki = 0.5, kd = 0.0, output_limit = 2.0 }}
[[controllers]]
name = "stiff"
[[controllers.loops]]
input = "r"
output = "theta"
controller = {{ kind = "pid", kp = 3.0, ki = 1.0, kd = 0.0, output_limit = 2.0 }}

[[control]]
name = "step"
duration_secs = 4.0
controllers = ["soft", "stiff"]
[[control.references]]
output = "theta"
unit = "si"
signal = {{ kind = "step", at_secs = 0.5, to = 0.5 }}
"#,
        robot = common::root()
            .join("robots/servomotor/servomotor.toml")
            .display()
    )
}

/// Run the fixture into `dir/results`; the result folder.
fn run(dir: &Path) -> PathBuf {
    let path = common::write(dir, "s.toml", &scenario());
    let s = Scenario::load(&path).expect("scenario loads");
    run_scenario(
        &s,
        &RunOptions {
            out_dir: dir.join("results"),
            sink: Some(plantbench::record::Sink::None),
            progress: false,
        },
    )
    .expect("scenario runs")
    .results_dir
}

/// Parse `bytes` as XML; the root element's name and attributes.
fn parse_svg(path: &Path) -> (String, BTreeMap<String, String>) {
    let text = std::fs::read_to_string(path).expect("SVG reads");
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut root = None;
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Start(e)) | Ok(quick_xml::events::Event::Empty(e)) => {
                if root.is_none() {
                    let attrs = e
                        .attributes()
                        .map(|a| {
                            let a = a.expect("attribute parses");
                            (
                                String::from_utf8_lossy(a.key.as_ref()).into_owned(),
                                String::from_utf8_lossy(&a.value).into_owned(),
                            )
                        })
                        .collect();
                    root = Some((
                        String::from_utf8_lossy(e.name().as_ref()).into_owned(),
                        attrs,
                    ));
                }
            }
            Ok(quick_xml::events::Event::Eof) => break,
            Ok(_) => {}
            Err(e) => panic!("{}: not XML: {e}", path.display()),
        }
    }
    root.unwrap_or_else(|| panic!("{}: no element", path.display()))
}

/// Every `![caption](target)` of a Markdown text.
fn image_links(md: &str) -> Vec<String> {
    md.split("![")
        .skip(1)
        .filter_map(|rest| rest.split_once("](")?.1.split_once(')'))
        .map(|(target, _)| target.to_string())
        .collect()
}

/// The body rows of the Markdown table whose header row starts with `header`, as cells.
fn table_rows(section: &str, header: &str) -> Vec<Vec<String>> {
    let mut lines = section.lines().skip_while(|l| !l.starts_with(header));
    lines.next();
    lines.next(); // the |---| line
    lines
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split('|')
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect()
}

/// The report's section that starts with heading `heading` (up to the next `## `).
fn section<'a>(md: &'a str, heading: &str) -> &'a str {
    let start = md
        .find(heading)
        .unwrap_or_else(|| panic!("no section {heading}"));
    let rest = &md[start + heading.len()..];
    &md[start..start + heading.len() + rest.find("\n## ").unwrap_or(rest.len())]
}

/// `shown` (a table cell printed with `digits` decimals) equals `value` to that precision.
fn shows(shown: &str, value: f64, digits: i32) -> bool {
    let parsed: f64 = shown.parse().unwrap_or(f64::NAN);
    (parsed - value).abs() <= 0.5 * 10f64.powi(-digits) + 1e-12 * value.abs()
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().expect("a number")
}

#[test]
fn report_plots_exist_parse_match_the_summary_and_repeat_byte_for_byte() {
    let (a, b) = (common::tempdir(), common::tempdir());
    let dir = run(a.path());
    let md = std::fs::read_to_string(dir.join("report.md")).expect("report.md");

    // Every linked plot exists, lies under plots/, and parses as an 800 px wide SVG.
    let links = image_links(&md);
    let kinds = ["_fit.svg", "_poles.svg", "_landscape.svg", "_responses.svg"];
    for kind in kinds {
        assert!(
            links.iter().any(|l| l.ends_with(kind)),
            "no {kind} plot linked: {links:?}"
        );
    }
    for l in &links {
        assert!(l.starts_with("plots/") && l.ends_with(".svg"), "{l}");
        let path = dir.join(l);
        assert!(path.is_file(), "{l} linked but missing");
        let (name, attrs) = parse_svg(&path);
        assert_eq!(name, "svg", "{l}");
        assert_eq!(attrs.get("width").map(String::as_str), Some("800"), "{l}");
    }
    // Two validation records, two fit plots; and no plot is written without a link.
    assert_eq!(links.iter().filter(|l| l.ends_with("_fit.svg")).count(), 2);
    let mut written: Vec<String> = std::fs::read_dir(dir.join("plots"))
        .expect("plots folder")
        .map(|e| format!("plots/{}", e.expect("entry").file_name().to_string_lossy()))
        .collect();
    written.sort();
    let mut linked = links.clone();
    linked.sort();
    assert_eq!(written, linked);

    // The report's tables show the figures of summary.json (read as plain JSON).
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("summary.json")).expect("summary.json"))
            .expect("summary parses");
    let mut checked = 0;
    for id in summary["identify"].as_array().expect("identify") {
        let name = id["name"].as_str().expect("name");
        let sec = section(&md, &format!("## Identification `{name}`"));
        let rows = table_rows(sec, "| validation record |");
        let scores = id["selected"]["validation"].as_array().expect("scores");
        assert_eq!(rows.len(), scores.len(), "{name}");
        for (row, score) in rows.iter().zip(scores) {
            assert_eq!(row[0], score["record"].as_str().expect("record"));
            assert!(
                shows(&row[1], f(&score["fit_percent"]), 2),
                "{row:?} vs {score}"
            );
            assert!(
                shows(&row[2], f(&score["error_percent"]), 2),
                "{row:?} vs {score}"
            );
            checked += 2;
        }
    }
    for e in summary["experiments"].as_array().expect("experiments") {
        let name = e["name"].as_str().expect("name");
        let sec = section(&md, &format!("## {name}\n"));
        let rows = table_rows(sec, "| channel |");
        let channels = e["channels"].as_array().expect("channels");
        assert_eq!(rows.len(), channels.len(), "{name}");
        for (row, c) in rows.iter().zip(channels) {
            assert_eq!(row[0], c["name"].as_str().expect("channel"));
            for (cell, key) in row[3..6].iter().zip(["min", "max", "last"]) {
                assert!(
                    shows(cell, f(&c[key]), 5),
                    "{name} {row:?}: {key} {}",
                    c[key]
                );
                checked += 1;
            }
        }
    }
    let control = section(&md, "## Control");
    let rows = table_rows(control, "| set | controller |");
    let metrics = summary["control"].as_array().expect("control rows");
    assert_eq!(rows.len(), metrics.len());
    for (row, m) in rows.iter().zip(metrics) {
        assert_eq!(row[0], m["set"].as_str().expect("set"));
        // IAE, ISE, ITAE, RMSE with 4 decimals.
        for (cell, key) in row[7..11].iter().zip(["iae", "ise", "itae", "rmse"]) {
            assert!(shows(cell, f(&m[key]), 4), "{row:?}: {key} {}", m[key]);
            checked += 1;
        }
    }
    println!(
        "{} plots, {checked} table figures checked against summary.json",
        links.len()
    );

    // The same scenario and seed again: byte-identical plots.
    let again = run(b.path());
    for l in &links {
        let (x, y) = (std::fs::read(dir.join(l)), std::fs::read(again.join(l)));
        assert_eq!(
            x.expect("first"),
            y.expect("second"),
            "{l} differs between runs"
        );
    }
    assert_eq!(
        md,
        std::fs::read_to_string(again.join("report.md")).expect("second report")
    );

    // compare writes its fit chart beside COMPARISON.md and links it; one bar per cell.
    let c = Comparison::from_dirs(&[dir.clone(), again.clone()]).expect("compares");
    let out = a.path().join("cmp/COMPARISON.md");
    let chart = plantbench::compare::write_markdown(&c, &out)
        .expect("writes")
        .expect("a chart for identification results");
    assert_eq!(chart, a.path().join("cmp/COMPARISON_fits.svg"));
    let cmp_md = std::fs::read_to_string(&out).expect("COMPARISON.md");
    assert_eq!(
        image_links(&cmp_md),
        vec!["COMPARISON_fits.svg".to_string()]
    );
    let (name, _) = parse_svg(&chart);
    assert_eq!(name, "svg");
    let svg = std::fs::read_to_string(&chart).expect("chart");
    assert!(!c.fit.cells.is_empty());
    for cell in &c.fit.cells {
        assert!(
            svg.contains(&cell.column),
            "{} not in the legend",
            cell.column
        );
        assert!(svg.contains(&cell.row), "{} not labelled", cell.row);
    }
}
