//! Prediction-error method for the general MISO family `A y = sum_i B_i/F_i u_i + C/D e`
//! (MATLAB's `armax`, `oe`, `bj`, `polyest`): minimise `V(theta) = (1/N) sum e(t)^2` of the
//! one-step prediction errors `e = (D/C) (A y - sum_i B_i/F_i u_i)`.
//!
//! Initial conditions: every filter starts from a zero state with the signals taken as zero
//! before the first sample (MATLAB's `InitialCondition = 'zero'`); `e(t)` is computed from
//! t = 0 but only rows `t >= max(na, nk_i+nb_i-1, nc, nd, nf_i)` enter V, so the transient of
//! the zero start is partly discarded. Because all filters start from rest, shifting and
//! filtering commute and the gradient below is exact for this V.
//!
//! Gradient (Ljung, ch. 10), `J = de/dtheta`, each group one filter of one signal, shifted:
//! `de/da_k = D/C y(t-k)`, `de/db_ij = -D/(C F_i) u_i(t-nk_i-j)`, `de/dc_k = -e(t-k)/C`,
//! `de/dd_k = v(t-k)/C` with `v = A y - sum B_i/F_i u_i`, and
//! `de/df_ik = D/(C F_i) w_i(t-k)` with `w_i = B_i/F_i u_i`.
//!
//! Minimiser: Levenberg-Marquardt ([`super::lm`]). Stability: trial parameters have the
//! roots of C, D, F_i reflected into the unit circle ([`super::stability`]) *before* their
//! cost is evaluated, so accepted steps are both stable and cost-decreasing; A may be
//! unstable. Starting values: [`super::pem_init`]. Covariance `V (J^T J)^-1` at the optimum,
//! from the QR factor of J.

use nalgebra::{DMatrix, DVector};

use super::arx::{check_data, Arx, Fir};
use super::data::IdData;
use super::estimate::{Estimate, Estimator, MethodInfo};
use super::lm::{self, LmOptions, LsProblem};
use super::lsq;
use super::model::{PolyModel, PolyParts};
use super::pem_init::{self, Polys};
use super::stability::reflect_into_unit_circle;
use super::structure::{Orders, Structure};
use crate::error::{Error, Result};

/// Options of the PEM search.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PemOptions {
    pub lm: LmOptions,
    /// Order of the high-order ARX/AR models of the initialisation; `None`:
    /// `max(largest order + 2, min(30, N / (10 (m + 1))))` for m inputs.
    pub high_order: Option<usize>,
}

impl Default for PemOptions {
    fn default() -> Self {
        Self { lm: LmOptions::default(), high_order: None }
    }
}

/// PEM estimator of one structure. ARX and FIR are delegated to least squares (their
/// prediction error is linear in the parameters, so PEM's optimum is the LS solution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pem {
    pub structure: Structure,
    pub options: PemOptions,
}

impl Pem {
    pub fn new(structure: Structure) -> Self {
        Self { structure, options: PemOptions::default() }
    }
}

impl Estimator for Pem {
    fn structure(&self) -> Structure {
        self.structure
    }

    fn estimate(&self, data: &IdData, orders: &Orders) -> Result<Estimate> {
        match self.structure {
            Structure::Arx => Arx::default().estimate(data, orders),
            Structure::Fir => Fir::default().estimate(data, orders),
            s => fit(s, &self.options, data, orders),
        }
    }
}

/// First row entering V: where every regressor of every polynomial exists.
pub(crate) fn first_row(orders: &Orders) -> usize {
    let nf = orders.nf.iter().copied().max().unwrap_or(0);
    orders.max_arx_lag().max(orders.nc).max(orders.nd).max(nf)
}

/// Parameter vector in `Estimate::parameters` order: a, b_i (no delay zeros), c, d, f_i.
pub(crate) fn pack(orders: &Orders, p: &Polys) -> Vec<f64> {
    let mut theta = p.a[1..].to_vec();
    for (b, nk) in p.b.iter().zip(&orders.nk) {
        theta.extend_from_slice(&b[*nk..]);
    }
    theta.extend_from_slice(&p.c[1..]);
    theta.extend_from_slice(&p.d[1..]);
    for f in &p.f {
        theta.extend_from_slice(&f[1..]);
    }
    theta
}

/// Writes `theta` into the preallocated polynomials (the inverse of `pack`).
pub(crate) fn unpack(orders: &Orders, theta: &[f64], p: &mut Polys) {
    let mut at = 0;
    let mut take = |dst: &mut [f64]| {
        dst.copy_from_slice(&theta[at..at + dst.len()]);
        at += dst.len();
    };
    take(&mut p.a[1..]);
    for (b, nk) in p.b.iter_mut().zip(&orders.nk) {
        take(&mut b[*nk..]);
    }
    take(&mut p.c[1..]);
    take(&mut p.d[1..]);
    for f in p.f.iter_mut() {
        take(&mut f[1..]);
    }
}

fn blank(orders: &Orders, m: usize) -> Polys {
    let monic = |n: usize| {
        let mut v = vec![0.0; n + 1];
        v[0] = 1.0;
        v
    };
    Polys {
        a: monic(orders.na),
        b: (0..m).map(|i| vec![0.0; orders.nk[i] + orders.nb[i]]).collect(),
        c: monic(orders.nc),
        d: monic(orders.nd),
        f: (0..m).map(|i| monic(orders.nf_of(i))).collect(),
    }
}

/// `out = num/den x` from rest (`den` monic), into a preallocated buffer.
fn filter_into(num: &[f64], den: &[f64], x: &[f64], out: &mut [f64]) {
    for t in 0..x.len() {
        let mut acc = 0.0;
        for (j, c) in num.iter().enumerate().take(t + 1) {
            acc += c * x[t - j];
        }
        for (j, c) in den.iter().enumerate().take(t + 1).skip(1) {
            acc -= c * out[t - j];
        }
        out[t] = acc;
    }
}

fn mul_into(p: &[f64], r: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.resize(p.len() + r.len() - 1, 0.0);
    for (i, a) in p.iter().enumerate() {
        for (j, b) in r.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
}

/// The PEM criterion with preallocated signal buffers.
pub(crate) struct PemProblem<'a> {
    data: &'a IdData,
    orders: &'a Orders,
    t0: usize,
    p: Polys,
    /// `w_i = B_i/F_i u_i`, `v = A y - sum w_i`, `e = D/C v`.
    w: Vec<Vec<f64>>,
    v: Vec<f64>,
    e: Vec<f64>,
    /// Filtered regressors: `D/C y`, `D/(C F_i) u_i`, `D/(C F_i) w_i`, `e/C`, `v/C`.
    ya: Vec<f64>,
    ub: Vec<Vec<f64>>,
    wf: Vec<Vec<f64>>,
    ec: Vec<f64>,
    vc: Vec<f64>,
    cf: Vec<f64>,
}

impl<'a> PemProblem<'a> {
    pub(crate) fn new(data: &'a IdData, orders: &'a Orders) -> Self {
        let (n, m) = (data.len(), data.n_inputs());
        Self {
            data,
            orders,
            t0: first_row(orders),
            p: blank(orders, m),
            w: vec![vec![0.0; n]; m],
            v: vec![0.0; n],
            e: vec![0.0; n],
            ya: vec![0.0; n],
            ub: vec![vec![0.0; n]; m],
            wf: vec![vec![0.0; n]; m],
            ec: vec![0.0; n],
            vc: vec![0.0; n],
            cf: Vec::new(),
        }
    }

    /// Fills `w`, `v`, `e` for `theta` and returns V.
    fn errors(&mut self, theta: &[f64]) -> f64 {
        unpack(self.orders, theta, &mut self.p);
        let (y, u) = (&self.data.output, &self.data.inputs);
        for i in 0..u.len() {
            filter_into(&self.p.b[i], &self.p.f[i], &u[i], &mut self.w[i]);
        }
        for t in 0..y.len() {
            let mut acc = 0.0;
            for (j, c) in self.p.a.iter().enumerate().take(t + 1) {
                acc += c * y[t - j];
            }
            for w in &self.w {
                acc -= w[t];
            }
            self.v[t] = acc;
        }
        filter_into(&self.p.d, &self.p.c, &self.v, &mut self.e);
        let rows = &self.e[self.t0..];
        let v = rows.iter().map(|x| x * x).sum::<f64>() / rows.len().max(1) as f64;
        if v.is_finite() { v } else { f64::INFINITY }
    }
}

impl LsProblem for PemProblem<'_> {
    fn n_params(&self) -> usize {
        self.orders.n_params()
    }

    fn n_rows(&self) -> usize {
        self.data.len() - self.t0
    }

    fn cost(&mut self, theta: &[f64]) -> f64 {
        self.errors(theta)
    }

    fn residuals_and_jacobian(&mut self, theta: &[f64], e: &mut DVector<f64>, j: &mut DMatrix<f64>) -> f64 {
        let cost = self.errors(theta);
        let (t0, rows) = (self.t0, self.data.len() - self.t0);
        let o = self.orders;
        let (p, y, u) = (&self.p, &self.data.output, &self.data.inputs);
        e.copy_from_slice(&self.e[t0..]);
        let mut col = 0;
        // Column of J from a filtered signal s: J[r, col] = sign * s(t0 + r - lag).
        let mut put = |j: &mut DMatrix<f64>, s: &[f64], sign: f64, lag: usize| {
            let dst = j.column_mut(col);
            for (x, v) in dst.into_iter().zip(&s[t0 - lag..t0 - lag + rows]) {
                *x = sign * v;
            }
            col += 1;
        };
        if o.na > 0 {
            filter_into(&p.d, &p.c, y, &mut self.ya);
            for k in 1..=o.na {
                put(j, &self.ya, 1.0, k);
            }
        }
        for i in 0..u.len() {
            if o.nb[i] == 0 && o.nf_of(i) == 0 {
                continue;
            }
            mul_into(&p.c, &p.f[i], &mut self.cf);
            filter_into(&p.d, &self.cf, &u[i], &mut self.ub[i]);
            if o.nf_of(i) > 0 {
                filter_into(&p.d, &self.cf, &self.w[i], &mut self.wf[i]);
            }
        }
        for i in 0..u.len() {
            for k in 0..o.nb[i] {
                put(j, &self.ub[i], -1.0, o.nk[i] + k);
            }
        }
        if o.nc > 0 {
            filter_into(&[1.0], &p.c, &self.e, &mut self.ec);
            for k in 1..=o.nc {
                put(j, &self.ec, -1.0, k);
            }
        }
        if o.nd > 0 {
            filter_into(&[1.0], &p.c, &self.v, &mut self.vc);
            for k in 1..=o.nd {
                put(j, &self.vc, 1.0, k);
            }
        }
        for i in 0..u.len() {
            for k in 1..=o.nf_of(i) {
                put(j, &self.wf[i], 1.0, k);
            }
        }
        cost
    }

    fn project(&mut self, theta: &mut [f64]) -> bool {
        unpack(self.orders, theta, &mut self.p);
        let mut changed = false;
        let p = &mut self.p;
        for poly in std::iter::once(&mut p.c).chain(std::iter::once(&mut p.d)).chain(p.f.iter_mut()) {
            match reflect_into_unit_circle(poly) {
                Some(c) => changed |= c,
                None => return false,
            }
        }
        if changed {
            theta.copy_from_slice(&pack(self.orders, &self.p));
        }
        true
    }
}

fn high_order(options: &PemOptions, data: &IdData, orders: &Orders) -> usize {
    let largest = [orders.na, orders.nc, orders.nd]
        .into_iter()
        .chain(orders.nb.iter().copied())
        .chain(orders.nf.iter().copied())
        .max()
        .unwrap_or(0);
    options
        .high_order
        .unwrap_or_else(|| (largest + 2).max(30.min(data.len() / (10 * (data.n_inputs() + 1)))))
}

fn fit(structure: Structure, options: &PemOptions, data: &IdData, orders: &Orders) -> Result<Estimate> {
    check_data(structure, data, orders)?;
    let label = orders.label(structure);
    let t0 = first_row(orders);
    let d = orders.n_params();
    let n_rows = data.len().saturating_sub(t0);
    if n_rows <= d {
        return Err(Error::ident(
            label,
            format!(
                "{d} parameters need more than {d} rows, but {} samples from row {t0} give {n_rows}; \
                 lower the orders or use more data",
                data.len()
            ),
        ));
    }
    let nh = high_order(options, data, orders);
    let (start, init_note) = pem_init::initial(structure, data, orders, nh).ok_or_else(|| {
        Error::ident(
            label.clone(),
            format!(
                "the linear regressions of the initialisation (high-order ARX of order {nh}) are rank deficient; \
                 use more or richer data, lower the orders, or set PemOptions::high_order lower"
            ),
        )
    })?;
    let theta0 = pack(orders, &start);
    let mut problem = PemProblem::new(data, orders);
    let r = lm::minimise(&mut problem, &theta0, &options.lm);
    if !r.cost.is_finite() {
        return Err(Error::ident(label, "the prediction errors of the initial model are not finite; check the data scaling"));
    }
    let v = r.cost;
    unpack(orders, &r.theta, &mut problem.p);
    let p = problem.p.clone();
    let uses = |s: bool, poly: Vec<f64>| if s { poly } else { vec![1.0] };
    let parts = PolyParts {
        structure,
        a: uses(structure.uses_a(), p.a),
        b: p.b,
        c: uses(structure.uses_c(), p.c),
        d: uses(structure.uses_d(), p.d),
        f: if structure.uses_f() { p.f } else { vec![vec![1.0]; data.n_inputs()] },
        nk: orders.nk.clone(),
        sample_time_secs: data.sample_time_secs,
        input_names: data.input_names.clone(),
        output_name: data.output_name.clone(),
        noise_variance: v,
    };
    let model = PolyModel::new(parts)?;
    let mut notes = vec![
        init_note,
        format!("rows {t0}..{} (0-based, {n_rows} rows); zero pre-sample filter states, d = {d}", data.len()),
        format!("Levenberg-Marquardt stopped: {}", r.reason),
        format!("cost history (accepted steps): {:?}", r.history),
    ];
    let (covariance, std_devs) = match lsq::solve(r.j, r.e, n_rows) {
        Ok(sol) => {
            let cov = sol.covariance(v);
            let sd = (0..d).map(|k| cov[(k, k)].max(0.0).sqrt()).collect();
            notes.push("covariance V (J^T J)^-1 at the optimum, from the QR factor of J".into());
            (Some(cov), Some(sd))
        }
        Err(_) => {
            notes.push("J is rank deficient at the optimum (over-parameterised?); no covariance".into());
            (None, None)
        }
    };
    let ratio = d as f64 / n_rows as f64;
    Ok(Estimate {
        model,
        orders: orders.clone(),
        loss_v: v,
        fpe: v * (1.0 + ratio) / (1.0 - ratio),
        first_row: t0,
        n_rows,
        n_params: d,
        covariance,
        std_devs,
        method: MethodInfo {
            name: "prediction-error method, Levenberg-Marquardt".into(),
            iterations: r.iterations,
            converged: r.converged,
            final_cost: v,
            notes,
        },
    })
}

/// The accepted-step cost history a PEM estimate records in its notes.
pub fn cost_history(e: &Estimate) -> Option<Vec<f64>> {
    let line = e.method.notes.iter().find_map(|n| n.strip_prefix("cost history (accepted steps): "))?;
    line.trim_matches(|c| c == '[' || c == ']')
        .split(", ")
        .map(|s| s.parse().ok())
        .collect()
}
