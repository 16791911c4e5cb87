//! Hammerstein-Wiener models (MATLAB `idnlhw`/`nlhw`): static input nonlinearities, an
//! output-error linear block `sum_i B_i/F_i`, a static output nonlinearity, estimated by
//! minimising the simulation error jointly over all parameters.

mod nonlinearity;

pub use nonlinearity::{Activation, Nonlinearity, OneHiddenLayer};
