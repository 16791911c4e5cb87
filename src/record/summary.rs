//! `summary.json` and `report.md`: what ran, with which seeds and versions, and the figures
//! of every experiment. Nothing here depends on the wall clock, so equal runs give equal bytes.

use serde::{Deserialize, Serialize};

use super::common::format_roots;
use super::control_summary::{control_markdown, LoopMetrics};
use super::diagnostics::{frequency_markdown, residuals_markdown};
use super::frequency_summary::{FrfSummary, TruthSummary};
use super::hw_summary::HwSummary;
use super::structure_comparison::{structures_markdown, EqualOrders, StructureBest};
use crate::data::{Dataset, Role};
use crate::freq::FrfError;
use crate::ident::resid::Residuals;
use crate::report::figures::{IdentifyLinks, ReportLinks};

pub use super::common::CONTROL_METRICS_FILE;

/// plantbench version that produced a result (the crate version).
pub const PLANTBENCH_VERSION: &str = env!("CARGO_PKG_VERSION");
/// Rapier version the simulation is built on (see Cargo.toml).
pub const RAPIER_VERSION: &str = "0.36";
/// Rerun SDK version; recordings open in the viewer of this version.
pub const RERUN_VERSION: &str = "0.36.3";

/// The whole run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Summary {
    /// Scenario name (`name` of the scenario file).
    pub scenario: String,
    /// Free-text description of the scenario.
    pub description: String,
    /// The scenario file as given on the command line.
    pub scenario_file: String,
    /// Seed all random streams were drawn from.
    pub seed: u64,
    /// Name of the robot, or `none` for a scenario without one.
    pub robot: String,
    /// plantbench version that wrote the result.
    pub plantbench_version: String,
    /// Rapier version the simulation used.
    pub rapier_version: String,
    /// Rerun SDK version of the recording.
    pub rerun_version: String,
    /// Physics step [s].
    pub physics_dt_secs: f64,
    /// Rapier solver iterations per physics step.
    pub solver_iterations: usize,
    /// Sample time of the datasets and controllers [s].
    pub sample_time_secs: f64,
    /// One entry per simulated experiment and loaded dataset.
    pub experiments: Vec<ExperimentSummary>,
    /// One entry per `[[identify]]` search.
    pub identify: Vec<IdentifySummary>,
    /// One row per control run, controller set and loop.
    #[serde(default)]
    pub control: Vec<LoopMetrics>,
}

/// What an identification search found.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct IdentifySummary {
    /// Name of the `[[identify]]` entry.
    pub name: String,
    /// Estimation record (experiment or dataset name).
    pub dataset: String,
    /// Validation record names.
    pub validation: Vec<String>,
    /// Output channel the models predict.
    pub output: String,
    /// Input channels, in model order.
    pub inputs: Vec<String>,
    /// Candidates tried and how many failed (see the search table for why).
    pub candidates: usize,
    /// How many of the candidates failed to estimate.
    pub failed: usize,
    /// Selection rule, e.g. `validation_fit`.
    pub selection: String,
    /// How fits were computed.
    pub scoring: String,
    /// Search table, one row per candidate: `models/<name>_search.csv` in the results folder.
    pub search_table: String,
    /// Delay of each input to the output from the Pearson cross-correlation, when asked.
    pub correlation_delays: Vec<CorrelationDelay>,
    /// The selected model, or `None` when no candidate succeeded.
    pub selected: Option<SelectedModel>,
    /// The Hammerstein-Wiener model started from the selection, when asked.
    #[serde(default)]
    pub hammerstein_wiener: Option<HwSummary>,
    /// For a search of several structures: the best candidate of each.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub structure_bests: Vec<StructureBest>,
    /// For a search of ARX and ARMAX: ARMAX minus ARX at equal (na, nb, nk).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub equal_orders: Option<EqualOrders>,
    /// `spa` (Blackman-Tukey) estimate of the frequency response from the estimation record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spa: Option<FrfSummary>,
    /// `etfe` (ratio of DFTs) from the estimation record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub etfe: Option<FrfSummary>,
    /// The true plant's frequency response (simulated robots only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthSummary>,
}

/// The lag of largest |r| between an input and the output, over lags >= 0.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CorrelationDelay {
    /// Input channel.
    pub input: String,
    /// Delay [s]: `lag_samples` times the sample time.
    pub delay_secs: f64,
    /// Lag of the largest |r| [samples].
    pub lag_samples: usize,
    /// Pearson coefficient at that lag.
    pub coefficient: f64,
}

/// The selected model and its figures.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SelectedModel {
    /// e.g. `ARMAX na=3 nb=[4 2] nc=2 nk=[1 2]`.
    pub label: String,
    /// Model file, relative to the results folder (`models/<name>.json`).
    pub model_file: String,
    /// MATLAB `compare` fit on the estimation record [%]; 100 is perfect.
    pub estimation_fit_percent: f64,
    /// Per validation record: simulation fit% and the SCARA study's error%.
    pub validation: Vec<ValidationScore>,
    /// Loss V: mean squared one-step prediction error on the estimation record [output unit^2].
    pub loss_v: f64,
    /// Akaike's final prediction error `V (1 + d/N) / (1 - d/N)`.
    pub fpe: f64,
    /// Akaike's information criterion `N ln V + 2d`.
    pub aic: f64,
    /// Bayesian information criterion (MDL) `N ln V + d ln N`.
    pub bic: f64,
    /// How the estimate was computed (method, iterations, converged).
    pub method: String,
    /// The polynomials in q^-1, as MATLAB prints them.
    pub polynomials: String,
    /// Poles and zeros per input, as [re, im].
    pub poles: Vec<Vec<[f64; 2]>>,
    /// Zeros per input, as [re, im].
    pub zeros: Vec<Vec<[f64; 2]>>,
    /// Frequency-response error against the true plant over the excited band, per input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub truth_frf_error: Vec<FrfError>,
    /// The same error against the `spa` estimate from the estimation record.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spa_frf_error: Vec<FrfError>,
}

/// Scores of the selected model on one validation record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ValidationScore {
    /// Validation record name.
    pub record: String,
    /// MATLAB `compare` fit `100 (1 - ||y - yhat|| / ||y - mean(y)||)` [%]; 100 is perfect.
    pub fit_percent: f64,
    /// Relative error `100 sqrt(sum (y - yhat)^2 / sum y^2)` [%]; 0 is perfect.
    pub error_percent: f64,
    /// Residual analysis (MATLAB `resid`) on the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residuals: Option<Residuals>,
}

/// Figures of one experiment or loaded dataset.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ExperimentSummary {
    /// Experiment or dataset name.
    pub name: String,
    /// `simulated`, or `file <path>` for measured data.
    pub source: String,
    /// Number of samples.
    pub samples: usize,
    /// Record length [s]: samples times the sample time.
    pub duration_secs: f64,
    /// Dataset CSV file, relative to the results folder (`<name>.csv`).
    pub dataset_csv: String,
    /// Dataset JSON file, relative to the results folder (`<name>.json`).
    pub dataset_json: String,
    /// Range and end value of every series.
    pub channels: Vec<ChannelFigures>,
    /// One entry per closed-loop channel.
    pub tracking: Vec<TrackingFigures>,
}

/// Range and end value of one series.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ChannelFigures {
    /// Channel name.
    pub name: String,
    /// Unit symbol of the channel.
    pub unit: String,
    /// Whether the series is an input, output or reference.
    pub role: Role,
    /// Smallest value, in the channel's unit.
    pub min: f64,
    /// Largest value, in the channel's unit.
    pub max: f64,
    /// Last value (NaN for an empty series), in the channel's unit.
    pub last: f64,
}

/// Tracking error of a closed-loop output (reference minus measurement).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct TrackingFigures {
    /// Tracked output channel.
    pub output: String,
    /// Unit symbol of the output.
    pub unit: String,
    /// Root-mean-square tracking error, in the output's unit.
    pub rms_error: f64,
    /// Largest absolute tracking error, in the output's unit.
    pub max_abs_error: f64,
    /// Tracking error at the last sample (NaN for an empty record), in the output's unit.
    pub final_error: f64,
}

impl ExperimentSummary {
    /// Figures of a dataset: range of every series and tracking error of every reference;
    /// `source` is `simulated` or `file <path>`.
    pub fn from_dataset(ds: &Dataset, source: &str) -> Self {
        let channels = ds
            .series
            .iter()
            .map(|s| ChannelFigures {
                name: s.channel.name.clone(),
                unit: s.channel.unit.symbol().to_string(),
                role: s.role,
                min: s.values.iter().copied().fold(f64::INFINITY, f64::min),
                max: s.values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                last: s.values.last().copied().unwrap_or(f64::NAN),
            })
            .collect();
        let tracking = ds
            .by_role(Role::Reference)
            .filter_map(|r| {
                let y = ds.get(&r.channel.name, Role::Output)?;
                let e: Vec<f64> = r.values.iter().zip(&y.values).map(|(r, y)| r - y).collect();
                let n = e.len().max(1) as f64;
                Some(TrackingFigures {
                    output: r.channel.name.clone(),
                    unit: r.channel.unit.symbol().to_string(),
                    rms_error: (e.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
                    max_abs_error: e.iter().fold(0.0, |m, v| m.max(v.abs())),
                    final_error: e.last().copied().unwrap_or(f64::NAN),
                })
            })
            .collect();
        Self {
            name: ds.name.clone(),
            source: source.to_string(),
            samples: ds.len(),
            duration_secs: ds.len() as f64 * ds.sample_time_secs,
            dataset_csv: format!("{}.csv", ds.name),
            dataset_json: format!("{}.json", ds.name),
            channels,
            tracking,
        }
    }
}

impl Summary {
    /// The human-readable report, without plots.
    pub fn to_markdown(&self) -> String {
        self.to_markdown_with(&ReportLinks::default())
    }

    /// The human-readable report, embedding the plots of `links` in their sections.
    pub fn to_markdown_with(&self, links: &ReportLinks) -> String {
        let mut md = format!(
            "# {}\n\n{}\n\nRobot `{}`, seed {}, physics dt {} s x {} solver iterations, sample time {} s.\n\
             plantbench {}, Rapier {}, Rerun {}.\n",
            self.scenario,
            self.description,
            self.robot,
            self.seed,
            self.physics_dt_secs,
            self.solver_iterations,
            self.sample_time_secs,
            self.plantbench_version,
            self.rapier_version,
            self.rerun_version
        );
        for e in &self.experiments {
            md.push_str(&experiment_markdown(e));
        }
        let none = IdentifyLinks::default();
        for id in &self.identify {
            md.push_str(&identify_markdown(
                id,
                links.identify.get(&id.name).unwrap_or(&none),
            ));
        }
        md.push_str(&control_markdown(
            &self.control,
            CONTROL_METRICS_FILE,
            &links.control,
        ));
        md
    }
}

fn identify_markdown(id: &IdentifySummary, links: &IdentifyLinks) -> String {
    let mut md = format!(
        "\n## Identification `{}`: {} from {}\n\nEstimated on `{}`, validated on {:?}; {} candidates ({} failed), selected by {}; {}. Table: `{}`.\n",
        id.name,
        id.output,
        id.inputs.join(", "),
        id.dataset,
        id.validation,
        id.candidates,
        id.failed,
        id.selection,
        id.scoring,
        id.search_table
    );
    for d in &id.correlation_delays {
        md.push_str(&format!(
            "\nCross-correlation: `{}` leads `{}` by {} samples ({:.3} s), r = {:.3}.",
            d.input, id.output, d.lag_samples, d.delay_secs, d.coefficient
        ));
    }
    if !id.correlation_delays.is_empty() {
        md.push('\n');
    }
    if let Some(l) = &links.landscape {
        md.push_str(&l.markdown());
    }
    let Some(m) = &id.selected else {
        md.push_str("\nNo candidate succeeded.\n");
        return md;
    };
    md.push_str(&format!(
        "\nSelected **{}** ({}), estimation fit {:.2} %, V {:.5e}, FPE {:.5e}, AIC {:.2}, BIC {:.2}. Model: `{}`.\n\n| validation record | fit % | error % |\n|---|---|---|\n",
        m.label, m.method, m.estimation_fit_percent, m.loss_v, m.fpe, m.aic, m.bic, m.model_file
    ));
    for v in &m.validation {
        md.push_str(&format!(
            "| {} | {:.2} | {:.2} |\n",
            v.record, v.fit_percent, v.error_percent
        ));
    }
    for l in &links.fits {
        md.push_str(&l.markdown());
    }
    md.push_str(&format!("\n```\n{}\n```\n", m.polynomials.trim_end()));
    md.push_str(&format!(
        "\nPoles per input: {}.\nZeros per input: {}.\n",
        format_roots(&m.poles),
        format_roots(&m.zeros)
    ));
    for l in &links.poles {
        md.push_str(&l.markdown());
    }
    md.push_str(&structures_markdown(
        &id.structure_bests,
        id.equal_orders.as_ref(),
    ));
    if let Some(hw) = &id.hammerstein_wiener {
        md.push_str(&hw.to_markdown());
    }
    md.push_str(&residuals_markdown(id, links));
    md.push_str(&frequency_markdown(id, links));
    md
}

fn experiment_markdown(e: &ExperimentSummary) -> String {
    let mut md = format!(
        "\n## {}\n\n{} samples ({} s, {}), data in `{}`.\n\n| channel | role | unit | min | max | last |\n|---|---|---|---|---|---|\n",
        e.name, e.samples, e.duration_secs, e.source, e.dataset_csv
    );
    for c in &e.channels {
        md.push_str(&format!(
            "| {} | {:?} | {} | {:.5} | {:.5} | {:.5} |\n",
            c.name, c.role, c.unit, c.min, c.max, c.last
        ));
    }
    if !e.tracking.is_empty() {
        md.push_str("\n| tracked output | unit | RMS error | max abs error | final error |\n|---|---|---|---|---|\n");
        for t in &e.tracking {
            md.push_str(&format!(
                "| {} | {} | {:.5} | {:.5} | {:.5} |\n",
                t.output, t.unit, t.rms_error, t.max_abs_error, t.final_error
            ));
        }
    }
    md
}
