//! Where a row's best structure by fit is not its best by a frequency-response error: the
//! free-run fit on validation records and the closeness to the plant's response can rank
//! structures differently.

use serde::{Deserialize, Serialize};

use super::structures::{better, Figure, StructureTable};

/// A row whose best structure by mean fit differs from its best by mean error.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Disagreement {
    /// Robot or dataset, output and configuration.
    pub row: String,
    /// The error the fit is ranked against.
    pub figure: Figure,
    /// Highest mean fit among the structures both tables have in the row.
    pub fit_best: String,
    /// Lowest mean error among them.
    pub figure_best: String,
}

impl Disagreement {
    /// In words, as the report writes it.
    pub fn sentence(&self) -> String {
        let what = match self.figure {
            Figure::SpaFrfError => "the spa error",
            _ => "the truth error",
        };
        format!(
            "{}: fit ranks {} first, {what} ranks {} first.",
            self.row, self.fit_best, self.figure_best
        )
    }
}

/// The best of `columns` in `row` of `t` by mean, the first in column order on ties.
fn best_of<'a>(t: &StructureTable, row: &str, columns: &[&'a String]) -> Option<&'a String> {
    let mut best: Option<(&String, f64)> = None;
    for col in columns {
        let Some(cell) = t.cells.iter().find(|c| c.row == row && &c.column == *col) else {
            continue;
        };
        match best {
            Some((_, m)) if !better(t.figure, cell.stats.mean, m) => {}
            _ => best = Some((col, cell.stats.mean)),
        }
    }
    best.map(|(c, _)| c)
}

/// The rows of `other` whose best structure differs from the fit table's, judged over the
/// structures both tables have in the row (at least two).
pub fn disagreements(fit: &StructureTable, other: &StructureTable) -> Vec<Disagreement> {
    let mut out = Vec::new();
    for row in &other.rows {
        let has = |t: &StructureTable, col: &String| {
            t.cells.iter().any(|c| &c.row == row && &c.column == col)
        };
        let common: Vec<&String> = other
            .columns
            .iter()
            .filter(|c| has(other, c) && has(fit, c))
            .collect();
        if common.len() < 2 {
            continue;
        }
        if let (Some(f), Some(o)) = (best_of(fit, row, &common), best_of(other, row, &common)) {
            if f != o {
                out.push(Disagreement {
                    row: row.clone(),
                    figure: other.figure,
                    fit_best: f.clone(),
                    figure_best: o.clone(),
                });
            }
        }
    }
    out
}
