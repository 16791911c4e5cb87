//! The identification's model diagnostics in the recording:
//! - `residuals/<record>/autocorrelation/{r_e, band_99}` and
//!   `residuals/<record>/cross_correlation/<input>/{r_eu, band_99}`: the selected model's
//!   residual correlations as bar charts against lag, with the 99 % band shaded;
//! - `bode/<input>/{gain, phase}`: 2D plots against log frequency of the data estimates, the
//!   truth and the models, the excited band marked.

use super::plot::{Plot, PlotSeries, Style};
use super::{color, entity_name};
use crate::error::Result;
use crate::ident::resid::Residuals;
use crate::record::layout::{BodeViews, ResidualViews};
use crate::record::rerun_log::rec_err;
use crate::record::Recorder;
use crate::report::plots::{
    bode_points, bode_value_range, format_p, independence_verdict, whiteness_verdict, BodeQuantity,
    CLOSED_LOOP_NOTE,
};
use crate::report::traces::{BodeKind, BodeTrace, IdentifyTraces};

/// Colours of the data estimates and the truth on the viewer's dark background.
const SPA: [u8; 3] = [150, 150, 150];
const ETFE: [u8; 3] = [110, 110, 110];
const TRUTH: [u8; 3] = [235, 235, 235];
const BAND: [u8; 3] = [230, 159, 0];

/// Bars of width `width` centred on `lags` (the viewer puts a bar's left edge at its x).
fn bars(
    values: &[f64],
    lags: impl Iterator<Item = f64>,
    width: f64,
    rgba: [u8; 4],
) -> rerun::BarChart {
    let [r, g, b, a] = rgba;
    rerun::BarChart::new(values.to_vec())
        .with_abscissa(lags.map(|k| k - width / 2.0).collect::<Vec<f64>>())
        .with_widths(vec![width as f32; values.len()])
        .with_color(rerun::Color::from_unmultiplied_rgba(r, g, b, a))
}

/// A shaded band ±`band` over lags `from..=to`: two bars, one up, one down.
fn band_bars(band: f64, from: i64, to: i64, [r, g, b]: [u8; 3]) -> rerun::BarChart {
    let span = (to - from + 1) as f64;
    rerun::BarChart::new(vec![band, -band])
        .with_abscissa(vec![from as f64 - 0.5; 2])
        .with_widths(vec![span as f32; 2])
        .with_color(rerun::Color::from_unmultiplied_rgba(r, g, b, 60))
}

impl Recorder {
    /// The selected model's residual analysis on each record it has one for.
    pub(super) fn log_residuals(
        &self,
        root: &str,
        t: &IdentifyTraces,
    ) -> Result<Vec<ResidualViews>> {
        let Some(rec) = &self.rec else {
            return Ok(Vec::new());
        };
        let mut views = Vec::new();
        for r in t.residuals.iter().filter(|r| r.selected) {
            let res = &r.residuals;
            if res.autocorrelation.is_empty() {
                continue;
            }
            let base = format!("{root}/residuals/{}", entity_name(&r.record));
            let auto = format!("{base}/autocorrelation");
            let [cr, cg, cb] = color(0);
            let lags = (0..res.autocorrelation.len()).map(|k| k as f64);
            rec.log_static(
                format!("{auto}/r_e"),
                &bars(&res.autocorrelation, lags, 0.4, [cr, cg, cb, 255]),
            )
            .map_err(rec_err)?;
            let m = res.lags as i64;
            rec.log_static(
                format!("{auto}/band_99"),
                &band_bars(res.band_99, 0, m, SPA),
            )
            .map_err(rec_err)?;
            views.push(ResidualViews {
                record: r.record.clone(),
                autocorrelation: (autocorrelation_title(&r.record, res), auto),
                cross_correlation: self.log_cross(&base, &r.record, res)?,
            });
        }
        Ok(views)
    }

    /// Each input's cross-correlation over -M..=M over its band (the judged lags only, when
    /// closed loop), under `<base>/cross_correlation/<input>`: title and entity of each.
    fn log_cross(
        &self,
        base: &str,
        record: &str,
        res: &Residuals,
    ) -> Result<Vec<(String, String)>> {
        let Some(rec) = &self.rec else {
            return Ok(Vec::new());
        };
        let m = res.lags as i64;
        let mut views = Vec::new();
        for (i, (u, values)) in res.cross_correlation.iter().enumerate() {
            let entity = format!("{base}/cross_correlation/{}", entity_name(u));
            let [r, g, b] = color(i);
            let lags = (0..values.len()).map(|k| (k as i64 - m) as f64);
            rec.log_static(
                format!("{entity}/r_eu"),
                &bars(values, lags, 0.4, [r, g, b, 255]),
            )
            .map_err(rec_err)?;
            let band = res.cross_band_99.get(u).copied().unwrap_or(f64::NAN);
            if band.is_finite() {
                let from = if res.closed_loop { 0 } else { -m };
                rec.log_static(
                    format!("{entity}/band_99"),
                    &band_bars(band, from, m, [r, g, b]),
                )
                .map_err(rec_err)?;
            }
            let outside = res
                .cross_correlation_outside_band
                .get(u)
                .copied()
                .unwrap_or(0);
            let judged = if res.closed_loop { m + 1 } else { 2 * m + 1 };
            let title = format!(
                "{record}: cross-correlation with {u}, {outside}/{judged} lags outside ±{band:.3}{}",
                if res.closed_loop { CLOSED_LOOP_NOTE } else { "" }
            );
            views.push((title, entity));
        }
        Ok(views)
    }

    /// The Bode plots: per input, gain and phase against log frequency.
    pub(super) fn log_bode(&self, root: &str, t: &IdentifyTraces) -> Result<Vec<BodeViews>> {
        let Some(bode) = &t.bode else {
            return Ok(Vec::new());
        };
        let mut views = Vec::new();
        for input in &bode.inputs {
            let base = format!("{root}/bode/{}", entity_name(input));
            let mut pair = Vec::new();
            for (q, leaf, unit) in [
                (BodeQuantity::Gain, "gain", "dB"),
                (BodeQuantity::Phase, "phase", "deg"),
            ] {
                let entity = format!("{base}/{leaf}");
                let bounds = self.log_plot(&entity, &bode_plot(bode, input, q, unit))?;
                let title = format!("{}: {leaf} {input} -> {} [{unit}]", t.name, t.output);
                // A plot with no finite point is not drawn: no view for it.
                if bounds.is_some() {
                    pair.push((title, entity, bounds));
                }
            }
            if let Ok([gain, phase]) = <[_; 2]>::try_from(pair) {
                views.push(BodeViews {
                    input: input.clone(),
                    gain,
                    phase,
                });
            }
        }
        Ok(views)
    }
}

/// One Bode plot: the band's edges, `etfe` dots within the others' range, `spa` thin, the
/// truth thick, the models in their palette colours.
fn bode_plot(bode: &BodeTrace, input: &str, q: BodeQuantity, y_label: &str) -> Plot {
    let range = bode_value_range(bode, input, q);
    let mut series = Vec::new();
    if let Some([lo, hi]) = bode.band_hz {
        let (y0, y1) = (range.start, range.end);
        series.push(PlotSeries {
            name: format!("excited band {lo:.3} - {hi:.3} Hz"),
            color: BAND,
            style: Style::Segments,
            points: vec![[lo, y0], [lo, y1], [hi, y0], [hi, y1]],
        });
    }
    let mut models = 0;
    for c in &bode.curves {
        let pts = bode_points(c, input, q);
        let (rgb, style) = match c.kind {
            BodeKind::Spa => (SPA, Style::Thin),
            BodeKind::Etfe => (ETFE, Style::Dots),
            BodeKind::Truth => (TRUTH, Style::Thick),
            BodeKind::Model => {
                models += 1;
                (color(models - 1), Style::Line)
            }
        };
        let total = pts.len();
        let points: Vec<[f64; 2]> = pts
            .into_iter()
            .filter(|p| c.kind != BodeKind::Etfe || range.contains(&p.1))
            .map(|(f, v)| [f, v])
            .collect();
        let label = match c.kind {
            BodeKind::Model => model_name(bode, &c.label),
            _ => c.label.clone(),
        };
        let name = match total - points.len() {
            0 => label,
            off => format!("{label} ({off} off scale)"),
        };
        series.push(PlotSeries {
            name,
            color: rgb,
            style,
            points,
        });
    }
    Plot {
        x_label: "frequency [Hz] (log)".into(),
        y_label: y_label.into(),
        series,
        equal: false,
        include: Vec::new(),
        log_x: true,
        legend_step: 26.0,
    }
}

/// The autocorrelation view's title: the whiteness verdict in short.
fn autocorrelation_title(record: &str, res: &Residuals) -> String {
    let outside = format!(
        "{}/{} lags outside ±{:.3}",
        res.autocorrelation_outside_band, res.lags, res.band_99
    );
    let p = format_p(res.ljung_box_p);
    if res.whiteness_expected {
        let verdict = if res.whiteness_passed {
            "passed"
        } else {
            "failed"
        };
        format!("{record}: autocorrelation, whiteness p = {p} {verdict}, {outside}")
    } else {
        format!("{record}: autocorrelation (no noise model: whiteness not expected), {outside}")
    }
}

/// A model's legend name: its structure (the label's first word) when no other model
/// shares it, else the whole label; legend lines must stay short beside a small plot.
fn model_name(bode: &BodeTrace, label: &str) -> String {
    let structure = label.split(' ').next().unwrap_or(label);
    let sharing = bode
        .curves
        .iter()
        .filter(|c| c.kind == BodeKind::Model)
        .filter(|c| c.label.split(' ').next() == Some(structure))
        .count();
    if sharing == 1 {
        structure.to_string()
    } else {
        label.to_string()
    }
}

/// Lines of the recording's text summary: the selected model's residual verdicts per record.
pub(super) fn residual_summary(t: &IdentifyTraces) -> String {
    let mut md = String::new();
    for r in t.residuals.iter().filter(|r| r.selected) {
        let res = &r.residuals;
        md.push_str(&format!(
            "Residuals of `{}` on {}: {}; {}{}.\n\n",
            r.model,
            r.record,
            whiteness_verdict(res),
            independence_verdict(res),
            if res.closed_loop {
                CLOSED_LOOP_NOTE
            } else {
                ""
            }
        ));
    }
    md
}
