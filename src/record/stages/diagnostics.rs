//! The identification's model diagnostics in the recording:
//! - `residuals/<record>/autocorrelation/{band_99, r_e}` and
//!   `residuals/<record>/cross_correlation/{band_99_<input>, r_eu_<input>}`: the selected
//!   model's residual correlations as bar charts against lag, over the shaded 99 % band;
//! - `bode/<input>/{gain, phase}`: 2D plots against log frequency of the data estimates, the
//!   truth and the models, the excited band marked.

use super::plot::{Plot, PlotSeries, Style};
use super::{color, entity_name};
use crate::error::Result;
use crate::ident::resid::Residuals;
use crate::record::layout::ResidualViews;
use crate::record::rerun_log::rec_err;
use crate::record::Recorder;
use crate::report::plots::{
    bode_points, bode_value_range, independence_verdict, whiteness_verdict, BodeQuantity,
    CLOSED_LOOP_NOTE,
};
use crate::report::traces::{BodeKind, BodeTrace, IdentifyTraces};

/// A Bode plot view: title, entity and the area to show.
type PlotView = (String, String, Option<[f64; 4]>);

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
            let base = format!("{root}/residuals/{}", entity_name(&r.record));
            let res = &r.residuals;
            if res.autocorrelation.is_empty() {
                continue;
            }
            let auto = format!("{base}/autocorrelation");
            let m = res.lags as i64;
            rec.log_static(
                format!("{auto}/band_99"),
                &band_bars(res.band_99, 0, m, SPA),
            )
            .map_err(rec_err)?;
            let [cr, cg, cb] = color(0);
            let lags = (0..res.autocorrelation.len()).map(|k| k as f64);
            rec.log_static(
                format!("{auto}/r_e"),
                &bars(&res.autocorrelation, lags, 0.4, [cr, cg, cb, 255]),
            )
            .map_err(rec_err)?;
            let title = format!(
                "{}: residual autocorrelation; {}",
                r.record,
                whiteness_verdict(res)
            );
            let cross = self.log_cross(&format!("{base}/cross_correlation"), res)?;
            let cross_title = format!(
                "{}: residual-input cross-correlation; {}{}",
                r.record,
                independence_verdict(res),
                if res.closed_loop {
                    CLOSED_LOOP_NOTE
                } else {
                    ""
                }
            );
            views.push(ResidualViews {
                autocorrelation: (title, auto),
                cross_correlation: cross.map(|e| (cross_title, e)),
            });
        }
        Ok(views)
    }

    /// Each input's cross-correlation over -M..=M beside the others, over its band (on the
    /// judged lags only when closed loop); the entity, or `None` without inputs.
    fn log_cross(&self, entity: &str, res: &Residuals) -> Result<Option<String>> {
        let Some(rec) = &self.rec else {
            return Ok(None);
        };
        let n = res.cross_correlation.len();
        if n == 0 {
            return Ok(None);
        }
        let m = res.lags as i64;
        let width = 0.8 / n as f64;
        for (i, (u, values)) in res.cross_correlation.iter().enumerate() {
            let u_name = entity_name(u);
            let c = color(i);
            if let Some(b) = res.cross_band_99.get(u) {
                let from = if res.closed_loop { 0 } else { -m };
                rec.log_static(
                    format!("{entity}/band_99_{u_name}"),
                    &band_bars(*b, from, m, c),
                )
                .map_err(rec_err)?;
            }
            let shift = -0.4 + width * (i as f64 + 0.5);
            let lags = (0..values.len()).map(|k| (k as i64 - m) as f64 + shift);
            let [r, g, b] = c;
            rec.log_static(
                format!("{entity}/r_eu_{u_name}"),
                &bars(values, lags, width, [r, g, b, 255]),
            )
            .map_err(rec_err)?;
        }
        Ok(Some(entity.to_string()))
    }

    /// The Bode plots: per input, gain and phase against log frequency.
    pub(super) fn log_bode(&self, root: &str, t: &IdentifyTraces) -> Result<Vec<[PlotView; 2]>> {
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
                let bounds = self.log_plot(
                    &entity,
                    &bode_plot(bode, input, q, &format!("{leaf} [{unit}]")),
                )?;
                let title = format!("{}: {leaf} {input} -> {} [{unit}]", t.name, t.output);
                pair.push((title, entity, bounds));
            }
            if let Ok(pair) = <[PlotView; 2]>::try_from(pair) {
                views.push(pair);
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
        let name = match total - points.len() {
            0 => c.label.clone(),
            off => format!("{} ({off} off scale)", c.label),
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
