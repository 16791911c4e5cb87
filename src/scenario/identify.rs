//! The `[[identify]]` stage of a scenario: which dataset to fit, which to validate on, which
//! channels, and the search over structures and orders.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::hammerstein_wiener::HwStageSpec;
use super::preprocess::PreprocessSpec;
use crate::config::{valid_name, Check};
use crate::error::Result;
use crate::ident::search::Selection;
use crate::ident::Structure;

/// One identification: a search whose best model is saved as `models/<name>.json`.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct IdentifySpec {
    /// Names the model file and the search table. Letters, digits, `-` and `_`.
    pub name: String,
    /// Estimation record: an experiment or dataset of this scenario.
    pub dataset: String,
    /// Validation records scored by simulation fit% (and error% for the report).
    #[serde(default)]
    pub validation: Vec<String>,
    /// The output channel modelled (one MISO model per output).
    pub output: String,
    /// The input channels (the actuation recorded in closed loop).
    pub inputs: Vec<String>,
    /// Structures to search, e.g. ["arx", "armax"].
    pub structures: Vec<Structure>,
    /// Inclusive ranges `[min, max]` of each order; nb and nk are common to all inputs.
    /// This one is na, the order of A (ARX, ARMAX, ARMA, ARARX, ARARMAX); default `[1, 1]`.
    #[serde(default = "one_range")]
    pub na: [usize; 2],
    /// Range of nb, the number of B coefficients of each input (>= 1); default `[1, 1]`.
    #[serde(default = "one_range")]
    pub nb: [usize; 2],
    /// Range of nc, the order of the noise numerator C (ARMA, ARMAX, ARARMAX, BJ);
    /// default `[1, 1]`.
    #[serde(default = "one_range")]
    pub nc: [usize; 2],
    /// Range of nd, the order of the noise denominator D (ARARX, ARARMAX, BJ);
    /// default `[1, 1]`.
    #[serde(default = "one_range")]
    pub nd: [usize; 2],
    /// Range of nf, the order of the denominator F (OE, BJ); default `[1, 1]`.
    #[serde(default = "one_range")]
    pub nf: [usize; 2],
    /// Range of nk, the input delay [samples], common to all inputs; default `[1, 1]`.
    #[serde(default = "one_range")]
    pub nk: [usize; 2],
    /// Score fits on k-step-ahead prediction instead of free-run simulation.
    #[serde(default)]
    pub prediction_steps: Option<usize>,
    /// Selection rule; `validation_fit` needs validation records.
    #[serde(default)]
    pub select: Selection,
    /// Remove the estimation record's means from both records first (MATLAB `detrend(z, 0)`).
    #[serde(default = "yes")]
    pub remove_means: bool,
    /// Fit on the first fraction of `dataset` and add the rest as a validation record named
    /// `<dataset>_val` (e.g. 0.7).
    #[serde(default)]
    pub estimation_fraction: Option<f64>,
    /// Report the Pearson cross-correlation delay of each input to the output over this lag
    /// window (the tendon study's analysis), on the estimation record [s].
    #[serde(default)]
    pub correlation_window_secs: Option<f64>,
    /// Filtering applied to every record before fitting, e.g. the tendon study's
    /// `{ lowpass = { cutoff_hz = 0.2 } }` (detrend, low-pass, decimate, in that order).
    #[serde(default)]
    pub preprocess: Option<PreprocessSpec>,
    /// The output integrates what the inputs drive (a joint position from motor voltages):
    /// fit on its difference and put the integrator 1/(1 - q^-1) back into the models. The
    /// output's mean is then kept (records should start at rest).
    #[serde(default)]
    pub integrating_output: bool,
    /// Also estimate a Hammerstein-Wiener model from the selected linear model.
    #[serde(default)]
    pub hammerstein_wiener: Option<HwStageSpec>,
    /// Largest lag M of the residual analysis (MATLAB `resid`): autocorrelation over 0..M,
    /// cross-correlation over -M..M; default 25.
    #[serde(default = "resid_lags")]
    pub resid_lags: usize,
    /// How the true plant's frequency response is measured when the estimation record was
    /// simulated; `truth = { enabled = false }` skips it.
    #[serde(default)]
    pub truth: TruthSpec,
}

/// The truth measurement: random-phase multisines at the estimation excitation's level and
/// band on a noise-free twin of the plant. Its cost is realisations x (settling + periods)
/// periods; the period is chosen so that this is `cost_ratio` times the estimation record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct TruthSpec {
    /// `false` skips the measurement (default true).
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Independent random-phase realisations (at least as many as excited signals).
    #[serde(default = "realisations")]
    pub realisations: usize,
    /// Periods averaged per realisation.
    #[serde(default = "periods")]
    pub periods: usize,
    /// Periods run first and discarded so transients settle.
    #[serde(default = "settling_periods")]
    pub settling_periods: usize,
    /// Simulated time of the measurement over the estimation record's (default 3).
    #[serde(default = "cost_ratio")]
    pub cost_ratio: f64,
}

impl Default for TruthSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            realisations: realisations(),
            periods: periods(),
            settling_periods: settling_periods(),
            cost_ratio: cost_ratio(),
        }
    }
}

fn resid_lags() -> usize {
    crate::config::DEFAULT_RESID_LAGS
}
fn realisations() -> usize {
    4
}
fn periods() -> usize {
    2
}
fn settling_periods() -> usize {
    1
}
fn cost_ratio() -> f64 {
    3.0
}

fn one_range() -> [usize; 2] {
    [1, 1]
}

fn yes() -> bool {
    true
}

impl IdentifySpec {
    /// Check names and ranges; `records` are the names of the scenario's experiments and
    /// datasets.
    pub fn validate(&self, check: &Check, key: &str, records: &[&str]) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        if !valid_name(&self.name) {
            return Err(check.error(
                &k("name"),
                "use letters, digits, `-` and `_` only (it names a file)",
            ));
        }
        for (field, name) in std::iter::once(("dataset", &self.dataset))
            .chain(self.validation.iter().map(|v| ("validation", v)))
        {
            if !records.contains(&name.as_str()) {
                return Err(check.error(&k(field), format!("`{name}` is no experiment or dataset of this scenario; they are {records:?}")));
            }
        }
        if self.prediction_steps == Some(0) {
            return Err(check.error(
                &k("prediction_steps"),
                "must be >= 1 (1 is the one-step predictor); leave it out for simulation",
            ));
        }
        if let Some(f) = self.estimation_fraction {
            check.in_range(&k("estimation_fraction"), f, 1e-6, 1.0 - 1e-6)?;
        }
        if let Some(w) = self.correlation_window_secs {
            check.non_negative(&k("correlation_window_secs"), w)?;
        }
        if let Some(p) = &self.preprocess {
            p.validate(check, &k("preprocess"))?;
        }
        self.validate_search(check, &k)?;
        if self.resid_lags == 0 {
            return Err(check.error(&k("resid_lags"), "must be >= 1 (MATLAB's default is 25)"));
        }
        self.truth.validate(check, &k("truth"))?;
        if self.integrating_output {
            self.validate_integrating(check, &k)?;
        }
        if let Some(hw) = &self.hammerstein_wiener {
            hw.validate(
                check,
                &k("hammerstein_wiener"),
                self.inputs.len(),
                &self.validation_names(),
            )?;
        }
        // The candidate count is bounded with the scenario's resources (`run::budget`).
        Ok(())
    }

    /// Inputs, structures, order ranges and the selection rule of the search.
    fn validate_search(&self, check: &Check, k: &dyn Fn(&str) -> String) -> Result<()> {
        if self.inputs.is_empty() {
            return Err(check.error(&k("inputs"), "name at least one input channel"));
        }
        if self.structures.is_empty() {
            return Err(check.error(
                &k("structures"),
                "name at least one structure, e.g. [\"arx\"]",
            ));
        }
        for (field, [lo, hi]) in [
            ("na", self.na),
            ("nb", self.nb),
            ("nc", self.nc),
            ("nd", self.nd),
            ("nf", self.nf),
            ("nk", self.nk),
        ] {
            if lo > hi {
                return Err(check.error(
                    &k(field),
                    format!("[{lo}, {hi}] is an empty range: write [min, max]"),
                ));
            }
        }
        if self.nb[0] == 0 {
            return Err(check.error(
                &k("nb"),
                "nb must be >= 1 (an input without B has no effect)",
            ));
        }
        if self.select == Selection::ValidationFit
            && self.validation.is_empty()
            && self.estimation_fraction.is_none()
        {
            return Err(check.error(&k("select"), "selection by validation fit needs `validation = [\"<record>\"]` or `estimation_fraction`, or choose select = \"aic\", \"bic\" or \"fpe\""));
        }
        Ok(())
    }

    /// What an integrating output rules out: FIR, k-step scoring, an output nonlinearity.
    fn validate_integrating(&self, check: &Check, k: &dyn Fn(&str) -> String) -> Result<()> {
        if self.structures.contains(&Structure::Fir) {
            return Err(check.error(
                &k("integrating_output"),
                "a FIR model has no A or F to carry the integrator; search arx, armax or oe",
            ));
        }
        if self.prediction_steps.is_some() {
            return Err(check.error(
                &k("integrating_output"),
                "integrating outputs are scored on free-run simulation; drop prediction_steps",
            ));
        }
        if let Some(hw) = &self.hammerstein_wiener {
            if hw.output_nonlinearity != super::hammerstein_wiener::NonlinearitySpec::Identity {
                return Err(check.error(
                    &k("hammerstein_wiener.output_nonlinearity"),
                    "with integrating_output the output nonlinearity must be identity (it would act before the integrator)",
                ));
            }
        }
        Ok(())
    }

    /// The truth measurement's settings, when it runs.
    pub fn truth_spec(&self) -> Option<&TruthSpec> {
        self.truth.enabled.then_some(&self.truth)
    }

    /// The validation records' names, with `<dataset>_val` last when a tail is held out.
    pub fn validation_names(&self) -> Vec<String> {
        let mut v = self.validation.clone();
        if self.estimation_fraction.is_some() {
            v.push(format!("{}_val", self.dataset));
        }
        v
    }
}

impl TruthSpec {
    /// Counts of at least 1 and a positive, finite cost ratio.
    fn validate(&self, check: &Check, key: &str) -> Result<()> {
        for (field, n) in [
            ("realisations", self.realisations),
            ("periods", self.periods),
        ] {
            if n == 0 {
                return Err(check.error(&format!("{key}.{field}"), "must be >= 1"));
            }
        }
        check.in_range(&format!("{key}.cost_ratio"), self.cost_ratio, 1e-3, 1e3)
    }
}
