//! The table of model structures across robots: rows (robot or dataset, output), columns
//! (ARX, ARMAX, OE, ..., Hammerstein-Wiener variants), cells over the cases of each row.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::collect::CaseResult;
use super::models::{located, models, rank};
use super::stats::{paired, Stats, Verdict};

/// Which figure of a validation record a cell holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Figure {
    /// Simulation fit % (higher is better).
    FitPercent,
    /// The SCARA study's error % (lower is better); linear models only.
    ErrorPercent,
    /// Frequency-response error against the true plant [%]: 100 x the mean over inputs of
    /// the mean relative error over the excited band (lower is better; simulated robots).
    TruthFrfError,
    /// The same error against the estimation record's `spa` estimate [%] (lower is better),
    /// tabled for rows without a true plant (measured data).
    SpaFrfError,
}

impl Figure {
    /// Whether a higher value is the better one.
    pub fn higher_is_better(self) -> bool {
        self == Self::FitPercent
    }

    /// The figure's name in `COMPARISON.csv`.
    pub fn name(self) -> &'static str {
        match self {
            Self::FitPercent => "fit_percent",
            Self::ErrorPercent => "error_percent",
            Self::TruthFrfError => "truth_frf_error_percent",
            Self::SpaFrfError => "spa_frf_error_percent",
        }
    }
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

fn entries(cases: &[CaseResult], figure: Figure) -> Vec<Entry> {
    let mut out = Vec::new();
    for l in located(cases) {
        for (head, orders, value) in models(l.id, figure) {
            out.push(Entry {
                row: l.row.clone(),
                column: format!("{head}{}", l.suffix),
                case: l.folder.clone(),
                value,
                orders,
            });
        }
    }
    out
}

/// Whether `a` is a better `figure` than `b`.
pub(super) fn better(figure: Figure, a: f64, b: f64) -> bool {
    if figure.higher_is_better() {
        a > b
    } else {
        a < b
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
    table_of(best_per_case(cases, figure), figure)
}

/// The table of `figure` over `cases` without the rows `skip` (e.g. those a truth table has).
pub fn structure_table_without(
    cases: &[CaseResult],
    figure: Figure,
    skip: &[String],
) -> StructureTable {
    let mut best = best_per_case(cases, figure);
    best.retain(|(row, _, _), _| !skip.contains(row));
    table_of(best, figure)
}

impl StructureTable {
    /// A table of `figure` with no rows.
    pub fn empty(figure: Figure) -> Self {
        Self {
            figure,
            rows: Vec::new(),
            columns: Vec::new(),
            cells: Vec::new(),
            pairs: Vec::new(),
        }
    }

    /// Whether no cell is filled (e.g. no result folder has the figure).
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

fn table_of(best: BTreeMap<(String, String, String), Entry>, figure: Figure) -> StructureTable {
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
