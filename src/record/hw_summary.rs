//! The Hammerstein-Wiener part of an identification's summary and report: the linear start
//! versus the estimate on every validation record.

use serde::{Deserialize, Serialize};

use super::common::format_roots;
use crate::freq::FrfError;
use crate::ident::resid::Residuals;

/// What the Hammerstein-Wiener stage estimated.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HwSummary {
    /// e.g. `HW nb=[1, 1] nf=[3, 3] nk=[2, 2] in=[network, network] out=identity`.
    pub label: String,
    /// The linear model it started from (the search's selection).
    pub start: String,
    /// The estimated model, `models/<name>_hw.json`.
    pub model_file: String,
    /// Each nonlinearity on a grid over its excited range (long format `block,x,value`).
    pub nonlinearity_file: String,
    /// Parameters held at their start value to fix the gain between blocks.
    pub normalisation: Vec<String>,
    /// Record that chose among starts and drove early stopping, if any.
    pub selected_on: Option<String>,
    /// Levenberg-Marquardt iterations of the chosen start.
    pub iterations: usize,
    /// Whether the chosen start met a convergence test (else it hit the iteration cap).
    pub converged: bool,
    /// Why the iterations stopped.
    pub reason: String,
    /// Cost `V` at the start and after every accepted Levenberg-Marquardt step.
    pub cost_history: Vec<f64>,
    /// Simulation fit% on the estimation record, of the start and of the estimate.
    pub estimation_fit_before: f64,
    /// Simulation fit% on the estimation record of the estimate.
    pub estimation_fit_after: f64,
    /// Fit% per validation record, linear start against Hammerstein-Wiener.
    pub validation: Vec<HwValidationScore>,
    /// Every start tried, in order.
    pub starts: Vec<HwStart>,
    /// Index into `starts` of the model kept.
    pub chosen_start: usize,
    /// Poles and zeros of the linear block per input, as [re, im].
    pub poles: Vec<Vec<[f64; 2]>>,
    /// Zeros of the linear block per input, as [re, im].
    pub zeros: Vec<Vec<[f64; 2]>>,
    /// Error of the model's best linear approximation (measured with the truth's multisines)
    /// against the true plant over the excited band, per input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub truth_frf_error: Vec<FrfError>,
    /// The same error, the model's `spa` estimate on the estimation input against the data's.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spa_frf_error: Vec<FrfError>,
}

/// Free-run simulation fit% of the linear start and of the Hammerstein-Wiener model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HwValidationScore {
    /// Validation record name.
    pub record: String,
    /// Free-run fit% of the linear start [%].
    pub linear_fit_percent: f64,
    /// Free-run fit% of the Hammerstein-Wiener model [%].
    pub hw_fit_percent: f64,
    /// Residual analysis of the Hammerstein-Wiener model's simulation errors (it has no
    /// noise model, so they need not be white).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub residuals: Option<Residuals>,
}

/// One start of the search (0 = the linear model with identity-like nonlinearities).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct HwStart {
    /// Levenberg-Marquardt iterations it ran.
    pub iterations: usize,
    /// Cost `V` it ended at.
    pub final_cost: f64,
    /// Simulation fit% on the estimation record [%].
    pub fit_percent: f64,
    /// Fit% on the selection record that ranks starts, when one is set.
    pub selection_fit_percent: Option<f64>,
}

impl HwSummary {
    /// The report section: the model, its estimation and the validation table.
    pub fn to_markdown(&self) -> String {
        let mut md = format!(
            "\n### Hammerstein-Wiener model\n\n**{}**, started from {} with identity-like nonlinearities; {} Levenberg-Marquardt iterations on the simulation error ({}; converged: {}), start {} of {} chosen{}. Gain fixed by holding {}. Estimation fit {:.2} % -> {:.2} %. Model: `{}`, nonlinearities on a grid: `{}`.\n\n| validation record | linear fit % | HW fit % | change |\n|---|---|---|---|\n",
            self.label,
            self.start,
            self.iterations,
            self.reason,
            self.converged,
            self.chosen_start,
            self.starts.len(),
            self.selected_on
                .as_ref()
                .map_or(" by estimation cost".to_string(), |r| format!(" by fit on `{r}`")),
            if self.normalisation.is_empty() {
                "nothing (no free gain)".to_string()
            } else {
                self.normalisation.join(", ")
            },
            self.estimation_fit_before,
            self.estimation_fit_after,
            self.model_file,
            self.nonlinearity_file
        );
        for v in &self.validation {
            md.push_str(&format!(
                "| {} | {:.2} | {:.2} | {:+.2} |\n",
                v.record,
                v.linear_fit_percent,
                v.hw_fit_percent,
                v.hw_fit_percent - v.linear_fit_percent
            ));
        }
        md.push_str(&format!(
            "\nLinear block poles per input: {}.\nZeros per input: {}.\n",
            format_roots(&self.poles),
            format_roots(&self.zeros)
        ));
        md
    }
}
