//! `HwModel`: `w_i = f_i(u_i)`, `x = sum_i B_i/F_i w_i`, `y = g(x)`. The linear block is in
//! output-error form with MATLAB `idpoly` conventions (B_i holds its nk_i leading delay
//! zeros, F_i monic), so an OE estimate plugs in unchanged; ARX models enter with F_i = A.

use serde::{Deserialize, Serialize};

use super::nonlinearity::Nonlinearity;
use crate::error::{Error, Result};
use crate::ident::model::PolyModel;
use crate::ident::poly;

/// A Hammerstein-Wiener model. Fields are public (it is also the JSON form);
/// [`HwModel::check`] validates, and every constructor and `from_json` call it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HwModel {
    /// One static nonlinearity per input.
    pub input_nl: Vec<Nonlinearity>,
    /// Numerators `B_i` with `nk_i` leading zeros.
    pub b: Vec<Vec<f64>>,
    /// Monic denominators `F_i`.
    pub f: Vec<Vec<f64>>,
    pub nk: Vec<usize>,
    pub output_nl: Nonlinearity,
    pub sample_time_secs: f64,
    pub input_names: Vec<String>,
    pub output_name: String,
}

/// The intermediate signals of one free run, kept for the estimator's sensitivities.
pub(crate) struct Trace {
    /// `w_i = f_i(u_i)`.
    pub w: Vec<Vec<f64>>,
    /// `v_i = B_i/F_i w_i`.
    pub v: Vec<Vec<f64>>,
    /// `x = sum_i v_i`.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl HwModel {
    /// The linear model `lin` (OE: B/F; ARX/FIR: B/A) with identity nonlinearities, i.e. the
    /// same simulation as `lin`. Refuses structures with both A != 1 and F != 1.
    pub fn from_linear(lin: &PolyModel) -> Result<Self> {
        let a = lin.a();
        let uses_f = lin.f().iter().any(|f| f.len() > 1);
        if a.len() > 1 && uses_f {
            return Err(Error::ident(
                lin.label(),
                "a Hammerstein-Wiener linear block is B/F or B/A; this model has both A and F; estimate an OE or ARX model first",
            ));
        }
        let f = if a.len() > 1 {
            vec![a.to_vec(); lin.n_inputs()]
        } else {
            lin.f().to_vec()
        };
        let m = Self {
            input_nl: vec![Nonlinearity::Identity; lin.n_inputs()],
            b: lin.b().to_vec(),
            f,
            nk: lin.nk().to_vec(),
            output_nl: Nonlinearity::Identity,
            sample_time_secs: lin.sample_time_secs(),
            input_names: lin.input_names().to_vec(),
            output_name: lin.output_name().to_string(),
        };
        m.check()?;
        Ok(m)
    }

    /// Same model with other nonlinearities (checked).
    pub fn with_nonlinearities(
        mut self,
        input_nl: Vec<Nonlinearity>,
        output_nl: Nonlinearity,
    ) -> Result<Self> {
        self.input_nl = input_nl;
        self.output_nl = output_nl;
        self.check()?;
        Ok(self)
    }

    pub fn n_inputs(&self) -> usize {
        self.b.len()
    }

    /// E.g. `HW nb=[2] nf=[2] nk=[1] in=[saturation] out=dead_zone`.
    pub fn label(&self) -> String {
        let nb: Vec<usize> = self
            .b
            .iter()
            .zip(&self.nk)
            .map(|(b, k)| b.len().saturating_sub(*k))
            .collect();
        let nf: Vec<usize> = self.f.iter().map(|f| f.len().saturating_sub(1)).collect();
        let name = |n: &Nonlinearity| match n {
            Nonlinearity::Identity => "identity",
            Nonlinearity::Saturation { .. } => "saturation",
            Nonlinearity::DeadZone { .. } => "dead_zone",
            Nonlinearity::PiecewiseLinear { .. } => "piecewise_linear",
            Nonlinearity::Polynomial { .. } => "polynomial",
            Nonlinearity::Network(_) => "network",
        };
        let ins: Vec<&str> = self.input_nl.iter().map(name).collect();
        format!(
            "HW nb={nb:?} nf={nf:?} nk={:?} in=[{}] out={}",
            self.nk,
            ins.join(", "),
            name(&self.output_nl)
        )
    }

    /// Shapes, monic F_i, delay zeros, finite values, valid nonlinearities.
    pub fn check(&self) -> Result<()> {
        let fail = |m: String| Err(Error::ident(self.label(), m));
        let m = self.b.len();
        if self.f.len() != m
            || self.nk.len() != m
            || self.input_nl.len() != m
            || self.input_names.len() != m
        {
            return fail(format!(
                "B has {m} inputs but F, nk, input nonlinearities and names have {}, {}, {} and {}; give one per input",
                self.f.len(),
                self.nk.len(),
                self.input_nl.len(),
                self.input_names.len()
            ));
        }
        if !(self.sample_time_secs.is_finite() && self.sample_time_secs > 0.0) {
            return fail(format!(
                "sample time must be positive, got {}",
                self.sample_time_secs
            ));
        }
        for i in 0..m {
            let (b, f, nk) = (&self.b[i], &self.f[i], self.nk[i]);
            if f.first() != Some(&1.0) {
                return fail(format!("F{} must be monic, got {f:?}", i + 1));
            }
            if b.len() <= nk || b[..nk].iter().any(|x| *x != 0.0) {
                return fail(format!(
                    "B{} must hold nk = {nk} leading zeros and at least one coefficient, got {b:?}",
                    i + 1
                ));
            }
            if b.iter().chain(f).any(|x| !x.is_finite()) {
                return fail(format!("B{0} and F{0} must be finite", i + 1));
            }
            if let Err(e) = self.input_nl[i].check() {
                return fail(format!("input nonlinearity {}: {e}", i + 1));
            }
        }
        if let Err(e) = self.output_nl.check() {
            return fail(format!("output nonlinearity: {e}"));
        }
        Ok(())
    }

    /// Free-run simulation from zero initial conditions.
    pub fn simulate(&self, u: &[Vec<f64>]) -> Result<Vec<f64>> {
        Ok(self.trace(u)?.y)
    }

    pub(crate) fn trace(&self, u: &[Vec<f64>]) -> Result<Trace> {
        if u.len() != self.n_inputs() {
            return Err(Error::ident(
                self.label(),
                format!(
                    "the model has {} inputs, got {} signals",
                    self.n_inputs(),
                    u.len()
                ),
            ));
        }
        let n = u.first().map_or(0, Vec::len);
        if u.iter().any(|s| s.len() != n) {
            return Err(Error::ident(
                self.label(),
                "input signals differ in length; give equally long inputs",
            ));
        }
        let w: Vec<Vec<f64>> = u
            .iter()
            .zip(&self.input_nl)
            .map(|(s, nl)| s.iter().map(|x| nl.eval(*x)).collect())
            .collect();
        let v: Vec<Vec<f64>> = w
            .iter()
            .enumerate()
            .map(|(i, wi)| poly::filter(&self.b[i], &self.f[i], wi))
            .collect();
        let mut x = vec![0.0; n];
        for vi in &v {
            x.iter_mut().zip(vi).for_each(|(a, b)| *a += b);
        }
        let y = x.iter().map(|x| self.output_nl.eval(*x)).collect();
        Ok(Trace { w, v, x, y })
    }

    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self)
            .map_err(|e| Error::ident(self.label(), format!("JSON encoding failed: {e}")))
    }

    pub fn from_json(text: &str) -> Result<Self> {
        let m: Self = serde_json::from_str(text).map_err(|e| {
            Error::ident(
                "Hammerstein-Wiener model",
                format!("not a valid model JSON: {e}"),
            )
        })?;
        m.check()?;
        Ok(m)
    }
}
