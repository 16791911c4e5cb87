//! Horizontal grouped bar charts with error bars.

use super::*;

/// Series names in order of first appearance over all groups.
fn series_in(groups: &[BarGroup]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for b in groups.iter().flat_map(|g| &g.bars) {
        if !out.contains(&b.series.as_str()) {
            out.push(&b.series);
        }
    }
    out
}

/// Height of one bar, px, and the gap after each group, in bar heights.
const BAR_PX: u32 = 26;
const GROUP_GAP_BARS: f64 = 0.8;

/// Where a grouped bar chart's parts go, px (rows in bar heights).
struct BarLayout {
    /// Rows top to bottom: each group's bars, then a gap.
    rows: f64,
    /// Width of the group labels left of the bars.
    label_px: u32,
    /// Width of one legend entry, as wide as the longest series name.
    column_px: u32,
    /// Legend entries per line.
    per_row: u32,
    /// Height of the legend below the chart.
    legend_px: u32,
    /// Height of the whole figure.
    height: u32,
}

impl BarLayout {
    fn new(groups: &[BarGroup], series: &[&str], bars: usize) -> Self {
        let rows = bars as f64 + GROUP_GAP_BARS * groups.len() as f64;
        let label_px = groups
            .iter()
            .map(|g| g.label.chars().count())
            .max()
            .unwrap_or(0)
            .clamp(6, 34) as u32
            * (TICK_PX * 6 / 10)
            + 16;
        let longest = series.iter().map(|s| s.chars().count()).max().unwrap_or(1) as u32;
        let column_px = longest * (LABEL_PX * 55 / 100) + 44;
        let per_row = ((WIDTH_PX - label_px - MARGIN_PX) / column_px).max(1);
        let legend_px = LABEL_PX * 2 + (series.len() as u32).div_ceil(per_row) * (LABEL_PX + 8);
        let plot_px = (rows * BAR_PX as f64).ceil() as u32;
        let height = plot_px + X_LABEL_AREA_PX + 2 * MARGIN_PX + TITLE_PX + 16 + legend_px;
        Self {
            rows,
            label_px,
            column_px,
            per_row,
            legend_px,
            height,
        }
    }
}

/// A horizontal grouped bar chart with error bars: one band per group (its label at the
/// left), one bar per series in each, coloured by series with a legend below. `x_label`
/// names the bar length with its unit, e.g. `fit (%)`. Bars and intervals are cut to
/// `clip` when given (a fit above 100 % is impossible, and one diverging case would squash
/// every other bar); the title should say so.
pub fn grouped_bars(
    title: &str,
    x_label: &str,
    groups: &[BarGroup],
    clip: Option<Range<f64>>,
) -> Result<String> {
    let bars: usize = groups.iter().map(|g| g.bars.len()).sum();
    if bars == 0 {
        return Err(plot_err(title, "no bars to draw"));
    }
    let cut = |v: f64| match &clip {
        Some(r) => v.clamp(r.start, r.end),
        None => v,
    };
    let series = series_in(groups);
    let layout = BarLayout::new(groups, &series, bars);
    let x = padded_range(
        groups
            .iter()
            .flat_map(|g| &g.bars)
            .flat_map(|b| {
                [
                    b.mean,
                    b.interval.map_or(b.mean, |i| i.0),
                    b.interval.map_or(b.mean, |i| i.1),
                ]
            })
            .map(cut)
            .chain([0.0]),
    );
    let height = layout.height;
    svg_figure(title, height, |root| {
        let (top, bottom) = root.split_vertically(height - layout.legend_px);
        let x_fmt = tick_format(&x);
        let mut c = ChartBuilder::on(&top)
            .caption(
                fit_text(title, TITLE_PX, WIDTH_PX - 2 * MARGIN_PX),
                (FONT, TITLE_PX),
            )
            .margin(MARGIN_PX)
            .x_label_area_size(X_LABEL_AREA_PX)
            .y_label_area_size(layout.label_px)
            .build_cartesian_2d(x, layout.rows..0.0)
            .map_err(|e| draw_err(title, e))?;
        c.configure_mesh()
            .disable_y_mesh()
            .y_labels(0)
            .x_label_formatter(&x_fmt)
            .x_desc(x_label)
            .axis_desc_style((FONT, LABEL_PX))
            .label_style((FONT, TICK_PX))
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(222, 222, 222))
            .draw()
            .map_err(|e| draw_err(title, e))?;
        let labels = draw_bars(&mut c, title, groups, &series, &cut)?;
        let x0 = c.x_range().start;
        for (label, centre) in labels {
            let (px, py) = c.backend_coord(&(x0, centre));
            let style = TextStyle::from((FONT, TICK_PX).into_font())
                .pos(Pos::new(HPos::Right, VPos::Center));
            top.draw(&Text::new(label.to_string(), (px - 8, py), style))
                .map_err(|e| draw_err(title, e))?;
        }
        bar_legend(&bottom, title, &series, &layout)
    })
}

/// Every group's bars and intervals, top to bottom; returns each group's label and the row
/// at its centre.
fn draw_bars<'g>(
    c: &mut Chart<'_, '_>,
    title: &str,
    groups: &'g [BarGroup],
    series: &[&str],
    cut: &dyn Fn(f64) -> f64,
) -> Result<Vec<(&'g str, f64)>> {
    let mut row = 0.0;
    let mut labels = Vec::new();
    for g in groups {
        let start = row;
        for b in &g.bars {
            let i = series.iter().position(|s| *s == b.series).unwrap_or(0);
            let col = colour(i);
            c.draw_series(std::iter::once(Rectangle::new(
                [(0.0, row + 0.1), (cut(b.mean), row + 0.9)],
                col.mix(0.8).filled(),
            )))
            .map_err(|e| draw_err(title, e))?;
            if let Some((lo, hi)) = b.interval {
                c.draw_series(std::iter::once(ErrorBar::new_horizontal(
                    row + 0.5,
                    cut(lo),
                    cut(b.mean),
                    cut(hi),
                    BLACK.stroke_width(2),
                    10,
                )))
                .map_err(|e| draw_err(title, e))?;
            }
            row += 1.0;
        }
        labels.push((g.label.as_str(), (start + row) / 2.0));
        row += GROUP_GAP_BARS;
    }
    Ok(labels)
}

/// The legend below the chart: a swatch and name per series, in columns.
fn bar_legend(bottom: &Area<'_>, title: &str, series: &[&str], layout: &BarLayout) -> Result<()> {
    for (i, s) in series.iter().enumerate() {
        let per_row = layout.per_row as usize;
        let (col_i, row_i) = ((i % per_row) as i32, (i / per_row) as i32);
        let x = layout.label_px as i32 + col_i * layout.column_px as i32;
        let y = LABEL_PX as i32 / 2 + row_i * (LABEL_PX as i32 + 8);
        bottom
            .draw(&Rectangle::new(
                [(x, y), (x + 22, y + LABEL_PX as i32 - 2)],
                colour(i).mix(0.8).filled(),
            ))
            .map_err(|e| draw_err(title, e))?;
        bottom
            .draw(&Text::new(
                s.to_string(),
                (x + 28, y + 1),
                (FONT, LABEL_PX).into_font(),
            ))
            .map_err(|e| draw_err(title, e))?;
    }
    Ok(())
}
