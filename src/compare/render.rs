//! Writing a comparison as Markdown (for people and GitHub) and as long-format CSV (one line
//! per statistic, for scripts).

use std::path::{Path, PathBuf};

use super::render_truth::{frf_md, residuals_md};
use super::structures::StructureTable;
use super::{Comparison, Stats};
use serde::Serialize;

use crate::csv_table::{rows_to_csv, Shortest};
use crate::error::{Error, Result};
use crate::report::plots::{grouped_bars, Bar, BarGroup};

pub(super) fn interval(s: &Stats) -> String {
    match s.half_width {
        Some(_) => format!("{:.2} [{:.2}, {:.2}]", s.mean, s.low(), s.high()),
        None => format!("{:.2}", s.mean),
    }
}

/// `[low, high]`, or a dash for a single case.
fn bracket(s: &Stats, digits: usize) -> String {
    match s.half_width {
        Some(_) => format!("[{:.digits$}, {:.digits$}]", s.low(), s.high()),
        None => "—".to_string(),
    }
}

pub(super) fn md_escape(s: &str) -> String {
    s.replace('|', "\\|").replace(['\n', '\r'], " ")
}

pub(super) fn structure_md(t: &StructureTable, md: &mut String) {
    if t.cells.is_empty() {
        md.push_str("(no identification results)\n\n");
        return;
    }
    markdown_grid(&t.rows, &t.columns, md, |row, col| {
        t.cells
            .iter()
            .find(|c| c.row == row && c.column == col)
            .map_or(String::new(), |c| {
                format!(
                    "{} n={}<br>`{}` ({}/{})<br>best {}/{}",
                    interval(&c.stats),
                    c.stats.n,
                    c.orders,
                    c.orders_count,
                    c.stats.n,
                    c.best_count,
                    c.row_cases
                )
            })
    });
}

/// A robot / output x structure table, each cell written by `cell(row, column)`.
pub(super) fn markdown_grid(
    rows: &[String],
    columns: &[String],
    md: &mut String,
    cell: impl Fn(&str, &str) -> String,
) {
    md.push_str(&format!("| robot / output | {} |\n", columns.join(" | ")));
    md.push_str(&format!("|---|{}\n", "---|".repeat(columns.len())));
    for row in rows {
        let cells: Vec<String> = columns.iter().map(|col| cell(row, col)).collect();
        md.push_str(&format!("| {} | {} |\n", md_escape(row), cells.join(" | ")));
    }
    md.push('\n');
}

pub(super) fn pairs_md(t: &StructureTable, md: &mut String) {
    if t.pairs.is_empty() {
        return;
    }
    md.push_str("| robot / output | difference | n | mean | 95 % interval | verdict |\n|---|---|---|---|---|---|\n");
    for p in &t.pairs {
        md.push_str(&format!(
            "| {} | {} − {} | {} | {:.2} | {} | {} |\n",
            md_escape(&p.row),
            p.minuend,
            p.subtrahend,
            p.stats.n,
            p.stats.mean,
            bracket(&p.stats, 2),
            p.verdict.text()
        ));
    }
    md.push('\n');
}

/// The comparison as Markdown.
pub fn markdown(c: &Comparison) -> String {
    markdown_with_chart(c, None)
}

/// The chart of the fit table: per row (robot / output) one bar per structure, its mean fit
/// with the 95 % interval; `None` without identification results.
pub fn fits_chart(c: &Comparison) -> Result<Option<String>> {
    let groups: Vec<BarGroup> = c
        .fit
        .rows
        .iter()
        .map(|row| BarGroup {
            label: row.clone(),
            bars: c
                .fit
                .columns
                .iter()
                .filter_map(|col| {
                    c.fit
                        .cells
                        .iter()
                        .find(|x| &x.row == row && &x.column == col)
                })
                .map(|cell| Bar {
                    series: cell.column.clone(),
                    mean: cell.stats.mean,
                    interval: cell
                        .stats
                        .half_width
                        .map(|_| (cell.stats.low(), cell.stats.high())),
                })
                .collect(),
        })
        .filter(|g| !g.bars.is_empty())
        .collect();
    if groups.is_empty() {
        return Ok(None);
    }
    grouped_bars(
        "Validation fit per structure: mean and 95 % interval (cut to -100..100 %)",
        "fit (%)",
        &groups,
        Some(-100.0..100.0),
    )
    .map(Some)
}

/// Where the fit chart of the Markdown report `md_path` goes: `<stem>_fits.svg` beside it.
pub fn chart_path(md_path: &Path) -> PathBuf {
    let stem = md_path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "COMPARISON".to_string());
    md_path.with_file_name(format!("{stem}_fits.svg"))
}

/// Write the comparison as Markdown to `md_path` with its fit chart beside it (both
/// atomically, the chart first so the link never dangles); returns the chart's path, if any.
pub fn write_markdown(c: &Comparison, md_path: &Path) -> Result<Option<PathBuf>> {
    if let Some(dir) = md_path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, "creating", e))?;
    }
    let chart = match fits_chart(c)? {
        Some(svg) => {
            let path = chart_path(md_path);
            crate::record::write_atomic(&path, svg.as_bytes())?;
            Some(path)
        }
        None => None,
    };
    let link = chart
        .as_ref()
        .and_then(|p| p.file_name())
        .map(|n| n.to_string_lossy().into_owned());
    crate::record::write_atomic(md_path, markdown_with_chart(c, link.as_deref()).as_bytes())?;
    Ok(chart)
}

/// The table of scenarios compared: result folders, failures and seeds.
fn sources_md(c: &Comparison, md: &mut String) {
    md.push_str("| scenario | result folders | failed | seeds |\n|---|---|---|---|\n");
    for src in &c.sources {
        let mut seeds = src.seeds.clone();
        seeds.sort_unstable();
        let seeds = match (seeds.first(), seeds.last()) {
            (Some(a), Some(b)) if seeds.len() > 2 && b - a + 1 == seeds.len() as u64 => {
                format!("{a}..{b}")
            }
            _ => seeds
                .iter()
                .map(u64::to_string)
                .collect::<Vec<_>>()
                .join(", "),
        };
        md.push_str(&format!(
            "| {} | {} | {} | {seeds} |\n",
            src.scenario, src.cases, src.failed
        ));
    }
}

/// The controllers table and the paired differences between controllers on one run.
fn controllers_md(c: &Comparison, md: &mut String) {
    md.push_str("## Controllers (lower is better for every metric)\n\n| scenario | run | output | controller | n |");
    for (_, head) in super::controllers::METRICS {
        md.push_str(&format!(" {head} |"));
    }
    md.push_str(&format!(
        "\n|---|---|---|---|---|{}\n",
        "---|".repeat(super::controllers::METRICS.len())
    ));
    for r in &c.controllers {
        let n = r.metrics.values().map(|s| s.n).max().unwrap_or(0);
        md.push_str(&format!(
            "| {} | {} | {} | {} ({}) | {n} |",
            md_escape(&r.scenario),
            r.control,
            r.output,
            r.set,
            r.controller
        ));
        for (name, _) in super::controllers::METRICS {
            md.push_str(&format!(
                " {} |",
                r.metrics.get(name).map_or(String::new(), interval)
            ));
        }
        md.push('\n');
    }
    md.push_str("\n### Paired differences between controllers on the same run\n\n| scenario | run | output | metric | difference | n | mean | 95 % interval | verdict |\n|---|---|---|---|---|---|---|---|---|\n");
    for p in &c.controller_pairs {
        md.push_str(&format!(
            "| {} | {} | {} | {} | {} − {} | {} | {:.4} | {} | {} |\n",
            md_escape(&p.scenario),
            p.control,
            p.output,
            p.metric,
            p.minuend,
            p.subtrahend,
            p.stats.n,
            p.stats.mean,
            bracket(&p.stats, 4),
            p.verdict.text()
        ));
    }
    md.push('\n');
}

/// The comparison as Markdown, embedding the fit chart `chart` (a path relative to it).
fn markdown_with_chart(c: &Comparison, chart: Option<&str>) -> String {
    let mut md = format!(
        "# Model structures and controllers across robots\n\n{} result folders. Cells give the mean over cases, the Student-t 95 % interval of the mean in brackets and the number of cases n; then the orders chosen most often (in how many cases) and how often the column was its row's best. A case's figure is the mean over its validation records. Paired differences are taken case by case between models fitted to the same records (one result folder), so the spread between cases cancels.\n\n",
        c.cases
    );
    sources_md(c, &mut md);
    md.push('\n');
    md.push_str("## Validation fit % (free-run simulation; higher is better)\n\n");
    if let Some(file) = chart {
        md.push_str(&format!(
            "![Validation fit % per structure and robot / output, mean and 95 % interval]({file})\n\n"
        ));
    }
    structure_md(&c.fit, &mut md);
    md.push_str("### Paired differences of fit % (points)\n\n");
    pairs_md(&c.fit, &mut md);
    if !c.error.cells.is_empty() {
        md.push_str("## Validation error % (sqrt(sum (o - p)^2 / sum o^2); lower is better; linear models)\n\n");
        structure_md(&c.error, &mut md);
        md.push_str("### Paired differences of error % (points)\n\n");
        pairs_md(&c.error, &mut md);
    }
    frf_md(c, &mut md);
    residuals_md(&c.residuals, &mut md);
    if !c.controllers.is_empty() {
        controllers_md(c, &mut md);
    }
    if !c.failed.is_empty() {
        md.push_str("## Failed cases\n\n| scenario | case | error |\n|---|---|---|\n");
        for f in &c.failed {
            md.push_str(&format!(
                "| {} | {} | {} |\n",
                f.scenario,
                f.case,
                md_escape(&f.error)
            ));
        }
        md.push('\n');
    }
    md
}

/// One line of `COMPARISON.csv` (long format): what it is, the statistics, then the extras.
#[derive(Serialize)]
struct ComparisonRow<'a> {
    table: &'static str,
    row: String,
    column: String,
    figure: &'a str,
    n: usize,
    mean: Shortest,
    std: Option<Shortest>,
    ci95_low: Option<Shortest>,
    ci95_high: Option<Shortest>,
    orders: &'a str,
    orders_count: Option<usize>,
    best_count: Option<usize>,
    verdict: &'a str,
}

impl<'a> ComparisonRow<'a> {
    fn new(table: &'static str, row: String, column: String, figure: &'a str, s: &Stats) -> Self {
        Self {
            table,
            row,
            column,
            figure,
            n: s.n,
            mean: Shortest(s.mean),
            std: Some(Shortest(s.std)),
            ci95_low: Some(Shortest(s.low())),
            ci95_high: Some(Shortest(s.high())),
            orders: "",
            orders_count: None,
            best_count: None,
            verdict: "",
        }
    }
}

/// The residual rows of `COMPARISON.csv`: per cell the whiteness and the independence pass
/// rate over n (case, validation record) pairs, without an interval.
fn residual_rows(c: &Comparison) -> Vec<ComparisonRow<'static>> {
    let mut rows = Vec::new();
    for cell in &c.residuals.cells {
        for (figure, rate) in [
            ("whiteness_pass_rate", cell.whiteness_rate()),
            ("independence_pass_rate", cell.independence_rate()),
        ] {
            let stats = Stats {
                n: cell.records,
                mean: rate,
                std: 0.0,
                half_width: None,
            };
            let unexpected = figure == "whiteness_pass_rate" && !cell.whiteness_expected;
            rows.push(ComparisonRow {
                std: None,
                ci95_low: None,
                ci95_high: None,
                verdict: if unexpected {
                    "whiteness not expected"
                } else {
                    ""
                },
                ..ComparisonRow::new(
                    "residuals",
                    cell.row.clone(),
                    cell.column.clone(),
                    figure,
                    &stats,
                )
            });
        }
    }
    rows
}

/// The comparison as long-format CSV: `table,row,column,figure,n,mean,std,low,high,...`.
pub fn csv(c: &Comparison) -> Result<String> {
    let fig = |f: super::Figure| f.name();
    let mut rows = Vec::new();
    for t in [&c.fit, &c.error, &c.truth_frf, &c.spa_frf] {
        for cell in &t.cells {
            rows.push(ComparisonRow {
                orders: &cell.orders,
                orders_count: Some(cell.orders_count),
                best_count: Some(cell.best_count),
                ..ComparisonRow::new(
                    "structures",
                    cell.row.clone(),
                    cell.column.clone(),
                    fig(cell.figure),
                    &cell.stats,
                )
            });
        }
        for p in &t.pairs {
            let d = format!("{} - {}", p.minuend, p.subtrahend);
            rows.push(ComparisonRow {
                verdict: p.verdict.text(),
                ..ComparisonRow::new("structure_pairs", p.row.clone(), d, fig(p.figure), &p.stats)
            });
        }
    }
    rows.extend(residual_rows(c));
    for r in &c.controllers {
        let row = format!("{} {} {}", r.scenario, r.control, r.output);
        for (name, s) in &r.metrics {
            rows.push(ComparisonRow::new(
                "controllers",
                row.clone(),
                r.set.clone(),
                name,
                s,
            ));
        }
    }
    for p in &c.controller_pairs {
        let row = format!("{} {} {}", p.scenario, p.control, p.output);
        let d = format!("{} - {}", p.minuend, p.subtrahend);
        rows.push(ComparisonRow {
            verdict: p.verdict.text(),
            ..ComparisonRow::new("controller_pairs", row, d, &p.metric, &p.stats)
        });
    }
    let bytes = rows_to_csv("comparison.csv", &rows)?;
    String::from_utf8(bytes).map_err(|e| Error::encode("comparison.csv", e))
}
