//! The Markdown of the tables that judge models by more than their fit: the
//! frequency-response error against the true plant (or, without one, the data's `spa`
//! estimate) with where its ranking disagrees with the fit's, and the residual tests.

use super::render::{markdown_grid, md_escape, pairs_md, structure_md};
use super::residuals::{ResidualCell, ResidualTable};
use super::structures::Figure;
use super::Comparison;

/// The frequency-response error tables, each with its ranking sentences and paired
/// differences; nothing when no folder has them.
pub(super) fn frf_md(c: &Comparison, md: &mut String) {
    if !c.truth_frf.is_empty() {
        md.push_str("## Frequency-response error against the true plant % (lower is better; simulated robots)\n\nA case's figure is 100 x the mean over inputs of the mean relative error |G_model - G_true| / |G_true| over the excited band; the truth is the plant's best linear approximation at the estimation record's excitation, measured on a noise-free twin.\n\n");
        structure_md(&c.truth_frf, md);
        rankings_md(c, Figure::TruthFrfError, md);
        md.push_str("### Paired differences of truth FRF error % (points)\n\n");
        pairs_md(&c.truth_frf, md);
    }
    if !c.spa_frf.is_empty() {
        md.push_str("## Frequency-response error against the `spa` estimate % (lower is better; rows without a true plant)\n\nThere is no true plant for these rows (measured data), so the reference is the `spa` (Blackman-Tukey) estimate from the estimation record: an estimate itself, so this ranks agreement with the data's response, not closeness to the plant. Same figure and layout as above.\n\n");
        structure_md(&c.spa_frf, md);
        rankings_md(c, Figure::SpaFrfError, md);
        md.push_str("### Paired differences of spa FRF error % (points)\n\n");
        pairs_md(&c.spa_frf, md);
    }
}

/// The rows of the `figure` table whose best structure is not the fit's, in words.
fn rankings_md(c: &Comparison, figure: Figure, md: &mut String) {
    let lines: Vec<String> = c
        .rankings
        .iter()
        .filter(|d| d.figure == figure)
        .map(|d| md_escape(&d.sentence()))
        .collect();
    if lines.is_empty() {
        return;
    }
    md.push_str("Where the fit and this error disagree on the best structure (the highest mean fit, the lowest mean error, among the structures both tables have):\n\n");
    for l in lines {
        md.push_str(&format!("- {l}\n"));
    }
    md.push('\n');
}

/// `passed/n (rate %)`.
fn rate(passed: usize, n: usize) -> String {
    format!("{passed}/{n} ({:.0} %)", 100.0 * passed as f64 / n as f64)
}

/// One table of `t`, each cell written by `cell`.
fn grid(t: &ResidualTable, md: &mut String, cell: impl Fn(&ResidualCell) -> String) {
    markdown_grid(&t.rows, &t.columns, md, |row, col| {
        t.cells
            .iter()
            .find(|c| c.row == row && c.column == col)
            .map_or(String::new(), |c| {
                format!("{}<br>{} cases", cell(c), c.cases)
            })
    });
}

/// The whiteness and independence pass rates; nothing when no folder has residuals.
pub(super) fn residuals_md(t: &ResidualTable, md: &mut String) {
    if t.is_empty() {
        return;
    }
    md.push_str("## Residual tests on the validation records\n\nCells give the (case, validation record) pairs whose residuals pass, of n, the rate, and the cases they come from. A structure without a noise model (OE, Hammerstein-Wiener) is not expected to leave white residuals: its passes are shown, its failures are no fault.\n\n### Whiteness (Ljung-Box test of the residuals' autocorrelation)\n\n");
    grid(t, md, |c| {
        if c.whiteness_expected {
            rate(c.whiteness_passed, c.records)
        } else {
            format!(
                "not expected ({} white)",
                rate(c.whiteness_passed, c.records)
            )
        }
    });
    md.push_str("### Independence from the inputs (no cross-correlation lag outside its band)\n\n");
    grid(t, md, |c| rate(c.independence_passed, c.records));
}
