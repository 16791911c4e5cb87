//! SVG plots for `report.md` and `COMPARISON.md`: pure functions from plain slices to SVG
//! text, so a caller decides where the file goes (written atomically beside the report).
//!
//! Every plot is 800 px wide (GitHub shows a Markdown image at up to about that width), with
//! text of at least 14 px and axis labels that carry units. Long series are thinned to a
//! min/max envelope per pixel column, which keeps every peak while bounding the file size.
//! Output depends only on the inputs (no hash-map order, no clock), so equal runs give equal
//! bytes.

use std::ops::Range;

use plotters::chart::MeshStyle;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::palette::CHART_PALETTE;
use super::traces::LandscapePoint;
use crate::error::{Error, Result};

mod bars;
mod bode;
mod landscape;
mod log_scatter;
mod resid;
mod roots;
mod time;

pub use bars::grouped_bars;
pub use bode::{bode, bode_points, bode_value_range, BodeQuantity};
pub use landscape::{best_per_order, landscape, LANDSCAPE_FLOOR_PERCENT, LANDSCAPE_MAX_DOTS};
pub use log_scatter::{log_scatter, LogPanel, LogSeries};
pub use resid::{
    format_p, independence_verdict, residual_panels, whiteness_verdict, CLOSED_LOOP_NOTE,
};
#[cfg(test)]
use roots::root_extent;
pub use roots::{pole_zero, ROOT_VIEW_LIMIT};
pub use time::time_panels;

/// Width of every plot, px.
pub const WIDTH_PX: u32 = 800;
/// Height of one panel of a time plot, px.
pub const PANEL_HEIGHT_PX: u32 = 320;
// Font sizes as plotters takes them: its SVG backend writes `font-size` as size / 1.24, so
// these give 19.4 px titles, 16.1 px labels and legends and 14.5 px tick labels.
/// Font of titles.
const TITLE_PX: u32 = 24;
/// Font of axis descriptions and legends.
const LABEL_PX: u32 = 20;
/// Font of tick labels.
const TICK_PX: u32 = 18;
const FONT: &str = "sans-serif";
/// Points kept per line before thinning (a minimum and a maximum per pair of pixel columns
/// of the plot area): finer detail would not show at 800 px and only grows the file.
const MAX_POINTS: usize = 700;

/// The colour of the `i`-th series.
fn colour(i: usize) -> RGBColor {
    let [r, g, b] = CHART_PALETTE[i % CHART_PALETTE.len()];
    RGBColor(r, g, b)
}

/// How a line is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stroke {
    /// The next palette colour, solid.
    Solid,
    /// Black, dashed: a reference or a measurement that the others are judged against.
    Reference,
}

/// One named line of a time plot: `values[k]` at `time_secs[k]` of its panel.
#[derive(Clone, Copy, Debug)]
pub struct Line<'a> {
    /// Legend text.
    pub label: &'a str,
    /// One value per time sample; non-finite values are left out.
    pub values: &'a [f64],
    /// How it is drawn.
    pub stroke: Stroke,
}

/// One panel of a time plot: lines over a shared time axis.
#[derive(Clone, Debug)]
pub struct Panel<'a> {
    /// Panel title.
    pub title: String,
    /// Vertical axis description with unit, e.g. `theta (rad)`.
    pub y_label: String,
    /// The lines, drawn in order (later on top).
    pub lines: Vec<Line<'a>>,
}

/// Roots of one input's transfer function, as `[re, im]`.
#[derive(Clone, Copy, Debug)]
pub struct RootSet<'a> {
    /// Input name for the legend.
    pub input: &'a str,
    /// Poles, `[re, im]`.
    pub poles: &'a [[f64; 2]],
    /// Zeros, `[re, im]`.
    pub zeros: &'a [[f64; 2]],
}

/// One bar of a grouped bar chart: a mean with an interval.
#[derive(Clone, Debug)]
pub struct Bar {
    /// Series (legend) name, e.g. the structure; bars of equal series share a colour.
    pub series: String,
    /// Bar length.
    pub mean: f64,
    /// Interval drawn as an error bar, `(low, high)`; `None` for a single case.
    pub interval: Option<(f64, f64)>,
}

/// A group of bars sharing one label, e.g. a robot and output.
#[derive(Clone, Debug)]
pub struct BarGroup {
    /// Group label, shown beside its bars.
    pub label: String,
    /// Its bars, in drawing order.
    pub bars: Vec<Bar>,
}

/// The error of a plot that could not be drawn.
fn plot_err(title: &str, what: impl std::fmt::Display) -> Error {
    Error::Encode {
        path: format!("plot `{title}`").into(),
        message: format!("drawing failed: {what}"),
        source: None,
    }
}

/// The drawing library's error on the plot `title`, kept as the source.
fn draw_err(title: &str, e: impl std::error::Error + Send + Sync + 'static) -> Error {
    Error::Encode {
        path: format!("plot `{title}`").into(),
        message: "drawing failed".into(),
        source: Some(Box::new(e)),
    }
}

/// Finite `(x, y)` pairs, thinned to at most about `max_points` by keeping the minimum and
/// maximum of each run of consecutive samples (in time order), so no peak is lost.
pub fn thin(x: &[f64], y: &[f64], max_points: usize) -> Vec<(f64, f64)> {
    let finite: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .map(|(&a, &b)| (a, b))
        .filter(|(a, b)| a.is_finite() && b.is_finite())
        .collect();
    let buckets = (max_points / 2).max(1);
    if finite.len() <= max_points.max(2) {
        return finite;
    }
    let mut out = Vec::with_capacity(2 * buckets);
    for b in 0..buckets {
        let lo = b * finite.len() / buckets;
        let hi = ((b + 1) * finite.len() / buckets).min(finite.len());
        let chunk = &finite[lo..hi];
        let (mut imin, mut imax) = (0, 0);
        for (i, p) in chunk.iter().enumerate() {
            if p.1 < chunk[imin].1 {
                imin = i;
            }
            if p.1 > chunk[imax].1 {
                imax = i;
            }
        }
        if chunk.is_empty() {
            continue;
        }
        let (a, b) = (imin.min(imax), imin.max(imax));
        out.push(chunk[a]);
        if b != a {
            out.push(chunk[b]);
        }
    }
    out
}

/// The range of the finite values, widened by 5 % on each side; a constant or empty input
/// gets a range of width 2 around it (or 0..1).
pub fn padded_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return 0.0..1.0;
    }
    let span = hi - lo;
    if span <= f64::EPSILON * lo.abs().max(1.0) {
        return lo - 1.0..hi + 1.0;
    }
    lo - 0.05 * span..hi + 0.05 * span
}

/// Tick labels for an axis spanning `range`: as many decimals as a tenth of the span needs,
/// and zero without a sign.
fn tick_format(range: &Range<f64>) -> impl Fn(&f64) -> String {
    let step = (range.end - range.start).abs() / 10.0;
    let decimals = if step > 0.0 && step.is_finite() {
        (-step.log10().floor()).clamp(0.0, 6.0) as usize
    } else {
        0
    };
    let magnitude = range.start.abs().max(range.end.abs());
    // Beyond 3 decimals (or past 1e5) a fixed format gets too wide for the label area.
    let exponent = decimals > 3 || magnitude >= 1e5;
    move |v: &f64| {
        if exponent {
            return if *v == 0.0 || v.abs() < 1e-3 * step {
                "0".to_string()
            } else {
                format!("{v:.1e}")
            };
        }
        let s = format!("{v:.decimals$}");
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            s.trim_start_matches('-').to_string()
        } else {
            s
        }
    }
}

type Chart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Axis sizes shared by every chart, px.
const Y_LABEL_AREA_PX: u32 = 80;
const X_LABEL_AREA_PX: u32 = 56;
const MARGIN_PX: u32 = 16;

/// A chart with title, mesh and axis descriptions on `area`.
fn chart<'a, 'b>(
    area: &'a DrawingArea<SVGBackend<'b>, plotters::coord::Shift>,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: Range<f64>,
    y: Range<f64>,
) -> Result<Chart<'a, 'b>> {
    let (x_fmt, y_fmt) = (tick_format(&x), tick_format(&y));
    let caption = fit_text(
        title,
        TITLE_PX,
        area.dim_in_pixel().0.saturating_sub(2 * MARGIN_PX),
    );
    let mut c = ChartBuilder::on(area)
        .caption(caption, (FONT, TITLE_PX))
        .margin(MARGIN_PX)
        .x_label_area_size(X_LABEL_AREA_PX)
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(x, y)
        .map_err(|e| draw_err(title, e))?;
    house_mesh(
        c.configure_mesh()
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt),
        x_label,
        y_label,
    )
    .draw()
    .map_err(|e| draw_err(title, e))?;
    Ok(c)
}

/// The house style of a mesh: axis descriptions, fonts and light grid lines.
fn house_mesh<'m, 'a, 'b, X: Ranged, Y: Ranged, DB: DrawingBackend>(
    mesh: &'m mut MeshStyle<'a, 'b, X, Y, DB>,
    x_label: &str,
    y_label: &str,
) -> &'m mut MeshStyle<'a, 'b, X, Y, DB> {
    mesh.x_desc(x_label)
        .y_desc(y_label)
        .axis_desc_style((FONT, LABEL_PX))
        .label_style((FONT, TICK_PX))
        .light_line_style(TRANSPARENT)
        .bold_line_style(RGBColor(222, 222, 222))
}

/// Draw the legend of `c` at `position`, in the house style (linear or log axes alike).
fn legend<'a, 'b: 'a, CT: plotters::coord::CoordTranslate>(
    c: &mut ChartContext<'a, SVGBackend<'b>, CT>,
    title: &str,
    position: SeriesLabelPosition,
) -> Result<()> {
    c.configure_series_labels()
        .position(position)
        .label_font((FONT, LABEL_PX))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(160, 160, 160))
        .draw()
        .map_err(|e| draw_err(title, e))
}

/// The drawing area of a whole figure.
type Area<'b> = DrawingArea<SVGBackend<'b>, plotters::coord::Shift>;

/// A figure of the house width and `height` px on white: `draw` fills the area, and the
/// SVG text comes back. Errors name `title`.
fn svg_figure(
    title: &str,
    height: u32,
    draw: impl FnOnce(&Area<'_>) -> Result<()>,
) -> Result<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH_PX, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw_err(title, e))?;
        draw(&root)?;
        root.present().map_err(|e| draw_err(title, e))?;
    }
    Ok(svg)
}

/// At most as many characters as a line of `font_px` text fits in `width_px`, cut with an
/// ellipsis: plotters does not wrap, and a clipped title hides its end.
fn fit_text(text: &str, font_px: u32, width_px: u32) -> String {
    // The SVG font is font_px / 1.24 px; an average sans-serif glyph is about 0.55 em wide.
    let max_chars = (f64::from(width_px) / (f64::from(font_px) / 1.24 * 0.55)) as usize;
    if text.chars().count() <= max_chars {
        return text.to_string();
    }
    let kept: String = text.chars().take(max_chars.saturating_sub(1)).collect();
    format!("{}…", kept.trim_end())
}

/// `title` cut so that `note` still fits after it on a chart title line.
fn with_note(title: &str, note: &str) -> String {
    let glyph_px = f64::from(TITLE_PX) / 1.24 * 0.55;
    let note_px = (note.chars().count() as f64 * glyph_px).ceil() as u32;
    let width = (WIDTH_PX - 2 * MARGIN_PX).saturating_sub(note_px);
    format!("{}{note}", fit_text(title, TITLE_PX, width))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parse `svg` as XML and return the number of elements named `name`.
    fn count_elements(svg: &str, name: &str) -> usize {
        let mut reader = quick_xml::Reader::from_str(svg);
        let mut n = 0;
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Start(e)) | Ok(quick_xml::events::Event::Empty(e)) => {
                    if e.name().as_ref() == name.as_bytes() {
                        n += 1;
                    }
                }
                Ok(quick_xml::events::Event::Eof) => return n,
                Ok(_) => {}
                Err(e) => panic!("SVG does not parse: {e}"),
            }
        }
    }

    fn texts(svg: &str) -> Vec<String> {
        let mut reader = quick_xml::Reader::from_str(svg);
        let mut out = Vec::new();
        loop {
            match reader.read_event() {
                Ok(quick_xml::events::Event::Text(t)) => {
                    let s = t.decode().map(|s| s.trim().to_string()).unwrap_or_default();
                    if !s.is_empty() {
                        out.push(s);
                    }
                }
                Ok(quick_xml::events::Event::Eof) => return out,
                Ok(_) => {}
                Err(e) => panic!("SVG does not parse: {e}"),
            }
        }
    }

    #[test]
    fn thinning_keeps_every_extreme_and_bounds_the_size() {
        let n = 10_000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * 0.01).collect();
        let mut y: Vec<f64> = t.iter().map(|t| (0.7 * t).sin()).collect();
        y[1234] = 5.0; // a spike
        y[8765] = -4.0;
        y[10] = f64::NAN;
        let p = thin(&t, &y, 1400);
        assert!(p.len() <= 1400, "{} points", p.len());
        assert!(p.iter().all(|(a, b)| a.is_finite() && b.is_finite()));
        assert!(p.contains(&(t[1234], 5.0)) && p.contains(&(t[8765], -4.0)));
        assert!(p.windows(2).all(|w| w[0].0 < w[1].0), "time order kept");
        // Short series pass unchanged (less the non-finite sample).
        assert_eq!(thin(&t[..20], &y[..20], 1400).len(), 19);
    }

    #[test]
    fn ranges_pad_by_five_percent_and_survive_constants() {
        let r = padded_range([0.0, 10.0, f64::NAN]);
        assert!((r.start + 0.5).abs() < 1e-12 && (r.end - 10.5).abs() < 1e-12);
        assert_eq!(padded_range([3.0, 3.0]), 2.0..4.0);
        assert_eq!(padded_range(std::iter::empty()), 0.0..1.0);
    }

    #[test]
    fn long_titles_are_cut_to_the_width_with_an_ellipsis() {
        let long = "x".repeat(200);
        let cut = fit_text(&long, TITLE_PX, 768);
        assert!(cut.ends_with('…') && cut.chars().count() < 200);
        // At 24 / 1.24 px and 0.55 em a glyph, 768 px hold 72 characters.
        assert_eq!(cut.chars().count(), 72);
        assert_eq!(fit_text("short", TITLE_PX, 768), "short");
    }

    #[test]
    fn ticks_carry_the_decimals_the_span_needs_and_an_unsigned_zero() {
        let f = tick_format(&(-1.0..1.0));
        assert_eq!(
            (f(&-0.0), f(&-1e-17), f(&0.4), f(&-0.8)),
            ("0.0".into(), "0.0".into(), "0.4".into(), "-0.8".into())
        );
        let f = tick_format(&(0.0..250.0));
        assert_eq!(f(&50.0), "50");
        assert_eq!(tick_format(&(0.0..0.01))(&0.002), "0.002");
        let tiny = tick_format(&(-1e-5..1e-6));
        assert_eq!((tiny(&-5e-6), tiny(&0.0)), ("-5.0e-6".into(), "0".into()));
    }

    #[test]
    fn time_panels_draw_every_line_with_its_legend_and_units() {
        let t: Vec<f64> = (0..500).map(|k| k as f64 * 0.02).collect();
        let meas: Vec<f64> = t.iter().map(|t| t.sin()).collect();
        let sim: Vec<f64> = t.iter().map(|t| 0.9 * t.sin()).collect();
        let panels = [Panel {
            title: "rec1: fit 81.2 %".into(),
            y_label: "theta (rad)".into(),
            lines: vec![
                Line {
                    label: "measured",
                    values: &meas,
                    stroke: Stroke::Reference,
                },
                Line {
                    label: "simulated",
                    values: &sim,
                    stroke: Stroke::Solid,
                },
            ],
        }];
        let svg = time_panels("Validation", &t, &panels).unwrap();
        let text = texts(&svg);
        for want in [
            "measured",
            "simulated",
            "time (s)",
            "theta (rad)",
            "Validation",
        ] {
            assert!(text.iter().any(|s| s == want), "missing {want}: {text:?}");
        }
        assert!(svg.contains(&format!("width=\"{WIDTH_PX}\"")));
        // Every font is at least 14 px.
        for size in svg.split("font-size=\"").skip(1) {
            let px: f64 = size.split('"').next().unwrap().parse().unwrap();
            assert!(px >= 14.0, "font {px} px");
        }
        assert_eq!(
            svg,
            time_panels("Validation", &t, &panels).unwrap(),
            "deterministic"
        );
        let bad = [Panel {
            lines: vec![Line {
                label: "short",
                values: &sim[..3],
                stroke: Stroke::Solid,
            }],
            ..panels[0].clone()
        }];
        let err = time_panels("Validation", &t, &bad).unwrap_err().to_string();
        assert!(err.contains("short") && err.contains("3 values"), "{err}");
    }

    #[test]
    fn pole_zero_map_is_round_and_marks_every_root() {
        let poles = [[0.5, 0.3], [0.5, -0.3], [0.9, 0.0]];
        let zeros = [[-0.4, 0.0]];
        let sets = [
            RootSet {
                input: "u1",
                poles: &poles,
                zeros: &zeros,
            },
            RootSet {
                input: "u2",
                poles: &poles[2..],
                zeros: &[],
            },
        ];
        let svg = pole_zero("Poles and zeros", &sets).unwrap();
        // Zeros are circles, plus one legend marker (u2 has none, so no entry for them).
        assert_eq!(count_elements(&svg, "circle"), zeros.len() + 1);
        assert!(!texts(&svg).iter().any(|s| s == "u2 zeros"));
        let text = texts(&svg);
        for want in [
            "Re",
            "Im",
            "u1 poles",
            "u2 poles",
            "u1 zeros",
            "unit circle",
        ] {
            assert!(text.iter().any(|s| s == want), "missing {want}");
        }
        // The unit circle's polyline is as wide as it is tall in pixels.
        let circle = svg
            .split("<polyline")
            .filter_map(|p| p.split("points=\"").nth(1))
            .filter_map(|p| p.split('"').next())
            .max_by_key(|p| p.split_whitespace().count())
            .unwrap();
        let pts: Vec<(f64, f64)> = circle
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect();
        let span = |f: fn(&(f64, f64)) -> f64| {
            let v: Vec<f64> = pts.iter().map(f).collect();
            v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
        };
        let (w, h) = (span(|p| p.0), span(|p| p.1));
        assert!((w - h).abs() <= 2.0 && w > 300.0, "circle {w} x {h} px");
        // A root outside the unit circle widens the axes to hold it; a far one is counted.
        let far = pole_zero(
            "far",
            &[RootSet {
                input: "u",
                poles: &poles,
                zeros: &[[-16.0, 0.0]],
            }],
        )
        .unwrap();
        assert!(texts(&far)
            .iter()
            .any(|t| t == "far (1 beyond ±2.5 not shown)"));
        assert_eq!(
            count_elements(&far, "circle"),
            0,
            "the far zero is not drawn"
        );
        assert!(
            (root_extent(&[RootSet {
                input: "u",
                poles: &[[-2.0, 0.0]],
                zeros: &[]
            }]) - 2.3)
                .abs()
                < 1e-12
        );
        assert!(pole_zero("empty", &[]).is_err());
    }

    #[test]
    fn landscape_best_per_order_is_the_maximum() {
        let p = |s: &str, o, f| LandscapePoint {
            structure: s.into(),
            label: format!("{s} total {o}"),
            total_order: o,
            fit_percent: f,
            selected: s == "ARMAX" && o == 3,
        };
        let points = vec![
            p("ARX", 2, 40.0),
            p("ARX", 2, 55.0),
            p("ARX", 3, 60.0),
            p("ARMAX", 3, 62.0),
            p("ARMAX", 4, -900.0),
            p("ARX", 4, f64::NAN),
        ];
        assert_eq!(best_per_order(&points, "ARX"), vec![(2, 55.0), (3, 60.0)]);
        assert_eq!(
            best_per_order(&points, "ARMAX"),
            vec![(3, 62.0), (4, -900.0)]
        );
        let svg = landscape("Order search", &points).unwrap();
        let text = texts(&svg);
        assert!(
            text.iter().any(|s| s.contains("2 below -50 % not shown")),
            "{text:?}"
        );
        for want in [
            "total order",
            "fit (%)",
            "ARX best per order",
            "ARMAX best per order",
            "selected",
        ] {
            assert!(text.iter().any(|s| s == want), "missing {want}");
        }
        // Four visible dots, the selection ring and its legend marker.
        assert_eq!(count_elements(&svg, "circle"), 4 + 1 + 1);
    }

    #[test]
    fn grouped_bars_draw_one_bar_and_one_error_bar_per_figure() {
        let bar = |s: &str, m: f64, i| Bar {
            series: s.into(),
            mean: m,
            interval: i,
        };
        let groups = vec![
            BarGroup {
                label: "scara / q1".into(),
                bars: vec![
                    bar("ARX", 50.0, Some((45.0, 55.0))),
                    bar("ARMAX", 60.0, Some((58.0, 62.0))),
                ],
            },
            BarGroup {
                label: "tendon1 / theta".into(),
                bars: vec![bar("ARMAX", 80.0, None)],
            },
        ];
        let svg = grouped_bars("Fits", "fit (%)", &groups, Some(-100.0..100.0)).unwrap();
        // Background, the plot frame... count only the filled bar rectangles by colour.
        let bars =
            svg.matches("fill=\"#0072B2\"").count() + svg.matches("fill=\"#D55E00\"").count();
        assert_eq!(bars, 3 + 2, "three bars and two legend swatches");
        let text = texts(&svg);
        for want in ["scara / q1", "tendon1 / theta", "ARX", "ARMAX", "fit (%)"] {
            assert!(text.iter().any(|s| s == want), "missing {want}");
        }
        assert!(grouped_bars("none", "fit (%)", &[], None).is_err());
    }
}
