//! Model structures of the general MISO polynomial family and their orders, named as in
//! MATLAB's `idpoly`:
//!
//! `A(q) y(t) = sum_i B_i(q)/F_i(q) u_i(t - nk_i) + C(q)/D(q) e(t)`.
//!
//! Each structure is this family with some polynomials fixed to 1 (or B absent for ARMA).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Which polynomials of the general form a model estimates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Structure {
    /// `y = B u + e`.
    Fir,
    /// `A y = B u + e`.
    Arx,
    /// `A y = B u + C e`.
    Armax,
    /// `A y = C e` (time series, no inputs).
    Arma,
    /// `A y = B u + e / D`.
    Ararx,
    /// `A y = B u + C/D e`.
    Ararmax,
    /// `y = B/F u + e`.
    Oe,
    /// `y = B/F u + C/D e`.
    Bj,
}

impl Structure {
    /// Whether A(q) is estimated (otherwise fixed to 1).
    pub fn uses_a(self) -> bool {
        matches!(
            self,
            Self::Arx | Self::Armax | Self::Arma | Self::Ararx | Self::Ararmax
        )
    }

    /// Whether the model has inputs, i.e. B polynomials (false only for ARMA).
    pub fn uses_b(self) -> bool {
        !matches!(self, Self::Arma)
    }

    /// Whether the noise numerator C(q) is estimated (otherwise fixed to 1).
    pub fn uses_c(self) -> bool {
        matches!(self, Self::Armax | Self::Arma | Self::Ararmax | Self::Bj)
    }

    /// Whether the noise denominator D(q) is estimated (otherwise fixed to 1).
    pub fn uses_d(self) -> bool {
        matches!(self, Self::Ararx | Self::Ararmax | Self::Bj)
    }

    /// Whether the input denominators F_i(q) are estimated (otherwise fixed to 1).
    pub fn uses_f(self) -> bool {
        matches!(self, Self::Oe | Self::Bj)
    }

    /// The MATLAB name, as used in candidate labels.
    pub fn label(self) -> &'static str {
        match self {
            Self::Fir => "FIR",
            Self::Arx => "ARX",
            Self::Armax => "ARMAX",
            Self::Arma => "ARMA",
            Self::Ararx => "ARARX",
            Self::Ararmax => "ARARMAX",
            Self::Oe => "OE",
            Self::Bj => "BJ",
        }
    }
}

impl std::fmt::Display for Structure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// Polynomial orders, MATLAB style: `nb`, `nf`, `nk` have one entry per input; `nk_i` is the
/// input delay in samples (B_i starts at q^-nk_i). `nf` may be left empty for structures
/// without F.
#[derive(
    Clone, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema,
)]
pub struct Orders {
    /// Free coefficients of A(q) after the leading 1.
    pub na: usize,
    /// Coefficients of each B_i(q), one entry per input.
    pub nb: Vec<usize>,
    /// Free coefficients of C(q) after the leading 1.
    pub nc: usize,
    /// Free coefficients of D(q) after the leading 1.
    pub nd: usize,
    /// Free coefficients of each F_i(q) after the leading 1; empty means none.
    #[serde(default)]
    pub nf: Vec<usize>,
    /// Input delay of each input [samples].
    pub nk: Vec<usize>,
}

impl Orders {
    /// ARX orders `[na nb nk]` for any number of inputs.
    pub fn arx(na: usize, nb: &[usize], nk: &[usize]) -> Self {
        Self {
            na,
            nb: nb.to_vec(),
            nk: nk.to_vec(),
            ..Self::default()
        }
    }

    /// FIR orders `[nb nk]`.
    pub fn fir(nb: &[usize], nk: &[usize]) -> Self {
        Self::arx(0, nb, nk)
    }

    /// Number of inputs these orders describe.
    pub fn n_inputs(&self) -> usize {
        self.nb.len()
    }

    /// `nf_i`, treating an empty `nf` as all zeros.
    pub fn nf_of(&self, input: usize) -> usize {
        self.nf.get(input).copied().unwrap_or(0)
    }

    /// Number of free parameters `d` of a model with these orders.
    pub fn n_params(&self) -> usize {
        self.na + self.nb.iter().sum::<usize>() + self.nc + self.nd + self.nf.iter().sum::<usize>()
    }

    /// Largest lag of the regression `A y = B u` (the first row where every ARX regressor
    /// exists): `max(na, max_i(nk_i + nb_i - 1))`.
    pub fn max_arx_lag(&self) -> usize {
        let b = self
            .nb
            .iter()
            .zip(&self.nk)
            .filter(|(nb, _)| **nb > 0)
            .map(|(nb, nk)| nk + nb - 1)
            .max()
            .unwrap_or(0);
        self.na.max(b)
    }

    /// Candidate label used in errors and reports, e.g. `ARX na=2 nb=[2] nk=[3]`.
    pub fn label(&self, structure: Structure) -> String {
        let list = |v: &[usize]| {
            let s: Vec<String> = v.iter().map(|x| x.to_string()).collect();
            format!("[{}]", s.join(" "))
        };
        let mut parts = vec![structure.label().to_string()];
        if structure.uses_a() {
            parts.push(format!("na={}", self.na));
        }
        if structure.uses_b() {
            parts.push(format!("nb={}", list(&self.nb)));
        }
        if structure.uses_c() {
            parts.push(format!("nc={}", self.nc));
        }
        if structure.uses_d() {
            parts.push(format!("nd={}", self.nd));
        }
        if structure.uses_f() {
            parts.push(format!("nf={}", list(&self.nf)));
        }
        if structure.uses_b() {
            parts.push(format!("nk={}", list(&self.nk)));
        }
        parts.join(" ")
    }

    /// Checks the orders fit `structure` with `n_inputs` inputs: unused polynomials have order
    /// 0, per-input vectors have one entry per input, and there is something to estimate.
    pub fn validate(&self, structure: Structure, n_inputs: usize) -> Result<()> {
        let fail = |m: String| Err(Error::ident(self.label(structure), m));
        let unused = |name: &str, order: usize, uses: bool| -> Option<String> {
            (!uses && order > 0).then(|| {
                format!("{structure} has no {name} polynomial; set {name} to 0 (got {order})")
            })
        };
        let nf_sum = self.nf.iter().sum::<usize>();
        if let Some(m) = [
            unused("na", self.na, structure.uses_a()),
            unused("nc", self.nc, structure.uses_c()),
            unused("nd", self.nd, structure.uses_d()),
            unused("nf", nf_sum, structure.uses_f()),
        ]
        .into_iter()
        .flatten()
        .next()
        {
            return fail(m);
        }
        if !structure.uses_b() {
            if n_inputs > 0 || !self.nb.is_empty() || !self.nk.is_empty() {
                return fail(format!(
                    "{structure} is a time-series model; give no inputs and empty nb, nk"
                ));
            }
        } else {
            if n_inputs == 0 {
                return fail(format!(
                    "{structure} needs at least one input; choose input channels"
                ));
            }
            if self.nb.len() != n_inputs || self.nk.len() != n_inputs {
                return fail(format!(
                    "nb and nk need one entry per input ({n_inputs} inputs), got {} and {}",
                    self.nb.len(),
                    self.nk.len()
                ));
            }
            if structure.uses_f() && self.nf.len() != n_inputs {
                return fail(format!(
                    "nf needs one entry per input ({n_inputs} inputs), got {}",
                    self.nf.len()
                ));
            }
            if !structure.uses_f() && !self.nf.is_empty() && self.nf.len() != n_inputs {
                return fail(format!("nf must be empty or have {n_inputs} zeros"));
            }
        }
        if self.n_params() == 0 {
            return fail("all orders are 0, nothing to estimate; raise na or nb".into());
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn structures_use_the_matlab_polynomials() {
        assert!(Structure::Arx.uses_a() && !Structure::Arx.uses_c() && !Structure::Arx.uses_f());
        assert!(!Structure::Oe.uses_a() && Structure::Oe.uses_f() && !Structure::Oe.uses_c());
        assert!(Structure::Bj.uses_c() && Structure::Bj.uses_d() && Structure::Bj.uses_f());
        assert!(!Structure::Arma.uses_b());
        assert_eq!(
            serde_json::to_string(&Structure::Ararmax).ok().as_deref(),
            Some("\"ararmax\"")
        );
    }

    #[test]
    fn orders_are_validated_against_the_structure() {
        let arx = Orders::arx(2, &[2], &[3]);
        assert!(arx.validate(Structure::Arx, 1).is_ok());
        assert_eq!(arx.label(Structure::Arx), "ARX na=2 nb=[2] nk=[3]");
        assert_eq!(arx.max_arx_lag(), 4);
        assert_eq!(arx.n_params(), 4);
        // FIR has na = 0.
        let e = arx
            .validate(Structure::Fir, 1)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("FIR") && e.contains("na"), "{e}");
        // OE has na = nc = nd = 0.
        let oe = Orders {
            nc: 1,
            nf: vec![1],
            ..Orders::fir(&[2], &[1])
        };
        assert!(oe.validate(Structure::Oe, 1).is_err());
        let oe = Orders {
            nf: vec![1],
            ..Orders::fir(&[2], &[1])
        };
        assert!(oe.validate(Structure::Oe, 1).is_ok());
        // Wrong number of inputs.
        assert!(arx.validate(Structure::Arx, 2).is_err());
        assert!(Orders::arx(0, &[0], &[1])
            .validate(Structure::Arx, 1)
            .is_err());
    }
}
