//! `plantbench compare`: one table of model structures across robots and outputs, one of
//! controllers x metrics, with means, Student-t 95 % intervals over cases and paired
//! differences, from any mix of run, sweep and shard folders; and regression checks of
//! fresh results against a committed baseline.

pub mod baseline;
pub mod collect;
pub mod controllers;
mod render;
pub mod stats;
pub mod structures;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use collect::{collect, CaseResult};
pub use controllers::{ControllerPair, ControllerRow};
pub use render::{chart_path, fits_chart, write_markdown};
pub use stats::{Stats, Verdict};
pub use structures::{Figure, StructureTable};

use crate::error::Result;

/// A failed case, listed so that a missing replicate is visible.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FailedCase {
    pub scenario: String,
    pub case: String,
    pub error: String,
}

/// One scenario's result folders: how many, how many failed, which seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Source {
    pub scenario: String,
    pub cases: usize,
    pub failed: usize,
    pub seeds: Vec<u64>,
}

/// Everything `compare` reports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Comparison {
    /// Result folders read (runs and sweep cases).
    pub cases: usize,
    /// Per scenario, the folders read.
    pub sources: Vec<Source>,
    pub fit: StructureTable,
    pub error: StructureTable,
    pub controllers: Vec<ControllerRow>,
    pub controller_pairs: Vec<ControllerPair>,
    pub failed: Vec<FailedCase>,
}

/// Output format of `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    Md,
    Csv,
    Json,
}

impl Comparison {
    /// Compare every result below `dirs`.
    pub fn from_dirs(dirs: &[PathBuf]) -> Result<Self> {
        Ok(Self::from_cases(&collect(dirs)?))
    }

    /// Compare these cases.
    pub fn from_cases(cases: &[CaseResult]) -> Self {
        let (controllers, controller_pairs) = controllers::controller_table(cases);
        let mut sources: Vec<Source> = Vec::new();
        for c in cases {
            let i = match sources.iter().position(|s| s.scenario == c.scenario) {
                Some(i) => i,
                None => {
                    sources.push(Source {
                        scenario: c.scenario.clone(),
                        cases: 0,
                        failed: 0,
                        seeds: Vec::new(),
                    });
                    sources.len() - 1
                }
            };
            let s = &mut sources[i];
            s.cases += 1;
            s.failed += usize::from(c.summary.is_none());
            if !s.seeds.contains(&c.seed) {
                s.seeds.push(c.seed);
            }
        }
        Self {
            cases: cases.len(),
            sources,
            fit: structures::structure_table(cases, Figure::FitPercent),
            error: structures::structure_table(cases, Figure::ErrorPercent),
            controllers,
            controller_pairs,
            failed: cases
                .iter()
                .filter(|c| c.summary.is_none())
                .map(|c| FailedCase {
                    scenario: c.scenario.clone(),
                    case: c.case.clone(),
                    error: c.error.clone().unwrap_or_default(),
                })
                .collect(),
        }
    }

    /// The report in `format`.
    pub fn render(&self, format: Format) -> Result<String> {
        match format {
            Format::Md => Ok(render::markdown(self)),
            Format::Csv => render::csv(self),
            Format::Json => serde_json::to_string_pretty(self)
                .map_err(|e| crate::error::Error::encode("comparison.json", e)),
        }
    }
}
