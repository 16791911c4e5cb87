//! Linear black-box identification with MATLAB System Identification Toolbox semantics:
//! the MISO polynomial family `A y = sum_i B_i/F_i u_i(t - nk_i) + C/D e` ([`Structure`],
//! [`Orders`], [`PolyModel`]), estimators behind one trait ([`Estimator`]: least-squares
//! [`Arx`]/[`Fir`], and the prediction-error method [`Pem`] for ARMAX, ARMA, ARARX, ARARMAX,
//! OE and BJ), an order-recursive ARX search from one QR ([`ArxGrid`]), and
//! scores that say how they were computed ([`Scores`]). Hammerstein-Wiener models (static
//! input/output nonlinearities around an OE linear block, MATLAB `nlhw`) are in [`hw`].

mod arx;
mod data;
mod estimate;
mod grid;
pub mod hw;
pub mod integrate;
mod lm;
mod lsq;
mod model;
mod pem;
mod pem_init;
pub mod resid;
mod scores;
pub mod search;
mod spec;
mod stability;
mod structure;

pub use arx::{Arx, Fir};
pub use data::IdData;
pub use estimate::{Estimate, Estimator, MethodInfo};
pub use grid::{ArxGrid, GridResult, NbSearch, RowPolicy};
pub use lm::LmOptions;
pub use model::{Initial, PolyModel, PolyParts};
pub use pem::{cost_history, Pem, PemOptions};
pub use scores::{
    error_percent, fit_percent, rmse, score, score_with, Criteria, Criterion, Horizon,
    InitialHandling, Scores,
};
pub use spec::{HwStageOptions, IdentifyPlan, NonlinearityStart};
pub use structure::{Orders, Structure};
