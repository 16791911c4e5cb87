//! Hammerstein-Wiener models (MATLAB `idnlhw`/`nlhw`): static input nonlinearities, an
//! output-error linear block `sum_i B_i/F_i`, a static output nonlinearity ([`HwModel`]),
//! estimated by minimising the simulation error jointly over all parameters ([`estimate`]).

mod estimate;
mod model;
mod nonlinearity;
#[cfg(test)]
mod tests;

pub use estimate::{estimate, EarlyStopping, HwOptions, HwReport, StartSummary};
pub use model::HwModel;
pub use nonlinearity::{Activation, Nonlinearity, OneHiddenLayer};
