//! The identification stage's static 2D plots, drawn as Rerun primitives with their own
//! frame, ticks, labels and legend.

use crate::error::Result;
use crate::record::rerun_log::rec_err;
use crate::record::Recorder;

/// Canvas of a 2D plot, in scene units.
const PLOT_W: f64 = 400.0;
const PLOT_H: f64 = 260.0;

/// How a plot series is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Style {
    Line,
    /// A line half as wide: a rough estimate behind the others.
    Thin,
    /// A line more than twice as wide: the reference the others are judged against.
    Thick,
    /// Small points (many of them, e.g. a raw estimate at every frequency).
    Dots,
    Points,
    /// Separate segments, the points taken in pairs.
    Segments,
}

pub(super) struct PlotSeries {
    pub name: String,
    pub color: [u8; 3],
    pub style: Style,
    pub points: Vec<[f64; 2]>,
}

pub(super) struct Plot {
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<PlotSeries>,
    /// Equal scales on both axes (the z plane).
    pub equal: bool,
    /// Points the axes must include.
    pub include: Vec<[f64; 2]>,
    /// A log scale on x (positive x only), ticks at 1, 2 and 5 of each decade.
    pub log_x: bool,
    /// Distance between legend lines [scene units]: wider for a plot of many series, whose
    /// view shows the canvas small.
    pub legend_step: f32,
}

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

/// Tick positions and labels of a log axis over `[lo, hi]` (in log10 units): 1, 2 and 5 of
/// each decade when there are few decades, else the decades alone.
fn log_ticks(lo: f64, hi: f64) -> Vec<(f64, String)> {
    let mantissas: &[f64] = if hi - lo <= 2.5 {
        &[1.0, 2.0, 5.0]
    } else {
        &[1.0]
    };
    let mut out = Vec::new();
    let mut decade = lo.floor();
    while decade <= hi && out.len() < 24 {
        for m in mantissas {
            let v = m * 10f64.powf(decade);
            if (lo..=hi).contains(&v.log10()) {
                let decimals = (-decade).max(0.0) as usize;
                out.push((v.log10(), format!("{v:.decimals$}")));
            }
        }
        decade += 1.0;
    }
    out
}

/// A plot's data range (padded) mapped onto its canvas of `w` x `h`, y growing upwards; on
/// a log x axis `x` is in log10 units.
struct Canvas {
    log_x: bool,
    x: (f64, f64),
    y: (f64, f64),
    w: f64,
    h: f64,
}

impl Canvas {
    /// The canvas for the plot's finite points, or `None` when it has none.
    fn fit(plot: &Plot) -> Option<Self> {
        let tx = |x: f64| if plot.log_x { x.log10() } else { x };
        let all = plot
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .chain(&plot.include)
            .map(|p| [tx(p[0]), p[1]])
            .filter(|p| p[0].is_finite() && p[1].is_finite());
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for p in all {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
        }
        if x0 > x1 {
            return None;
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
        Some(Self {
            log_x: plot.log_x,
            x: (x0, x1),
            y: (y0, y1),
            w,
            h,
        })
    }

    /// `x` in the canvas's units (log10 on a log axis).
    fn tx(&self, x: f64) -> f64 {
        if self.log_x {
            x.log10()
        } else {
            x
        }
    }

    fn map(&self, p: [f64; 2]) -> [f32; 2] {
        let ((x0, x1), (y0, y1)) = (self.x, self.y);
        [
            ((self.tx(p[0]) - x0) / (x1 - x0) * self.w) as f32,
            (self.h - (p[1] - y0) / (y1 - y0) * self.h) as f32,
        ]
    }
}

impl Recorder {
    /// Draw a plot at `entity` as static 2D primitives: frame, ticks with labels, axis
    /// labels, a legend, and each series under `series/<name>`. y grows upwards.
    pub(super) fn log_plot(&self, entity: &str, plot: &Plot) -> Result<Option<[f64; 4]>> {
        let Some(rec) = &self.rec else {
            return Ok(None);
        };
        let Some(canvas) = Canvas::fit(plot) else {
            return Ok(None);
        };
        log_axes(rec, entity, plot, &canvas)?;
        for (i, s) in plot.series.iter().enumerate() {
            log_series(rec, entity, plot.legend_step * i as f32, s, &canvas)?;
        }
        Ok(Some(plot_bounds(canvas.w, canvas.h)))
    }
}

/// The frame, the ticks with their labels and the axis labels.
fn log_axes(
    rec: &rerun::RecordingStream,
    entity: &str,
    plot: &Plot,
    canvas: &Canvas,
) -> Result<()> {
    let ((x0, x1), (y0, y1)) = (canvas.x, canvas.y);
    let (wf, hf) = (canvas.w as f32, canvas.h as f32);
    let grey = rerun::Color::from_rgb(150, 150, 150);
    rec.log_static(
        format!("{entity}/frame"),
        &rerun::LineStrips2D::new([[[0.0, 0.0], [wf, 0.0], [wf, hf], [0.0, hf], [0.0, 0.0]]])
            .with_colors([grey])
            .with_radii([rerun::Radius::new_ui_points(0.5)]),
    )
    .map_err(rec_err)?;
    let mut tick_lines = Vec::new();
    let mut tick_pos = Vec::new();
    let mut tick_labels = Vec::new();
    let x_ticks: Vec<(f64, String)> = if canvas.log_x {
        log_ticks(x0, x1)
    } else {
        ticks(x0, x1)
            .into_iter()
            .map(|x| (x, fmt_tick(x)))
            .collect()
    };
    for (x, label) in x_ticks {
        // In canvas units already: map from x0 directly.
        let px = ((x - x0) / (x1 - x0) * canvas.w) as f32;
        tick_lines.push(vec![[px, hf], [px, hf + 4.0]]);
        tick_pos.push([px, hf + 12.0]);
        tick_labels.push(label);
    }
    for y in &ticks(y0, y1) {
        let [_, py] = canvas.map([x0, *y]);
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
    Ok(())
}

/// A series under `series/<name>` and its legend line right of the frame, `legend_y` below
/// the first.
fn log_series(
    rec: &rerun::RecordingStream,
    entity: &str,
    legend_y: f32,
    s: &PlotSeries,
    canvas: &Canvas,
) -> Result<()> {
    let [r, g, b] = s.color;
    let color = rerun::Color::from_rgb(r, g, b);
    let pts: Vec<[f32; 2]> = s
        .points
        .iter()
        .map(|p| canvas.map(*p))
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let path = format!("{entity}/series/{}", super::entity_name(&s.name));
    let strips = |strips: Vec<Vec<[f32; 2]>>, radius: f32| {
        rerun::LineStrips2D::new(strips)
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(radius)])
    };
    let points = |radius: f32| {
        rerun::Points2D::new(pts.clone())
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(radius)])
    };
    match s.style {
        Style::Line => rec.log_static(path.as_str(), &strips(vec![pts.clone()], 1.5)),
        Style::Thin => rec.log_static(path.as_str(), &strips(vec![pts.clone()], 0.75)),
        Style::Thick => rec.log_static(path.as_str(), &strips(vec![pts.clone()], 3.5)),
        Style::Segments => rec.log_static(
            path.as_str(),
            &strips(pts.chunks_exact(2).map(<[_]>::to_vec).collect(), 1.0),
        ),
        Style::Dots => rec.log_static(path.as_str(), &points(2.0)),
        Style::Points => rec.log_static(path.as_str(), &points(4.0)),
    }
    .map_err(rec_err)?;
    // Legend right of the frame, one line per series, clear of the data.
    let y = 6.0 + legend_y;
    rec.log_static(
        format!("{entity}/legend/{}", super::entity_name(&s.name)),
        &rerun::Points2D::new([[canvas.w as f32 + 14.0, y]])
            .with_labels([s.name.clone()])
            .with_colors([color])
            .with_radii([rerun::Radius::new_ui_points(4.0)])
            .with_show_labels(true),
    )
    .map_err(rec_err)?;
    Ok(())
}

/// The area a plot of canvas `w` x `h` occupies with its tick and axis labels.
pub fn plot_bounds(w: f64, h: f64) -> [f64; 4] {
    // Room for the tick labels left and below, the legend on the right.
    [-60.0, w + 190.0, -30.0, h + 45.0]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_ticks_are_decades_and_their_halves_and_fifths_when_few() {
        let few: Vec<String> = log_ticks(-1.1, 0.5).into_iter().map(|t| t.1).collect();
        assert_eq!(few, ["0.1", "0.2", "0.5", "1", "2"]);
        let many: Vec<String> = log_ticks(-2.0, 2.2).into_iter().map(|t| t.1).collect();
        assert_eq!(many, ["0.01", "0.1", "1", "10", "100"]);
        assert!(log_ticks(-1.1, 0.5)
            .iter()
            .all(|t| (-1.1..=0.5).contains(&t.0)));
    }
}
