//! The two panels of a residual analysis, as MATLAB's `resid` draws them: the residuals'
//! autocorrelation over lags 0..M and their cross-correlation with each input over -M..M,
//! each with its 99 % band, the verdicts in the titles.

use super::*;
use crate::ident::resid::Residuals;

/// Stems and markers of one correlation, and its band.
struct Stems<'a> {
    label: String,
    /// Lag of `values[0]`.
    first_lag: i64,
    values: &'a [f64],
    band: f64,
    colour: RGBColor,
    /// Horizontal shift of the stems [lags], so several inputs stand side by side.
    shift: f64,
}

/// `p` with two decimals, or in exponent form when that would print 0.00.
pub fn format_p(p: f64) -> String {
    if p >= 0.005 || p == 0.0 || !p.is_finite() {
        format!("{p:.2}")
    } else {
        format!("{p:.1e}")
    }
}

/// The whiteness verdict, e.g. `whiteness: Ljung-Box p = 0.41, passed; 2/25 lags outside`.
pub fn whiteness_verdict(r: &Residuals) -> String {
    let outside = format!("{}/{} lags outside", r.autocorrelation_outside_band, r.lags);
    if r.whiteness_expected {
        let verdict = if r.whiteness_passed {
            "passed"
        } else {
            "failed"
        };
        format!(
            "whiteness: Ljung-Box p = {}, {verdict}; {outside}",
            format_p(r.ljung_box_p)
        )
    } else {
        format!(
            "no noise model: whiteness not expected (p = {}); {outside}",
            format_p(r.ljung_box_p)
        )
    }
}

/// The independence verdict without the closed-loop note, e.g. `independence: passed` or
/// `independence: failed; 3 lags outside (u1 2, u2 1)`.
pub fn independence_verdict(r: &Residuals) -> String {
    if r.independence_passed {
        return "independence: passed".into();
    }
    let total: usize = r.cross_correlation_outside_band.values().sum();
    let mut s = format!("independence: failed; {total} lags outside");
    if r.cross_correlation_outside_band.len() > 1 {
        let per: Vec<String> = r
            .cross_correlation_outside_band
            .iter()
            .map(|(u, n)| format!("{u} {n}"))
            .collect();
        s.push_str(&format!(" ({})", per.join(", ")));
    }
    s
}

/// The note a closed-loop record's independence verdict carries.
pub const CLOSED_LOOP_NOTE: &str = " (lags >= 0 judged: closed loop)";

/// The independence verdict with its closed-loop note, without the per-input counts when
/// both would not fit on a title line.
fn independence_title(r: &Residuals) -> String {
    let note = if r.closed_loop { CLOSED_LOOP_NOTE } else { "" };
    let full = format!("{}{note}", independence_verdict(r));
    if fit_text(&full, TITLE_PX, WIDTH_PX - 2 * MARGIN_PX) == full {
        return full;
    }
    let total: usize = r.cross_correlation_outside_band.values().sum();
    with_note(&format!("independence: failed; {total} lags outside"), note)
}

/// Two stacked panels: the autocorrelation of the residuals at lags 0..=M with its band
/// ±`band_99`, and the cross-correlation with each input (one colour each) at lags -M..=M
/// with each input's ±`cross_band_99`. One marker per lag; bands as horizontal lines over a
/// light shade.
pub fn residual_panels(title: &str, r: &Residuals) -> Result<String> {
    if r.autocorrelation.is_empty() {
        return Err(plot_err(title, "no autocorrelation to draw"));
    }
    let m = r.lags as i64;
    let auto = [Stems {
        label: format!("residual autocorrelation, 99 % band ±{:.3}", r.band_99),
        first_lag: 0,
        values: &r.autocorrelation,
        band: r.band_99,
        colour: colour(0),
        shift: 0.0,
    }];
    let n = r.cross_correlation.len();
    let cross: Vec<Stems<'_>> = r
        .cross_correlation
        .iter()
        .enumerate()
        .map(|(i, (u, values))| {
            let band = r.cross_band_99.get(u).copied().unwrap_or(f64::NAN);
            Stems {
                label: format!("with {u}, 99 % band ±{band:.3}"),
                first_lag: -m,
                values,
                band,
                colour: colour(i),
                shift: if n > 1 {
                    (i as f64 - (n - 1) as f64 / 2.0) * 0.6 / n as f64
                } else {
                    0.0
                },
            }
        })
        .collect();
    let panels = if cross.is_empty() { 1 } else { 2 };
    let height = PANEL_HEIGHT_PX * panels + TITLE_PX + 24;
    svg_figure(title, height, |root| {
        let root = root
            .titled(
                &fit_text(title, TITLE_PX + 2, WIDTH_PX - 2 * MARGIN_PX),
                (FONT, TITLE_PX + 2),
            )
            .map_err(|e| draw_err(title, e))?;
        let areas = root.split_evenly((panels as usize, 1));
        let top = whiteness_verdict(r);
        stem_panel(&areas[0], &top, "autocorrelation", (0, m), &auto, None)?;
        if let Some(area) = areas.get(1) {
            let bottom = independence_title(r);
            let unjudged = r.closed_loop.then_some(-m);
            stem_panel(
                area,
                &bottom,
                "cross-correlation",
                (-m, m),
                &cross,
                unjudged,
            )?;
        }
        Ok(())
    })
}

/// One panel over lags `lags.0..=lags.1`: the bands, then each correlation's stems and
/// markers; lags from `unjudged` to below 0 are shaded as not judged.
fn stem_panel(
    area: &Area<'_>,
    title: &str,
    y_label: &str,
    lags: (i64, i64),
    stems: &[Stems<'_>],
    unjudged: Option<i64>,
) -> Result<()> {
    let (x0, x1) = (lags.0 as f64 - 0.5, lags.1 as f64 + 0.5);
    let y = padded_range(
        stems
            .iter()
            .flat_map(|s| s.values.iter().copied().chain([s.band, -s.band]))
            .chain([0.0]),
    );
    // Headroom for the legend's rows above the data (about 22 px each of a ~190 px area).
    let rows = stems.len() + usize::from(unjudged.is_some());
    let y = y.start..y.end + (y.end - y.start) * 0.12 * rows as f64;
    let mut c = chart(area, title, "lag (samples)", y_label, x0..x1, y.clone())?;
    if let Some(from) = unjudged {
        let grey = RGBColor(120, 120, 120).mix(0.12);
        c.draw_series([Rectangle::new(
            [(from as f64 - 0.5, y.start), (-0.5, y.end)],
            grey.filled(),
        )])
        .map_err(|e| draw_err(title, e))?
        .label("not judged (closed loop)")
        .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + 24, y + 6)], grey.filled()));
    }
    for s in stems {
        band(&mut c, title, s, (x0, x1))?;
    }
    for s in stems {
        let col = s.colour;
        let points: Vec<(f64, f64)> = s
            .values
            .iter()
            .enumerate()
            .filter(|(_, v)| v.is_finite())
            .map(|(k, v)| ((s.first_lag + k as i64) as f64 + s.shift, *v))
            .collect();
        c.draw_series(
            points
                .iter()
                .map(|&(x, v)| PathElement::new(vec![(x, 0.0), (x, v)], col.stroke_width(2))),
        )
        .map_err(|e| draw_err(title, e))?;
        c.draw_series(points.iter().map(|&p| Circle::new(p, 3, col.filled())))
            .map_err(|e| draw_err(title, e))?
            .label(s.label.clone())
            .legend(move |(x, y)| Rectangle::new([(x + 8, y - 5), (x + 16, y + 5)], col.filled()));
    }
    legend(&mut c, title, SeriesLabelPosition::UpperRight)
}

/// A correlation's band: lines at ±`band` over the panel's lags on a light shade.
fn band(c: &mut Chart<'_, '_>, title: &str, s: &Stems<'_>, x: (f64, f64)) -> Result<()> {
    if !s.band.is_finite() {
        return Ok(());
    }
    let (b, col) = (s.band, s.colour);
    c.draw_series([Rectangle::new(
        [(x.0, -b), (x.1, b)],
        col.mix(0.08).filled(),
    )])
    .map_err(|e| draw_err(title, e))?;
    for level in [b, -b] {
        let line = LineSeries::new([(x.0, level), (x.1, level)], col.stroke_width(1));
        c.draw_series(line).map_err(|e| draw_err(title, e))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::BTreeMap;

    fn analysis() -> Residuals {
        Residuals {
            method: "one-step".into(),
            samples: 100,
            dropped_samples: 2,
            lags: 10,
            autocorrelation: vec![1.0; 11],
            cross_correlation: BTreeMap::from([("u".to_string(), vec![0.0; 21])]),
            band_99: 0.2576,
            cross_band_99: BTreeMap::from([("u".to_string(), 0.3)]),
            autocorrelation_outside_band: 3,
            cross_correlation_outside_band: BTreeMap::from([("u".to_string(), 0)]),
            ljung_box_q: 40.0,
            ljung_box_dof: 9,
            ljung_box_p: 0.0004,
            whiteness_expected: true,
            whiteness_passed: false,
            independence_passed: true,
            closed_loop: false,
        }
    }

    #[test]
    fn verdicts_name_the_test_its_figure_and_the_outcome() {
        let mut r = analysis();
        assert_eq!(
            whiteness_verdict(&r),
            "whiteness: Ljung-Box p = 4.0e-4, failed; 3/10 lags outside"
        );
        assert_eq!(independence_verdict(&r), "independence: passed");
        r.whiteness_expected = false;
        r.ljung_box_p = 0.5;
        assert_eq!(
            whiteness_verdict(&r),
            "no noise model: whiteness not expected (p = 0.50); 3/10 lags outside"
        );
        r.independence_passed = false;
        r.cross_correlation_outside_band.insert("u".into(), 2);
        r.closed_loop = true;
        assert_eq!(
            independence_title(&r),
            "independence: failed; 2 lags outside (lags >= 0 judged: closed loop)"
        );
        assert_eq!(format_p(0.0), "0.00");
    }

    #[test]
    fn a_residual_plot_needs_an_autocorrelation() {
        let mut r = analysis();
        assert!(residual_panels("ok", &r).is_ok());
        r.cross_correlation.clear();
        let one_panel = residual_panels("ok", &r).expect("draws");
        assert!(!one_panel.contains("independence"));
        r.autocorrelation.clear();
        assert!(residual_panels("empty", &r).is_err());
    }
}
