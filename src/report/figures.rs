//! Which plots a run's report shows, the files they go to beside `report.md`, their captions,
//! and their SVG, all from the series the stages produced. The plan (names and captions) is
//! computed without drawing, so the Markdown writer and the file writer agree on every link.

use std::collections::BTreeMap;

use super::plots::{self, Line, Panel, RootSet, Stroke};
use super::traces::{ControlTraces, IdentifyTraces, StudyTraces};
use crate::error::Result;

mod diagnostics;
use diagnostics::{bode_plot, residuals_plot};

/// Folder of the plots, beside `report.md`.
pub const PLOTS_DIR: &str = "plots";

/// One plot as the report links it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PlotLink {
    /// Alternative text and caption.
    pub caption: String,
    /// Path relative to `report.md`, e.g. `plots/id_rec_fit.svg`.
    pub file: String,
}

impl PlotLink {
    /// The Markdown image line, `![caption](file)`, with a blank line before and after.
    pub fn markdown(&self) -> String {
        let caption = self.caption.replace(['[', ']'], "");
        format!("\n![{caption}]({})\n", self.file)
    }
}

/// The plots of one identification entry, by where they go in its section.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct IdentifyLinks {
    /// Measured versus simulated output, one per validation record.
    pub fits: Vec<PlotLink>,
    /// Pole-zero maps (the selected model, then the Hammerstein-Wiener model's).
    pub poles: Vec<PlotLink>,
    /// Fit against total order over every candidate.
    pub landscape: Option<PlotLink>,
    /// The selected model's residual analysis, per validation record: `(record, plot)`.
    pub residuals: Vec<(String, PlotLink)>,
    /// Gain and phase of the data estimates, the truth and the models.
    pub bode: Option<PlotLink>,
}

/// Every plot of a report, by section.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ReportLinks {
    /// By `[[identify]]` name.
    pub identify: BTreeMap<String, IdentifyLinks>,
    /// By `[[control]]` name: the responses of its controller sets.
    pub control: BTreeMap<String, Vec<PlotLink>>,
}

#[derive(Clone, Debug)]
enum Kind {
    Fit {
        identify: usize,
        record: usize,
    },
    Poles {
        identify: usize,
        model: &'static str,
    },
    Landscape {
        identify: usize,
    },
    Residuals {
        identify: usize,
        trace: usize,
    },
    Bode {
        identify: usize,
    },
    Responses {
        control: String,
    },
}

#[derive(Clone, Debug)]
struct Planned {
    link: PlotLink,
    kind: Kind,
}

/// The plots of one run: what to draw and where it goes.
#[derive(Clone, Debug)]
pub struct Figures {
    /// The links, by section, for the Markdown writer.
    pub links: ReportLinks,
    planned: Vec<Planned>,
}

/// `name` with every character outside `[A-Za-z0-9_-]` replaced by `_`, for a file name.
pub fn file_stem(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `name (unit)`, or the name alone without a unit.
fn with_unit(name: &str, unit: &str) -> String {
    if unit.is_empty() {
        name.to_string()
    } else {
        format!("{name} ({unit})")
    }
}

/// Whether a validation trace has anything to draw.
fn drawable(v: &[f64]) -> bool {
    v.iter().any(|x| x.is_finite())
}

/// The plots planned so far and the files they took.
#[derive(Default)]
struct Planner {
    planned: Vec<Planned>,
    used: Vec<String>,
}

impl Planner {
    /// Plan a plot in a file of its own, even when two names sanitize alike.
    fn push(&mut self, caption: String, stem: String, kind: Kind) {
        let mut name = format!("{PLOTS_DIR}/{stem}.svg");
        let mut n = 2;
        while self.used.contains(&name) {
            name = format!("{PLOTS_DIR}/{stem}_{n}.svg");
            n += 1;
        }
        self.used.push(name.clone());
        self.planned.push(Planned {
            link: PlotLink {
                caption,
                file: name,
            },
            kind,
        });
    }

    /// Identification `i`'s landscape, a fit plot per drawable record, and its pole-zero maps.
    fn identify(&mut self, i: usize, t: &IdentifyTraces) {
        let id = file_stem(&t.name);
        if t.landscape
            .iter()
            .any(|p| p.fit_percent.is_finite() && p.fit_percent >= plots::LANDSCAPE_FLOOR_PERCENT)
        {
            self.push(
                format!(
                    "{}: validation fit of every candidate against its total order",
                    t.name
                ),
                format!("{id}_landscape"),
                Kind::Landscape { identify: i },
            );
        }
        for (r, v) in t.validations.iter().enumerate() {
            if !drawable(&v.measured) {
                continue;
            }
            self.push(
                format!(
                    "{}: measured and simulated {} on {}",
                    t.name, t.output, v.record
                ),
                format!("{id}_{}_fit", file_stem(&v.record)),
                Kind::Fit {
                    identify: i,
                    record: r,
                },
            );
        }
        for (model, what, suffix) in [
            ("linear", "the selected model", "poles"),
            (
                "hw",
                "the Hammerstein-Wiener model's linear block",
                "hw_poles",
            ),
        ] {
            let mut roots = t.pole_zero.iter().filter(|p| p.model == model);
            if roots.any(|p| !p.poles.is_empty() || !p.zeros.is_empty()) {
                self.push(
                    format!("{}: poles and zeros of {what}", t.name),
                    format!("{id}_{suffix}"),
                    Kind::Poles { identify: i, model },
                );
            }
        }
        self.diagnostics(i, t, &id);
    }

    /// One responses plot per `[[control]]` entry with a drawable run, in first-run order.
    fn controls(&mut self, control: &[ControlTraces]) {
        let mut controls: Vec<&str> = Vec::new();
        for c in control {
            if !controls.contains(&c.control.as_str()) {
                controls.push(&c.control);
            }
        }
        for c in controls {
            let runs: Vec<&ControlTraces> = control.iter().filter(|r| r.control == c).collect();
            if !runs
                .iter()
                .any(|r| r.loops.iter().any(|l| drawable(&l.output_values)))
            {
                continue;
            }
            self.push(
                format!("{c}: reference, output and actuation of every controller set"),
                format!("{}_responses", file_stem(c)),
                Kind::Responses {
                    control: c.to_string(),
                },
            );
        }
    }
}

/// The planned plots' links, by section, for the Markdown writer.
fn links(traces: &StudyTraces, planned: &[Planned]) -> ReportLinks {
    let mut links = ReportLinks::default();
    for p in planned {
        let link = p.link.clone();
        match &p.kind {
            Kind::Fit { identify, .. }
            | Kind::Poles { identify, .. }
            | Kind::Landscape { identify }
            | Kind::Residuals { identify, .. }
            | Kind::Bode { identify } => {
                let t = &traces.identify[*identify];
                let entry = links.identify.entry(t.name.clone()).or_default();
                match p.kind {
                    Kind::Fit { .. } => entry.fits.push(link),
                    Kind::Poles { .. } => entry.poles.push(link),
                    Kind::Residuals { trace, .. } => entry
                        .residuals
                        .push((t.residuals[trace].record.clone(), link)),
                    Kind::Bode { .. } => entry.bode = Some(link),
                    _ => entry.landscape = Some(link),
                }
            }
            Kind::Responses { control } => {
                links.control.entry(control.clone()).or_default().push(link)
            }
        }
    }
    links
}

impl Figures {
    /// Plan the plots of `traces` (nothing is drawn yet).
    pub fn plan(traces: &StudyTraces) -> Self {
        let mut planner = Planner::default();
        for (i, t) in traces.identify.iter().enumerate() {
            planner.identify(i, t);
        }
        planner.controls(&traces.control);
        let links = links(traces, &planner.planned);
        Self {
            links,
            planned: planner.planned,
        }
    }

    /// Draw every planned plot: `(file relative to report.md, SVG text)`, in plan order.
    pub fn render(&self, traces: &StudyTraces) -> Result<Vec<(String, String)>> {
        self.planned
            .iter()
            .map(|p| {
                let svg = match &p.kind {
                    Kind::Fit { identify, record } => {
                        fit_plot(&traces.identify[*identify], *record)?
                    }
                    Kind::Poles { identify, model } => {
                        poles_plot(&traces.identify[*identify], model)?
                    }
                    Kind::Landscape { identify } => {
                        let t = &traces.identify[*identify];
                        plots::landscape(
                            &format!(
                                "{}: order search ({} candidates)",
                                t.name,
                                t.landscape.len()
                            ),
                            &t.landscape,
                        )?
                    }
                    Kind::Residuals { identify, trace } => {
                        residuals_plot(&traces.identify[*identify], *trace)?
                    }
                    Kind::Bode { identify } => bode_plot(&traces.identify[*identify])?,
                    Kind::Responses { control } => responses_plot(traces, control)?,
                };
                Ok((p.link.file.clone(), svg))
            })
            .collect()
    }
}

/// `v` cut or padded (with NaN, which is not drawn) to `n` samples.
fn to_len(v: &[f64], n: usize) -> Vec<f64> {
    let mut out: Vec<f64> = v.iter().copied().take(n).collect();
    out.resize(n, f64::NAN);
    out
}

fn fit_plot(t: &IdentifyTraces, record: usize) -> Result<String> {
    let v = &t.validations[record];
    let n = v.measured.len();
    let time: Vec<f64> = (0..n).map(|k| k as f64 * t.sample_time_secs).collect();
    let simulated = to_len(&v.simulated, n);
    let predicted = v.predicted.as_ref().map(|p| (p, to_len(&p.values, n)));
    let hw = v.hw_simulated.as_ref().map(|h| to_len(h, n));
    let sim_label = format!("simulated, fit {:.1} %", v.simulation_fit_percent);
    let pred_label = predicted
        .as_ref()
        .map(|(p, _)| format!("{}-step prediction, fit {:.1} %", p.steps, p.fit_percent));
    let hw_label = format!(
        "Hammerstein-Wiener, fit {:.1} %",
        v.hw_fit_percent.unwrap_or(f64::NAN)
    );
    let mut lines = vec![
        Line {
            label: "measured",
            values: &v.measured,
            stroke: Stroke::Reference,
        },
        Line {
            label: &sim_label,
            values: &simulated,
            stroke: Stroke::Solid,
        },
    ];
    if let (Some((_, values)), Some(label)) = (&predicted, &pred_label) {
        lines.push(Line {
            label,
            values,
            stroke: Stroke::Solid,
        });
    }
    if let Some(values) = &hw {
        lines.push(Line {
            label: &hw_label,
            values,
            stroke: Stroke::Solid,
        });
    }
    let panel = Panel {
        title: t.selected.clone().unwrap_or_default(),
        y_label: with_unit(&t.output, &t.unit),
        lines,
    };
    plots::time_panels(
        &format!("{}: {} on {}", t.name, t.output, v.record),
        &time,
        &[panel],
    )
}

fn poles_plot(t: &IdentifyTraces, model: &str) -> Result<String> {
    let sets: Vec<RootSet<'_>> = t
        .pole_zero
        .iter()
        .filter(|p| p.model == model)
        .map(|p| RootSet {
            input: &p.input,
            poles: &p.poles,
            zeros: &p.zeros,
        })
        .collect();
    let label = match model {
        "hw" => t.hw_label.clone(),
        _ => t.selected.clone(),
    };
    plots::pole_zero(&format!("{}: {}", t.name, label.unwrap_or_default()), &sets)
}

/// One `[[control]]` entry: per output, the reference and every set's output; per input,
/// every set's actuation; over the longest run's time.
fn responses_plot(traces: &StudyTraces, control: &str) -> Result<String> {
    let runs: Vec<&ControlTraces> = traces
        .control
        .iter()
        .filter(|r| r.control == control)
        .collect();
    let ts = runs.first().map_or(1.0, |r| r.sample_time_secs);
    let n = runs
        .iter()
        .flat_map(|r| &r.loops)
        .map(|l| l.output_values.len())
        .max()
        .unwrap_or(0);
    let time: Vec<f64> = (0..n).map(|k| k as f64 * ts).collect();
    // (output, unit) and (input, unit) in order of first appearance.
    let mut outputs: Vec<(&str, &str)> = Vec::new();
    let mut inputs: Vec<(&str, &str)> = Vec::new();
    for l in runs.iter().flat_map(|r| &r.loops) {
        if !outputs.iter().any(|o| o.0 == l.output) {
            outputs.push((&l.output, &l.unit));
        }
        if !inputs.iter().any(|i| i.0 == l.input) {
            inputs.push((&l.input, &l.input_unit));
        }
    }
    // Owned, padded series first; the panels borrow them.
    // One colour per controller set, whichever controller each of its loops runs (the
    // metrics table names them).
    let label = |r: &ControlTraces, _controller: &str| r.set.clone();
    let mut series: Vec<(String, Vec<f64>)> = Vec::new();
    // (title, y label, lines as (series index, stroke)).
    type PanelSpec = (String, String, Vec<(usize, Stroke)>);
    let mut panel_specs: Vec<PanelSpec> = Vec::new();
    for (out, unit) in &outputs {
        let mut lines = Vec::new();
        if let Some(l) = runs
            .iter()
            .flat_map(|r| &r.loops)
            .find(|l| l.output == *out)
        {
            series.push(("reference".to_string(), to_len(&l.reference, n)));
            lines.push((series.len() - 1, Stroke::Reference));
        }
        for r in &runs {
            for l in r.loops.iter().filter(|l| l.output == *out) {
                series.push((label(r, &l.controller), to_len(&l.output_values, n)));
                lines.push((series.len() - 1, Stroke::Solid));
            }
        }
        panel_specs.push((format!("{out}: tracking"), with_unit(out, unit), lines));
    }
    for (inp, unit) in &inputs {
        let mut lines = Vec::new();
        for r in &runs {
            for l in r.loops.iter().filter(|l| l.input == *inp) {
                series.push((label(r, &l.controller), to_len(&l.actuation, n)));
                lines.push((series.len() - 1, Stroke::Solid));
            }
        }
        panel_specs.push((format!("{inp}: actuation"), with_unit(inp, unit), lines));
    }
    let panels: Vec<Panel<'_>> = panel_specs
        .into_iter()
        .map(|(title, y_label, lines)| Panel {
            title,
            y_label,
            lines: lines
                .into_iter()
                .map(|(i, stroke)| Line {
                    label: &series[i].0,
                    values: &series[i].1,
                    stroke,
                })
                .collect(),
        })
        .collect();
    let plant = runs.first().map_or("", |r| r.plant.as_str());
    plots::time_panels(&format!("{control} on the {plant}"), &time, &panels)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_stems_keep_only_safe_characters() {
        assert_eq!(file_stem("q1 arx/armax.v2"), "q1_arx_armax_v2");
        assert_eq!(file_stem("step-50_deg"), "step-50_deg");
    }

    #[test]
    fn padding_cuts_or_fills_with_nan() {
        assert_eq!(to_len(&[1.0, 2.0, 3.0], 2), vec![1.0, 2.0]);
        let p = to_len(&[1.0], 3);
        assert_eq!(p[0], 1.0);
        assert!(p[1].is_nan() && p[2].is_nan());
    }
}
