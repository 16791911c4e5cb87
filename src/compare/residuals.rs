//! Residual tests across robots: per structure and row, how many (case, validation record)
//! pairs pass the Ljung-Box whiteness test and the test of independence from the inputs.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::collect::CaseResult;
use super::models::{hw_variant, located, mean, rank};
use super::structures::{better, Figure};
use crate::ident::resid::Residuals;
use crate::record::summary::{IdentifySummary, ValidationScore};

/// One structure's residual verdicts over the validation records of a row's cases.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResidualCell {
    /// Robot or dataset, output and configuration (as the structures tables name rows).
    pub row: String,
    /// Model structure.
    pub column: String,
    /// (case, validation record) pairs with a residual analysis.
    pub records: usize,
    /// Cases those pairs come from.
    pub cases: usize,
    /// Whether the structure has a noise model, so white residuals are expected: false for
    /// OE and Hammerstein-Wiener, whose passes are counted but whose failures are no fault.
    pub whiteness_expected: bool,
    /// Pairs whose residuals pass the Ljung-Box test.
    pub whiteness_passed: usize,
    /// Pairs with no judged cross-correlation lag outside its band.
    pub independence_passed: usize,
}

impl ResidualCell {
    /// Fraction of pairs passing the whiteness test.
    pub fn whiteness_rate(&self) -> f64 {
        self.whiteness_passed as f64 / self.records as f64
    }

    /// Fraction of pairs passing the independence test.
    pub fn independence_rate(&self) -> f64 {
        self.independence_passed as f64 / self.records as f64
    }
}

/// The residual tests by structure x robot/output.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ResidualTable {
    /// Row labels, in order.
    pub rows: Vec<String>,
    /// Column (structure) labels, in order.
    pub columns: Vec<String>,
    /// Every filled cell, by row then column.
    pub cells: Vec<ResidualCell>,
}

impl ResidualTable {
    /// Whether no result folder had a residual analysis.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

fn analyses(v: &[ValidationScore]) -> Vec<&Residuals> {
    v.iter().filter_map(|v| v.residuals.as_ref()).collect()
}

/// (column head, mean validation fit, residual analyses) of every model of `id` that has
/// any: the models the fit table counts.
fn analysed(id: &IdentifySummary) -> Vec<(String, f64, Vec<&Residuals>)> {
    let mut out = Vec::new();
    if !id.structure_bests.is_empty() {
        for b in &id.structure_bests {
            let fit = b.validation_fit_percent.unwrap_or(f64::NAN);
            out.push((b.structure.clone(), fit, analyses(&b.validation)));
        }
    } else if let Some(m) = &id.selected {
        let head = m.label.split_whitespace().next().unwrap_or("").to_string();
        let fits: Vec<f64> = m.validation.iter().map(|v| v.fit_percent).collect();
        out.push((
            head,
            mean(&fits).unwrap_or(f64::NAN),
            analyses(&m.validation),
        ));
    }
    if let Some(hw) = &id.hammerstein_wiener {
        let fits: Vec<f64> = hw.validation.iter().map(|v| v.hw_fit_percent).collect();
        let rs = hw
            .validation
            .iter()
            .filter_map(|v| v.residuals.as_ref())
            .collect();
        out.push((hw_variant(&hw.label).0, mean(&fits).unwrap_or(f64::NAN), rs));
    }
    out.retain(|(_, _, rs)| !rs.is_empty());
    out
}

/// Build the residual table over `cases`. Two searches of one structure in one case: the
/// better-fitting one counts, as in the fit table.
pub fn residual_table(cases: &[CaseResult]) -> ResidualTable {
    let mut best: BTreeMap<(String, String, String), (f64, Vec<&Residuals>)> = BTreeMap::new();
    for l in located(cases) {
        for (head, fit, rs) in analysed(l.id) {
            let key = (
                l.row.clone(),
                format!("{head}{}", l.suffix),
                l.folder.clone(),
            );
            match best.get(&key) {
                Some((old, _)) if !better(Figure::FitPercent, fit, *old) => {}
                _ => {
                    best.insert(key, (fit, rs));
                }
            }
        }
    }
    let mut sums: BTreeMap<(String, String), ResidualCell> = BTreeMap::new();
    for ((row, column, _), (_, rs)) in &best {
        let c = sums
            .entry((row.clone(), column.clone()))
            .or_insert_with(|| ResidualCell {
                row: row.clone(),
                column: column.clone(),
                records: 0,
                cases: 0,
                whiteness_expected: false,
                whiteness_passed: 0,
                independence_passed: 0,
            });
        c.cases += 1;
        c.records += rs.len();
        c.whiteness_expected |= rs.iter().any(|r| r.whiteness_expected);
        c.whiteness_passed += rs.iter().filter(|r| r.whiteness_passed).count();
        c.independence_passed += rs.iter().filter(|r| r.independence_passed).count();
    }
    let mut rows: Vec<String> = sums.keys().map(|(r, _)| r.clone()).collect();
    rows.dedup();
    let mut columns: Vec<String> = sums.keys().map(|(_, c)| c.clone()).collect();
    columns.sort_by_key(|c| rank(c));
    columns.dedup();
    let mut cells = Vec::new();
    for row in &rows {
        for col in &columns {
            if let Some(c) = sums.remove(&(row.clone(), col.clone())) {
                cells.push(c);
            }
        }
    }
    ResidualTable {
        rows,
        columns,
        cells,
    }
}
