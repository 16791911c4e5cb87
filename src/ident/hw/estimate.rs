//! Joint estimation of a Hammerstein-Wiener model by minimising the simulation error
//! `sum_t (y - yhat)^2` over the linear block and both nonlinearities with
//! Levenberg-Marquardt ([`crate::ident::LmOptions`]). The Jacobian is analytic: with
//! `x = sum_i B_i/F_i w_i` and `y = g(x)`,
//! - `dx/db_ik = q^-k w_i / F_i` (one filtering per input, then shifts),
//! - `dx/df_ik = -q^-k v_i / F_i` with `v_i = B_i/F_i w_i`,
//! - `dx/dtheta_fi = B_i/F_i (df_i/dtheta)` (one filtering per parameter),
//! - `dyhat/dtheta = g'(x) dx/dtheta`, plus `dg/dtheta_g` for the output parameters.
//!
//! Gain ambiguity: a nonlinearity with a free gain (piecewise linear, polynomial, network)
//! can trade a factor with B_i. For each input whose own nonlinearity, or the output one,
//! has a free gain, the first coefficient of B_i after its delay is held at its start value
//! (so the linear start fixes the scale). Saturation and dead zone have slope 1 and need no
//! fix. With free-gain nonlinearities on both sides one scale (input of g versus output of
//! f_i) remains; the regularisation below and Marquardt's damping keep it bounded.
//!
//! Regularisation: the cost is `V = (||y - yhat||^2 + rho N var(y) ||theta - theta_0||^2) /
//! (N + d)`, a ridge towards the start scaled to the output energy (default rho = 1e-8, so
//! it only matters in directions the data do not determine).
//!
//! Unstable F_i are reflected into the unit circle (as in PEM); saturation and dead-zone
//! bounds that cross are rejected as trial steps.

use nalgebra::{DMatrix, DVector};
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use serde::Serialize;

use super::model::HwModel;
use super::nonlinearity::Nonlinearity;
use crate::error::{Error, Result};
use crate::ident::data::IdData;
use crate::ident::lm::{self, LmOptions, LsProblem};
use crate::ident::scores::fit_percent;
use crate::ident::stability::reflect_into_unit_circle;
use crate::linsys::BfFilter;

/// Options of [`estimate`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HwOptions {
    /// Levenberg-Marquardt settings (default: at most 200 iterations).
    pub lm: LmOptions,
    /// Ridge weight rho (see the module notes).
    pub regularisation: f64,
    /// Extra starts besides the given one: every parameter multiplied by
    /// `1 + restart_spread * N(0, 1)` from a ChaCha8 stream seeded with `seed`.
    pub restarts: usize,
    /// Relative standard deviation of the restart perturbation (default 0.2).
    pub restart_spread: f64,
    /// Seed of the restart perturbations, so restarts are reproducible.
    pub seed: u64,
    /// Early stopping on the validation record (ignored without one).
    pub early_stopping: Option<EarlyStopping>,
}

/// Check the validation fit every `check_every` LM iterations; stop after `patience` checks
/// without improvement and keep the parameters of the best check. (LM restarts its damping
/// at each check, which costs a few extra trial steps but keeps the minimiser unchanged.)
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EarlyStopping {
    /// LM iterations between validation checks (0 is treated as 1).
    pub check_every: usize,
    /// Checks without a better validation fit before stopping (0 is treated as 1).
    pub patience: usize,
}

impl Default for HwOptions {
    fn default() -> Self {
        Self {
            lm: LmOptions {
                max_iterations: 200,
                ..LmOptions::default()
            },
            regularisation: 1e-8,
            restarts: 0,
            restart_spread: 0.2,
            seed: 1,
            early_stopping: None,
        }
    }
}

/// One start of the search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct StartSummary {
    /// LM iterations of this start (0 when the perturbed start was not admissible).
    pub iterations: usize,
    /// Regularised cost V at the end of this start (infinite when not admissible).
    pub final_cost: f64,
    /// Simulation fit% on the estimation data after this start (NaN when not admissible).
    pub fit_percent: f64,
    /// Fit on the validation record, when one was given.
    pub validation_fit_percent: Option<f64>,
    /// Why this start stopped (converged, iteration limit, early stop, not admissible).
    pub reason: String,
}

/// What [`estimate`] did. The chosen start is the one with the best validation fit when a
/// validation record is given, else the lowest cost.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HwReport {
    /// The estimated model (of the chosen start).
    pub model: HwModel,
    /// LM iterations of the chosen start (up to its best check under early stopping).
    pub iterations: usize,
    /// Whether the chosen start met LM's stopping rule.
    pub converged: bool,
    /// Why the chosen start stopped.
    pub reason: String,
    /// Cost at the start and after every accepted step of the chosen start.
    pub cost_history: Vec<f64>,
    /// Simulation fit% of the start model on the estimation data.
    pub fit_before: f64,
    /// Simulation fit% of the estimate on the estimation data.
    pub fit_after: f64,
    /// Simulation fit% of the start model on the validation record, when one was given.
    pub validation_fit_before: Option<f64>,
    /// Simulation fit% of the estimate on the validation record, when one was given.
    pub validation_fit_after: Option<f64>,
    /// Summary of every start, the given one first.
    pub starts: Vec<StartSummary>,
    /// Which start was chosen (0 = the given model).
    pub chosen_start: usize,
    /// Parameters held fixed for the gain normalisation, e.g. `b1[1]`.
    pub fixed: Vec<String>,
}

/// Where each block's parameters sit in theta.
struct Layout {
    /// Free indices into B_i.
    b_idx: Vec<Vec<usize>>,
    nf: Vec<usize>,
    n_in: Vec<usize>,
    n_out: usize,
    fixed: Vec<String>,
}

impl Layout {
    fn of(m: &HwModel) -> Self {
        let free_out = m.output_nl.has_free_gain();
        let mut fixed = Vec::new();
        let b_idx = (0..m.n_inputs())
            .map(|i| {
                let first = m.nk[i];
                let skip = m.input_nl[i].has_free_gain() || free_out;
                if skip {
                    fixed.push(format!("b{}[{first}]", i + 1));
                }
                (first + usize::from(skip)..m.b[i].len()).collect()
            })
            .collect();
        Self {
            b_idx,
            nf: m.f.iter().map(|f| f.len() - 1).collect(),
            n_in: m.input_nl.iter().map(Nonlinearity::n_params).collect(),
            n_out: m.output_nl.n_params(),
            fixed,
        }
    }

    fn len(&self) -> usize {
        self.b_idx.iter().map(Vec::len).sum::<usize>()
            + self.nf.iter().sum::<usize>()
            + self.n_in.iter().sum::<usize>()
            + self.n_out
    }

    fn pack(&self, m: &HwModel) -> Vec<f64> {
        let mut p = Vec::with_capacity(self.len());
        for i in 0..m.n_inputs() {
            p.extend(self.b_idx[i].iter().map(|k| m.b[i][*k]));
            p.extend_from_slice(&m.f[i][1..]);
            p.extend(m.input_nl[i].params());
        }
        p.extend(m.output_nl.params());
        p
    }

    fn unpack(&self, theta: &[f64], m: &mut HwModel) {
        let mut at = 0;
        for i in 0..m.n_inputs() {
            for k in &self.b_idx[i] {
                m.b[i][*k] = theta[at];
                at += 1;
            }
            m.f[i][1..].copy_from_slice(&theta[at..at + self.nf[i]]);
            at += self.nf[i];
            // Lengths come from this layout, so the set cannot be refused.
            m.input_nl[i].set_params(&theta[at..at + self.n_in[i]]);
            at += self.n_in[i];
        }
        m.output_nl.set_params(&theta[at..at + self.n_out]);
    }
}

pub(crate) struct HwProblem<'a> {
    model: HwModel,
    layout: Layout,
    y: &'a [f64],
    u: &'a [Vec<f64>],
    theta0: Vec<f64>,
    /// `sqrt(rho N var(y))`, the weight of the ridge rows.
    ridge: f64,
}

impl<'a> HwProblem<'a> {
    pub(crate) fn new(start: &HwModel, data: &'a IdData, regularisation: f64) -> Self {
        let layout = Layout::of(start);
        let theta0 = layout.pack(start);
        let n = data.output.len() as f64;
        let mean = crate::linsys::mean(&data.output);
        let var = data.output.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n.max(1.0);
        Self {
            model: start.clone(),
            layout,
            y: &data.output,
            u: &data.inputs,
            theta0,
            ridge: (regularisation.max(0.0) * n * var).sqrt(),
        }
    }

    /// The start's parameter vector.
    #[cfg(test)]
    pub(crate) fn start_theta(&self) -> Vec<f64> {
        self.theta0.clone()
    }

    fn at(&mut self, theta: &[f64]) -> &HwModel {
        self.layout.unpack(theta, &mut self.model);
        &self.model
    }

    fn ridge_cost(&self, theta: &[f64]) -> f64 {
        self.ridge.powi(2)
            * theta
                .iter()
                .zip(&self.theta0)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
    }
}

/// Writes `sig` delayed by `k` samples (zeros before the record), scaled by `-gp`, into
/// column `col` of `j`.
fn put_shifted(j: &mut DMatrix<f64>, col: usize, sig: &[f64], k: usize, gp: &[f64], sign: f64) {
    for t in 0..sig.len() {
        j[(t, col)] = if t >= k {
            -sign * gp[t] * sig[t - k]
        } else {
            0.0
        };
    }
}

impl LsProblem for HwProblem<'_> {
    fn n_params(&self) -> usize {
        self.layout.len()
    }

    fn n_rows(&self) -> usize {
        self.y.len() + self.layout.len()
    }

    fn cost(&mut self, theta: &[f64]) -> f64 {
        let (y, u) = (self.y, self.u);
        let Ok(yhat) = self.at(theta).simulate(u) else {
            return f64::INFINITY;
        };
        let sse: f64 = y.iter().zip(&yhat).map(|(a, b)| (a - b).powi(2)).sum();
        let c = (sse + self.ridge_cost(theta)) / self.n_rows() as f64;
        if c.is_finite() {
            c
        } else {
            f64::INFINITY
        }
    }

    fn residuals_and_jacobian(
        &mut self,
        theta: &[f64],
        e: &mut DVector<f64>,
        j: &mut DMatrix<f64>,
    ) -> f64 {
        let (y, u) = (self.y, self.u);
        let n = y.len();
        let model = self.at(theta).clone();
        let Ok(tr) = model.trace(u) else {
            return f64::INFINITY;
        };
        let gp: Vec<f64> =
            tr.x.iter()
                .map(|x| model.output_nl.eval_with_slope(*x).1)
                .collect();
        j.fill(0.0);
        let mut col = 0;
        for (i, ui) in u.iter().enumerate().take(model.n_inputs()) {
            let wf = BfFilter::filter(&[1.0], &model.f[i], &tr.w[i]);
            for k in &self.layout.b_idx[i] {
                put_shifted(j, col, &wf, *k, &gp, 1.0);
                col += 1;
            }
            let vf = BfFilter::filter(&[1.0], &model.f[i], &tr.v[i]);
            for k in 1..=self.layout.nf[i] {
                put_shifted(j, col, &vf, k, &gp, -1.0);
                col += 1;
            }
            let np = self.layout.n_in[i];
            if np > 0 {
                let mut grads = vec![vec![0.0; n]; np];
                let mut g = vec![0.0; np];
                for t in 0..n {
                    model.input_nl[i].param_gradient(ui[t], &mut g);
                    for p in 0..np {
                        grads[p][t] = g[p];
                    }
                }
                for s in &grads {
                    let sx = BfFilter::filter(&model.b[i], &model.f[i], s);
                    put_shifted(j, col, &sx, 0, &gp, 1.0);
                    col += 1;
                }
            }
        }
        let mut g = vec![0.0; self.layout.n_out];
        for t in 0..n {
            model.output_nl.param_gradient(tr.x[t], &mut g);
            for (p, gv) in g.iter().enumerate() {
                j[(t, col + p)] = -gv;
            }
        }
        for t in 0..n {
            e[t] = y[t] - tr.y[t];
        }
        for k in 0..theta.len() {
            e[n + k] = self.ridge * (theta[k] - self.theta0[k]);
            j[(n + k, k)] = self.ridge;
        }
        let c = e.norm_squared() / self.n_rows() as f64;
        if c.is_finite() && j.iter().all(|x| x.is_finite()) {
            c
        } else {
            f64::INFINITY
        }
    }

    fn project(&mut self, theta: &mut [f64]) -> bool {
        let mut m = self.model.clone();
        self.layout.unpack(theta, &mut m);
        for f in &mut m.f {
            if reflect_into_unit_circle(f).is_none() {
                return false;
            }
        }
        if m.check().is_err() {
            return false;
        }
        theta.copy_from_slice(&self.layout.pack(&m));
        true
    }
}

fn checked_data(m: &HwModel, d: &IdData, what: &str) -> Result<()> {
    let n = d.output.len();
    if d.inputs.len() != m.n_inputs() || d.inputs.iter().any(|u| u.len() != n) {
        return Err(Error::ident(
            m.label(),
            format!(
                "{what} data must have {} inputs as long as the output ({n} samples)",
                m.n_inputs()
            ),
        ));
    }
    if n < 2 * Layout::of(m).len() + 10
        || d.output
            .iter()
            .chain(d.inputs.iter().flatten())
            .any(|x| !x.is_finite())
    {
        return Err(Error::ident(m.label(), format!("{what} data must be finite and much longer than the parameter count, got {n} samples")));
    }
    Ok(())
}

/// One LM run, possibly cut into checked chunks by early stopping.
struct Run {
    theta: Vec<f64>,
    cost: f64,
    iterations: usize,
    converged: bool,
    reason: String,
    history: Vec<f64>,
}

/// One LM run from `theta`, with early stopping on `validation` when the options ask for it.
fn run(
    problem: &mut HwProblem<'_>,
    start: &HwModel,
    theta: &[f64],
    options: &HwOptions,
    validation: Option<&IdData>,
) -> Result<Run> {
    let (Some(es), Some(val)) = (options.early_stopping, validation) else {
        let r = lm::minimise(problem, theta, &options.lm);
        return Ok(Run {
            theta: r.theta,
            cost: r.cost,
            iterations: r.iterations,
            converged: r.converged,
            reason: r.reason,
            history: r.history,
        });
    };
    run_with_early_stopping(problem, start, theta, options, es, val)
}

/// LM in chunks of `es.check_every` iterations, keeping the parameters of the best
/// validation fit and stopping after `es.patience` checks without improvement.
fn run_with_early_stopping(
    problem: &mut HwProblem<'_>,
    start: &HwModel,
    theta: &[f64],
    options: &HwOptions,
    es: EarlyStopping,
    val: &IdData,
) -> Result<Run> {
    let score = |p: &HwProblem<'_>, th: &[f64]| -> Result<f64> {
        let mut m = start.clone();
        p.layout.unpack(th, &mut m);
        fit_of(&m, val)
    };
    let mut best_fit = score(problem, theta)?;
    let mut best = Run {
        theta: theta.to_vec(),
        cost: problem.cost(theta),
        iterations: 0,
        converged: false,
        reason: String::new(),
        history: Vec::new(),
    };
    best.history.push(best.cost);
    let (mut current, mut history, mut iterations, mut bad) =
        (theta.to_vec(), best.history.clone(), 0, 0);
    let reason = loop {
        let chunk = es
            .check_every
            .max(1)
            .min(options.lm.max_iterations.saturating_sub(iterations));
        if chunk == 0 {
            break format!("maximum iterations ({}) reached", options.lm.max_iterations);
        }
        let r = lm::minimise(
            problem,
            &current,
            &LmOptions {
                max_iterations: chunk,
                ..options.lm
            },
        );
        iterations += r.iterations;
        history.extend_from_slice(&r.history[1..]);
        current = r.theta;
        let fit = score(problem, &current)?;
        if fit > best_fit {
            best_fit = fit;
            bad = 0;
            best = Run {
                theta: current.clone(),
                cost: r.cost,
                iterations,
                converged: false,
                reason: String::new(),
                history: history.clone(),
            };
        } else {
            bad += 1;
        }
        if r.converged {
            best.converged = true;
            break r.reason;
        }
        if bad >= es.patience.max(1) {
            break format!("early stop: validation fit not improved in {bad} checks of {} iterations; kept the best check", es.check_every);
        }
        if r.iterations < chunk {
            break r.reason;
        }
    };
    best.reason = reason;
    Ok(best)
}

fn fit_of(m: &HwModel, d: &IdData) -> Result<f64> {
    Ok(fit_percent(&d.output, &m.simulate(&d.inputs)?))
}

/// Estimates all parameters of `start` (its structure, nonlinearity types and linear orders
/// are kept) on `data`, scoring starts on `validation` when given.
pub fn estimate(
    start: &HwModel,
    data: &IdData,
    validation: Option<&IdData>,
    options: &HwOptions,
) -> Result<HwReport> {
    start.check()?;
    checked_data(start, data, "estimation")?;
    if let Some(v) = validation {
        checked_data(start, v, "validation")?;
    }
    let fit_before = fit_of(start, data)?;
    let validation_fit_before = validation.map(|v| fit_of(start, v)).transpose()?;
    let mut problem = HwProblem::new(start, data, options.regularisation);
    let theta0 = problem.theta0.clone();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(options.seed);
    let mut best: Option<(f64, usize, Run, HwModel)> = None;
    let mut starts = Vec::new();
    for s in 0..=options.restarts {
        let mut th = theta0.clone();
        if s > 0 {
            for x in &mut th {
                let z: f64 = StandardNormal.sample(&mut rng);
                *x *= 1.0 + options.restart_spread * z;
            }
            if !problem.project(&mut th) {
                starts.push(StartSummary {
                    iterations: 0,
                    final_cost: f64::INFINITY,
                    fit_percent: f64::NAN,
                    validation_fit_percent: None,
                    reason: "perturbed start not admissible".into(),
                });
                continue;
            }
        }
        let r = run(&mut problem, start, &th, options, validation)?;
        let mut m = start.clone();
        problem.layout.unpack(&r.theta, &mut m);
        let fit = fit_of(&m, data)?;
        let vfit = validation.map(|v| fit_of(&m, v)).transpose()?;
        // Higher is better: validation fit, else minus the cost.
        let merit = vfit.unwrap_or(-r.cost);
        starts.push(StartSummary {
            iterations: r.iterations,
            final_cost: r.cost,
            fit_percent: fit,
            validation_fit_percent: vfit,
            reason: r.reason.clone(),
        });
        if merit.is_finite() && best.as_ref().is_none_or(|b| merit > b.0) {
            best = Some((merit, s, r, m));
        }
    }
    let Some((_, chosen_start, r, model)) = best else {
        return Err(Error::ident(
            start.label(),
            "no start gave a finite cost; check that the start model simulates the data stably",
        ));
    };
    Ok(HwReport {
        fit_after: fit_of(&model, data)?,
        validation_fit_after: validation.map(|v| fit_of(&model, v)).transpose()?,
        model,
        iterations: r.iterations,
        converged: r.converged,
        reason: r.reason,
        cost_history: r.history,
        fit_before,
        validation_fit_before,
        starts,
        chosen_start,
        fixed: problem.layout.fixed,
    })
}
