//! The SVG plots of `report.md` and `COMPARISON.md`: every plot parses as XML, every plot the
//! report links exists (and every written plot is linked), the figures the report's tables
//! show equal those in `summary.json`, and equal runs write byte-identical plots.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use common::diagnostics;
use plantbench::compare::Comparison;
use plantbench::report::figures::Figures;
use plantbench::report::palette::CHART_PALETTE;
use plantbench::report::traces::StudyTraces;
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
    run_outcome(dir).results_dir
}

/// Run the fixture into `dir/results`; what it produced.
fn run_outcome(dir: &Path) -> plantbench::run::RunOutcome {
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

/// Every element of an SVG: its name, its attributes, and its text (for `<text>`).
fn elements(svg: &str) -> Vec<(String, BTreeMap<String, String>, String)> {
    let mut reader = quick_xml::Reader::from_str(svg);
    let mut out: Vec<(String, BTreeMap<String, String>, String)> = Vec::new();
    loop {
        match reader.read_event() {
            Ok(quick_xml::events::Event::Start(e)) | Ok(quick_xml::events::Event::Empty(e)) => {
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
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                out.push((name, attrs, String::new()));
            }
            Ok(quick_xml::events::Event::Text(t)) => {
                if let Some(last) = out.last_mut() {
                    last.2.push_str(&t.decode().expect("text"));
                }
            }
            // Entities (`&gt;`) come as events of their own.
            Ok(quick_xml::events::Event::GeneralRef(r)) => {
                if let Some(last) = out.last_mut() {
                    let name = r.decode().expect("entity");
                    last.2.push_str(match name.as_ref() {
                        "gt" => ">",
                        "lt" => "<",
                        "amp" => "&",
                        "quot" => "\"",
                        "apos" => "'",
                        other => panic!("entity {other}"),
                    });
                }
            }
            Ok(quick_xml::events::Event::Eof) => {
                for e in &mut out {
                    e.2 = e.2.trim().to_string();
                }
                return out;
            }
            Ok(_) => {}
            Err(e) => panic!("not XML: {e}"),
        }
    }
}

fn num(attrs: &BTreeMap<String, String>, key: &str) -> f64 {
    attrs[key]
        .parse()
        .unwrap_or_else(|_| panic!("{key}: {attrs:?}"))
}

/// `(x, y)` pixel points of a polyline.
fn polyline(attrs: &BTreeMap<String, String>) -> Vec<(f64, f64)> {
    attrs["points"]
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').expect("x,y");
            (x.parse().expect("x"), y.parse().expect("y"))
        })
        .collect()
}

/// Least-squares line `y = a + b x`; also the largest residual.
fn line_fit(points: &[(f64, f64)]) -> (f64, f64, f64) {
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = points.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let b = sxy / sxx;
    let a = my - b * mx;
    let worst = points
        .iter()
        .map(|p| (p.1 - a - b * p.0).abs())
        .fold(0.0, f64::max);
    (a, b, worst)
}

/// `#RRGGBB` of a palette colour.
fn hex(rgb: [u8; 3]) -> String {
    format!("#{:02X}{:02X}{:02X}", rgb[0], rgb[1], rgb[2])
}

/// One stem panel of a residual plot: markers at their lags and values, one per lag, and the
/// band's two lines at ±`band` in data coordinates.
fn check_stem_panel(
    els: &[&(String, BTreeMap<String, String>, String)],
    colour: &str,
    first_lag: i64,
    values: &[f64],
    band: f64,
) {
    let markers: Vec<(f64, f64)> = els
        .iter()
        .filter(|(n, a, _)| n == "circle" && a["fill"] == colour && a["r"] == "3")
        .map(|(_, a, _)| (num(a, "cx"), num(a, "cy")))
        .collect();
    assert_eq!(markers.len(), values.len(), "one marker per lag ({colour})");
    // x is the lag, y the value, each through one linear map.
    let by_lag: Vec<(f64, f64)> = markers
        .iter()
        .enumerate()
        .map(|(k, m)| ((first_lag + k as i64) as f64, m.0))
        .collect();
    let (_, dx, worst) = line_fit(&by_lag);
    assert!(
        dx > 5.0 && worst <= 1.0,
        "lags map to x: {dx} px/lag, off {worst}"
    );
    let by_value: Vec<(f64, f64)> = markers.iter().zip(values).map(|(m, v)| (*v, m.1)).collect();
    let (y0, dy, worst) = line_fit(&by_value);
    assert!(dy < 0.0 && worst <= 1.0, "values map to y: off {worst} px");
    let bands: Vec<Vec<(f64, f64)>> = els
        .iter()
        .filter(|(n, a, _)| n == "polyline" && a["stroke"] == colour)
        .map(|(_, a, _)| polyline(a))
        .filter(|p| p.len() == 2 && p[0].1 == p[1].1 && (p[1].0 - p[0].0).abs() > 200.0)
        .collect();
    assert_eq!(bands.len(), 2, "two band lines in {colour}");
    let mut levels: Vec<f64> = bands.iter().map(|p| (p[0].1 - y0) / dy).collect();
    levels.sort_by(f64::total_cmp);
    let tol = 1.5 / dy.abs();
    assert!(
        (levels[0] + band).abs() <= tol && (levels[1] - band).abs() <= tol,
        "bands at {levels:?}, want ±{band}"
    );
    // The band spans every lag.
    let (lo, hi) = (markers[0].0, markers[markers.len() - 1].0);
    assert!(bands
        .iter()
        .all(|p| p[0].0.min(p[1].0) <= lo && p[0].0.max(p[1].0) >= hi));
}

#[test]
fn residual_plots_draw_one_marker_per_lag_and_the_bands_where_they_are() {
    let mut t = diagnostics::traces("servo", &["r", "u2"]);
    diagnostics::fill(
        &mut t,
        &["smooth", "prbs"],
        "ARMAX na=2 nb=[2] nc=1 nk=[1]",
        false,
    );
    // The second record: closed loop, and a structure without a noise model.
    for r in t.residuals.iter_mut().filter(|r| r.record == "prbs") {
        r.residuals.closed_loop = true;
        r.residuals.whiteness_expected = false;
    }
    let traces = StudyTraces {
        identify: vec![t.clone()],
        control: Vec::new(),
    };
    let figures = Figures::plan(&traces);
    let links = &figures.links.identify["servo"];
    let files: Vec<(&str, &str)> = links
        .residuals
        .iter()
        .map(|(r, l)| (r.as_str(), l.file.as_str()))
        .collect();
    assert_eq!(
        files,
        vec![
            ("smooth", "plots/residuals_servo_smooth.svg"),
            ("prbs", "plots/residuals_servo_prbs.svg")
        ],
        "the selected model's, one per record"
    );
    let rendered: BTreeMap<String, String> = figures
        .render(&traces)
        .expect("draws")
        .into_iter()
        .collect();
    assert_eq!(
        rendered,
        {
            let again: BTreeMap<String, String> = figures
                .render(&traces)
                .expect("draws")
                .into_iter()
                .collect();
            again
        },
        "deterministic"
    );
    for (record, file) in files {
        let r = &t
            .residuals
            .iter()
            .find(|r| r.selected && r.record == record)
            .expect("selected")
            .residuals;
        let els = elements(&rendered[file]);
        let texts: Vec<&str> = els
            .iter()
            .filter(|e| e.0 == "text")
            .map(|e| e.2.as_str())
            .collect();
        // The second panel starts at its title: split the elements there.
        let split = els
            .iter()
            .position(|e| e.0 == "text" && e.2.starts_with("independence:"))
            .unwrap_or_else(|| panic!("no independence title: {texts:?}"));
        let (top, bottom): (Vec<_>, Vec<_>) =
            (els[..split].iter().collect(), els[split..].iter().collect());
        check_stem_panel(
            &top,
            &hex(CHART_PALETTE[0]),
            0,
            &r.autocorrelation,
            r.band_99,
        );
        for (i, (u, values)) in r.cross_correlation.iter().enumerate() {
            check_stem_panel(
                &bottom,
                &hex(CHART_PALETTE[i]),
                -(r.lags as i64),
                values,
                r.cross_band_99[u],
            );
        }
        if record == "smooth" {
            assert!(
                texts.contains(&"whiteness: Ljung-Box p = 0.09, passed; 2/25 lags outside"),
                "{texts:?}"
            );
            assert!(
                texts.contains(&"independence: failed; 2 lags outside (r 1, u2 1)"),
                "{texts:?}"
            );
        } else {
            assert!(
                texts.contains(
                    &"no noise model: whiteness not expected (p = 0.09); 2/25 lags outside"
                ),
                "{texts:?}"
            );
            assert!(
                texts
                    .iter()
                    .any(|s| s.ends_with("(lags >= 0 judged: closed loop)")),
                "{texts:?}"
            );
            assert!(texts.contains(&"not judged (closed loop)"));
        }
    }
}

#[test]
fn bode_plot_has_a_gain_and_a_phase_panel_per_input_on_a_log_axis_spanning_the_data() {
    let inputs = ["r", "u2"];
    let mut t = diagnostics::traces("servo", &inputs);
    diagnostics::fill(&mut t, &["smooth"], "ARMAX na=2 nb=[2] nc=1 nk=[1]", false);
    let bode = t.bode.clone().expect("bode");
    let traces = StudyTraces {
        identify: vec![t],
        control: Vec::new(),
    };
    let figures = Figures::plan(&traces);
    let link = figures.links.identify["servo"]
        .bode
        .clone()
        .expect("a Bode plot");
    assert_eq!(link.file, "plots/bode_servo.svg");
    let rendered: BTreeMap<String, String> = figures
        .render(&traces)
        .expect("draws")
        .into_iter()
        .collect();
    let els = elements(&rendered[&link.file]);
    let texts: Vec<&str> = els
        .iter()
        .filter(|e| e.0 == "text")
        .map(|e| e.2.as_str())
        .collect();
    assert_eq!(els[0].1.get("width").map(String::as_str), Some("800"));
    // Two panels per input: a gain and a phase axis each.
    for (want, n) in [
        ("gain (dB)", 2),
        ("phase (deg)", 2),
        ("frequency (Hz)", 4),
        ("r: gain", 1),
        ("u2: phase", 1),
    ] {
        assert_eq!(
            texts.iter().filter(|s| **s == want).count(),
            n,
            "{want}: {texts:?}"
        );
    }
    // The first model: one polyline per panel, x linear in log10 f.
    let model = &bode.curves[3];
    let freqs = &model.frf.frequencies_hz;
    let lines: Vec<Vec<(f64, f64)>> = els
        .iter()
        .filter(|(n, a, _)| {
            n == "polyline" && a["stroke"] == hex(CHART_PALETTE[0]) && a["stroke-width"] == "2"
        })
        .map(|(_, a, _)| polyline(a))
        .filter(|p| p.len() > 2)
        .collect();
    assert_eq!(lines.len(), 2 * inputs.len(), "the model in every panel");
    let by_log_f: Vec<(f64, f64)> = freqs
        .iter()
        .zip(&lines[0])
        .map(|(f, p)| (f.log10(), p.0))
        .collect();
    assert_eq!(lines[0].len(), freqs.len());
    let (x0, dx, worst) = line_fit(&by_log_f);
    assert!(worst <= 1.0, "x is linear in log f: off {worst} px");
    let px = |f: f64| x0 + dx * f.log10();
    // The data span the axis: 0.05 to 20 Hz take up nearly the whole plot width, and the
    // decade ticks sit where the data put them.
    let span = px(20.0) - px(0.05);
    assert!(
        span > 0.85 * (800.0 - 80.0 - 32.0) && px(0.05) > 80.0 && px(20.0) < 800.0,
        "{span}"
    );
    for (label, f) in [("0.1", 0.1), ("1", 1.0), ("10", 10.0)] {
        assert!(
            els.iter()
                .any(|(n, a, s)| n == "text" && s == label && (num(a, "x") - px(f)).abs() <= 3.0),
            "tick {label} at {} px",
            px(f)
        );
    }
    // The truth thick and black; etfe dots, the one at -200 dB left out and counted.
    let truth = els
        .iter()
        .filter(|(n, a, _)| n == "polyline" && a["stroke"] == "#000000" && a["stroke-width"] == "3")
        .filter(|(_, a, _)| polyline(a).len() > 2)
        .count();
    assert_eq!(truth, 2 * inputs.len());
    let dots = els
        .iter()
        .filter(|(n, a, _)| n == "circle" && a["fill"] == "#AFAFAF" && a["r"] == "2")
        .count();
    assert_eq!(dots, inputs.len() * (2 * diagnostics::ETFE_POINTS - 1));
    assert!(texts.contains(&"etfe (1 off scale)"), "{texts:?}");
    // The excited band shaded in every panel from 0.1 to 10 Hz.
    let shades: Vec<(f64, f64)> = els
        .iter()
        .filter(|(n, a, _)| n == "rect" && a["fill"] == "#E69F00" && num(a, "width") > 100.0)
        .map(|(_, a, _)| (num(a, "x"), num(a, "x") + num(a, "width")))
        .collect();
    assert_eq!(shades.len(), 2 * inputs.len());
    for (lo, hi) in shades {
        assert!(
            (lo - px(0.1)).abs() <= 2.0 && (hi - px(10.0)).abs() <= 2.0,
            "{lo}..{hi}"
        );
    }
    assert!(texts.contains(&"excited band 0.100 - 10.0 Hz"), "{texts:?}");
}

/// From the line starting `marker` up to the next record or subsection.
fn subsection<'a>(text: &'a str, marker: &str) -> &'a str {
    let start = text.find(marker).unwrap_or_else(|| panic!("no {marker}"));
    let rest = &text[start + marker.len()..];
    let end = [rest.find("\nOn `"), rest.find("\n### ")]
        .into_iter()
        .flatten()
        .min()
        .unwrap_or(rest.len());
    &text[start..start + marker.len() + end]
}

/// No residual analysis, frequency response or error anywhere: as before they existed.
fn clear_diagnostics(summary: &mut plantbench::record::Summary, traces: &mut StudyTraces) {
    for id in &mut summary.identify {
        id.spa = None;
        id.etfe = None;
        id.truth = None;
        if let Some(m) = &mut id.selected {
            m.truth_frf_error.clear();
            m.spa_frf_error.clear();
            m.validation.iter_mut().for_each(|v| v.residuals = None);
        }
        for b in &mut id.structure_bests {
            b.truth_frf_error.clear();
            b.spa_frf_error.clear();
            b.validation.iter_mut().for_each(|v| v.residuals = None);
        }
        if let Some(hw) = &mut id.hammerstein_wiener {
            hw.truth_frf_error.clear();
            hw.spa_frf_error.clear();
            hw.validation.iter_mut().for_each(|v| v.residuals = None);
        }
    }
    for t in &mut traces.identify {
        t.residuals.clear();
        t.bode = None;
    }
}

fn frf_error(input: &str, mean: f64, worst: f64) -> plantbench::freq::FrfError {
    plantbench::freq::FrfError {
        input: input.into(),
        mean_relative_error: mean,
        worst_gain_error_db: worst,
        frequencies: 30,
    }
}

#[test]
fn report_tabulates_residuals_and_frequency_errors_and_links_their_plots() {
    use plantbench::record::frequency_summary::{ExcitedSignal, TruthSummary};
    use plantbench::report::report_markdown;
    let dir = common::tempdir();
    let outcome = run_outcome(dir.path());
    let (mut summary, mut traces) = (outcome.summary, outcome.traces);
    clear_diagnostics(&mut summary, &mut traces);
    let bare = report_markdown(&summary, &traces);
    for absent in [
        "### Residual analysis",
        "### Frequency response",
        "residuals_",
        "bode_",
    ] {
        assert!(
            !bare.contains(absent),
            "{absent} written though nothing was computed"
        );
    }

    // The selected model and the other structure's best on both records; the second record
    // closed loop; the truth, and each model's errors against it and spa.
    let id = &mut summary.identify[0];
    let selected = id.selected.as_mut().expect("a selection");
    let label = selected.label.clone();
    for (k, v) in selected.validation.iter_mut().enumerate() {
        v.residuals = Some(diagnostics::residuals(25, &["r"], k == 1, k as u64));
    }
    selected.truth_frf_error = vec![frf_error("r", 0.0312, 0.47)];
    selected.spa_frf_error = vec![frf_error("r", 0.1184, 1.93)];
    let records: Vec<String> = selected
        .validation
        .iter()
        .map(|v| v.record.clone())
        .collect();
    // A second structure's best, by hand (the fixture's search may keep one structure).
    let mut other = id.structure_bests[0].clone();
    other.structure = "OE".into();
    other.label = "OE nb=[1] nf=1 nk=[1]".into();
    id.structure_bests.push(other);
    let other = id.structure_bests.last_mut().expect("pushed");
    let other_label = other.label.clone();
    other.validation = id.selected.as_ref().expect("selection").validation.clone();
    for v in &mut other.validation {
        if let Some(r) = &mut v.residuals {
            r.whiteness_passed = false;
            r.independence_passed = true;
        }
    }
    other.truth_frf_error = vec![frf_error("r", 0.2501, 3.08)];
    let note = "A nonlinear plant has a best linear approximation at every excitation level.";
    id.truth = Some(TruthSummary {
        frf: diagnostics::bode(&["r"]).curves[2].frf.clone(),
        band_hz: [0.1, 10.0],
        excited: vec![ExcitedSignal {
            channel: "r".into(),
            kind: "input".into(),
            rms: 0.5,
            offset: 0.0,
        }],
        realisations: 4,
        periods: 3,
        settling_periods: 1,
        period_samples: 512,
        simulated_secs: 81.92,
        note: note.into(),
    });
    let names: Vec<&str> = records.iter().map(String::as_str).collect();
    diagnostics::fill(&mut traces.identify[0], &names, &label, false);
    let md = report_markdown(&summary, &traces);
    let sec = section(&md, "## Identification `servo`");
    let resid = subsection(sec, "\n### Residual analysis");
    assert!(
        resid.contains(
            "Residuals: one-step prediction errors from zero initial conditions, start-up dropped."
        ),
        "{resid}"
    );
    let structure_of = |l: &str| {
        summary.identify[0]
            .structure_bests
            .iter()
            .find(|b| b.label == l)
            .map(|b| b.structure.clone())
            .expect("a structure")
    };
    for (k, record) in records.iter().enumerate() {
        let part = subsection(sec, &format!("\nOn `{record}`:"));
        let rows = table_rows(part, "| structure | model | Ljung-Box Q |");
        assert_eq!(rows.len(), 2, "{part}");
        let closed = if k == 1 { " (lags >= 0)" } else { "" };
        let want = [
            (
                format!("{} (selected)", structure_of(&label)),
                &label,
                "passed",
                format!("failed (1 lags outside){closed}"),
            ),
            (
                structure_of(&other_label),
                &other_label,
                "failed",
                format!("passed{closed}"),
            ),
        ];
        for (row, (structure, model, white, indep)) in rows.iter().zip(&want) {
            assert_eq!(&row[0], structure);
            assert_eq!(&row[1], *model);
            assert_eq!(row[2..6], ["31.25", "0.09", "23", "2/25"]);
            assert_eq!(row[6], *white);
            assert_eq!(&row[7], indep);
        }
        let links = image_links(part);
        assert_eq!(links, vec![format!("plots/residuals_servo_{record}.svg")]);
    }
    assert!(sec.contains("independence is judged on lags >= 0 only"));
    let freq = subsection(sec, "\n### Frequency response");
    assert!(freq.contains(&format!("The truth is {note}")), "{freq}");
    assert_eq!(image_links(freq), vec!["plots/bode_servo.svg".to_string()]);
    let rows = table_rows(freq, "| structure | model | input |");
    assert_eq!(
        rows,
        vec![
            vec![
                format!("{} (selected)", structure_of(&label)),
                label.clone(),
                "r".into(),
                "0.0312".into(),
                "0.47".into(),
                "0.1184".into(),
                "1.93".into()
            ],
            vec![
                structure_of(&other_label),
                other_label.clone(),
                "r".into(),
                "0.2501".into(),
                "3.08".into(),
                "-".into(),
                "-".into()
            ],
        ]
    );
    // Every linked plot is drawn.
    let drawn: Vec<String> = Figures::plan(&traces)
        .render(&traces)
        .expect("draws")
        .into_iter()
        .map(|(f, _)| f)
        .collect();
    for l in image_links(&md) {
        assert!(drawn.contains(&l), "{l} linked, not drawn");
    }
}
