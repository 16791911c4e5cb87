//! Log-log scatters with labelled points.

use super::*;

/// One series of a log-log scatter.
#[derive(Clone, Debug)]
pub struct LogSeries {
    /// Legend text; empty for no legend entry.
    pub label: String,
    /// Palette index of its colour (series may share one).
    pub colour: usize,
    /// `(x, y, point label)`; points with a non-positive or non-finite coordinate are left
    /// out, an empty label draws none.
    pub points: Vec<(f64, f64, String)>,
    /// Join the points in order by a line (false: dots only).
    pub joined: bool,
}

/// One panel of log-log scatters.
#[derive(Clone, Debug)]
pub struct LogPanel {
    /// Panel title.
    pub title: String,
    /// Horizontal axis description with unit.
    pub x_label: String,
    /// Vertical axis description with unit.
    pub y_label: String,
    /// The series, drawn in order (later on top).
    pub series: Vec<LogSeries>,
}

/// Decades around the positive finite values, as a log-scale range.
fn log_range(values: impl IntoIterator<Item = f64>) -> Range<f64> {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return 0.1..10.0;
    }
    let span = (hi / lo).log10().max(0.3);
    lo / 10f64.powf(0.06 * span)..hi * 10f64.powf(0.06 * span)
}

/// A point a log-log scatter can draw: both coordinates positive and finite.
fn shown(p: &&(f64, f64, String)) -> bool {
    p.0.is_finite() && p.0 > 0.0 && p.1.is_finite() && p.1 > 0.0
}

/// A chart with log scales on both axes.
type LogChart<'a, 'b> = ChartContext<'a, SVGBackend<'b>, Cartesian2d<LogCoord<f64>, LogCoord<f64>>>;

/// Log-log scatters (e.g. error against cost), one panel above the other, every point
/// labelled beside its dot.
pub fn log_scatter(title: &str, panels: &[LogPanel]) -> Result<String> {
    let panel_px = 480;
    let height = panel_px * panels.len().max(1) as u32;
    svg_figure(title, height, |root| {
        let areas = root.split_evenly((panels.len().max(1), 1));
        for (panel, area) in panels.iter().zip(&areas) {
            log_panel(area, title, panel)?;
        }
        Ok(())
    })
}

/// One panel: its mesh with ticks at 1, 2 and 5 of each decade, its series and legend.
fn log_panel(area: &Area<'_>, title: &str, panel: &LogPanel) -> Result<()> {
    let all = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter(shown))
    };
    if all().next().is_none() {
        return Err(plot_err(
            title,
            format!("panel `{}` has no positive finite point", panel.title),
        ));
    }
    let x = log_range(all().map(|p| p.0));
    let y = log_range(all().map(|p| p.1));
    let caption = fit_text(
        &format!("{title}: {}", panel.title),
        LABEL_PX,
        WIDTH_PX.saturating_sub(2 * MARGIN_PX),
    );
    let mut c = ChartBuilder::on(area)
        .caption(caption, (FONT, LABEL_PX))
        .margin(MARGIN_PX)
        .x_label_area_size(X_LABEL_AREA_PX)
        .y_label_area_size(Y_LABEL_AREA_PX)
        .build_cartesian_2d(x.log_scale(), y.log_scale())
        .map_err(|e| draw_err(title, e))?;
    // Only 1, 2 and 5 of each decade: plotters puts a tick on every integer mantissa.
    let fmt = |v: &f64| {
        let m = v / 10f64.powf(v.log10().floor());
        if [1.0, 2.0, 5.0].iter().any(|k| (m - k).abs() < 0.05) {
            format!("{v:.0e}")
        } else {
            String::new()
        }
    };
    house_mesh(
        c.configure_mesh()
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt),
        &panel.x_label,
        &panel.y_label,
    )
    .draw()
    .map_err(|e| draw_err(title, e))?;
    for s in &panel.series {
        draw_log_series(&mut c, title, s)?;
    }
    legend(&mut c, title, SeriesLabelPosition::UpperRight)
}

/// One series: its dots (joined when asked), its legend entry and each point's label.
fn draw_log_series(c: &mut LogChart<'_, '_>, title: &str, s: &LogSeries) -> Result<()> {
    let col = colour(s.colour);
    let points: Vec<&(f64, f64, String)> = s.points.iter().filter(shown).collect();
    if s.joined {
        c.draw_series(LineSeries::new(
            points.iter().map(|p| (p.0, p.1)),
            col.stroke_width(2),
        ))
        .map_err(|e| draw_err(title, e))?;
    }
    let dots = c
        .draw_series(
            points
                .iter()
                .map(|p| Circle::new((p.0, p.1), 4, col.filled())),
        )
        .map_err(|e| draw_err(title, e))?;
    if !s.label.is_empty() {
        dots.label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 12, y), 5, col.filled()));
    }
    let style = TextStyle::from((FONT, TICK_PX).into_font()).color(&col);
    c.draw_series(
        points
            .iter()
            .filter(|p| !p.2.is_empty())
            .map(|p| Text::new(p.2.clone(), (p.0 * 1.05, p.1 * 1.05), style.clone())),
    )
    .map_err(|e| draw_err(title, e))?;
    Ok(())
}
