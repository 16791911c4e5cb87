//! The table of model structures across robots: rows (robot or dataset, output), columns
//! (ARX, ARMAX, OE, ..., Hammerstein-Wiener variants), cells over the cases of each row.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::collect::CaseResult;
use super::stats::{paired, Stats, Verdict};
use crate::record::summary::IdentifySummary;

/// Which figure of a validation record a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Simulation fit % (higher is better).
    FitPercent,
    /// The SCARA study's error % (lower is better); linear models only.
    ErrorPercent,
}

/// One model's figure in one case: the mean over its validation records.
#[derive(Clone, Debug)]
struct Entry {
    row: String,
    column: String,
    /// The case folder: figures of one folder saw the same records.
    case: String,
    value: f64,
    orders: String,
}

/// One cell of the table.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cell {
    /// Robot or dataset, output and configuration.
    pub row: String,
    /// Model structure (`ARX`, `ARMAX`, ..., `HW dead_zone/identity`).
    pub column: String,
    /// Which figure the cell holds.
    pub figure: Figure,
    /// Mean and 95 % interval over cases.
    pub stats: Stats,
    /// The orders chosen most often and in how many cases.
    pub orders: String,
    /// In how many cases those orders were chosen.
    pub orders_count: usize,
    /// Cases in which this column was the row's best.
    pub best_count: usize,
    /// Cases of the row.
    pub row_cases: usize,
}

/// A paired difference `minuend - subtrahend` over the cases both were fitted in.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Pair {
    /// Row the difference is taken in.
    pub row: String,
    /// Structure the difference is taken from.
    pub minuend: String,
    /// Structure subtracted.
    pub subtrahend: String,
    /// Which figure is differenced.
    pub figure: Figure,
    /// Mean and interval of the paired differences.
    pub stats: Stats,
    /// Where that interval lies against 0.
    pub verdict: Verdict,
}

/// The structures table of one figure.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct StructureTable {
    /// Which figure the table holds.
    pub figure: Figure,
    /// Row labels, in order.
    pub rows: Vec<String>,
    /// Column (structure) labels, in order.
    pub columns: Vec<String>,
    /// Every filled cell.
    pub cells: Vec<Cell>,
    /// Paired differences between columns of each row.
    pub pairs: Vec<Pair>,
}

/// Where a structure sorts among the columns: the polynomial family in MATLAB's order,
/// then the rest, then Hammerstein-Wiener variants.
fn rank(column: &str) -> (usize, String) {
    let head = column.split_whitespace().next().unwrap_or("");
    let r = ["ARX", "ARMAX", "ARIMAX", "OE", "BJ", "FIR"]
        .iter()
        .position(|s| *s == head)
        .unwrap_or(if head == "HW" { 8 } else { 7 });
    (r, column.to_string())
}

/// `HW dead_zone/identity` from `HW nb=[..] nf=[..] nk=[..] in=[dead_zone, identity] out=identity`.
fn hw_variant(label: &str) -> (String, String) {
    let (inputs, output) = match (label.find("in=["), label.find("out=")) {
        (Some(i), Some(o)) => {
            let ins = &label[i + 4..];
            let ins = &ins[..ins.find(']').unwrap_or(ins.len())];
            let out = label[o + 4..].split_whitespace().next().unwrap_or("");
            (ins.to_string(), out.to_string())
        }
        _ => (String::new(), String::new()),
    };
    let mut kinds: Vec<&str> = inputs
        .split(',')
        .map(str::trim)
        .filter(|k| !k.is_empty() && *k != "identity")
        .collect();
    kinds.dedup();
    let ins = if kinds.is_empty() {
        "identity".to_string()
    } else {
        kinds.join("+")
    };
    let body = label.strip_prefix("HW").unwrap_or(label);
    let orders = body[..body.find("in=[").unwrap_or(body.len())]
        .trim()
        .to_string();
    (format!("HW {ins}/{output}"), orders)
}

fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| crate::linsys::mean(v))
}

/// The row of an identification: robot (or the dataset, for measured data), output, and
/// the case's configuration.
fn row_of(case: &CaseResult, robot: &str, id: &IdentifySummary) -> String {
    let who = if robot == "none" { &id.dataset } else { robot };
    if case.group.is_empty() {
        format!("{who} {}", id.output)
    } else {
        format!("{who} {} [{}]", id.output, case.group)
    }
}

fn entries(cases: &[CaseResult], figure: Figure) -> Vec<Entry> {
    let mut out = Vec::new();
    for case in cases {
        let Some(s) = &case.summary else { continue };
        let folder = case.folder.display().to_string();
        // Fits of one output and structure on several estimation records are told apart.
        let structure = |id: &IdentifySummary| {
            id.selected
                .as_ref()
                .map(|m| m.label.split_whitespace().next().unwrap_or("").to_string())
        };
        let several = |id: &IdentifySummary| {
            s.identify.iter().any(|o| {
                o.output == id.output && structure(o) == structure(id) && o.dataset != id.dataset
            })
        };
        for id in &s.identify {
            let row = row_of(case, &s.robot, id);
            let suffix = if several(id) {
                format!(" on {}", id.dataset)
            } else {
                String::new()
            };
            // A search over several structures reports the best of each; its selection is
            // one of them.
            let bests = figure == Figure::FitPercent && !id.structure_bests.is_empty();
            if bests {
                for b in &id.structure_bests {
                    if let Some(v) = b.validation_fit_percent.filter(|v| v.is_finite()) {
                        let orders = b.label.split_once(' ').map_or("", |(_, o)| o);
                        out.push(Entry {
                            row: row.clone(),
                            column: format!("{}{suffix}", b.structure),
                            case: folder.clone(),
                            value: v,
                            orders: orders.to_string(),
                        });
                    }
                }
            }
            if let (Some(m), false) = (&id.selected, bests) {
                let values: Vec<f64> = m
                    .validation
                    .iter()
                    .map(|v| match figure {
                        Figure::FitPercent => v.fit_percent,
                        Figure::ErrorPercent => v.error_percent,
                    })
                    .collect();
                if let Some(v) = mean(&values) {
                    let mut parts = m.label.splitn(2, ' ');
                    let head = parts.next().unwrap_or("").to_string();
                    out.push(Entry {
                        row: row.clone(),
                        column: format!("{head}{suffix}"),
                        case: folder.clone(),
                        value: v,
                        orders: parts.next().unwrap_or("").to_string(),
                    });
                }
            }
            if let (Some(hw), Figure::FitPercent) = (&id.hammerstein_wiener, figure) {
                let values: Vec<f64> = hw.validation.iter().map(|v| v.hw_fit_percent).collect();
                if let Some(v) = mean(&values) {
                    let (variant, orders) = hw_variant(&hw.label);
                    out.push(Entry {
                        row: row.clone(),
                        column: format!("{variant}{suffix}"),
                        case: folder.clone(),
                        value: v,
                        orders,
                    });
                }
            }
        }
    }
    out
}

/// Whether `a` is a better `figure` than `b`.
fn better(figure: Figure, a: f64, b: f64) -> bool {
    match figure {
        Figure::FitPercent => a > b,
        Figure::ErrorPercent => a < b,
    }
}

/// (row, column, case) -> best entry of that case (two searches of one structure: the
/// better one counts).
fn best_per_case(
    cases: &[CaseResult],
    figure: Figure,
) -> BTreeMap<(String, String, String), Entry> {
    let mut best: BTreeMap<(String, String, String), Entry> = BTreeMap::new();
    for e in entries(cases, figure) {
        let key = (e.row.clone(), e.column.clone(), e.case.clone());
        match best.get(&key) {
            Some(old) if !better(figure, e.value, old.value) => {}
            _ => {
                best.insert(key, e);
            }
        }
    }
    best
}

/// Build the table of `figure` over `cases`.
pub fn structure_table(cases: &[CaseResult], figure: Figure) -> StructureTable {
    let best = best_per_case(cases, figure);
    let mut rows: Vec<String> = best.keys().map(|(r, _, _)| r.clone()).collect();
    rows.dedup();
    let mut columns: Vec<String> = best.keys().map(|(_, c, _)| c.clone()).collect();
    columns.sort_by_key(|c| rank(c));
    columns.dedup();
    let mut cells = Vec::new();
    let mut pairs = Vec::new();
    for row in &rows {
        let in_row: Vec<&Entry> = best.values().filter(|e| &e.row == row).collect();
        let present: Vec<&String> = columns
            .iter()
            .filter(|c| in_row.iter().any(|e| &e.column == *c))
            .collect();
        cells.extend(row_cells(row, &in_row, &columns, &present, figure));
        pairs.extend(row_pairs(row, &in_row, &present, figure));
    }
    StructureTable {
        figure,
        rows,
        columns,
        cells,
        pairs,
    }
}

/// The cells of `row`, one per column `present` in it: statistics over cases, the orders
/// chosen most often and how often the column was the row's best.
fn row_cells(
    row: &str,
    in_row: &[&Entry],
    columns: &[String],
    present: &[&String],
    figure: Figure,
) -> Vec<Cell> {
    let mut row_cases: Vec<&str> = in_row.iter().map(|e| e.case.as_str()).collect();
    row_cases.sort_unstable();
    row_cases.dedup();
    // The best column of each case, first in column order on ties.
    let mut winners: BTreeMap<&str, (&str, f64)> = BTreeMap::new();
    for col in columns {
        for e in in_row.iter().filter(|e| &e.column == col) {
            let w = winners.entry(&e.case).or_insert((col, e.value));
            if better(figure, e.value, w.1) {
                *w = (col, e.value);
            }
        }
    }
    let mut cells = Vec::new();
    for col in present {
        let es: Vec<&&Entry> = in_row.iter().filter(|e| &e.column == *col).collect();
        let values: Vec<f64> = es.iter().map(|e| e.value).collect();
        let Some(stats) = Stats::of(&values) else {
            continue;
        };
        let mut counts: BTreeMap<&str, usize> = BTreeMap::new();
        for e in &es {
            *counts.entry(&e.orders).or_default() += 1;
        }
        let (orders, orders_count) = counts
            .iter()
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            .map_or((String::new(), 0), |(o, c)| (o.to_string(), *c));
        cells.push(Cell {
            row: row.to_string(),
            column: (*col).clone(),
            figure,
            stats,
            orders,
            orders_count,
            best_count: winners.values().filter(|(c, _)| c == col).count(),
            row_cases: row_cases.len(),
        });
    }
    cells
}

/// Paired differences between every two columns `present` in `row`, case by case.
fn row_pairs(row: &str, in_row: &[&Entry], present: &[&String], figure: Figure) -> Vec<Pair> {
    let series = |col: &str| -> Vec<(String, f64)> {
        in_row
            .iter()
            .filter(|e| e.column == col)
            .map(|e| (e.case.clone(), e.value))
            .collect()
    };
    let mut pairs = Vec::new();
    for (i, a) in present.iter().enumerate() {
        for b in &present[i + 1..] {
            if let Some(stats) = paired(&series(a), &series(b)) {
                pairs.push(Pair {
                    row: row.to_string(),
                    minuend: (*b).clone(),
                    subtrahend: (*a).clone(),
                    figure,
                    verdict: stats.verdict(),
                    stats,
                });
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hw_columns_name_their_nonlinearities() {
        let (v, o) =
            hw_variant("HW nb=[2, 2] nf=[4, 4] nk=[2, 2] in=[dead_zone, identity] out=identity");
        assert_eq!(v, "HW dead_zone/identity");
        assert_eq!(o, "nb=[2, 2] nf=[4, 4] nk=[2, 2]");
        let (v, _) = hw_variant("HW nb=[1] nf=[1] nk=[1] in=[identity] out=saturation");
        assert_eq!(v, "HW identity/saturation");
    }

    #[test]
    fn columns_sort_as_the_polynomial_family() {
        let mut c = vec![
            "HW network/identity",
            "OE",
            "ARMAX",
            "BJ",
            "ARX",
            "ARX on rbs",
        ];
        c.sort_by_key(|c| rank(c));
        assert_eq!(
            c,
            [
                "ARX",
                "ARX on rbs",
                "ARMAX",
                "OE",
                "BJ",
                "HW network/identity"
            ]
        );
    }
}
