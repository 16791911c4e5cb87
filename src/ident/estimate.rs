//! The estimator seam: an `Estimator` turns data and orders into an `Estimate`, a value
//! carrying the model, its estimation-data figures of merit and how they were computed
//! (python-control style result object).

use nalgebra::DMatrix;
use serde::Serialize;

use super::data::IdData;
use super::model::PolyModel;
use super::scores::Criteria;
use super::structure::{Orders, Structure};
use crate::error::Result;

/// How an estimate was obtained.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodInfo {
    /// E.g. "least squares, QR".
    pub name: String,
    /// Iterations of an iterative method; 0 for direct solutions.
    pub iterations: usize,
    /// Whether the stopping rule was met (always true for direct solutions).
    pub converged: bool,
    /// Final value of the minimised cost (the loss V for least squares).
    pub final_cost: f64,
    /// Rows used, conditioning, covariance formula and other details worth reporting.
    pub notes: Vec<String>,
}

/// A fitted model and how well it fits its estimation data.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Estimate {
    /// The fitted polynomial model.
    pub model: PolyModel,
    /// Orders and delays of the fitted candidate.
    pub orders: Orders,
    /// Loss V: mean squared one-step prediction error over the rows used.
    pub loss_v: f64,
    /// Akaike's final prediction error `V (1 + d/N) / (1 - d/N)`.
    pub fpe: f64,
    /// First data row (0-based) of the estimation rows.
    pub first_row: usize,
    /// N: rows used.
    pub n_rows: usize,
    /// d: estimated parameters.
    pub n_params: usize,
    /// Parameter covariance (`V (R^T R)^-1` for least squares, `V (J^T J)^-1` for PEM),
    /// parameters ordered as [`Estimate::parameters`]: `a1..a_na, b1_1.., b2_1.., c.., d.., f1.., f2..`.
    pub covariance: Option<DMatrix<f64>>,
    /// Square roots of the covariance diagonal, same order.
    pub std_devs: Option<Vec<f64>>,
    /// Method name, iterations, convergence and notes.
    pub method: MethodInfo,
}

impl Estimate {
    /// Parameter vector `a1..a_na, b1 (without delay zeros) of each input, ...` in the same
    /// order as `covariance` and `std_devs`.
    pub fn parameters(&self) -> Vec<f64> {
        let m = &self.model;
        let mut p: Vec<f64> = m.a()[1..].to_vec();
        for (b, nk) in m.b().iter().zip(m.nk()) {
            p.extend_from_slice(&b[*nk..]);
        }
        p.extend_from_slice(&m.c()[1..]);
        p.extend_from_slice(&m.d()[1..]);
        if m.structure().uses_f() {
            for f in m.f() {
                p.extend_from_slice(&f[1..]);
            }
        }
        p
    }

    /// V, FPE, AIC, AICc and BIC of the estimation rows.
    pub fn criteria(&self) -> Criteria {
        Criteria::from_loss(self.loss_v, self.n_rows, self.n_params)
    }

    /// Candidate label, e.g. `ARX na=2 nb=[2] nk=[3]`.
    pub fn label(&self) -> String {
        self.orders.label(self.model.structure())
    }
}

/// A method that fits one model structure. Each structure has its own estimator type (no
/// string dispatch); they share this call.
pub trait Estimator {
    /// The structure this estimator produces.
    fn structure(&self) -> Structure;
    /// Fits the model of `orders` to `data`; errors name the candidate when the data or
    /// orders cannot be fitted.
    fn estimate(&self, data: &IdData, orders: &Orders) -> Result<Estimate>;
}
