//! Pole-zero maps in the z plane.

use super::*;

/// Roots farther than this from the origin (in |re| or |im|) are left off a pole-zero map
/// and counted in its title: one far zero would shrink the unit circle to a dot.
pub const ROOT_VIEW_LIMIT: f64 = 2.5;

/// The axis range of a pole-zero map: square, holding the unit circle and every root within
/// [`ROOT_VIEW_LIMIT`].
pub(super) fn root_extent(sets: &[RootSet<'_>]) -> f64 {
    let r = sets
        .iter()
        .flat_map(|s| s.poles.iter().chain(s.zeros))
        .map(|[re, im]| re.abs().max(im.abs()))
        .filter(|v| v.is_finite() && *v <= ROOT_VIEW_LIMIT)
        .fold(1.0, f64::max);
    1.15 * r
}

/// Whether a root is drawn on the map.
fn in_view(v: &&[f64; 2]) -> bool {
    v[0].is_finite() && v[1].is_finite() && v[0].abs().max(v[1].abs()) <= ROOT_VIEW_LIMIT
}

/// A pole-zero map in the z plane: the unit circle, poles as crosses and zeros as circles,
/// one colour per input, with equal scales on both axes so the circle is round. Roots
/// beyond [`ROOT_VIEW_LIMIT`] are counted in the title, not drawn.
pub fn pole_zero(title: &str, sets: &[RootSet<'_>]) -> Result<String> {
    if sets.is_empty() {
        return Err(plot_err(title, "no inputs to draw"));
    }
    let r = root_extent(sets);
    let outside = sets
        .iter()
        .flat_map(|s| s.poles.iter().chain(s.zeros))
        .filter(|v| !in_view(v))
        .count();
    let title = &if outside > 0 {
        with_note(
            title,
            &format!(" ({outside} beyond ±{ROOT_VIEW_LIMIT} not shown)"),
        )
    } else {
        title.to_string()
    };
    // Square plot area: the width left of an 800 px figure, the same height.
    let side = WIDTH_PX - Y_LABEL_AREA_PX - 2 * MARGIN_PX;
    let height = side + X_LABEL_AREA_PX + 2 * MARGIN_PX + TITLE_PX + 16;
    // Equal scales: measure the plot area that the layout leaves, then stretch the shorter
    // axis's range to it.
    let (w_px, h_px) = {
        let mut probe = String::new();
        let root = SVGBackend::with_string(&mut probe, (WIDTH_PX, height)).into_drawing_area();
        let c = chart(&root, title, "Re", "Im", -r..r, -r..r)?;
        c.plotting_area().dim_in_pixel()
    };
    let (rx, ry) = if w_px >= h_px {
        (r * f64::from(w_px) / f64::from(h_px.max(1)), r)
    } else {
        (r, r * f64::from(h_px) / f64::from(w_px.max(1)))
    };
    svg_figure(title, height, |root| {
        let mut c = chart(root, title, "Re", "Im", -rx..rx, -ry..ry)?;
        let circle: Vec<(f64, f64)> = (0..=360)
            .map(|d| (d as f64).to_radians())
            .map(|a| (a.cos(), a.sin()))
            .collect();
        c.draw_series(LineSeries::new(
            circle,
            RGBColor(90, 90, 90).stroke_width(1),
        ))
        .map_err(|e| draw_err(title, e))?
        .label("unit circle")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RGBColor(90, 90, 90)));
        for (i, s) in sets.iter().enumerate() {
            let col = colour(i);
            let finite = in_view;
            // An input without zeros (or poles) gets no legend entry for them.
            if s.poles.iter().any(|p| finite(&p)) {
                c.draw_series(
                    s.poles
                        .iter()
                        .filter(finite)
                        .map(|[re, im]| Cross::new((*re, *im), 7, col.stroke_width(2))),
                )
                .map_err(|e| draw_err(title, e))?
                .label(format!("{} poles", s.input))
                .legend(move |(x, y)| Cross::new((x + 12, y), 6, col.stroke_width(2)));
            }
            if s.zeros.iter().any(|z| finite(&z)) {
                c.draw_series(
                    s.zeros
                        .iter()
                        .filter(finite)
                        .map(|[re, im]| Circle::new((*re, *im), 6, col.stroke_width(2))),
                )
                .map_err(|e| draw_err(title, e))?
                .label(format!("{} zeros", s.input))
                .legend(move |(x, y)| Circle::new((x + 12, y), 5, col.stroke_width(2)));
            }
        }
        legend(&mut c, title, SeriesLabelPosition::UpperRight)?;
        Ok(())
    })
}
