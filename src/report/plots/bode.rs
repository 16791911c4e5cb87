//! Bode plots: gain and phase against log frequency, one panel pair per input, with the data
//! estimates, the truth and the models overlaid and the excited band shaded.

use super::*;
use crate::report::traces::{BodeCurve, BodeKind, BodeTrace};

/// A chart with a log frequency axis.
type BodeChart<'a, 'b> =
    ChartContext<'a, SVGBackend<'b>, Cartesian2d<LogCoord<f64>, RangedCoordf64>>;

/// Colour of the `spa` estimate and of the `etfe` points.
const SPA_GREY: RGBColor = RGBColor(140, 140, 140);
const ETFE_GREY: RGBColor = RGBColor(175, 175, 175);

/// Which of gain and phase a panel shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BodeQuantity {
    /// Gain [dB].
    Gain,
    /// Phase [deg].
    Phase,
}

impl BodeQuantity {
    fn values(self, c: &BodeCurve, input: usize) -> Option<&[f64]> {
        let v = match self {
            Self::Gain => c.frf.gain_db.get(input)?,
            Self::Phase => c.frf.phase_deg.get(input)?,
        };
        Some(v)
    }
}

/// `(f, value)` of one curve for the named input: positive finite frequencies, finite values.
pub fn bode_points(c: &BodeCurve, input: &str, q: BodeQuantity) -> Vec<(f64, f64)> {
    let Some(i) = c.frf.inputs.iter().position(|u| u == input) else {
        return Vec::new();
    };
    let Some(values) = q.values(c, i) else {
        return Vec::new();
    };
    c.frf
        .frequencies_hz
        .iter()
        .zip(values)
        .filter(|(f, v)| f.is_finite() && **f > 0.0 && v.is_finite())
        .map(|(f, v)| (*f, *v))
        .collect()
}

/// Tick labels of a log frequency axis: 1, 2 and 5 of each decade, as plain numbers.
fn hz_tick(v: &f64) -> String {
    let m = v / 10f64.powf(v.log10().floor());
    if ![1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 0.05) {
        return String::new();
    }
    let decimals = (-v.log10().floor()).max(0.0) as usize;
    format!("{v:.decimals$}")
}

/// The frequency range of every curve and the band, padded by a few percent in log terms.
fn frequency_range(trace: &BodeTrace) -> Option<Range<f64>> {
    let fs = trace
        .curves
        .iter()
        .flat_map(|c| c.frf.frequencies_hz.iter().copied())
        .chain(trace.band_hz.into_iter().flatten())
        .filter(|f| f.is_finite() && *f > 0.0);
    let (lo, hi) = fs.fold((f64::INFINITY, 0.0f64), |(lo, hi), f| {
        (lo.min(f), hi.max(f))
    });
    if !lo.is_finite() {
        return None;
    }
    let pad = 10f64.powf(0.03 * (hi / lo).log10().max(0.3));
    Some(lo / pad..hi * pad)
}

/// Gain and phase against log frequency, one panel pair per input (gain above phase): `spa`
/// thin grey, `etfe` grey points, the truth thick black, each model in its palette colour,
/// the excited band shaded. `etfe` points beyond the other curves' range are left out and
/// counted in the legend (an estimate at a spectral null would flatten every other curve).
pub fn bode(title: &str, trace: &BodeTrace) -> Result<String> {
    let Some(x) = frequency_range(trace) else {
        return Err(plot_err(title, "no positive finite frequency to draw"));
    };
    if trace.inputs.is_empty() {
        return Err(plot_err(title, "no inputs to draw"));
    }
    let panels = 2 * trace.inputs.len();
    let height = PANEL_HEIGHT_PX * panels as u32 + TITLE_PX + 24;
    svg_figure(title, height, |root| {
        let root = root
            .titled(
                &fit_text(title, TITLE_PX + 2, WIDTH_PX - 2 * MARGIN_PX),
                (FONT, TITLE_PX + 2),
            )
            .map_err(|e| draw_err(title, e))?;
        let areas = root.split_evenly((panels, 1));
        for (i, input) in trace.inputs.iter().enumerate() {
            for (j, q) in [BodeQuantity::Gain, BodeQuantity::Phase]
                .into_iter()
                .enumerate()
            {
                let area = &areas[2 * i + j];
                bode_panel(area, title, trace, input, q, x.clone(), i == 0 && j == 0)?;
            }
        }
        Ok(())
    })
}

/// The value range of a panel: every curve but `etfe`, unless `etfe` is all there is. A
/// phase panel with a truth or a model takes its range from those alone: a data estimate's
/// phase, unwrapped through the noise above the excited band, runs off by thousands of
/// degrees and would flatten the curves that matter.
pub fn bode_value_range(trace: &BodeTrace, input: &str, q: BodeQuantity) -> Range<f64> {
    let parametric = |k: BodeKind| matches!(k, BodeKind::Truth | BodeKind::Model);
    let phase_by_models =
        matches!(q, BodeQuantity::Phase) && trace.curves.iter().any(|c| parametric(c.kind));
    let others: Vec<f64> = trace
        .curves
        .iter()
        .filter(|c| c.kind != BodeKind::Etfe)
        .filter(|c| !phase_by_models || parametric(c.kind))
        .flat_map(|c| bode_points(c, input, q).into_iter().map(|p| p.1))
        .collect();
    if others.is_empty() {
        let etfe = trace.curves.iter().flat_map(|c| bode_points(c, input, q));
        return padded_range(etfe.map(|p| p.1));
    }
    padded_range(others)
}

/// One panel: mesh, band, curves, and (in the first panel) the legend.
fn bode_panel(
    area: &Area<'_>,
    title: &str,
    trace: &BodeTrace,
    input: &str,
    q: BodeQuantity,
    x: Range<f64>,
    with_legend: bool,
) -> Result<()> {
    let (what, y_label) = match q {
        BodeQuantity::Gain => ("gain", "gain (dB)"),
        BodeQuantity::Phase => ("phase", "phase (deg)"),
    };
    let y = bode_value_range(trace, input, q);
    let y_fmt = tick_format(&y);
    let caption = fit_text(
        &format!("{input}: {what}"),
        TITLE_PX,
        WIDTH_PX.saturating_sub(2 * MARGIN_PX),
    );
    let mut c = ChartBuilder::on(area)
        .caption(caption, (FONT, TITLE_PX))
        .margin(MARGIN_PX)
        .x_label_area_size(X_LABEL_AREA_PX)
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(x.log_scale(), y.clone())
        .map_err(|e| draw_err(title, e))?;
    house_mesh(
        c.configure_mesh()
            .x_label_formatter(&hz_tick)
            .y_label_formatter(&y_fmt),
        "frequency (Hz)",
        y_label,
    )
    .draw()
    .map_err(|e| draw_err(title, e))?;
    if let Some([lo, hi]) = trace.band_hz {
        let shade = RGBColor(230, 159, 0).mix(0.12);
        c.draw_series([Rectangle::new([(lo, y.start), (hi, y.end)], shade.filled())])
            .map_err(|e| draw_err(title, e))?
            .label(format!(
                "excited band {} - {} Hz",
                hz_label(lo),
                hz_label(hi)
            ))
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], shade.filled()));
    }
    let mut models = 0;
    for curve in &trace.curves {
        let pts = bode_points(curve, input, q);
        let colour_index = models;
        if curve.kind == BodeKind::Model {
            models += 1;
        }
        if pts.is_empty() {
            continue;
        }
        draw_curve(&mut c, title, curve, pts, &y, colour_index)?;
    }
    // Gains mostly fall with frequency: the lower left is where the curves are not.
    if with_legend {
        legend(&mut c, title, SeriesLabelPosition::LowerLeft)?;
    }
    Ok(())
}

/// A band edge with as many decimals as it needs (three significant digits).
fn hz_label(f: f64) -> String {
    let decimals = (2.0 - f.abs().log10().floor()).clamp(0.0, 6.0) as usize;
    format!("{f:.decimals$}")
}

/// One curve in its style; `model` is its index among the models (for the palette).
fn draw_curve(
    c: &mut BodeChart<'_, '_>,
    title: &str,
    curve: &BodeCurve,
    pts: Vec<(f64, f64)>,
    y: &Range<f64>,
    model: usize,
) -> Result<()> {
    let style = match curve.kind {
        BodeKind::Spa => SPA_GREY.stroke_width(1),
        BodeKind::Truth => BLACK.stroke_width(3),
        BodeKind::Model => colour(model).stroke_width(2),
        BodeKind::Etfe => {
            let total = pts.len();
            let shown: Vec<(f64, f64)> = pts
                .into_iter()
                .filter(|p| y.start <= p.1 && p.1 <= y.end)
                .collect();
            let off = total - shown.len();
            // A long record's etfe has thousands of points: keep each run's extremes.
            let (f, v): (Vec<f64>, Vec<f64>) = shown.into_iter().unzip();
            let shown = thin(&f, &v, MAX_POINTS);
            let label = if off > 0 {
                format!("{} ({off} off scale)", curve.label)
            } else {
                curve.label.clone()
            };
            c.draw_series(shown.iter().map(|&p| Circle::new(p, 2, ETFE_GREY.filled())))
                .map_err(|e| draw_err(title, e))?
                .label(label)
                .legend(|(x, y)| Circle::new((x + 12, y), 3, ETFE_GREY.filled()));
            return Ok(());
        }
    };
    let (f, v): (Vec<f64>, Vec<f64>) = pts.into_iter().unzip();
    c.draw_series(LineSeries::new(thin(&f, &v, MAX_POINTS), style))
        .map_err(|e| draw_err(title, e))?
        .label(curve.label.clone())
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frequency_ticks_label_1_2_5_of_each_decade_as_plain_numbers() {
        let labels: Vec<String> = [0.05, 0.1, 0.3, 2.0, 10.0, 500.0]
            .iter()
            .map(hz_tick)
            .collect();
        assert_eq!(labels, ["0.05", "0.1", "", "2", "10", "500"]);
        assert_eq!(
            (hz_label(0.123), hz_label(12.5)),
            ("0.123".into(), "12.5".into())
        );
    }

    #[test]
    fn the_frequency_axis_holds_every_curve_and_the_band() {
        let trace = BodeTrace {
            inputs: vec!["u".into()],
            band_hz: Some([0.01, 1.0]),
            curves: Vec::new(),
        };
        let r = frequency_range(&trace).expect("the band alone");
        assert!(r.start < 0.01 && r.end > 1.0);
        let empty = BodeTrace {
            band_hz: None,
            ..trace
        };
        assert!(bode("none", &empty).is_err());
    }
}
