//! `PolyModel`: an identified (or hand-written) MISO model of the general polynomial form
//! `A y = sum_i B_i/F_i u_i + C/D e`, with simulation, k-step prediction, poles/zeros and
//! responses. Coefficients follow MATLAB's `idpoly`: vectors in `q^-1`, monic A, C, D, F_i,
//! and B_i holding its `nk_i` leading delay zeros (`B = [0 0 0 b1 b2]` for nk = 3).

use std::path::Path;

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::poly;
use super::structure::{Orders, Structure};
use crate::error::{Error, Result};

/// The polynomials and metadata of a model, unchecked. `PolyModel::new` validates them; this is
/// also the JSON form of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PolyParts {
    pub structure: Structure,
    pub a: Vec<f64>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub f: Vec<Vec<f64>>,
    pub nk: Vec<usize>,
    pub sample_time_secs: f64,
    pub input_names: Vec<String>,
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

    pub fn parts(&self) -> &PolyParts {
        &self.parts
    }
    pub fn structure(&self) -> Structure {
        self.parts.structure
    }
    pub fn a(&self) -> &[f64] {
        &self.parts.a
    }
    /// B_i of every input, with the delay zeros.
    pub fn b(&self) -> &[Vec<f64>] {
        &self.parts.b
    }
    pub fn c(&self) -> &[f64] {
        &self.parts.c
    }
    pub fn d(&self) -> &[f64] {
        &self.parts.d
    }
    pub fn f(&self) -> &[Vec<f64>] {
        &self.parts.f
    }
    pub fn nk(&self) -> &[usize] {
        &self.parts.nk
    }
    pub fn sample_time_secs(&self) -> f64 {
        self.parts.sample_time_secs
    }
    pub fn input_names(&self) -> &[String] {
        &self.parts.input_names
    }
    pub fn output_name(&self) -> &str {
        &self.parts.output_name
    }
    pub fn noise_variance(&self) -> f64 {
        self.parts.noise_variance
    }
    pub fn n_inputs(&self) -> usize {
        self.parts.b.len()
    }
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

    /// Samples a free run needs from the past before the ARX recursion is fully defined:
    /// `max(na, max_i(len(B_i) - 1))`.
    pub fn simulation_lag(&self) -> usize {
        let b = self
            .parts
            .b
            .iter()
            .map(|b| b.len().saturating_sub(1))
            .max()
            .unwrap_or(0);
        self.orders().na.max(b)
    }

    /// Noise-free output `y = sum_i B_i/(A F_i) u_i` (a free run, no measured outputs used
    /// except for `Initial::PastData`'s first `simulation_lag()` samples).
    pub fn simulate(&self, u: &[Vec<f64>], initial: Initial<'_>) -> Result<Vec<f64>> {
        let n = self.check_inputs(u, None)?;
        match initial {
            Initial::Zero => {
                let mut y = vec![0.0; n];
                for (i, ui) in u.iter().enumerate() {
                    let den = poly::mul(&self.parts.a, &self.parts.f[i]);
                    for (acc, v) in y.iter_mut().zip(poly::filter(&self.parts.b[i], &den, ui)) {
                        *acc += v;
                    }
                }
                Ok(y)
            }
            Initial::PastData(measured) => {
                if !self.parts.f.iter().all(|f| is_one(f)) {
                    return Err(self.err(
                        "past-data initial conditions for simulation need F = 1 (one common \
                         denominator A); simulate with Initial::Zero",
                    ));
                }
                if measured.len() != n {
                    return Err(self.err(format!(
                        "measured output has {} samples, inputs have {n}; give equally long signals",
                        measured.len()
                    )));
                }
                let n0 = self.simulation_lag().min(n);
                let mut y = measured[..n0].to_vec();
                y.resize(n, 0.0);
                let a = &self.parts.a;
                for t in n0..n {
                    let mut acc = 0.0;
                    for (bi, ui) in self.parts.b.iter().zip(u) {
                        for (j, c) in bi.iter().enumerate() {
                            acc += c * ui[t - j];
                        }
                    }
                    for (j, c) in a.iter().enumerate().skip(1) {
                        acc -= c * y[t - j];
                    }
                    y[t] = acc;
                }
                Ok(y)
            }
        }
    }

    /// The k-step predictor polynomials `(N_y, C, [N_u_i], [C F_i])` of
    /// `yhat(t|t-k) = N_y/C y + sum_i N_u_i/(C F_i) u_i`, where with `H = C/(A D)` and
    /// `Hbar_k` its first k impulse-response terms: `N_y = C - Hbar_k A D` (first k
    /// coefficients exactly zero, so only `y(t-k)` and older are used) and
    /// `N_u_i = Hbar_k D B_i`. This is `W_k G u + (1 - W_k) y` with `W_k = Hbar_k H^-1`
    /// (Ljung, eq. 3.31), valid for every structure of the family.
    fn predictor(&self, k: usize) -> (Vec<f64>, Vec<Vec<f64>>, Vec<Vec<f64>>) {
        let p = &self.parts;
        let ad = poly::mul(&p.a, &p.d);
        let hbar = poly::impulse(&p.c, &ad, k);
        let mut ny = poly::sub(&p.c, &poly::mul(&hbar, &ad));
        for c in ny.iter_mut().take(k) {
            *c = 0.0;
        }
        let hd = poly::mul(&hbar, &p.d);
        let nu = p.b.iter().map(|b| poly::mul(&hd, b)).collect();
        let den_u = p.f.iter().map(|f| poly::mul(&p.c, f)).collect();
        (ny, nu, den_u)
    }

    /// Samples after which the k-step predictor no longer reaches before the data: the
    /// largest degree of its polynomials. When C = F = 1 (ARX, FIR, ARARX) the predictor is
    /// FIR in the data and is exact from this sample on; otherwise transients of the
    /// zero pre-sample state decay with the roots of C and F.
    pub fn prediction_lag(&self, k: usize) -> usize {
        let (ny, nu, den_u) = self.predictor(k.max(1));
        let deg = |p: &[f64]| p.len().saturating_sub(1);
        nu.iter()
            .chain(&den_u)
            .map(|p| deg(p))
            .chain([deg(&ny), deg(&self.parts.c)])
            .max()
            .unwrap_or(0)
    }

    /// k-step-ahead prediction `yhat(t | t-k)` from measured `y` and `u` (k >= 1; k = 1 is the
    /// one-step predictor, for ARX/FIR exactly the regression `yhat = phi^T theta`).
    /// Signals before the first sample are taken as zero.
    pub fn predict(&self, y: &[f64], u: &[Vec<f64>], k: usize) -> Result<Vec<f64>> {
        if k == 0 {
            return Err(self.err("prediction horizon k must be at least 1 (k = 1: one step ahead)"));
        }
        let n = self.check_inputs(u, Some(y.len()))?;
        let (ny, nu, den_u) = self.predictor(k);
        let mut out = poly::filter(&ny, &self.parts.c, y);
        for ((num, den), ui) in nu.iter().zip(&den_u).zip(u) {
            for (acc, v) in out.iter_mut().zip(poly::filter(num, den, ui)) {
                *acc += v;
            }
        }
        out.truncate(n);
        Ok(out)
    }

    /// Poles per input: roots of `A F_i` (of A alone for a time-series model).
    pub fn poles(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        let dens: Vec<Vec<f64>> = if self.n_inputs() == 0 {
            vec![self.parts.a.clone()]
        } else {
            self.parts
                .f
                .iter()
                .map(|f| poly::mul(&self.parts.a, f))
                .collect()
        };
        dens.iter()
            .map(|p| {
                poly::roots(p).ok_or_else(|| {
                    self.err("pole computation (companion eigenvalues) did not converge")
                })
            })
            .collect()
    }

    /// Zeros per input: roots of `B_i` without its delay.
    pub fn zeros(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        self.parts
            .b
            .iter()
            .zip(&self.parts.nk)
            .map(|(b, nk)| {
                if b[*nk..].iter().all(|c| *c == 0.0) {
                    return Ok(Vec::new());
                }
                poly::roots(&b[*nk..]).ok_or_else(|| {
                    self.err("zero computation (companion eigenvalues) did not converge")
                })
            })
            .collect()
    }

    /// Static gain `B_i(1) / (A(1) F_i(1))` of one input; infinite for an integrator.
    pub fn dc_gain(&self, input: usize) -> Option<f64> {
        let b = self.parts.b.get(input)?;
        let f = self.parts.f.get(input)?;
        Some(poly::at_one(b) / (poly::at_one(&self.parts.a) * poly::at_one(f)))
    }

    fn response(&self, x: &[f64]) -> Vec<Vec<f64>> {
        (0..self.n_inputs())
            .map(|i| {
                poly::filter(
                    &self.parts.b[i],
                    &poly::mul(&self.parts.a, &self.parts.f[i]),
                    x,
                )
            })
            .collect()
    }

    /// First `n` samples of the unit-step response of each input's `B_i/(A F_i)`.
    pub fn step_response(&self, n: usize) -> Vec<Vec<f64>> {
        self.response(&vec![1.0; n])
    }

    /// First `n` samples of the unit-pulse response of each input's `B_i/(A F_i)`.
    pub fn impulse_response(&self, n: usize) -> Vec<Vec<f64>> {
        let mut x = vec![0.0; n];
        if let Some(v) = x.first_mut() {
            *v = 1.0;
        }
        self.response(&x)
    }

    /// `G_i(e^{i omega Ts})` at angular frequencies `omegas` in rad/s, as
    /// `(magnitude, phase in rad)`; the phase is unwrapped along `omegas`.
    pub fn frequency_response(&self, input: usize, omegas: &[f64]) -> Result<Vec<(f64, f64)>> {
        let (b, f) = match (self.parts.b.get(input), self.parts.f.get(input)) {
            (Some(b), Some(f)) => (b, f),
            _ => {
                return Err(self.err(format!(
                    "input index {input} out of range (model has {} inputs)",
                    self.n_inputs()
                )))
            }
        };
        let ts = self.parts.sample_time_secs;
        let mut out: Vec<(f64, f64)> = Vec::with_capacity(omegas.len());
        let mut prev: Option<f64> = None;
        for w in omegas {
            let q_inv = Complex::from_polar(1.0, -w * ts);
            let g =
                poly::eval(b, q_inv) / (poly::eval(&self.parts.a, q_inv) * poly::eval(f, q_inv));
            let mut ph = g.arg();
            if let Some(p) = prev {
                let tau = std::f64::consts::TAU;
                ph -= tau * ((ph - p) / tau).round();
            }
            prev = Some(ph);
            out.push((g.norm(), ph));
        }
        Ok(out)
    }

    /// JSON text of the model.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Encode {
            path: "model JSON".into(),
            message: format!("encoding {}", self.label()),
            source: Some(e.into()),
        })
    }

    /// A model from JSON text (validated).
    pub fn from_json(text: &str) -> Result<Self> {
        serde_json::from_str(text).map_err(|e| Error::Encode {
            path: "model JSON".into(),
            message: "expected the fields of PolyParts".into(),
            source: Some(e.into()),
        })
    }

    pub fn save(&self, path: &Path) -> Result<()> {
        std::fs::write(path, self.to_json()?).map_err(|e| Error::io(path, "write", e))
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "read", e))?;
        Self::from_json(&text)
    }
}

impl std::fmt::Display for PolyModel {
    /// MATLAB-like listing: `A(q) = 1 - 1.274 q^-1 + 0.3935 q^-2`, `B1(q) = 0.06662 q^-3 + ...`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let p = &self.parts;
        writeln!(
            f,
            "{} model, output `{}`, {}",
            p.structure,
            p.output_name,
            self.label()
        )?;
        if p.structure.uses_a() {
            writeln!(f, "A(q) = {}", poly::format_q(&p.a))?;
        }
        for (i, b) in p.b.iter().enumerate() {
            writeln!(f, "B{}(q) = {}", i + 1, poly::format_q(b))?;
        }
        if p.structure.uses_c() {
            writeln!(f, "C(q) = {}", poly::format_q(&p.c))?;
        }
        if p.structure.uses_d() {
            writeln!(f, "D(q) = {}", poly::format_q(&p.d))?;
        }
        if p.structure.uses_f() {
            for (i, fi) in p.f.iter().enumerate() {
                writeln!(f, "F{}(q) = {}", i + 1, poly::format_q(fi))?;
            }
        }
        if !p.input_names.is_empty() {
            writeln!(f, "Inputs: {}", p.input_names.join(", "))?;
        }
        write!(f, "Sample time: {} s", p.sample_time_secs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn first_order() -> PolyModel {
        // y(t) - 0.7 y(t-1) = 0.5 u(t-1)
        PolyModel::arx(vec![1.0, -0.7], vec![vec![0.0, 0.5]], vec![1], 0.1).unwrap()
    }

    #[test]
    fn simulate_first_order_matches_closed_form_step() {
        let m = first_order();
        let y = m.simulate(&[vec![1.0; 30]], Initial::Zero).unwrap();
        for (t, yt) in y.iter().enumerate() {
            // y(t) = 0.5 (1 - 0.7^t) / 0.3 for a unit step applied at t = 0, delay 1.
            let exact = 0.5 * (1.0 - 0.7f64.powi(t as i32)) / 0.3;
            assert!((yt - exact).abs() < 1e-12, "t={t}: {yt} vs {exact}");
        }
        let s = m.step_response(200);
        assert!((s[0][199] - m.dc_gain(0).unwrap()).abs() < 1e-12);
        assert!((m.dc_gain(0).unwrap() - 0.5 / 0.3).abs() < 1e-12);
        let h = m.impulse_response(5);
        assert_eq!(h[0][0], 0.0);
        assert!((h[0][3] - 0.5 * 0.49).abs() < 1e-15);
    }

    #[test]
    fn poles_zeros_and_dc_frequency_response() {
        let a = poly::mul(&[1.0, -0.5], &[1.0, -0.8]);
        let m = PolyModel::arx(a, vec![vec![0.0, 0.0, 1.0, -0.3]], vec![2], 0.05).unwrap();
        let p = m.poles().unwrap();
        assert!((p[0][0].re - 0.5).abs() < 1e-12 && (p[0][1].re - 0.8).abs() < 1e-12);
        let z = m.zeros().unwrap();
        assert_eq!(z[0].len(), 1);
        assert!((z[0][0].re - 0.3).abs() < 1e-12 && z[0][0].im.abs() < 1e-12);
        let dc = m.dc_gain(0).unwrap();
        assert!((dc - 0.7 / (0.5 * 0.2)).abs() < 1e-12);
        let fr = m.frequency_response(0, &[0.0, 1.0, 10.0]).unwrap();
        assert!((fr[0].0 - dc).abs() < 1e-12 && fr[0].1.abs() < 1e-12);
        assert!(fr[2].1 < 0.0, "a low-pass with delay lags");
        assert!(m.frequency_response(1, &[0.0]).is_err());
        let s = m.step_response(400);
        assert!((s[0][399] - dc).abs() < 1e-9);
    }

    #[test]
    fn display_prints_matlab_like_polynomials() {
        let m = PolyModel::arx(
            vec![1.0, -2.186, 1.586],
            vec![vec![0.0, 0.0, 0.0, 0.0666, 0.04448]],
            vec![3],
            0.04,
        )
        .unwrap();
        let text = m.to_string();
        assert!(
            text.contains("A(q) = 1 - 2.186 q^-1 + 1.586 q^-2"),
            "{text}"
        );
        assert!(
            text.contains("B1(q) = 0.0666 q^-3 + 0.04448 q^-4"),
            "{text}"
        );
    }

    #[test]
    fn json_round_trip_and_validation() {
        let m = first_order().with_noise_variance(0.01).unwrap();
        let back = PolyModel::from_json(&m.to_json().unwrap()).unwrap();
        assert_eq!(back, m);
        // Deserialising validates: a non-monic A is refused.
        let bad = m.to_json().unwrap().replacen("1.0,", "2.0,", 1);
        assert!(PolyModel::from_json(&bad).is_err());
        // B must carry its delay zeros.
        assert!(PolyModel::arx(vec![1.0], vec![vec![0.5, 0.5]], vec![1], 1.0).is_err());
    }

    /// For any structure, `y - yhat(t|t-k) = Hbar_k e` when `y = G u + H e` from rest: the
    /// one-step errors are the innovations, the k-step errors their first k-term MA.
    #[test]
    fn general_predictor_errors_are_the_innovations_for_armax_and_bj() {
        let n = 200;
        let u: Vec<f64> = (0..n).map(|t| ((t * 7919) % 11) as f64 - 5.0).collect();
        let e: Vec<f64> = (0..n)
            .map(|t| ((t * 104729) % 7) as f64 * 0.1 - 0.3)
            .collect();
        let armax = PolyParts {
            structure: Structure::Armax,
            c: vec![1.0, 0.5, 0.2],
            ..PolyParts::arx(
                vec![1.0, -1.3, 0.6],
                vec![vec![0.0, 1.0, 0.5]],
                vec![1],
                1.0,
            )
        };
        let bj = PolyParts {
            structure: Structure::Bj,
            c: vec![1.0, 0.4],
            d: vec![1.0, -0.7],
            f: vec![vec![1.0, -0.9, 0.2]],
            ..PolyParts::arx(vec![1.0], vec![vec![0.0, 0.0, 1.0]], vec![2], 1.0)
        };
        for parts in [armax, bj] {
            let m = PolyModel::new(parts).unwrap();
            let ad = poly::mul(m.a(), m.d());
            let mut y = m.simulate(&[u.clone()], Initial::Zero).unwrap();
            for (yt, v) in y.iter_mut().zip(poly::filter(m.c(), &ad, &e)) {
                *yt += v;
            }
            for k in [1, 3] {
                let p = m.predict(&y, &[u.clone()], k).unwrap();
                let hbar = poly::impulse(m.c(), &ad, k);
                let expected = poly::filter(&hbar, &[1.0], &e);
                for t in 0..n {
                    assert!(
                        (y[t] - p[t] - expected[t]).abs() < 1e-9,
                        "{} k={k} t={t}",
                        m.label()
                    );
                }
            }
        }
    }

    #[test]
    fn predictor_k_steps_matches_iterating_the_arx_model() {
        let m = PolyModel::arx(
            vec![1.0, -1.2, 0.5],
            vec![vec![0.0, 1.0, 0.4]],
            vec![1],
            1.0,
        )
        .unwrap();
        let n = 60;
        let u: Vec<f64> = (0..n).map(|t| ((t * 7919) % 13) as f64 - 6.0).collect();
        let y: Vec<f64> = (0..n).map(|t| ((t * 104729) % 17) as f64 * 0.1).collect();
        // One step: the regression.
        let p1 = m.predict(&y, &[u.clone()], 1).unwrap();
        for t in 2..n {
            let r = 1.2 * y[t - 1] - 0.5 * y[t - 2] + u[t - 1] + 0.4 * u[t - 2];
            assert!((p1[t] - r).abs() < 1e-12);
        }
        // k steps: iterate the noise-free recursion from measured data up to t-k.
        let k = 3;
        let pk = m.predict(&y, &[u.clone()], k).unwrap();
        for t in 10..n {
            let mut z = y.clone();
            for s in (t - k + 1)..=t {
                z[s] = 1.2 * z[s - 1] - 0.5 * z[s - 2] + u[s - 1] + 0.4 * u[s - 2];
            }
            assert!((pk[t] - z[t]).abs() < 1e-10, "t={t}");
        }
        assert!(m.predict(&y, &[u.clone()], 0).is_err());
        // Past-data simulation reproduces a noise-free record exactly.
        let sim = m.simulate(&[u.clone()], Initial::Zero).unwrap();
        let again = m.simulate(&[u], Initial::PastData(&sim)).unwrap();
        assert!(sim.iter().zip(&again).all(|(a, b)| (a - b).abs() < 1e-9));
    }
}
