//! Logging the identification and control stages from their traces.
//!
//! Identification, under `/identify/<entry>`:
//! - `<record>/measured`, `<record>/simulated`, `<record>/predicted` (k-step, when scored),
//!   `<record>/hw_simulated` (Hammerstein-Wiener), `<record>/residual` (measured - simulated):
//!   time series of the validation record's length, records one after another on `sim_time`
//!   and each from 0 on `run_time`;
//! - `summary`: a Markdown table of the fits, the selected model and the delays;
//! - `landscape`, `pole_zero`, `nonlinearities`, `correlation`: static 2D plots drawn with
//!   their own axes (`<plot>/series/<name>` holds each curve or point set).
//!
//! Control runs are datasets (`/outputs/<run>`, `/inputs/<run>`, `/references/<run>`,
//! `/controller/<run>`); this module only records which of them the Control tab overlays.

use crate::error::Result;
use crate::report::traces::{ControlTraces, IdentifyTraces};

use super::layout::{ControlViews, IdentifyViews};
use super::rerun_log::rec_err;
use super::Recorder;

/// Canvas of a 2D plot, in scene units.
const PLOT_W: f64 = 400.0;
const PLOT_H: f64 = 260.0;
/// Fits below this are drawn at it (a diverged simulation has a fit of -1e6 %).
const FIT_FLOOR: f64 = -100.0;

/// How a plot series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Style {
    Line,
    Points,
}

struct PlotSeries {
    name: String,
    color: [u8; 3],
    style: Style,
    points: Vec<[f64; 2]>,
}

struct Plot {
    x_label: String,
    y_label: String,
    series: Vec<PlotSeries>,
    /// Equal scales on both axes (the z plane).
    equal: bool,
    /// Points the axes must include.
    include: Vec<[f64; 2]>,
}

const COLORS: [[u8; 3]; 6] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
];

/// Round tick positions covering `[lo, hi]`.
fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-12);
    let raw = span / 4.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * span && out.len() < 12 {
        out.push(if t.abs() < 1e-12 * span { 0.0 } else { t });
        t += step;
    }
    out
}

fn fmt_tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

impl Recorder {
    /// Draw a plot at `entity` as static 2D primitives: frame, ticks with labels, axis
    /// labels, a legend, and each series under `series/<name>`. y grows upwards.
    fn log_plot(&self, entity: &str, plot: &Plot) -> Result<()> {
        let Some(rec) = &self.rec else { return Ok(()) };
        let all = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(&plot.include)
            .filter(|p| p[0].is_finite() && p[1].is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in all {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        if x0 > x1 {
            return Ok(());
        }
        let pad = |lo: f64, hi: f64| {
            let m = ((hi - lo) * 0.05).max(1e-9 + 0.05 * lo.abs().max(hi.abs()));
            (lo - m, hi + m)
        };
        (x0, x1) = pad(x0, x1);
        (y0, y1) = pad(y0, y1);
        let (w, h) = if plot.equal {
            // One scale on both axes: the canvas takes the data's aspect.
            let s = PLOT_H / (y1 - y0).max((x1 - x0) * PLOT_H / PLOT_W);
            ((x1 - x0) * s, (y1 - y0) * s)
        } else {
            (PLOT_W, PLOT_H)
        };
        let map = |p: [f64; 2]| -> [f32; 2] {
            [
                ((p[0] - x0) / (x1 - x0) * w) as f32,
                (h - (p[1] - y0) / (y1 - y0) * h) as f32,
            ]
        };
        let (wf, hf) = (w as f32, h as f32);
        let grey = rerun::Color::from_rgb(150, 150, 150);
        rec.log_static(
            format!("{entity}/frame"),
            &rerun::LineStrips2D::new([[[0.0, 0.0], [wf, 0.0], [wf, hf], [0.0, hf], [0.0, 0.0]]])
                .with_colors([grey])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )
        .map_err(rec_err)?;
        let xt = ticks(x0, x1);
        let yt = ticks(y0, y1);
        let mut tick_lines = Vec::new();
        let mut tick_pos = Vec::new();
        let mut tick_labels = Vec::new();
        for x in &xt {
            let [px, _] = map([*x, y0]);
            tick_lines.push(vec![[px, hf], [px, hf + 4.0]]);
            tick_pos.push([px, hf + 12.0]);
            tick_labels.push(fmt_tick(*x));
        }
        for y in &yt {
            let [_, py] = map([x0, *y]);
            tick_lines.push(vec![[0.0, py], [-4.0, py]]);
            tick_pos.push([-22.0, py]);
            tick_labels.push(fmt_tick(*y));
        }
        rec.log_static(
            format!("{entity}/ticks"),
            &rerun::LineStrips2D::new(tick_lines)
                .with_colors([grey])
                .with_radii([rerun::Radius::new_ui_points(0.5)]),
        )
        .map_err(rec_err)?;
        rec.log_static(
            format!("{entity}/tick_labels"),
            &rerun::Points2D::new(tick_pos)
                .with_labels(tick_labels)
                .with_radii([rerun::Radius::new_ui_points(0.1)])
                .with_colors([grey])
                .with_show_labels(true),
        )
        .map_err(rec_err)?;
        rec.log_static(
            format!("{entity}/axis_labels"),
            &rerun::Points2D::new([[wf / 2.0, hf + 28.0], [-22.0, -14.0]])
                .with_labels([plot.x_label.clone(), plot.y_label.clone()])
                .with_radii([rerun::Radius::new_ui_points(0.1)])
                .with_colors([grey])
                .with_show_labels(true),
        )
        .map_err(rec_err)?;
        for (i, s) in plot.series.iter().enumerate() {
            let [r, g, b] = s.color;
            let color = rerun::Color::from_rgb(r, g, b);
            let pts: Vec<[f32; 2]> = s
                .points
                .iter()
                .filter(|p| p[0].is_finite() && p[1].is_finite())
                .map(|p| map(*p))
                .collect();
            let path = format!("{entity}/series/{}", entity_name(&s.name));
            match s.style {
                Style::Line => rec.log_static(
                    path.as_str(),
                    &rerun::LineStrips2D::new([pts])
                        .with_colors([color])
                        .with_radii([rerun::Radius::new_ui_points(1.5)]),
                ),
                Style::Points => rec.log_static(
                    path.as_str(),
                    &rerun::Points2D::new(pts)
                        .with_colors([color])
                        .with_radii([rerun::Radius::new_ui_points(4.0)]),
                ),
            }
            .map_err(rec_err)?;
            // Legend, top right, one line per series.
            let y = 10.0 + 14.0 * i as f32;
            rec.log_static(
                format!("{entity}/legend/{}", entity_name(&s.name)),
                &rerun::Points2D::new([[wf - 110.0, y]])
                    .with_labels([s.name.clone()])
                    .with_colors([color])
                    .with_radii([rerun::Radius::new_ui_points(4.0)])
                    .with_show_labels(true),
            )
            .map_err(rec_err)?;
        }
        Ok(())
    }

    /// Log one identification entry: overlays per validation record, its summary, and the
    /// landscape, pole-zero, nonlinearity and correlation plots it has.
    pub fn log_identify(&mut self, t: &IdentifyTraces) -> Result<()> {
        if self.rec.is_none() {
            return Ok(());
        }
        let root = format!("/identify/{}", entity_name(&t.name));
        let mut views = IdentifyViews {
            name: t.name.clone(),
            summary: format!("{root}/summary"),
            ..IdentifyViews::default()
        };
        let unit = &t.unit;
        for v in &t.validations {
            let base = format!("{root}/{}", entity_name(&v.record));
            let mut overlays = Vec::new();
            let mut series = |leaf: &str, name: String, values: &[f64]| -> Result<()> {
                let path = format!("{base}/{leaf}");
                self.log_series(&path, &name, values, t.sample_time_secs)?;
                overlays.push(path);
                Ok(())
            };
            series(
                "measured",
                format!("{} measured [{unit}]", v.record),
                &v.measured,
            )?;
            series(
                "simulated",
                format!("simulated, fit {:.1} % [{unit}]", v.simulation_fit_percent),
                &v.simulated,
            )?;
            if let Some(p) = &v.predicted {
                series(
                    "predicted",
                    format!(
                        "{}-step prediction, fit {:.1} % [{unit}]",
                        p.steps, p.fit_percent
                    ),
                    &p.values,
                )?;
            }
            if let (Some(hw), Some(fit)) = (&v.hw_simulated, v.hw_fit_percent) {
                series(
                    "hw_simulated",
                    format!("Hammerstein-Wiener, fit {fit:.1} % [{unit}]"),
                    hw,
                )?;
            }
            let residual = format!("{base}/residual");
            self.log_series(
                &residual,
                &format!("{} measured - simulated [{unit}]", v.record),
                &v.residual(),
                t.sample_time_secs,
            )?;
            views.records.push((v.record.clone(), overlays, residual));
            self.end_experiment(v.measured.len() as f64 * t.sample_time_secs);
        }
        if !t.landscape.is_empty() {
            let mut structures: Vec<&str> = Vec::new();
            for p in &t.landscape {
                if !structures.contains(&p.structure.as_str()) {
                    structures.push(&p.structure);
                }
            }
            let mut series: Vec<PlotSeries> = structures
                .iter()
                .enumerate()
                .map(|(i, s)| PlotSeries {
                    name: s.to_string(),
                    color: COLORS[i % COLORS.len()],
                    style: Style::Points,
                    points: t
                        .landscape
                        .iter()
                        .filter(|p| p.structure == *s)
                        .map(|p| [p.total_order as f64, p.fit_percent.max(FIT_FLOOR)])
                        .collect(),
                })
                .collect();
            if let Some(sel) = t.landscape.iter().find(|p| p.selected) {
                series.push(PlotSeries {
                    name: format!("selected: {}", sel.label),
                    color: [0, 0, 0],
                    style: Style::Points,
                    points: vec![[sel.total_order as f64, sel.fit_percent.max(FIT_FLOOR)]],
                });
            }
            let entity = format!("{root}/landscape");
            self.log_plot(
                &entity,
                &Plot {
                    x_label: "parameters (na + nb + nc + nd + nf)".into(),
                    y_label: format!("fit % (floor {FIT_FLOOR})"),
                    series,
                    equal: false,
                    include: Vec::new(),
                },
            )?;
            views
                .plots
                .push((format!("{}: fit against order", t.name), entity));
        }
        if !t.pole_zero.is_empty() {
            let circle: Vec<[f64; 2]> = (0..=128)
                .map(|k| {
                    let a = k as f64 / 128.0 * std::f64::consts::TAU;
                    [a.cos(), a.sin()]
                })
                .collect();
            let mut series = vec![PlotSeries {
                name: "unit circle".into(),
                color: [150, 150, 150],
                style: Style::Line,
                points: circle,
            }];
            // Far roots would squash the circle to a dot: draw them clamped to |z| <= 3.
            let clamp = |z: &[f64; 2]| {
                let r = (z[0] * z[0] + z[1] * z[1]).sqrt();
                if r > 3.0 {
                    [z[0] * 3.0 / r, z[1] * 3.0 / r]
                } else {
                    *z
                }
            };
            for (i, pz) in t.pole_zero.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                series.push(PlotSeries {
                    name: format!("{} poles ({})", pz.model, pz.input),
                    color,
                    style: Style::Points,
                    points: pz.poles.iter().map(clamp).collect(),
                });
                if !pz.zeros.is_empty() {
                    // Zeros in a darker shade of their input's colour.
                    let [r, g, b] = color;
                    series.push(PlotSeries {
                        name: format!("{} zeros ({})", pz.model, pz.input),
                        color: [r / 2, g / 2, b / 2],
                        style: Style::Points,
                        points: pz.zeros.iter().map(clamp).collect(),
                    });
                }
            }
            let entity = format!("{root}/pole_zero");
            self.log_plot(
                &entity,
                &Plot {
                    x_label: "Re z".into(),
                    y_label: "Im z".into(),
                    series,
                    equal: true,
                    include: vec![[-1.1, -1.1], [1.1, 1.1]],
                },
            )?;
            views.plots.push((
                format!("{}: poles and zeros (|z| clamped at 3)", t.name),
                entity,
            ));
        }
        for (i, c) in t.hw_curves.iter().enumerate() {
            let entity = format!("{root}/nonlinearities/{}", entity_name(&c.block));
            self.log_plot(
                &entity,
                &Plot {
                    x_label: c.signal.clone(),
                    y_label: format!("{}({})", c.block, c.signal),
                    series: vec![PlotSeries {
                        name: c.block.clone(),
                        color: COLORS[i % COLORS.len()],
                        style: Style::Line,
                        points: c.x.iter().zip(&c.value).map(|(x, v)| [*x, *v]).collect(),
                    }],
                    equal: false,
                    include: Vec::new(),
                },
            )?;
            views.plots.push((
                format!("{}: nonlinearity {} of {}", t.name, c.block, c.signal),
                entity,
            ));
        }
        if !t.correlation.is_empty() {
            let mut series = Vec::new();
            for (i, c) in t.correlation.iter().enumerate() {
                let color = COLORS[i % COLORS.len()];
                series.push(PlotSeries {
                    name: format!("r({}, {})", c.input, t.output),
                    color,
                    style: Style::Line,
                    points: c
                        .lags
                        .iter()
                        .zip(&c.coefficients)
                        .map(|(k, r)| [*k as f64, *r])
                        .collect(),
                });
                series.push(PlotSeries {
                    name: format!("delay {} samples ({:.3} s)", c.delay_samples, c.delay_secs),
                    color,
                    style: Style::Points,
                    points: vec![[c.delay_samples as f64, c.coefficient]],
                });
            }
            let entity = format!("{root}/correlation");
            self.log_plot(
                &entity,
                &Plot {
                    x_label: "lag [samples]".into(),
                    y_label: "r".into(),
                    series,
                    equal: false,
                    include: vec![[0.0, 0.0]],
                },
            )?;
            views
                .plots
                .push((format!("{}: cross-correlation", t.name), entity));
        }
        if let Some(rec) = &self.rec {
            rec.log_static(
                views.summary.as_str(),
                &rerun::TextDocument::new(identify_summary(t))
                    .with_media_type(rerun::MediaType::markdown()),
            )
            .map_err(rec_err)?;
        }
        self.inventory.borrow_mut().identify.push(views);
        Ok(())
    }

    /// Note a control run (its dataset is logged by `log_dataset`): the Control tab overlays
    /// every run of its `[[control]]` entry.
    pub fn log_control(&self, t: &ControlTraces) {
        if self.rec.is_none() {
            return;
        }
        let mut inv = self.inventory.borrow_mut();
        let idx = match inv.control.iter().position(|c| c.control == t.control) {
            Some(i) => i,
            None => {
                inv.control.push(ControlViews {
                    control: t.control.clone(),
                    ..ControlViews::default()
                });
                inv.control.len() - 1
            }
        };
        let views = &mut inv.control[idx];
        for l in &t.loops {
            let title = format!(
                "{}: {} [{}] against its reference",
                t.control, l.output, l.unit
            );
            let slot = match views.outputs.iter().position(|(n, _)| *n == title) {
                Some(i) => i,
                None => {
                    // The reference is the same for every run of the entry: the first's.
                    views
                        .outputs
                        .push((title, vec![format!("/references/{}/{}", t.run, l.output)]));
                    views.outputs.len() - 1
                }
            };
            let out = &mut views.outputs[slot].1;
            out.push(format!("/outputs/{}/{}", t.run, l.output));
            if l.model_output.is_some() {
                out.push(format!("/references/{}/{}_y_model", t.run, l.output));
            }
            let input = format!("/inputs/{}/{}", t.run, l.input);
            if !views.actuation.contains(&input) {
                views.actuation.push(input);
            }
            for g in &l.gains {
                views
                    .gains
                    .push(format!("/controller/{}/{}_{}", t.run, l.output, g.name));
            }
        }
    }
}

/// An entity path part: letters, digits, `_`, `-` and `.` are kept, anything else (which
/// paths would split on or escape) becomes `_`.
pub fn entity_name(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.') {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn identify_summary(t: &IdentifyTraces) -> String {
    let mut md = format!(
        "# Identification `{}`\n\nOutput `{}` [{}] from {}.\n\n",
        t.name,
        t.output,
        t.unit,
        if t.inputs.is_empty() {
            "noise only".to_string()
        } else {
            t.inputs.join(", ")
        }
    );
    match &t.selected {
        Some(l) => md.push_str(&format!("Selected model: `{l}`.\n\n")),
        None => md.push_str("No candidate fitted.\n\n"),
    }
    if let Some(l) = &t.hw_label {
        md.push_str(&format!("Hammerstein-Wiener model: `{l}`.\n\n"));
    }
    if !t.validations.is_empty() {
        md.push_str("| record | samples | simulation fit % | scored fit % | Hammerstein-Wiener fit % |\n|---|---|---|---|---|\n");
        for v in &t.validations {
            md.push_str(&format!(
                "| {} | {} | {:.2} | {:.2} | {} |\n",
                v.record,
                v.measured.len(),
                v.simulation_fit_percent,
                v.fit_percent,
                v.hw_fit_percent
                    .map_or("-".to_string(), |f| format!("{f:.2}"))
            ));
        }
        md.push('\n');
    }
    for c in &t.correlation {
        md.push_str(&format!(
            "Delay {} -> {}: {} samples ({:.4} s), r = {:.3}.\n\n",
            c.input, t.output, c.delay_samples, c.delay_secs, c.coefficient
        ));
    }
    md.push_str(&format!(
        "{} candidates fitted. Overlays: records follow each other on `sim_time`; each starts at 0 on `run_time`.\n",
        t.landscape.len()
    ));
    md
}
