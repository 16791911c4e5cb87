//! ARX and FIR by linear least squares: `A(q) y(t) = sum_i B_i(q) u_i(t) + e(t)` is the linear
//! regression `y(t) = phi(t)^T theta + e(t)` with
//! `phi(t) = [-y(t-1) .. -y(t-na), u_1(t-nk_1) .. u_1(t-nk_1-nb_1+1), u_2(..) ..]`.
//! Only rows where every regressor exists are used (t >= max(na, max_i(nk_i+nb_i-1))), so
//! no pre-sample values are invented; the problem is solved by column-pivoted QR of `Phi`.

use nalgebra::{DMatrix, DVector};

use super::data::IdData;
use super::estimate::{Estimate, Estimator, MethodInfo};
use super::lsq::{self, LsFailure, LsSolution};
use super::model::{PolyModel, PolyParts};
use super::scores;
use super::structure::{Orders, Structure};
use crate::error::{Error, Result};
use crate::linsys::regressor::{self, Column};

/// ARX least squares. `first_row` (0-based) starts the estimation rows later than the first
/// row where every regressor exists, e.g. to compare candidates on common rows.
#[derive(Clone, Copy, Debug, Default)]
pub struct Arx {
    /// First estimation row (0-based); `None`: the largest lag.
    pub first_row: Option<usize>,
}

/// FIR least squares (ARX with na = 0).
#[derive(Clone, Copy, Debug, Default)]
pub struct Fir {
    /// First estimation row (0-based); `None`: the largest lag.
    pub first_row: Option<usize>,
}

impl Estimator for Arx {
    fn structure(&self) -> Structure {
        Structure::Arx
    }
    fn estimate(&self, data: &IdData, orders: &Orders) -> Result<Estimate> {
        fit(Structure::Arx, data, orders, self.first_row)
    }
}

impl Estimator for Fir {
    fn structure(&self) -> Structure {
        Structure::Fir
    }
    fn estimate(&self, data: &IdData, orders: &Orders) -> Result<Estimate> {
        fit(Structure::Fir, data, orders, self.first_row)
    }
}

/// Names of the regressors in column order, e.g. `-y(t-1)`, `u(t-3)`.
pub(crate) fn column_names(data: &IdData, orders: &Orders) -> Vec<String> {
    let mut names: Vec<String> = (1..=orders.na)
        .map(|j| format!("-{}(t-{j})", data.output_name))
        .collect();
    for (i, (nb, nk)) in orders.nb.iter().zip(&orders.nk).enumerate() {
        for j in 0..*nb {
            names.push(format!("{}(t-{})", data.input_names[i], nk + j));
        }
    }
    names
}

/// Refuses data an ARX fit cannot use: empty, unequal lengths, non-finite values, constant
/// used inputs, and orders that do not match the inputs.
pub(crate) fn check_data(structure: Structure, data: &IdData, orders: &Orders) -> Result<()> {
    let label = orders.label(structure);
    let fail = |m: String| Err(Error::ident(label.clone(), m));
    orders.validate(structure, data.n_inputs())?;
    if data.input_names.len() != data.inputs.len() {
        return fail(format!(
            "{} input names for {} input signals; give one name per input",
            data.input_names.len(),
            data.inputs.len()
        ));
    }
    let n = data.len();
    if n == 0 {
        return fail(format!(
            "the data has no samples (empty range?); give a non-empty range of `{}`",
            data.output_name
        ));
    }
    for (name, u) in data.input_names.iter().zip(&data.inputs) {
        if u.len() != n {
            return fail(format!(
                "input `{name}` has {} samples but output `{}` has {n}; give equally long signals",
                u.len(),
                data.output_name
            ));
        }
    }
    let signals = std::iter::once((&data.output_name, &data.output))
        .chain(data.input_names.iter().zip(&data.inputs));
    for (name, v) in signals {
        if let Some(t) = v.iter().position(|x| !x.is_finite()) {
            return fail(format!(
                "`{name}` is not finite at sample {t} ({}); remove or interpolate NaN/inf samples",
                v[t]
            ));
        }
    }
    for ((name, u), nb) in data.input_names.iter().zip(&data.inputs).zip(&orders.nb) {
        let (lo, hi) = u
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(*x), hi.max(*x))
            });
        if *nb > 0 && lo == hi {
            return fail(format!(
                "input `{name}` is constant ({lo}, zero variance) and carries no information; \
                 excite it or drop it (nb = 0)"
            ));
        }
    }
    Ok(())
}

/// The regressor columns `phi(t)` of `orders` in column order (see the module notes).
pub(crate) fn columns<'a>(data: &'a IdData, orders: &Orders) -> Vec<Column<'a>> {
    regressor::columns(&regressor::arx_lags(
        &data.output,
        &data.inputs,
        orders.na,
        &orders.nb,
        &orders.nk,
    ))
}

/// `Phi` and `y` over rows `t0..N`.
pub(crate) fn regression(
    data: &IdData,
    orders: &Orders,
    t0: usize,
) -> (DMatrix<f64>, DVector<f64>) {
    let rows = data.len().saturating_sub(t0);
    (
        regressor::matrix(&columns(data, orders), t0, data.len()),
        DVector::from_iterator(rows, data.output[t0..].iter().copied()),
    )
}

/// First estimation row for `orders`, checked: at least the max lag, and more rows than
/// parameters.
pub(crate) fn rows_for(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    first_row: Option<usize>,
) -> Result<usize> {
    let lag = orders.max_arx_lag();
    let t0 = first_row.unwrap_or(lag);
    let label = orders.label(structure);
    if t0 < lag {
        return Err(Error::ident(
            label,
            format!("first row {t0} is before the largest lag {lag}; start at row {lag} or later"),
        ));
    }
    let n_rows = data.len().saturating_sub(t0);
    let d = orders.n_params();
    if n_rows <= d {
        return Err(Error::ident(
            label,
            format!(
                "{d} parameters need more than {d} regression rows, but {} samples starting at row {t0} give {n_rows}; \
                 lower the orders or use more data",
                data.len()
            ),
        ));
    }
    Ok(t0)
}

/// The ARX/FIR model for a parameter vector in column order.
pub(crate) fn model_from_theta(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    theta: &[f64],
    v: f64,
) -> Result<PolyModel> {
    let mut a = vec![1.0];
    a.extend_from_slice(&theta[..orders.na]);
    let mut at = orders.na;
    let mut b = Vec::with_capacity(orders.n_inputs());
    for (nb, nk) in orders.nb.iter().zip(&orders.nk) {
        let mut bi = vec![0.0; *nk];
        bi.extend_from_slice(&theta[at..at + nb]);
        at += nb;
        b.push(bi);
    }
    let mut parts = PolyParts::arx(a, b, orders.nk.clone(), data.sample_time_secs);
    parts.structure = structure;
    parts.input_names = data.input_names.clone();
    parts.output_name = data.output_name.clone();
    parts.noise_variance = v;
    PolyModel::new(parts)
}

pub(crate) fn rank_error(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    f: LsFailure,
) -> Error {
    let LsFailure::RankDeficient(j) = f;
    let names = column_names(data, orders);
    let col = names
        .get(j)
        .cloned()
        .unwrap_or_else(|| format!("column {j}"));
    Error::ident(
        orders.label(structure),
        format!(
            "regressor `{col}` is numerically a combination of the others (collinear inputs, too little \
             excitation or too high orders); lower the orders or use a richer input"
        ),
    )
}

/// An `Estimate` from a least-squares solution over `n_rows` rows starting at `t0`.
// The plain and the grid fit both pass their own rows, method and notes.
#[allow(clippy::too_many_arguments)]
pub(crate) fn finish(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    sol: &LsSolution,
    t0: usize,
    n_rows: usize,
    method: &str,
    mut notes: Vec<String>,
) -> Result<Estimate> {
    let d = orders.n_params();
    let v = sol.rss / n_rows as f64;
    let fpe = scores::fpe(v, n_rows, d);
    let cov = sol.covariance(v);
    let std_devs = (0..d).map(|j| cov[(j, j)].max(0.0).sqrt()).collect();
    let model = model_from_theta(structure, data, orders, sol.theta.as_slice(), v)?;
    notes.push(format!(
        "rows {t0}..{} (0-based, {n_rows} rows where every regressor exists), d = {d}",
        data.len()
    ));
    notes.push("covariance V (R^T R)^-1 from the R factor; V = RSS / N".into());
    notes.push(format!("min/max |R_jj| = {:.3e}", sol.diag_ratio));
    Ok(Estimate {
        model,
        orders: orders.clone(),
        loss_v: v,
        fpe,
        first_row: t0,
        n_rows,
        n_params: d,
        covariance: Some(cov),
        std_devs: Some(std_devs),
        method: MethodInfo {
            name: method.into(),
            iterations: 0,
            converged: true,
            final_cost: v,
            notes,
        },
    })
}

fn fit(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    first_row: Option<usize>,
) -> Result<Estimate> {
    check_data(structure, data, orders)?;
    let t0 = rows_for(structure, data, orders, first_row)?;
    let (phi, y) = regression(data, orders, t0);
    let n_rows = y.len();
    let sol =
        lsq::solve_pivoted(phi, y, n_rows).map_err(|f| rank_error(structure, data, orders, f))?;
    finish(
        structure,
        data,
        orders,
        &sol,
        t0,
        n_rows,
        "least squares, column-pivoted QR",
        Vec::new(),
    )
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::ident::model::Initial;
    use rand::SeedableRng;
    use rand_distr::{Distribution, StandardNormal};

    /// The shipped hair-dryer record (u, y columns); a missing file fails the test.
    pub(crate) fn dryer() -> IdData {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenarios/data/dryer/dryer.dat"
        );
        let text = std::fs::read_to_string(path)
            .unwrap_or_else(|e| panic!("measured data file {path} is missing: {e}"));
        let nums: Vec<f64> = text
            .split_whitespace()
            .filter_map(|s| s.parse().ok())
            .collect();
        let u: Vec<f64> = nums.iter().step_by(2).copied().collect();
        let y: Vec<f64> = nums.iter().skip(1).step_by(2).copied().collect();
        assert_eq!(u.len(), 1000);
        IdData::new("y", y, vec![("u".into(), u)], 0.08)
    }

    pub(crate) fn white(n: usize, seed: u64) -> Vec<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
    }

    #[test]
    fn dryer_arx_223_matches_matlab() {
        let data = dryer();
        let ze = data.range(0..300).remove_means();
        let e = Arx::default()
            .estimate(&ze, &Orders::arx(2, &[2], &[3]))
            .unwrap();
        let a = e.model.a();
        let b = &e.model.b()[0];
        println!(
            "A = {a:.8?}\nB = {b:.8?}\nV = {:.8e} FPE = {:.8e}\n{}",
            e.loss_v, e.fpe, e.model
        );
        let close = |x: f64, y: f64| (x - y).abs() < 1e-6;
        assert_eq!(a.len(), 3);
        assert!(
            close(a[0], 1.0) && close(a[1], -1.2737387) && close(a[2], 0.3935461),
            "{a:?}"
        );
        assert_eq!(b.len(), 5);
        assert!(b[..3].iter().all(|x| *x == 0.0));
        assert!(close(b[3], 0.0666179) && close(b[4], 0.0444819), "{b:?}");
        assert!(close(e.loss_v, 0.00168531), "V = {}", e.loss_v);
        assert!(close(e.fpe, 0.00173148), "FPE = {}", e.fpe);
        assert_eq!((e.n_rows, e.n_params, e.first_row), (296, 4, 4));
        assert_eq!(e.method.name, "least squares, column-pivoted QR");
    }

    /// y(t) - 1.5 y(t-1) + 0.7 y(t-2) = 1.0 u1(t-1) + 0.5 u1(t-2) - 0.8 u2(t-2) + e(t).
    fn two_input_system(n: usize, noise: f64) -> IdData {
        let u1 = white(n, 1);
        let u2 = white(n, 2);
        let e = white(n, 3);
        let m = PolyModel::arx(
            vec![1.0, -1.5, 0.7],
            vec![vec![0.0, 1.0, 0.5], vec![0.0, 0.0, -0.8]],
            vec![1, 2],
            0.01,
        )
        .unwrap();
        let mut y = m
            .simulate(&[u1.clone(), u2.clone()], Initial::Zero)
            .unwrap();
        // Equation noise: y = B/A u + 1/A e.
        let ye = crate::linsys::BfFilter::filter(&[1.0], m.a(), &e);
        for (yt, et) in y.iter_mut().zip(ye) {
            *yt += noise * et;
        }
        IdData::new("y", y, vec![("u1".into(), u1), ("u2".into(), u2)], 0.01)
    }

    const TRUE: [f64; 5] = [-1.5, 0.7, 1.0, 0.5, -0.8];

    #[test]
    fn two_input_arx_noise_free_is_recovered_exactly() {
        let data = two_input_system(400, 0.0);
        let e = Arx::default()
            .estimate(&data, &Orders::arx(2, &[2, 1], &[1, 2]))
            .unwrap();
        for (p, t) in e.parameters().iter().zip(TRUE) {
            assert!((p - t).abs() < 1e-9, "{p} vs {t}");
        }
        assert!(e.loss_v < 1e-20);
        assert_eq!(e.model.input_names(), ["u1", "u2"]);
    }

    #[test]
    fn two_input_arx_noisy_is_within_three_standard_deviations() {
        let data = two_input_system(5000, 0.3);
        let e = Arx::default()
            .estimate(&data, &Orders::arx(2, &[2, 1], &[1, 2]))
            .unwrap();
        let sd = e.std_devs.clone().unwrap();
        for ((p, t), s) in e.parameters().iter().zip(TRUE).zip(&sd) {
            assert!(*s > 0.0 && (p - t).abs() < 3.0 * s, "{p} vs {t} (sd {s})");
        }
        assert!((e.loss_v - 0.09).abs() < 0.01, "V = {}", e.loss_v);
    }

    #[test]
    fn fir_is_arx_without_a() {
        let data = two_input_system(300, 0.0);
        let e = Fir::default()
            .estimate(&data, &Orders::fir(&[3, 3], &[1, 1]))
            .unwrap();
        assert_eq!(e.model.structure(), Structure::Fir);
        assert_eq!(e.model.a(), [1.0]);
        assert!(Fir::default()
            .estimate(&data, &Orders::arx(1, &[3, 3], &[1, 1]))
            .is_err());
    }

    fn message(r: Result<Estimate>) -> String {
        match r {
            Ok(_) => String::from("no error"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn bad_requests_are_clear_errors_naming_the_candidate() {
        let data = two_input_system(50, 0.1);
        let orders = Orders::arx(2, &[2, 1], &[1, 2]);
        // More parameters than rows.
        let m = message(Arx::default().estimate(&data.range(0..6), &orders));
        assert!(
            m.contains("ARX na=2 nb=[2 1] nk=[1 2]") && m.contains("more than 5"),
            "{m}"
        );
        // Constant input.
        let mut c = data.clone();
        c.inputs[1] = vec![0.25; 50];
        let m = message(Arx::default().estimate(&c, &orders));
        assert!(
            m.contains("ARX na=2") && m.contains("`u2` is constant"),
            "{m}"
        );
        // NaN.
        let mut n = data.clone();
        n.output[17] = f64::NAN;
        let m = message(Arx::default().estimate(&n, &orders));
        assert!(m.contains("ARX na=2") && m.contains("sample 17"), "{m}");
        // Empty range.
        let m = message(Arx::default().estimate(&data.range(60..80), &orders));
        assert!(m.contains("ARX na=2") && m.contains("no samples"), "{m}");
        // Mismatched lengths.
        let mut l = data.clone();
        l.inputs[0].pop();
        let m = message(Arx::default().estimate(&l, &orders));
        assert!(m.contains("ARX na=2") && m.contains("equally long"), "{m}");
        // Collinear inputs.
        let mut k = data.clone();
        k.inputs[1] = k.inputs[0].iter().map(|x| 2.0 * x).collect();
        let m = message(Arx::default().estimate(&k, &Orders::arx(1, &[1, 1], &[1, 1])));
        assert!(m.contains("ARX na=1") && m.contains("combination"), "{m}");
        // The pivoted QR blames one of the two collinear regressors.
        assert!(m.contains("`u1(t-1)`") || m.contains("`u2(t-1)`"), "{m}");
        // Orders for the wrong number of inputs.
        let m = message(Arx::default().estimate(&data, &Orders::arx(2, &[2], &[1])));
        assert!(m.contains("one entry per input"), "{m}");
    }
}
