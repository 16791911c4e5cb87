//! Stacked time panels: measured against simulated outputs, or controller responses.

use super::*;

/// Check that every line of every panel has one value per time sample.
fn check_lengths(title: &str, time_secs: &[f64], panels: &[Panel<'_>]) -> Result<()> {
    if time_secs.is_empty() || panels.is_empty() {
        return Err(plot_err(title, "no samples or no panels to draw"));
    }
    for p in panels {
        for l in &p.lines {
            if l.values.len() != time_secs.len() {
                return Err(plot_err(
                    title,
                    format!(
                        "line `{}` of panel `{}` has {} values for {} time samples",
                        l.label,
                        p.title,
                        l.values.len(),
                        time_secs.len()
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// Stacked panels over one time axis `time_secs`, each with its own legend: measured versus
/// simulated outputs, or the responses of several controllers to one reference.
pub fn time_panels(title: &str, time_secs: &[f64], panels: &[Panel<'_>]) -> Result<String> {
    check_lengths(title, time_secs, panels)?;
    let height = PANEL_HEIGHT_PX * panels.len() as u32 + TITLE_PX + 24;
    svg_figure(title, height, |root| {
        let root = root
            .titled(
                &fit_text(title, TITLE_PX + 2, WIDTH_PX - 2 * MARGIN_PX),
                (FONT, TITLE_PX + 2),
            )
            .map_err(|e| draw_err(title, e))?;
        let x = padded_range(time_secs.iter().copied());
        let x = time_secs[0].min(x.start)..x.end;
        let areas = root.split_evenly((panels.len(), 1));
        // A label keeps its colour in every panel and enters the legend once, in the first
        // panel it appears in, so stacked panels do not repeat one legend.
        let mut solid_labels: Vec<&str> = Vec::new();
        let mut shown: Vec<&str> = Vec::new();
        for (panel, area) in panels.iter().zip(&areas) {
            let y = padded_range(panel.lines.iter().flat_map(|l| l.values.iter().copied()));
            let mut c = chart(area, &panel.title, "time (s)", &panel.y_label, x.clone(), y)?;
            let mut labelled = false;
            for l in &panel.lines {
                let points = thin(time_secs, l.values, MAX_POINTS);
                let style = match l.stroke {
                    Stroke::Reference => BLACK.stroke_width(2),
                    Stroke::Solid => {
                        let i = match solid_labels.iter().position(|s| *s == l.label) {
                            Some(i) => i,
                            None => {
                                solid_labels.push(l.label);
                                solid_labels.len() - 1
                            }
                        };
                        colour(i).stroke_width(2)
                    }
                };
                let drawn = match l.stroke {
                    Stroke::Reference => c
                        .draw_series(DashedLineSeries::new(points, 8, 5, style))
                        .map_err(|e| draw_err(title, e))?,
                    Stroke::Solid => c
                        .draw_series(LineSeries::new(points, style))
                        .map_err(|e| draw_err(title, e))?,
                };
                if !shown.contains(&l.label) {
                    shown.push(l.label);
                    labelled = true;
                    drawn
                        .label(l.label)
                        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
                }
            }
            if labelled {
                legend(&mut c, title, SeriesLabelPosition::UpperRight)?;
            }
        }
        Ok(())
    })
}
