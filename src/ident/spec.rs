//! The identification stages' validated specs turned into what the estimators run: search
//! spaces, horizons, Hammerstein-Wiener options and starting nonlinearities. The spec layer
//! only describes; building from it lives here, beside the estimators.

use super::hw::{Activation, EarlyStopping, HwOptions, Nonlinearity, OneHiddenLayer};
use super::search::SearchSpace;
use super::{Horizon, LmOptions};
use crate::scenario::hammerstein_wiener::{ActivationSpec, HwStageSpec, NonlinearitySpec};
use crate::scenario::identify::IdentifySpec;

/// What an `[[identify]]` entry searches and how it scores.
pub trait IdentifyPlan {
    /// How fits are computed.
    fn horizon(&self) -> Horizon;

    /// The orders searched.
    fn space(&self) -> SearchSpace;
}

impl IdentifyPlan for IdentifySpec {
    fn horizon(&self) -> Horizon {
        self.prediction_steps
            .map_or(Horizon::Simulation, Horizon::Prediction)
    }

    fn space(&self) -> SearchSpace {
        let r = |[lo, hi]: [usize; 2]| lo..=hi;
        SearchSpace {
            structures: self.structures.clone(),
            na: r(self.na),
            nb: r(self.nb),
            nc: r(self.nc),
            nd: r(self.nd),
            nf: r(self.nf),
            nk: r(self.nk),
        }
    }
}

/// The estimator options of an `[identify.hammerstein_wiener]` stage.
pub trait HwStageOptions {
    /// The estimator's options; `seed` seeds its restarts.
    fn options(&self, seed: u64) -> HwOptions;
}

impl HwStageOptions for HwStageSpec {
    fn options(&self, seed: u64) -> HwOptions {
        HwOptions {
            lm: LmOptions {
                max_iterations: self.max_iterations,
                ..LmOptions::default()
            },
            regularisation: self.regularisation,
            restarts: self.restarts,
            restart_spread: self.restart_spread,
            seed,
            early_stopping: self.early_stopping.map(|e| EarlyStopping {
                check_every: e.check_every,
                patience: e.patience,
            }),
        }
    }
}

/// The nonlinearity a Hammerstein-Wiener fit starts from.
pub trait NonlinearityStart {
    /// The starting nonlinearity for a signal spanning `[lo, hi]`.
    fn start(&self, lo: f64, hi: f64) -> Nonlinearity;
}

impl NonlinearityStart for NonlinearitySpec {
    fn start(&self, lo: f64, hi: f64) -> Nonlinearity {
        let (lo, hi) = if hi > lo {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        match *self {
            NonlinearitySpec::Identity => Nonlinearity::Identity,
            NonlinearitySpec::Network {
                units,
                activation,
                linear_term,
            } => {
                let act = match activation {
                    ActivationSpec::Tanh => Activation::Tanh,
                    ActivationSpec::Sigmoid => Activation::Sigmoid,
                };
                Nonlinearity::Network(if linear_term {
                    OneHiddenLayer::identity_with_linear_term(units, lo, hi, act)
                } else {
                    OneHiddenLayer::near_identity(units, lo, hi, act)
                })
            }
            NonlinearitySpec::Saturation => Nonlinearity::Saturation {
                lower: lo,
                upper: hi,
            },
            NonlinearitySpec::DeadZone => Nonlinearity::DeadZone {
                lower: -0.01 * (hi - lo),
                upper: 0.01 * (hi - lo),
            },
            NonlinearitySpec::PiecewiseLinear { breakpoints } => {
                let n = breakpoints.max(2);
                let b: Vec<f64> = (0..n)
                    .map(|j| lo + (hi - lo) * j as f64 / (n - 1) as f64)
                    .collect();
                Nonlinearity::PiecewiseLinear {
                    values: b.clone(),
                    breakpoints: b,
                }
            }
            NonlinearitySpec::Polynomial { degree } => {
                let mut coefficients = vec![0.0; degree.max(1) + 1];
                coefficients[1] = 1.0;
                Nonlinearity::Polynomial { coefficients }
            }
        }
    }
}
