//! The `[identify.hammerstein_wiener]` stage: a Hammerstein-Wiener model estimated from the
//! linear model the search selected (its B and F, or B and A), with identity-like
//! nonlinearities as the start, by minimising the simulation error.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::config::Check;
use crate::error::Result;

/// The nonlinearity of one side, built to start at (or fitted to) the identity over the
/// excited range of its signal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum NonlinearitySpec {
    /// The identity, `f(x) = x`, with no parameters (a linear side).
    Identity,
    /// One-hidden-layer network (MATLAB `idNeuralNetwork`). With `linear_term` (default, as
    /// MATLAB's sigmoid network) it starts as the identity through its linear term and
    /// extrapolates with a slope; without, its units are pre-fitted to the identity over
    /// the signal's range and flatten beyond it.
    Network {
        /// Hidden units.
        units: usize,
        /// Activation of the hidden units; default `tanh`.
        #[serde(default = "tanh")]
        activation: ActivationSpec,
        /// Add a term linear in the input to the network's output (default on).
        #[serde(default = "yes")]
        linear_term: bool,
    },
    /// Clamp, starting at the signal's range.
    Saturation,
    /// Dead zone, starting at +-1 % of the signal's span around 0.
    DeadZone,
    /// Piecewise linear through `breakpoints` values spread evenly over the signal's range.
    PiecewiseLinear {
        /// Number of breakpoints, 2 to 200.
        breakpoints: usize,
    },
    /// Polynomial of this degree, starting at `x`.
    Polynomial {
        /// Degree, 1 to 9 (higher degrees are ill-conditioned).
        degree: usize,
    },
}

/// Activation function of a network nonlinearity's hidden units.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ActivationSpec {
    /// Hyperbolic tangent, `tanh(z)`, in (-1, 1).
    Tanh,
    /// Logistic sigmoid, `1 / (1 + exp(-z))`, in (0, 1).
    Sigmoid,
}

fn tanh() -> ActivationSpec {
    ActivationSpec::Tanh
}

fn yes() -> bool {
    true
}

impl NonlinearitySpec {
    fn validate(&self, check: &Check, key: &str) -> Result<()> {
        match *self {
            Self::Network { units, .. } if !(1..=200).contains(&units) => Err(check.error(
                &format!("{key}.units"),
                format!("{units} hidden units; use 1 to 200"),
            )),
            Self::PiecewiseLinear { breakpoints } if !(2..=200).contains(&breakpoints) => {
                Err(check.error(
                    &format!("{key}.breakpoints"),
                    format!("{breakpoints} breakpoints; use 2 to 200"),
                ))
            }
            Self::Polynomial { degree } if !(1..=9).contains(&degree) => Err(check.error(
                &format!("{key}.degree"),
                format!("degree {degree}; use 1 to 9 (higher degrees are ill-conditioned)"),
            )),
            _ => Ok(()),
        }
    }
}

/// Estimation settings of the Hammerstein-Wiener stage.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct HwStageSpec {
    /// One nonlinearity for every input, or one per input.
    #[serde(default = "default_input")]
    pub input_nonlinearity: Vec<NonlinearitySpec>,
    /// Nonlinearity on the linear block's output; default `identity` (a Hammerstein model).
    #[serde(default = "identity")]
    pub output_nonlinearity: NonlinearitySpec,
    /// Levenberg-Marquardt iterations per start.
    #[serde(default = "iterations")]
    pub max_iterations: usize,
    /// Ridge towards the start, relative to the output energy.
    #[serde(default = "ridge")]
    pub regularisation: f64,
    /// Extra seeded starts (parameters perturbed by `1 + spread N(0,1)`), drawn from the
    /// identification's own stream (record `identify/<name>`, purpose `hw_restarts`).
    #[serde(default)]
    pub restarts: usize,
    /// The `spread` of the restarts' perturbation `1 + spread N(0,1)`, >= 0; default 0.2.
    #[serde(default = "spread")]
    pub restart_spread: f64,
    /// Record that picks among starts and drives early stopping: a validation record of
    /// this identification, or `<dataset>_val` with `estimation_fraction`. Without it the
    /// start with the lowest estimation cost wins and there is no early stopping.
    #[serde(default)]
    pub select_on: Option<String>,
    /// Check `select_on` every this many iterations and stop after `patience` checks
    /// without improvement (needs `select_on`).
    #[serde(default)]
    pub early_stopping: Option<EarlyStoppingSpec>,
    /// Points of each nonlinearity's grid in `models/<name>_hw_nonlinearities.csv`.
    #[serde(default = "grid_points")]
    pub grid_points: usize,
}

/// Early stopping of the Hammerstein-Wiener fit on the `select_on` record; the parameters
/// of the best check are kept.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct EarlyStoppingSpec {
    /// Iterations between checks of the `select_on` fit, >= 1.
    pub check_every: usize,
    /// Checks without improvement before the fit stops, >= 1.
    pub patience: usize,
}

fn default_input() -> Vec<NonlinearitySpec> {
    vec![NonlinearitySpec::Network {
        units: 10,
        activation: ActivationSpec::Tanh,
        linear_term: true,
    }]
}

fn identity() -> NonlinearitySpec {
    NonlinearitySpec::Identity
}

fn iterations() -> usize {
    100
}

fn ridge() -> f64 {
    1e-8
}

fn spread() -> f64 {
    0.2
}

fn grid_points() -> usize {
    101
}

impl HwStageSpec {
    /// `records` are the identification's validation record names.
    pub fn validate(
        &self,
        check: &Check,
        key: &str,
        inputs: usize,
        records: &[String],
    ) -> Result<()> {
        let k = |f: &str| format!("{key}.{f}");
        let n = self.input_nonlinearity.len();
        if n != 1 && n != inputs {
            return Err(check.error(
                &k("input_nonlinearity"),
                format!(
                    "{n} nonlinearities for {inputs} inputs; give one for all or one per input"
                ),
            ));
        }
        for (i, nl) in self.input_nonlinearity.iter().enumerate() {
            nl.validate(check, &format!("{}[{i}]", k("input_nonlinearity")))?;
        }
        self.output_nonlinearity
            .validate(check, &k("output_nonlinearity"))?;
        if !(1..=10_000).contains(&self.max_iterations) {
            return Err(check.error(&k("max_iterations"), "use 1 to 10000"));
        }
        check.non_negative(&k("regularisation"), self.regularisation)?;
        check.non_negative(&k("restart_spread"), self.restart_spread)?;
        if self.restarts > 100 {
            return Err(check.error(&k("restarts"), "at most 100 restarts"));
        }
        if !(2..=100_000).contains(&self.grid_points) {
            return Err(check.error(&k("grid_points"), "use 2 to 100000 points"));
        }
        if let Some(r) = &self.select_on {
            if !records.contains(r) {
                return Err(check.error(
                    &k("select_on"),
                    format!("`{r}` is not a validation record of this identification; they are {records:?}"),
                ));
            }
        }
        if let Some(es) = self.early_stopping {
            if self.select_on.is_none() {
                return Err(check.error(
                    &k("early_stopping"),
                    "early stopping needs `select_on = \"<validation record>\"`",
                ));
            }
            if es.check_every == 0 || es.patience == 0 {
                return Err(check.error(
                    &k("early_stopping"),
                    "check_every and patience must be >= 1",
                ));
            }
        }
        Ok(())
    }

    /// The input nonlinearity spec of input `i`.
    pub fn input(&self, i: usize) -> &NonlinearitySpec {
        self.input_nonlinearity
            .get(i)
            .or(self.input_nonlinearity.first())
            .unwrap_or(&NonlinearitySpec::Identity)
    }
}
