//! Logging the identification and control stages from their traces.
//!
//! Identification, under `/identify/<entry>`:
//! - `<record>/measured`, `<record>/simulated`, `<record>/predicted` (k-step, when scored),
//!   `<record>/hw_simulated` (Hammerstein-Wiener), `<record>/residual` (measured - simulated):
//!   time series of the validation record's length, records one after another on `sim_time`
//!   and each from 0 on `run_time`;
//! - `summary`: a Markdown table of the fits, the selected model and the delays;
//! - `landscape`, `pole_zero`, `nonlinearities`, `correlation`: static 2D plots drawn with
//!   their own axes (`<plot>/series/<name>` holds each curve or point set);
//! - `residuals/<record>/...` and `bode/<input>/...`: the model diagnostics (see
//!   `diagnostics`).
//!
//! Control runs are datasets (`/outputs/<run>`, `/inputs/<run>`, `/references/<run>`,
//! `/controller/<run>`); this module only records which of them the Control tab overlays.

mod diagnostics;
mod plot;

use crate::error::Result;
use crate::report::palette::CHART_PALETTE;
use crate::report::traces::{ControlTraces, Curve, IdentifyTraces, ValidationTrace};
pub use plot::plot_bounds;
use plot::{Plot, PlotSeries, Style};

use super::layout::{ControlViews, IdentifyViews};
use super::rerun_log::rec_err;
use super::Recorder;

/// Fits below this are drawn at it (a diverged simulation has a fit of -1e6 %).
const FIT_FLOOR: f64 = -100.0;

/// Colour `i` of the recording's 2D plots.
fn color(i: usize) -> [u8; 3] {
    CHART_PALETTE[i % CHART_PALETTE.len()]
}

impl Recorder {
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
        for v in &t.validations {
            let record = self.log_validation(&root, t, v)?;
            views.records.push(record);
            self.end_experiment(v.measured.len() as f64 * t.sample_time_secs);
        }
        let mut plots = Vec::new();
        if !t.landscape.is_empty() {
            plots.push((landscape_title(&t.name), "landscape".into(), landscape(t)));
        }
        if !t.pole_zero.is_empty() {
            plots.push((pole_zero_title(&t.name), "pole_zero".into(), pole_zero(t)));
        }
        for (i, c) in t.hw_curves.iter().enumerate() {
            plots.push((
                nonlinearity_title(&t.name, &c.block, &c.signal),
                format!("nonlinearities/{}", entity_name(&c.block)),
                nonlinearity(i, c),
            ));
        }
        if !t.correlation.is_empty() {
            plots.push((
                correlation_title(&t.name),
                "correlation".into(),
                correlation(t),
            ));
        }
        for (title, leaf, plot) in plots {
            let entity = format!("{root}/{leaf}");
            let bounds = self.log_plot(&entity, &plot)?;
            views.plots.push((title, entity, bounds));
        }
        views.residuals = self.log_residuals(&root, t)?;
        views.bode = self.log_bode(&root, t)?;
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

    /// One validation record's overlays (measured, simulated, predicted, Hammerstein-Wiener)
    /// and its residual; returns the record, the overlay paths and the residual's path.
    fn log_validation(
        &mut self,
        root: &str,
        t: &IdentifyTraces,
        v: &ValidationTrace,
    ) -> Result<(String, Vec<String>, String)> {
        let unit = &t.unit;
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
        Ok((v.record.clone(), overlays, residual))
    }
}

/// Fit against total order, one colour per structure, the selected candidate in black.
fn landscape(t: &IdentifyTraces) -> Plot {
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
            color: color(i),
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
    Plot {
        x_label: "parameters (na + nb + nc + nd + nf)".into(),
        y_label: format!("fit % (floor {FIT_FLOOR})"),
        series,
        equal: false,
        include: Vec::new(),
        log_x: false,
        legend_step: 14.0,
    }
}

/// The z plane: the unit circle, each model's poles and (darker) zeros per input.
fn pole_zero(t: &IdentifyTraces) -> Plot {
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
        let color = color(i);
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
    Plot {
        x_label: "Re z".into(),
        y_label: "Im z".into(),
        series,
        equal: true,
        include: vec![[-1.1, -1.1], [1.1, 1.1]],
        log_x: false,
        legend_step: 14.0,
    }
}

/// Nonlinearity `i` of the Hammerstein-Wiener model on its grid.
fn nonlinearity(i: usize, c: &Curve) -> Plot {
    Plot {
        x_label: c.signal.clone(),
        y_label: format!("{}({})", c.block, c.signal),
        series: vec![PlotSeries {
            name: c.block.clone(),
            color: color(i),
            style: Style::Line,
            points: c.x.iter().zip(&c.value).map(|(x, v)| [*x, *v]).collect(),
        }],
        equal: false,
        include: Vec::new(),
        log_x: false,
        legend_step: 14.0,
    }
}

/// Each input's cross-correlation with the output, and the delay read from it.
fn correlation(t: &IdentifyTraces) -> Plot {
    let mut series = Vec::new();
    for (i, c) in t.correlation.iter().enumerate() {
        let color = color(i);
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
    Plot {
        x_label: "lag [samples]".into(),
        y_label: "r".into(),
        series,
        equal: false,
        include: vec![[0.0, 0.0]],
        log_x: false,
        legend_step: 14.0,
    }
}

impl Recorder {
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
            views.add_loop(&t.control, &t.run, &l.output, &l.unit, &l.input);
            if l.model_output.is_some() {
                if let Some((_, out)) = views
                    .outputs
                    .iter_mut()
                    .find(|(n, _)| n.starts_with(&format!("{}: {} [", t.control, l.output)))
                {
                    out.push(format!("/references/{}/{}_y_model", t.run, l.output));
                }
            }
            for g in &l.gains {
                views
                    .gains
                    .push(format!("/controller/{}/{}_{}", t.run, l.output, g.name));
            }
        }
    }
}

/// View titles of the identification plots (shared with the planned layout).
pub fn landscape_title(entry: &str) -> String {
    format!("{entry}: fit against order")
}

/// See [`landscape_title`].
pub fn pole_zero_title(entry: &str) -> String {
    format!("{entry}: poles and zeros (|z| clamped at 3)")
}

/// See [`landscape_title`].
pub fn nonlinearity_title(entry: &str, block: &str, signal: &str) -> String {
    format!("{entry}: nonlinearity {block} of {signal}")
}

/// See [`landscape_title`].
pub fn correlation_title(entry: &str) -> String {
    format!("{entry}: cross-correlation")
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
    md.push_str(&diagnostics::residual_summary(t));
    md.push_str(&format!(
        "{} candidates fitted. Overlays: records follow each other on `sim_time`; each starts at 0 on `run_time`.\n",
        t.landscape.len()
    ));
    md
}
