//! Finding results under the folders `compare` is given: single runs
//! (`results/<scenario>/summary.json`), sweeps and shards of sweeps
//! (`<dir>/<scenario>/cases/<case>/`), in any mix.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::record::Summary;
use crate::sweep::{CaseRecord, CaseStatus};

/// How deep below a given folder results are looked for.
const MAX_DEPTH: usize = 6;

/// One result folder: a run, or a case of a sweep.
#[derive(Clone, Debug)]
pub struct CaseResult {
    /// The folder read.
    pub folder: PathBuf,
    /// Scenario name from its summary (or its case file when it failed).
    pub scenario: String,
    /// The case id of a sweep case, `-` for a single run.
    pub case: String,
    /// The case's overrides other than the seed, e.g. `springs=3` (empty for none): cases
    /// that differ only in seed are replicates of one configuration.
    pub group: String,
    /// Seed the case ran with.
    pub seed: u64,
    /// `None` for a failed case.
    pub summary: Option<Summary>,
    /// The failure text of a failed case.
    pub error: Option<String>,
}

/// Every result folder below `dirs`, sorted by scenario, group, seed and case. Errors when a
/// folder does not exist or holds no results at all.
pub fn collect(dirs: &[PathBuf]) -> Result<Vec<CaseResult>> {
    let mut out = Vec::new();
    for dir in dirs {
        if !dir.is_dir() {
            return Err(Error::Io {
                path: dir.clone(),
                action: "reading the results folder",
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "no such folder"),
            });
        }
        let before = out.len();
        walk(dir, 0, &mut out)?;
        if out.len() == before {
            return Err(Error::Encode {
                path: dir.clone(),
                message: "no results here: expected summary.json files written by `plantbench run` or case folders of `plantbench sweep`".into(),
                source: None,
            });
        }
    }
    out.sort_by(|a, b| {
        (&a.scenario, &a.group, a.seed, &a.case, &a.folder).cmp(&(
            &b.scenario,
            &b.group,
            b.seed,
            &b.case,
            &b.folder,
        ))
    });
    out.dedup_by(|a, b| a.folder == b.folder);
    Ok(out)
}

fn walk(dir: &Path, depth: usize, out: &mut Vec<CaseResult>) -> Result<()> {
    let summary_path = dir.join("summary.json");
    let case = CaseRecord::read(dir);
    if summary_path.is_file() || case.is_some() {
        out.push(read_folder(dir, case, &summary_path)?);
        return Ok(());
    }
    if depth >= MAX_DEPTH {
        return Ok(());
    }
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| Error::io(dir, "listing", e))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.is_dir()
                && p.file_name()
                    .and_then(|n| n.to_str())
                    .is_some_and(|n| !n.starts_with('.') && !n.ends_with(".failed"))
        })
        .collect();
    entries.sort();
    for e in entries {
        walk(&e, depth + 1, out)?;
    }
    Ok(())
}

fn read_folder(dir: &Path, case: Option<CaseRecord>, summary_path: &Path) -> Result<CaseResult> {
    let summary: Option<Summary> = match &case {
        Some(c) if c.status == CaseStatus::Failed => None,
        _ => {
            let text = std::fs::read_to_string(summary_path)
                .map_err(|e| Error::io(summary_path, "reading", e))?;
            Some(serde_json::from_str(&text).map_err(|e| Error::Encode {
                path: summary_path.to_path_buf(),
                message: "not a plantbench summary".into(),
                source: Some(e.into()),
            })?)
        }
    };
    let seed_of_case = case.as_ref().and_then(|c| {
        c.overrides
            .iter()
            .find(|(k, _)| k == "seed")
            .and_then(|(_, v)| v.as_u64())
    });
    // The readable case id without its seed names the configuration, as axes are labelled.
    let short = case.as_ref().and_then(|c| {
        (!c.case.starts_with("case-")).then(|| {
            c.case
                .split(',')
                .filter(|p| !p.starts_with("seed="))
                .collect::<Vec<_>>()
                .join(",")
        })
    });
    let group = short.unwrap_or_else(|| {
        case.as_ref().map_or(String::new(), |c| {
            c.overrides
                .iter()
                .filter(|(k, _)| k != "seed")
                .map(|(k, v)| {
                    let v = match v {
                        serde_json::Value::String(s) => s.clone(),
                        other => other.to_string(),
                    };
                    format!("{k}={v}")
                })
                .collect::<Vec<_>>()
                .join(",")
        })
    });
    let group = if group == "base" {
        String::new()
    } else {
        group
    };
    let scenario = case
        .as_ref()
        .map(|c| c.scenario.clone())
        .or_else(|| summary.as_ref().map(|s| s.scenario.clone()))
        .unwrap_or_default();
    let seed = summary
        .as_ref()
        .map(|s| s.seed)
        .or(seed_of_case)
        .unwrap_or_default();
    Ok(CaseResult {
        folder: dir.to_path_buf(),
        scenario,
        case: case.as_ref().map_or("-".to_string(), |c| c.case.clone()),
        group,
        seed,
        error: case.and_then(|c| c.error),
        summary,
    })
}
