//! `plantbench compare`: tables of model structures across robots and outputs (fit, error,
//! frequency-response error against the true plant or the data's `spa` estimate, residual
//! tests), one of controllers x metrics, with means, Student-t 95 % intervals over cases and
//! paired differences, from any mix of run, sweep and shard folders; and regression checks
//! of fresh results against a committed baseline.

pub mod baseline;
pub mod collect;
pub mod controllers;
mod models;
pub mod rankings;
mod render;
mod render_truth;
pub mod residuals;
pub mod stats;
pub mod structures;

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

pub use collect::{collect, CaseResult};
pub use controllers::{ControllerPair, ControllerRow};
pub use rankings::Disagreement;
pub use render::{chart_path, fits_chart, write_markdown};
pub use residuals::{ResidualCell, ResidualTable};
pub use stats::{Stats, Verdict};
pub use structures::{Figure, StructureTable};

use crate::error::Result;

/// A failed case, listed so that a missing replicate is visible.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FailedCase {
    /// Scenario name of the case.
    pub scenario: String,
    /// Case id (`springs=3,seed=8`), or the run folder's name for a single run.
    pub case: String,
    /// Why it failed, as the case's `error` file says.
    pub error: String,
}

/// One scenario's result folders: how many, how many failed, which seeds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Source {
    /// Scenario name.
    pub scenario: String,
    /// Result folders read for it.
    pub cases: usize,
    /// How many of them hold a failure instead of results.
    pub failed: usize,
    /// Seeds seen, in the order met.
    pub seeds: Vec<u64>,
}

/// Everything `compare` reports.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Comparison {
    /// Result folders read (runs and sweep cases).
    pub cases: usize,
    /// Per scenario, the folders read.
    pub sources: Vec<Source>,
    /// Fit % (NRMSE, MATLAB `compare` definition) by structure x robot/output.
    pub fit: StructureTable,
    /// The SCARA study's error % (lower is better; linear models only), same layout.
    pub error: StructureTable,
    /// Frequency-response error against the true plant % (lower is better; simulated
    /// robots), same layout; empty when no folder has it.
    #[serde(
        default = "empty_truth",
        skip_serializing_if = "StructureTable::is_empty"
    )]
    pub truth_frf: StructureTable,
    /// The same error against the data's `spa` estimate, for the rows without a true plant.
    #[serde(
        default = "empty_spa",
        skip_serializing_if = "StructureTable::is_empty"
    )]
    pub spa_frf: StructureTable,
    /// Rows whose best structure by fit is not their best by the truth (or `spa`) error.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub rankings: Vec<Disagreement>,
    /// Residual whiteness and independence pass rates by structure x robot/output.
    #[serde(default, skip_serializing_if = "ResidualTable::is_empty")]
    pub residuals: ResidualTable,
    /// Controller sets x metrics, mean and interval over cases.
    pub controllers: Vec<ControllerRow>,
    /// Paired differences between controller sets evaluated on the same cases.
    pub controller_pairs: Vec<ControllerPair>,
    /// Cases that failed, so a missing replicate is visible.
    pub failed: Vec<FailedCase>,
}

fn empty_truth() -> StructureTable {
    StructureTable::empty(Figure::TruthFrfError)
}

fn empty_spa() -> StructureTable {
    StructureTable::empty(Figure::SpaFrfError)
}

/// Output format of `compare`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// GitHub-flavoured Markdown tables.
    Md,
    /// Long-format CSV, one row per figure.
    Csv,
    /// The whole comparison as pretty-printed JSON.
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
        let fit = structures::structure_table(cases, Figure::FitPercent);
        let truth_frf = structures::structure_table(cases, Figure::TruthFrfError);
        let spa_frf =
            structures::structure_table_without(cases, Figure::SpaFrfError, &truth_frf.rows);
        let mut rankings = rankings::disagreements(&fit, &truth_frf);
        rankings.extend(rankings::disagreements(&fit, &spa_frf));
        Self {
            cases: cases.len(),
            sources,
            error: structures::structure_table(cases, Figure::ErrorPercent),
            fit,
            truth_frf,
            spa_frf,
            rankings,
            residuals: residuals::residual_table(cases),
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

    /// The structures table of `figure`.
    pub fn table(&self, figure: Figure) -> &StructureTable {
        match figure {
            Figure::FitPercent => &self.fit,
            Figure::ErrorPercent => &self.error,
            Figure::TruthFrfError => &self.truth_frf,
            Figure::SpaFrfError => &self.spa_frf,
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
