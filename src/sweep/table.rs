//! The merged sweep table: one row per case with its overrides, status and figures. It is a
//! pure function of the case folders, so merging the folders of several shards gives the
//! same bytes as one unsharded run.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::plan::SweepPlan;
use crate::error::{Error, Result};
use crate::freq::FrfError;
use crate::ident::resid::Residuals;
use crate::record::summary::ValidationScore;
use crate::record::Summary;

/// `case.json`, written last into every case folder: its presence marks the case complete.
pub const CASE_FILE: &str = "case.json";

/// Whether a case ran to the end.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CaseStatus {
    /// Ran to the end; its results are in the folder.
    Ok,
    /// Stopped with an error, kept in `case.json`.
    Failed,
}

/// What a case folder says about its case.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CaseRecord {
    /// Scenario name.
    pub scenario: String,
    /// Case id, also the folder name.
    pub case: String,
    /// `(key path, value)` as written in `[sweep]`, the seed last.
    pub overrides: Vec<(String, serde_json::Value)>,
    /// How the case ended.
    pub status: CaseStatus,
    /// Why the case failed (validation, divergence, ...).
    pub error: Option<String>,
}

impl CaseRecord {
    /// Read `dir/case.json`; `None` when the case has not completed.
    pub fn read(dir: &Path) -> Option<Self> {
        let text = std::fs::read_to_string(dir.join(CASE_FILE)).ok()?;
        serde_json::from_str(&text).ok()
    }
}

/// The sweep table: a header and one row of text cells per case.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepTable {
    /// Column names: case, overrides, status, error, then the figures.
    pub header: Vec<String>,
    /// One row per case, cells as text, in the header's order.
    pub rows: Vec<Vec<String>>,
}

/// The selected model's residual columns, per validation record with an analysis:
/// `<id>:whiteness_expected` (1 when its structure has a noise model), then
/// `<id>:whiteness_passed:<record>` and `<id>:independence_passed:<record>` (1 or 0) and
/// `<id>:ljung_box_p:<record>`. None without any analysis (older folders).
fn residual_columns(name: &str, validation: &[ValidationScore]) -> Vec<(String, String)> {
    let scored: Vec<(&str, &Residuals)> = validation
        .iter()
        .filter_map(|v| v.residuals.as_ref().map(|r| (v.record.as_str(), r)))
        .collect();
    let flag = |b: bool| u8::from(b).to_string();
    let mut out = Vec::new();
    if !scored.is_empty() {
        let expected = scored.iter().any(|(_, r)| r.whiteness_expected);
        out.push((format!("{name}:whiteness_expected"), flag(expected)));
    }
    for figure in ["whiteness_passed", "independence_passed", "ljung_box_p"] {
        for (record, r) in &scored {
            let value = match figure {
                "whiteness_passed" => flag(r.whiteness_passed),
                "independence_passed" => flag(r.independence_passed),
                _ => r.ljung_box_p.to_string(),
            };
            out.push((format!("{name}:{figure}:{record}"), value));
        }
    }
    out
}

/// The selected model's frequency-response error against `reference` (`truth` or `spa`),
/// per input: `<id>:<reference>_frf_mean_relative_error:<input>` (a fraction) and
/// `<id>:<reference>_frf_worst_gain_error_db:<input>`. Per input, as fits are per record,
/// so a multi-input model's worst input stays visible; none when not computed.
fn frf_columns(name: &str, reference: &str, errors: &[FrfError]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for e in errors {
        out.push((
            format!("{name}:{reference}_frf_mean_relative_error:{}", e.input),
            e.mean_relative_error.to_string(),
        ));
    }
    for e in errors {
        out.push((
            format!("{name}:{reference}_frf_worst_gain_error_db:{}", e.input),
            e.worst_gain_error_db.to_string(),
        ));
    }
    out
}

/// The figures of one completed case, as (column, value) in the summary's order. Columns
/// of figures a folder lacks are absent, so folders of older versions still merge.
fn figures(summary: &Summary) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for id in &summary.identify {
        match &id.selected {
            Some(m) => {
                out.push((format!("{}:selected", id.name), m.label.clone()));
                for v in &m.validation {
                    out.push((
                        format!("{}:fit_percent:{}", id.name, v.record),
                        v.fit_percent.to_string(),
                    ));
                }
                out.extend(residual_columns(&id.name, &m.validation));
                out.extend(frf_columns(&id.name, "truth", &m.truth_frf_error));
                out.extend(frf_columns(&id.name, "spa", &m.spa_frf_error));
            }
            None => out.push((format!("{}:selected", id.name), "no model".into())),
        }
        if let Some(hw) = &id.hammerstein_wiener {
            for v in &hw.validation {
                out.push((
                    format!("{}:hw_fit_percent:{}", id.name, v.record),
                    v.hw_fit_percent.to_string(),
                ));
            }
        }
    }
    for m in &summary.control {
        for (metric, v) in [("iae", m.iae), ("total_variation", m.total_variation)] {
            out.push((format!("{}:{}:{metric}", m.run, m.output), v.to_string()));
        }
        if let Some(s) = m.settling_time_secs {
            out.push((
                format!("{}:{}:settling_time_secs", m.run, m.output),
                s.to_string(),
            ));
        }
    }
    out
}

/// Merge the case folders under `root/cases/` for every case of `plan`. Cases without a
/// folder are `pending`.
pub fn merge(plan: &SweepPlan, root: &Path) -> Result<SweepTable> {
    let keys: Vec<String> = plan.cases.first().map_or_else(Vec::new, |c| {
        c.values.iter().map(|(k, _)| k.clone()).collect()
    });
    let mut columns: Vec<String> = Vec::new();
    let mut per_case: Vec<(String, Vec<(String, String)>)> = Vec::with_capacity(plan.cases.len());
    for case in &plan.cases {
        let dir = root.join("cases").join(&case.id);
        let (status, figs) = match CaseRecord::read(&dir) {
            None => ("pending".to_string(), Vec::new()),
            Some(r) if r.status == CaseStatus::Failed => (
                "failed".to_string(),
                vec![("error".to_string(), r.error.unwrap_or_default())],
            ),
            Some(_) => {
                let path = dir.join("summary.json");
                let text =
                    std::fs::read_to_string(&path).map_err(|e| Error::io(&path, "reading", e))?;
                let summary: Summary = serde_json::from_str(&text).map_err(|e| Error::Encode {
                    path: path.clone(),
                    message: "not a plantbench summary".into(),
                    source: Some(e.into()),
                })?;
                ("ok".to_string(), figures(&summary))
            }
        };
        for (c, _) in &figs {
            if c != "error" && !columns.contains(c) {
                columns.push(c.clone());
            }
        }
        per_case.push((status, figs));
    }
    let mut header = vec!["case".to_string()];
    header.extend(keys.iter().cloned());
    header.extend(["status".to_string(), "error".to_string()]);
    header.extend(columns.iter().cloned());
    let rows = plan
        .cases
        .iter()
        .zip(per_case)
        .map(|(case, (status, figs))| {
            let mut row = vec![case.id.clone()];
            row.extend(case.values.iter().map(|(_, v)| match v {
                serde_json::Value::String(s) => s.clone(),
                other => other.to_string(),
            }));
            let get = |k: &str| {
                figs.iter()
                    .find(|(c, _)| c == k)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_default()
            };
            row.push(status);
            row.push(get("error"));
            row.extend(columns.iter().map(|c| get(c)));
            row
        })
        .collect();
    Ok(SweepTable { header, rows })
}

impl SweepTable {
    /// The table as CSV (quoted where a cell holds a comma, quote or newline).
    pub fn to_csv(&self) -> Result<Vec<u8>> {
        let encode = |e: csv::Error| Error::encode("sweep.csv", e);
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header).map_err(encode)?;
        for r in &self.rows {
            w.write_record(r).map_err(encode)?;
        }
        w.into_inner()
            .map_err(|e| Error::encode("sweep.csv", e.into_error()))
    }

    /// The table as Markdown: counts, then one row per case with numbers to 2 decimals.
    pub fn to_markdown(&self, scenario: &str) -> String {
        let status_col = self.header.iter().position(|h| h == "status");
        let count = |s: &str| {
            self.rows
                .iter()
                .filter(|r| status_col.and_then(|i| r.get(i)).is_some_and(|x| x == s))
                .count()
        };
        let mut md = format!(
            "# Sweep of {scenario}\n\n{} cases: {} ok, {} failed, {} pending.\n\n",
            self.rows.len(),
            count("ok"),
            count("failed"),
            count("pending")
        );
        let cell = |s: &str| {
            let s = match s.parse::<f64>() {
                Ok(x) if s.contains('.') || s.contains('e') => format!("{x:.2}"),
                _ => s.to_string(),
            };
            s.replace('|', "\\|").replace(['\n', '\r'], " ")
        };
        md.push_str(&format!("| {} |\n", self.header.join(" | ")));
        md.push_str(&format!("|{}\n", "---|".repeat(self.header.len())));
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(|c| cell(c)).collect();
            md.push_str(&format!("| {} |\n", cells.join(" | ")));
        }
        md
    }
}
