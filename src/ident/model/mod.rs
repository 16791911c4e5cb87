//! `PolyModel`: an identified (or hand-written) MISO model of the general polynomial form
//! `A y = sum_i B_i/F_i u_i + C/D e`: its parts and validation here; simulation, k-step
//! prediction and responses in `simulate`; poles, zeros, gains and frequency responses in
//! `analysis`; JSON and printing in `io`. Coefficients follow MATLAB's `idpoly`: vectors in `q^-1`, monic A, C, D, F_i,
//! and B_i holding its `nk_i` leading delay zeros (`B = [0 0 0 b1 b2]` for nk = 3).

use serde::{Deserialize, Serialize};

use super::structure::{Orders, Structure};
use crate::error::{Error, Result};

mod analysis;
mod io;
mod simulate;

/// The polynomials and metadata of a model, unchecked. `PolyModel::new` validates them; this is
/// also the JSON form of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolyParts {
    /// Which polynomials are free (the rest are 1).
    pub structure: Structure,
    /// Monic output polynomial A.
    pub a: Vec<f64>,
    /// Numerator B_i per input, with its nk_i leading delay zeros.
    pub b: Vec<Vec<f64>>,
    /// Monic noise numerator C.
    pub c: Vec<f64>,
    /// Monic noise denominator D.
    pub d: Vec<f64>,
    /// Monic input denominator F_i per input.
    pub f: Vec<Vec<f64>>,
    /// Input delay nk_i in samples per input.
    pub nk: Vec<usize>,
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// Channel name per input.
    pub input_names: Vec<String>,
    /// Name of the output channel.
    pub output_name: String,
    /// Variance of the innovations `e` (the estimation loss V for identified models).
    pub noise_variance: f64,
}

impl PolyParts {
    /// An ARX (or, with `a = [1]`, FIR) model with default names `u1.., y` and unit variance.
    pub fn arx(a: Vec<f64>, b: Vec<Vec<f64>>, nk: Vec<usize>, sample_time_secs: f64) -> Self {
        let m = b.len();
        Self {
            structure: if a.len() <= 1 {
                Structure::Fir
            } else {
                Structure::Arx
            },
            a,
            b,
            c: vec![1.0],
            d: vec![1.0],
            f: vec![vec![1.0]; m],
            nk,
            sample_time_secs,
            input_names: (1..=m).map(|i| format!("u{i}")).collect(),
            output_name: "y".into(),
            noise_variance: 1.0,
        }
    }
}

/// Initial conditions of a simulation.
#[derive(Clone, Copy, Debug)]
pub enum Initial<'a> {
    /// Every signal is zero before the first sample.
    Zero,
    /// The first `n0` simulated samples are the measured outputs given here (MATLAB's
    /// "past data" for ARX-like models); the free run starts after them. Needs F = 1.
    PastData(&'a [f64]),
}

/// A validated polynomial model. Serialises as [`PolyParts`]; deserialising validates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "PolyParts", into = "PolyParts")]
pub struct PolyModel {
    parts: PolyParts,
}

impl TryFrom<PolyParts> for PolyModel {
    type Error = Error;
    fn try_from(p: PolyParts) -> Result<Self> {
        Self::new(p)
    }
}

impl From<PolyModel> for PolyParts {
    fn from(m: PolyModel) -> Self {
        m.parts
    }
}

fn orders_of(p: &PolyParts) -> Orders {
    Orders {
        na: p.a.len().saturating_sub(1),
        nb: p
            .b
            .iter()
            .zip(&p.nk)
            .map(|(b, nk)| b.len().saturating_sub(*nk))
            .collect(),
        nc: p.c.len().saturating_sub(1),
        nd: p.d.len().saturating_sub(1),
        nf: if p.structure.uses_f() {
            p.f.iter().map(|f| f.len().saturating_sub(1)).collect()
        } else {
            Vec::new()
        },
        nk: p.nk.clone(),
    }
}

fn is_one(p: &[f64]) -> bool {
    p == [1.0]
}

impl PolyModel {
    /// Checks the polynomials: finite, monic A/C/D/F_i, one B_i/F_i/nk_i/name per input, B_i
    /// starting with its nk_i delay zeros, and unused polynomials equal to 1.
    pub fn new(parts: PolyParts) -> Result<Self> {
        let s = parts.structure;
        let label = orders_of(&parts).label(s);
        let fail = |m: String| Err(Error::ident(label.clone(), m));
        let m = parts.b.len();
        if !(parts.sample_time_secs.is_finite() && parts.sample_time_secs > 0.0) {
            return fail(format!(
                "sample time must be positive, got {}",
                parts.sample_time_secs
            ));
        }
        if parts.nk.len() != m || parts.f.len() != m || parts.input_names.len() != m {
            return fail(format!(
                "B has {m} inputs but nk, F and input names have {}, {} and {}; give one per input",
                parts.nk.len(),
                parts.f.len(),
                parts.input_names.len()
            ));
        }
        let monic = |name: &str, p: &[f64]| -> Option<String> {
            (p.first() != Some(&1.0))
                .then(|| format!("{name} must be monic (first coefficient 1), got {p:?}"))
        };
        let mut problems: Vec<Option<String>> = vec![
            monic("A", &parts.a),
            monic("C", &parts.c),
            monic("D", &parts.d),
        ];
        for (i, f) in parts.f.iter().enumerate() {
            problems.push(monic(&format!("F{}", i + 1), f));
        }
        if let Some(p) = problems.into_iter().flatten().next() {
            return fail(p);
        }
        let all = parts
            .a
            .iter()
            .chain(&parts.c)
            .chain(&parts.d)
            .chain(parts.b.iter().flatten())
            .chain(parts.f.iter().flatten());
        if all.clone().any(|x| !x.is_finite())
            || !parts.noise_variance.is_finite()
            || parts.noise_variance < 0.0
        {
            return fail("coefficients and noise variance must be finite (variance >= 0)".into());
        }
        for (i, (b, nk)) in parts.b.iter().zip(&parts.nk).enumerate() {
            if b.len() < *nk || b[..*nk].iter().any(|x| *x != 0.0) {
                return fail(format!(
                    "B{} must start with nk = {nk} zero coefficients (MATLAB convention), got {b:?}",
                    i + 1
                ));
            }
        }
        let unused = [
            ("A", s.uses_a() || is_one(&parts.a)),
            ("C", s.uses_c() || is_one(&parts.c)),
            ("D", s.uses_d() || is_one(&parts.d)),
            ("F", s.uses_f() || parts.f.iter().all(|f| is_one(f))),
        ];
        if let Some((name, _)) = unused.iter().find(|(_, ok)| !ok) {
            return fail(format!("{s} has no {name} polynomial; set it to [1]"));
        }
        if s.uses_b() == (m == 0) {
            return fail(if m == 0 {
                format!("{s} needs at least one input")
            } else {
                format!("{s} is a time-series model; give no B polynomials")
            });
        }
        Ok(Self { parts })
    }

    /// ARX/FIR model from A and B_i (B_i with its nk_i leading zeros).
    pub fn arx(
        a: Vec<f64>,
        b: Vec<Vec<f64>>,
        nk: Vec<usize>,
        sample_time_secs: f64,
    ) -> Result<Self> {
        Self::new(PolyParts::arx(a, b, nk, sample_time_secs))
    }

    /// Same model with other channel names.
    pub fn with_names(mut self, output: &str, inputs: &[String]) -> Result<Self> {
        self.parts.output_name = output.to_string();
        self.parts.input_names = inputs.to_vec();
        Self::new(self.parts)
    }

    /// Same model with another innovations variance.
    pub fn with_noise_variance(mut self, v: f64) -> Result<Self> {
        self.parts.noise_variance = v;
        Self::new(self.parts)
    }

    /// The polynomials and metadata.
    pub fn parts(&self) -> &PolyParts {
        &self.parts
    }
    /// The model structure.
    pub fn structure(&self) -> Structure {
        self.parts.structure
    }
    /// The monic A polynomial.
    pub fn a(&self) -> &[f64] {
        &self.parts.a
    }
    /// B_i of every input, with the delay zeros.
    pub fn b(&self) -> &[Vec<f64>] {
        &self.parts.b
    }
    /// The monic C polynomial.
    pub fn c(&self) -> &[f64] {
        &self.parts.c
    }
    /// The monic D polynomial.
    pub fn d(&self) -> &[f64] {
        &self.parts.d
    }
    /// F_i of every input (monic).
    pub fn f(&self) -> &[Vec<f64>] {
        &self.parts.f
    }
    /// Input delays in samples.
    pub fn nk(&self) -> &[usize] {
        &self.parts.nk
    }
    /// Sample time [s].
    pub fn sample_time_secs(&self) -> f64 {
        self.parts.sample_time_secs
    }
    /// Channel name per input.
    pub fn input_names(&self) -> &[String] {
        &self.parts.input_names
    }
    /// Name of the output channel.
    pub fn output_name(&self) -> &str {
        &self.parts.output_name
    }
    /// Variance of the innovations.
    pub fn noise_variance(&self) -> f64 {
        self.parts.noise_variance
    }
    /// Number of inputs (0 for a time-series model).
    pub fn n_inputs(&self) -> usize {
        self.parts.b.len()
    }
    /// The orders implied by the polynomial lengths.
    pub fn orders(&self) -> Orders {
        orders_of(&self.parts)
    }
    /// Number of free parameters d.
    pub fn n_params(&self) -> usize {
        self.orders().n_params()
    }
    /// Candidate label, e.g. `ARX na=2 nb=[2] nk=[3]`.
    pub fn label(&self) -> String {
        self.orders().label(self.structure())
    }

    fn err(&self, message: impl Into<String>) -> Error {
        Error::ident(self.label(), message)
    }

    fn check_inputs(&self, u: &[Vec<f64>], n: Option<usize>) -> Result<usize> {
        if u.len() != self.n_inputs() {
            return Err(self.err(format!(
                "model has {} inputs, got {} input signals",
                self.n_inputs(),
                u.len()
            )));
        }
        let n = n.or_else(|| u.first().map(Vec::len)).unwrap_or(0);
        if let Some((i, x)) = u.iter().enumerate().find(|(_, x)| x.len() != n) {
            return Err(self.err(format!(
                "input {} (`{}`) has {} samples, expected {n}; give equally long signals",
                i + 1,
                self.parts.input_names[i],
                x.len()
            )));
        }
        Ok(n)
    }
}
