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
//! from the column-pivoted QR factor of J.

use nalgebra::{DMatrix, DVector};

use super::arx::{check_data, Arx, Fir};
use super::data::IdData;
use super::estimate::{Estimate, Estimator, MethodInfo};
use super::lm::{self, LmOptions, LsProblem};
use super::lsq;
use super::model::{PolyModel, PolyParts};
use super::pem_init::{self, Polys};
use super::scores;
use super::stability::reflect_into_unit_circle;
use super::structure::{Orders, Structure};
use crate::error::{Error, Result};
use crate::linsys::{mean_square, poly, BfFilter};

/// Options of the PEM search.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PemOptions {
    /// Stopping rules and damping of the minimiser.
    pub lm: LmOptions,
    /// Order of the high-order ARX/AR models of the initialisation; `None`:
    /// `max(largest order + 2, min(20, N / (10 (m + 1))))` for m inputs.
    pub high_order: Option<usize>,
}

/// PEM estimator of one structure. ARX and FIR are delegated to least squares (their
/// prediction error is linear in the parameters, so PEM's optimum is the LS solution).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pem {
    /// The structure estimated (ARX and FIR go to least squares).
    pub structure: Structure,
    /// Search options.
    pub options: PemOptions,
}

impl Pem {
    /// PEM of `structure` with default options.
    pub fn new(structure: Structure) -> Self {
        Self {
            structure,
            options: PemOptions::default(),
        }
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
        b: (0..m)
            .map(|i| vec![0.0; orders.nk[i] + orders.nb[i]])
            .collect(),
        c: monic(orders.nc),
        d: monic(orders.nd),
        f: (0..m).map(|i| monic(orders.nf_of(i))).collect(),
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
        for (((b, f), ui), w) in self.p.b.iter().zip(&self.p.f).zip(u).zip(&mut self.w) {
            BfFilter::filter_into(b, f, ui, w);
        }
        // v = A y - sum_i w_i, subtracted input by input.
        BfFilter::filter_into(&self.p.a, &[1.0], y, &mut self.v);
        for w in &self.w {
            for (v, w) in self.v.iter_mut().zip(w) {
                *v -= w;
            }
        }
        BfFilter::filter_into(&self.p.d, &self.p.c, &self.v, &mut self.e);
        let v = mean_square(&self.e[self.t0..]);
        if v.is_finite() {
            v
        } else {
            f64::INFINITY
        }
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

    fn residuals_and_jacobian(
        &mut self,
        theta: &[f64],
        e: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> f64 {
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
            BfFilter::filter_into(&p.d, &p.c, y, &mut self.ya);
            for k in 1..=o.na {
                put(j, &self.ya, 1.0, k);
            }
        }
        for (i, ui) in u.iter().enumerate() {
            if o.nb[i] == 0 && o.nf_of(i) == 0 {
                continue;
            }
            poly::mul_into(&p.c, &p.f[i], &mut self.cf);
            BfFilter::filter_into(&p.d, &self.cf, ui, &mut self.ub[i]);
            if o.nf_of(i) > 0 {
                BfFilter::filter_into(&p.d, &self.cf, &self.w[i], &mut self.wf[i]);
            }
        }
        for i in 0..u.len() {
            for k in 0..o.nb[i] {
                put(j, &self.ub[i], -1.0, o.nk[i] + k);
            }
        }
        if o.nc > 0 {
            BfFilter::filter_into(&[1.0], &p.c, &self.e, &mut self.ec);
            for k in 1..=o.nc {
                put(j, &self.ec, -1.0, k);
            }
        }
        if o.nd > 0 {
            BfFilter::filter_into(&[1.0], &p.c, &self.v, &mut self.vc);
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
        for poly in std::iter::once(&mut p.c)
            .chain(std::iter::once(&mut p.d))
            .chain(p.f.iter_mut())
        {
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
        .unwrap_or_else(|| (largest + 2).max(20.min(data.len() / (10 * (data.n_inputs() + 1)))))
}

/// The model of the polynomials `p` found for `structure`, the ones it does not use set to 1.
fn model_of(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    p: Polys,
    v: f64,
) -> Result<PolyModel> {
    let uses = |s: bool, poly: Vec<f64>| if s { poly } else { vec![1.0] };
    let parts = PolyParts {
        structure,
        a: uses(structure.uses_a(), p.a),
        b: p.b,
        c: uses(structure.uses_c(), p.c),
        d: uses(structure.uses_d(), p.d),
        f: if structure.uses_f() {
            p.f
        } else {
            vec![vec![1.0]; data.n_inputs()]
        },
        nk: orders.nk.clone(),
        sample_time_secs: data.sample_time_secs,
        input_names: data.input_names.clone(),
        output_name: data.output_name.clone(),
        noise_variance: v,
    };
    PolyModel::new(parts)
}

/// Parameter covariance `V (J^T J)^-1` and standard deviations at the optimum, from the
/// Jacobian `j` and errors `e` over `n_rows` rows and `d` parameters; `None` when J is rank deficient. Notes
/// which it was.
fn covariance_at_optimum(
    j: DMatrix<f64>,
    e: DVector<f64>,
    n_rows: usize,
    d: usize,
    v: f64,
    notes: &mut Vec<String>,
) -> (Option<DMatrix<f64>>, Option<Vec<f64>>) {
    match lsq::solve_pivoted(j, e, n_rows) {
        Ok(sol) => {
            let cov = sol.covariance(v);
            let sd = (0..d).map(|k| cov[(k, k)].max(0.0).sqrt()).collect();
            notes.push(
                "covariance V (J^T J)^-1 at the optimum, from the column-pivoted QR factor of J"
                    .into(),
            );
            (Some(cov), Some(sd))
        }
        Err(_) => {
            notes.push(
                "J is rank deficient at the optimum (over-parameterised?); no covariance".into(),
            );
            (None, None)
        }
    }
}

fn fit(
    structure: Structure,
    options: &PemOptions,
    data: &IdData,
    orders: &Orders,
) -> Result<Estimate> {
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
        return Err(Error::ident(
            label,
            "the prediction errors of the initial model are not finite; check the data scaling",
        ));
    }
    let v = r.cost;
    unpack(orders, &r.theta, &mut problem.p);
    let model = model_of(structure, data, orders, problem.p.clone(), v)?;
    let mut notes = vec![
        init_note,
        format!(
            "rows {t0}..{} (0-based, {n_rows} rows); zero pre-sample filter states, d = {d}",
            data.len()
        ),
        format!("Levenberg-Marquardt stopped: {}", r.reason),
        format!("cost history (accepted steps): {:?}", r.history),
    ];
    let (covariance, std_devs) = covariance_at_optimum(r.j, r.e, n_rows, d, v, &mut notes);
    Ok(Estimate {
        model,
        orders: orders.clone(),
        loss_v: v,
        fpe: scores::fpe(v, n_rows, d),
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
    let line = e
        .method
        .notes
        .iter()
        .find_map(|n| n.strip_prefix("cost history (accepted steps): "))?;
    line.trim_matches(|c| c == '[' || c == ']')
        .split(", ")
        .map(|s| s.parse().ok())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ident::arx::tests::{dryer, white};
    use crate::ident::model::Initial;
    use crate::ident::scores::{score, Horizon};
    use crate::ident::stability::is_stable;

    /// Data `y = sum B_i/(A F_i) u_i + C/(A D) e` from rest with white inputs and noise.
    fn simulate(parts: PolyParts, n: usize, noise: f64, seed: u64) -> (IdData, PolyModel) {
        let m = PolyModel::new(parts).unwrap();
        let u: Vec<Vec<f64>> = (0..m.n_inputs())
            .map(|i| white(n, seed + 10 + i as u64))
            .collect();
        let e: Vec<f64> = white(n, seed).iter().map(|x| noise * x).collect();
        let mut y = if u.is_empty() {
            vec![0.0; n]
        } else {
            m.simulate(&u, Initial::Zero).unwrap()
        };
        for (yt, v) in y
            .iter_mut()
            .zip(BfFilter::filter(m.c(), &poly::mul(m.a(), m.d()), &e))
        {
            *yt += v;
        }
        let inputs = u
            .into_iter()
            .enumerate()
            .map(|(i, x)| (format!("u{}", i + 1), x))
            .collect();
        (IdData::new("y", y, inputs, 0.01), m)
    }

    fn parts(structure: Structure, a: Vec<f64>, b: Vec<Vec<f64>>, nk: Vec<usize>) -> PolyParts {
        PolyParts {
            structure,
            ..PolyParts::arx(a, b, nk, 0.01)
        }
    }

    fn truth(m: &PolyModel) -> Vec<f64> {
        let p = Polys {
            a: m.a().to_vec(),
            b: m.b().to_vec(),
            c: m.c().to_vec(),
            d: m.d().to_vec(),
            f: m.f().to_vec(),
        };
        let mut orders = m.orders();
        if !m.structure().uses_f() {
            orders.nf.clear();
        }
        let mut theta = pack(&orders, &p);
        if !m.structure().uses_f() {
            theta.truncate(orders.n_params());
        }
        theta
    }

    /// Every parameter within `k` reported standard deviations of the truth; returns the
    /// largest |error| / sd.
    fn within(e: &Estimate, truth: &[f64], k: f64) -> f64 {
        let sd = e.std_devs.clone().unwrap();
        let p = e.parameters();
        assert_eq!((p.len(), sd.len()), (truth.len(), truth.len()));
        let mut worst: f64 = 0.0;
        for (j, ((p, t), s)) in p.iter().zip(truth).zip(&sd).enumerate() {
            let z = (p - t).abs() / s;
            assert!(
                *s > 0.0 && z < k,
                "{}: parameter {j}: {p} vs {t} (sd {s}, {z:.2} sd)",
                e.label()
            );
            worst = worst.max(z);
        }
        worst
    }

    fn armax_system() -> (IdData, PolyModel) {
        let a = poly::mul(&[1.0, -1.2, 0.52], &[1.0, -0.3, 0.2]);
        let b = vec![
            vec![0.0, 1.0, 0.5, -0.3, 0.1],
            vec![0.0, 0.0, 0.5, -0.4, 0.3, 0.2],
            vec![0.0, -0.8, 0.3, 0.2, -0.1],
        ];
        let mut p = parts(Structure::Armax, a, b, vec![1, 2, 1]);
        p.c = poly::mul(&[1.0, 0.5, 0.3], &[1.0, -0.4, 0.2]);
        simulate(p, 4000, 0.5, 7)
    }

    fn armax_orders() -> Orders {
        Orders {
            nc: 4,
            ..Orders::arx(4, &[4, 4, 4], &[1, 2, 1])
        }
    }

    #[test]
    fn armax_444_three_inputs_is_recovered_and_arx_is_biased() {
        let (data, m) = armax_system();
        let orders = armax_orders();
        let t = std::time::Instant::now();
        let e = Pem::new(Structure::Armax).estimate(&data, &orders).unwrap();
        let ms = t.elapsed().as_secs_f64() * 1e3;
        println!(
            "ARMAX(4,4,4) 3 inputs N=4000: {ms:.1} ms, {} iterations, {:?}",
            e.method.iterations, e.method.notes
        );
        assert!(e.method.converged, "{:?}", e.method.notes);
        let worst = within(&e, &truth(&m), 3.5);
        println!("ARMAX worst |error|/sd = {worst:.2}");
        assert!(is_stable(e.model.c()));
        assert!((e.loss_v - 0.25).abs() < 0.03, "V = {}", e.loss_v);
        // Least squares on the same data is biased by the coloured equation error.
        let arx = Arx::default()
            .estimate(&data, &Orders::arx(4, &[4, 4, 4], &[1, 2, 1]))
            .unwrap();
        let tr = truth(&m);
        let sd = arx.std_devs.clone().unwrap();
        let z = arx
            .parameters()
            .iter()
            .zip(&tr)
            .zip(&sd)
            .map(|((p, t), s)| (p - t).abs() / s)
            .fold(0.0, f64::max);
        println!("ARX worst |error|/sd = {z:.1}");
        assert!(
            z > 6.0,
            "ARX should be biased on ARMAX data: worst {z:.2} sd"
        );
    }

    #[test]
    fn cost_never_increases_and_estimates_are_reproducible() {
        let (data, _) = armax_system();
        let orders = armax_orders();
        // A poor start (low-order initialisation) makes the search take several steps.
        let pem = Pem {
            structure: Structure::Armax,
            options: PemOptions {
                high_order: Some(5),
                ..PemOptions::default()
            },
        };
        let e = pem.estimate(&data, &orders).unwrap();
        let h = cost_history(&e).unwrap();
        assert_eq!(h.len(), e.method.iterations + 1, "{h:?}");
        assert!(h.len() >= 3, "{h:?}");
        assert!(h.windows(2).all(|w| w[1] < w[0]), "{h:?}");
        assert_eq!(h.last().copied(), Some(e.method.final_cost));
        let again = pem.estimate(&data, &orders).unwrap();
        assert_eq!(e, again);
        assert_eq!(
            e.parameters()
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>(),
            again
                .parameters()
                .iter()
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        );
    }

    #[test]
    fn oe_two_inputs_is_recovered() {
        let mut p = parts(
            Structure::Oe,
            vec![1.0],
            vec![vec![0.0, 1.0, 0.5], vec![0.0, 0.0, 0.8]],
            vec![1, 2],
        );
        p.f = vec![vec![1.0, -1.2, 0.5], vec![1.0, -0.6]];
        let (data, m) = simulate(p, 4000, 0.3, 21);
        let orders = Orders {
            nf: vec![2, 1],
            ..Orders::fir(&[2, 1], &[1, 2])
        };
        let e = Pem::new(Structure::Oe).estimate(&data, &orders).unwrap();
        println!(
            "OE: {} iterations, {:?}",
            e.method.iterations, e.method.notes
        );
        within(&e, &truth(&m), 3.5);
        assert!(e.model.f().iter().all(|f| is_stable(f)));
    }

    #[test]
    fn bj_is_recovered() {
        let mut p = parts(Structure::Bj, vec![1.0], vec![vec![0.0, 1.0, 0.5]], vec![1]);
        p.f = vec![vec![1.0, -1.3, 0.6]];
        p.c = vec![1.0, 0.5];
        p.d = vec![1.0, -0.8];
        let (data, m) = simulate(p, 6000, 0.3, 31);
        let orders = Orders {
            nc: 1,
            nd: 1,
            nf: vec![2],
            ..Orders::fir(&[2], &[1])
        };
        let e = Pem::new(Structure::Bj).estimate(&data, &orders).unwrap();
        println!(
            "BJ: {} iterations, {:?}",
            e.method.iterations, e.method.notes
        );
        within(&e, &truth(&m), 3.5);
    }

    #[test]
    fn ararx_and_ararmax_are_recovered() {
        let mut p = parts(
            Structure::Ararx,
            vec![1.0, -1.3, 0.6],
            vec![vec![0.0, 1.0, 0.4]],
            vec![1],
        );
        p.d = vec![1.0, -0.7];
        let (data, m) = simulate(p.clone(), 5000, 0.3, 41);
        let orders = Orders {
            nd: 1,
            ..Orders::arx(2, &[2], &[1])
        };
        let e = Pem::new(Structure::Ararx).estimate(&data, &orders).unwrap();
        println!(
            "ARARX: {} iterations, {:?}",
            e.method.iterations, e.method.notes
        );
        within(&e, &truth(&m), 3.5);

        p.structure = Structure::Ararmax;
        p.c = vec![1.0, 0.5];
        let (data, m) = simulate(p, 5000, 0.3, 51);
        let orders = Orders {
            nc: 1,
            nd: 1,
            ..Orders::arx(2, &[2], &[1])
        };
        let e = Pem::new(Structure::Ararmax)
            .estimate(&data, &orders)
            .unwrap();
        println!(
            "ARARMAX: {} iterations, {:?}",
            e.method.iterations, e.method.notes
        );
        within(&e, &truth(&m), 3.5);
    }

    /// A non-minimum-phase C (root -2) has the same spectrum as its reflection (root -0.5)
    /// scaled by 4: PEM keeps C stable and finds the reflected spectral factor.
    #[test]
    fn unstable_noise_zeros_are_reflected() {
        let mut p = parts(
            Structure::Armax,
            vec![1.0, -0.7],
            vec![vec![0.0, 1.0]],
            vec![1],
        );
        p.c = vec![1.0, 2.0];
        let (data, _) = simulate(p, 4000, 0.2, 71);
        let orders = Orders {
            nc: 1,
            ..Orders::arx(1, &[1], &[1])
        };
        let e = Pem::new(Structure::Armax).estimate(&data, &orders).unwrap();
        assert!(is_stable(e.model.c()), "{:?}", e.model.c());
        within(&e, &[-0.7, 1.0, 0.5], 3.5);
        assert!(
            (e.loss_v / (4.0 * 0.04) - 1.0).abs() < 0.1,
            "V = {}",
            e.loss_v
        );
    }

    #[test]
    fn arma_time_series_is_recovered() {
        let mut p = parts(Structure::Arma, vec![1.0, -1.5, 0.7], vec![], vec![]);
        p.c = vec![1.0, 0.6];
        let (data, m) = simulate(p, 4000, 1.0, 61);
        let orders = Orders {
            na: 2,
            nc: 1,
            ..Orders::default()
        };
        let e = Pem::new(Structure::Arma).estimate(&data, &orders).unwrap();
        within(&e, &truth(&m), 3.5);
    }

    /// The analytic Jacobian against central differences of the prediction errors.
    #[test]
    fn jacobian_matches_finite_differences() {
        let cases = [
            (
                Structure::Armax,
                Orders {
                    nc: 2,
                    ..Orders::arx(2, &[2, 1], &[1, 2])
                },
            ),
            (
                Structure::Oe,
                Orders {
                    nf: vec![2, 1],
                    ..Orders::fir(&[2, 1], &[1, 0])
                },
            ),
            (
                Structure::Bj,
                Orders {
                    nc: 2,
                    nd: 1,
                    nf: vec![2, 1],
                    ..Orders::fir(&[2, 2], &[1, 3])
                },
            ),
            (
                Structure::Ararmax,
                Orders {
                    nc: 1,
                    nd: 2,
                    ..Orders::arx(2, &[2, 1], &[1, 1])
                },
            ),
        ];
        let n = 300;
        let data = IdData::new(
            "y",
            white(n, 90),
            vec![("u1".into(), white(n, 91)), ("u2".into(), white(n, 92))],
            1.0,
        );
        for (s, orders) in cases {
            let d = orders.n_params();
            // A stable point: small alternating coefficients.
            let theta: Vec<f64> = (0..d)
                .map(|k| 0.3 * (-1.0f64).powi(k as i32) / (1.0 + k as f64 * 0.2))
                .collect();
            let mut pr = PemProblem::new(&data, &orders);
            let rows = pr.n_rows();
            let mut e = DVector::zeros(rows);
            let mut j = DMatrix::zeros(rows, d);
            pr.residuals_and_jacobian(&theta, &mut e, &mut j);
            for k in 0..d {
                let h = 1e-6;
                let mut tp = theta.clone();
                tp[k] += h;
                pr.cost(&tp);
                let ep = pr.e[pr.t0..].to_vec();
                tp[k] -= 2.0 * h;
                pr.cost(&tp);
                let em = pr.e[pr.t0..].to_vec();
                let fd: Vec<f64> = ep
                    .iter()
                    .zip(&em)
                    .map(|(a, b)| (a - b) / (2.0 * h))
                    .collect();
                let col = j.column(k);
                let diff = fd
                    .iter()
                    .zip(col.iter())
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>()
                    .sqrt();
                let norm = col.norm();
                assert!(
                    norm > 0.0 && diff <= 1e-5 * norm,
                    "{s} parameter {k}: |J - J_fd| = {diff:.3e}, |J| = {norm:.3e}"
                );
            }
        }
    }

    #[test]
    fn dryer_armax_is_never_worse_than_arx_in_validation_simulation() {
        let data = dryer();
        let est = data.range(0..300);
        let (my, mu) = (
            crate::linsys::mean(&est.output),
            crate::linsys::mean(&est.inputs[0]),
        );
        let centre = |d: IdData| IdData {
            output: d.output.iter().map(|x| x - my).collect(),
            inputs: vec![d.inputs[0].iter().map(|x| x - mu).collect()],
            ..d
        };
        let ze = centre(est);
        let zv = centre(data.range(799..900));
        let arx = Arx::default()
            .estimate(&ze, &Orders::arx(2, &[2], &[3]))
            .unwrap();
        let arx_fit = score(&arx.model, &zv, Horizon::Simulation)
            .unwrap()
            .fit_percent;
        println!("dryer ARX(2,2,3) validation simulation fit {arx_fit:.3} %");
        for nc in [1, 2] {
            let orders = Orders {
                nc,
                ..Orders::arx(2, &[2], &[3])
            };
            let e = Pem::new(Structure::Armax).estimate(&ze, &orders).unwrap();
            let fit = score(&e.model, &zv, Horizon::Simulation)
                .unwrap()
                .fit_percent;
            println!("dryer ARMAX(2,2,{nc},3) validation simulation fit {fit:.3} % (V = {:.6e}, {} iterations)\n{}", e.loss_v, e.method.iterations, e.model);
            assert!(fit >= arx_fit, "ARMAX nc={nc}: {fit} % < ARX {arx_fit} %");
            assert!(
                e.loss_v <= arx.loss_v * 1.0001,
                "V {} vs ARX {}",
                e.loss_v,
                arx.loss_v
            );
        }
    }

    fn message(r: Result<Estimate>) -> String {
        match r {
            Ok(_) => String::from("no error"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn bad_requests_are_clear_errors_naming_the_candidate() {
        let (data, _) = armax_system();
        let orders = Orders {
            nc: 2,
            ..Orders::arx(2, &[2, 2, 2], &[1, 2, 1])
        };
        let label = "ARMAX na=2 nb=[2 2 2] nc=2 nk=[1 2 1]";
        let pem = Pem::new(Structure::Armax);
        let m = message(pem.estimate(&data.range(0..12), &orders));
        assert!(m.contains(label) && m.contains("more than 10 rows"), "{m}");
        let mut c = data.clone();
        c.inputs[2] = vec![1.0; c.len()];
        let m = message(pem.estimate(&c, &orders));
        assert!(m.contains(label) && m.contains("`u3` is constant"), "{m}");
        let mut n = data.clone();
        n.output[33] = f64::NAN;
        let m = message(pem.estimate(&n, &orders));
        assert!(m.contains(label) && m.contains("sample 33"), "{m}");
        let m = message(Pem::new(Structure::Oe).estimate(&data, &orders));
        assert!(m.contains("OE") && m.contains("no na polynomial"), "{m}");
        let m = message(pem.estimate(
            &data,
            &Orders {
                nc: 1,
                ..Orders::arx(2, &[2], &[1])
            },
        ));
        assert!(
            m.contains("ARMAX") && m.contains("one entry per input"),
            "{m}"
        );
        // Initialisation that cannot be solved names the candidate too.
        let big = Pem {
            options: PemOptions {
                high_order: Some(30),
                ..PemOptions::default()
            },
            ..pem
        };
        let m = message(big.estimate(&data.range(0..40), &orders));
        assert!(m.contains(label) && m.contains("rank deficient"), "{m}");
    }

    #[test]
    fn arx_and_fir_are_delegated_to_least_squares() {
        let (data, _) = armax_system();
        let orders = Orders::arx(2, &[2, 2, 2], &[1, 2, 1]);
        let p = Pem::new(Structure::Arx).estimate(&data, &orders).unwrap();
        let l = Arx::default().estimate(&data, &orders).unwrap();
        assert_eq!(p, l);
        assert_eq!(Pem::new(Structure::Fir).structure(), Structure::Fir);
    }
}
