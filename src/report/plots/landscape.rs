//! The order-search landscape: fit against total order.

use super::*;

/// Structures in order of first appearance.
fn structures_in(points: &[LandscapePoint]) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for p in points {
        if !out.contains(&p.structure.as_str()) {
            out.push(&p.structure);
        }
    }
    out
}

/// The best fit at each total order of one structure, in order.
pub fn best_per_order(points: &[LandscapePoint], structure: &str) -> Vec<(usize, f64)> {
    let mut best: Vec<(usize, f64)> = Vec::new();
    for p in points
        .iter()
        .filter(|p| p.structure == structure && p.fit_percent.is_finite())
    {
        match best.iter_mut().find(|(o, _)| *o == p.total_order) {
            Some(b) => b.1 = b.1.max(p.fit_percent),
            None => best.push((p.total_order, p.fit_percent)),
        }
    }
    best.sort_by_key(|b| b.0);
    best
}

/// Fits below this are left off the landscape (a diverging candidate would squash the rest).
pub const LANDSCAPE_FLOOR_PERCENT: f64 = -50.0;
/// At most this many candidates are drawn as dots; above it only the best per order is.
pub const LANDSCAPE_MAX_DOTS: usize = 1500;

/// The order-search landscape: validation fit against total order, a colour per structure,
/// each candidate a dot (for searches of up to [`LANDSCAPE_MAX_DOTS`] candidates) and the
/// best per order joined by a line; the selected candidate is ringed. Fits below
/// [`LANDSCAPE_FLOOR_PERCENT`] are left off and counted in the title.
pub fn landscape(title: &str, points: &[LandscapePoint]) -> Result<String> {
    let selected = points
        .iter()
        .find(|p| p.selected && p.fit_percent.is_finite())
        .map(|p| (p.total_order, p.fit_percent));
    let shown =
        |p: &&LandscapePoint| p.fit_percent.is_finite() && p.fit_percent >= LANDSCAPE_FLOOR_PERCENT;
    let visible: Vec<&LandscapePoint> = points.iter().filter(shown).collect();
    if visible.is_empty() {
        return Err(plot_err(
            title,
            format!("no candidate with a finite fit above {LANDSCAPE_FLOOR_PERCENT} %"),
        ));
    }
    let hidden = points.len() - visible.len();
    let full_title = if hidden > 0 {
        with_note(
            title,
            &format!(", {hidden} below {LANDSCAPE_FLOOR_PERCENT} % not shown"),
        )
    } else {
        title.to_string()
    };
    let x = padded_range(visible.iter().map(|p| p.total_order as f64));
    let y = padded_range(
        visible
            .iter()
            .map(|p| p.fit_percent)
            .chain(selected.map(|s| s.1)),
    );
    let height = 520;
    svg_figure(title, height, |root| {
        let mut c = chart(root, &full_title, "total order", "fit (%)", x, y)?;
        let dots = visible.len() <= LANDSCAPE_MAX_DOTS;
        for (i, s) in structures_in(points).into_iter().enumerate() {
            let col = colour(i);
            if dots {
                c.draw_series(visible.iter().filter(|p| p.structure == s).map(|p| {
                    Circle::new(
                        (p.total_order as f64, p.fit_percent),
                        3,
                        col.mix(0.5).filled(),
                    )
                }))
                .map_err(|e| draw_err(title, e))?;
            }
            let best: Vec<(f64, f64)> = best_per_order(points, s)
                .into_iter()
                .filter(|b| b.1 >= LANDSCAPE_FLOOR_PERCENT)
                .map(|(o, f)| (o as f64, f))
                .collect();
            c.draw_series(LineSeries::new(best, col.stroke_width(2)))
                .map_err(|e| draw_err(title, e))?
                .label(format!("{s} best per order"))
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], col.stroke_width(2))
                });
        }
        if let Some((order, fit)) = selected {
            c.draw_series(std::iter::once(Circle::new(
                (order as f64, fit),
                9,
                BLACK.stroke_width(2),
            )))
            .map_err(|e| draw_err(title, e))?
            .label("selected")
            .legend(|(x, y)| Circle::new((x + 12, y), 6, BLACK.stroke_width(2)));
        }
        legend(&mut c, title, SeriesLabelPosition::LowerRight)?;
        Ok(())
    })
}
