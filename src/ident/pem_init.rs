//! Starting values for PEM, from linear regressions only:
//!
//! - ARMAX, ARMA: Hannan-Rissanen (one pass of pseudo-linear regression / extended least
//!   squares). A high-order ARX (AR) model gives innovations estimates `ê`; then `y` is
//!   regressed on `-y(t-1..na)`, `u_i(t-nk_i..)`, `ê(t-1..nc)` for A, B and C together.
//! - ARARX, ARARMAX: instrumental variables for A, B (instruments: the noise-free output of
//!   the ARX least-squares model, and the inputs), consistent whatever the noise colour; the
//!   equation error `v = A y - B u` is then fitted as the ARMA noise `C/D e` below.
//! - OE, BJ: a high-order ARX model gives each input's contribution `x_i = B_h,i/A_h u_i`,
//!   nearly noise-free; B_i, F_i are the least-squares fit of `F_i x_i = B_i u_i`; the output
//!   error `v = y - sum B_i/F_i u_i` is then fitted as the ARMA noise.
//! - ARMA noise `v = C/D e`: AR least squares when nc = 0, else Hannan-Rissanen on `v`.
//!
//! C, D and F_i are reflected into the unit circle; A is left as estimated.

use nalgebra::DVector;

use super::data::IdData;
use super::lsq;
use super::stability::reflect_into_unit_circle;
use super::structure::{Orders, Structure};
use crate::linsys::regressor::{self, Lags};
use crate::linsys::BfFilter;

/// The polynomials of the general form, B_i with their nk_i leading zeros.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Polys {
    pub a: Vec<f64>,
    pub b: Vec<Vec<f64>>,
    pub c: Vec<f64>,
    pub d: Vec<f64>,
    pub f: Vec<Vec<f64>>,
}

/// Least squares of `target` on `regs` over the rows where every regressor exists.
fn ls(target: &[f64], regs: &[Lags<'_>]) -> Option<Vec<f64>> {
    let n = target.len();
    let cols = regressor::columns(regs);
    let (t0, d) = (regressor::first_row(&cols), cols.len());
    if d == 0 {
        return Some(Vec::new());
    }
    if n <= t0 + d {
        return None;
    }
    let phi = regressor::matrix(&cols, t0, n);
    let y = DVector::from_column_slice(&target[t0..]);
    lsq::solve_pivoted(phi, y, n - t0)
        .ok()
        .map(|s| s.theta.as_slice().to_vec())
}

/// Instrumental variables: `(Z^T Phi) theta = Z^T y`.
fn iv(target: &[f64], regs: &[Lags<'_>], instruments: &[Lags<'_>]) -> Option<Vec<f64>> {
    let n = target.len();
    let (cols, inst) = (regressor::columns(regs), regressor::columns(instruments));
    let t0 = regressor::first_row(&cols).max(regressor::first_row(&inst));
    let d = cols.len();
    if n <= t0 + d {
        return None;
    }
    let phi = regressor::matrix(&cols, t0, n);
    let z = regressor::matrix(&inst, t0, n);
    let y = DVector::from_column_slice(&target[t0..]);
    let theta = (z.transpose() * &phi).lu().solve(&(z.transpose() * y))?;
    theta
        .iter()
        .all(|x| x.is_finite())
        .then(|| theta.as_slice().to_vec())
}

/// `target - regs theta` at every sample, zero before the first.
fn residual(target: &[f64], regs: &[Lags<'_>], theta: &[f64]) -> Vec<f64> {
    let mut r = target.to_vec();
    for (c, th) in regressor::columns(regs).iter().zip(theta) {
        for (rt, s) in r.iter_mut().skip(c.lag).zip(c.signal) {
            *rt -= th * c.sign * s;
        }
    }
    r
}

/// `[1, theta[..n]]`, the monic polynomial of a block, and the rest of theta.
fn monic(theta: &[f64], n: usize) -> (Vec<f64>, &[f64]) {
    let mut p = vec![1.0];
    p.extend_from_slice(&theta[..n]);
    (p, &theta[n..])
}

fn with_delay(theta: &[f64], nk: usize) -> Vec<f64> {
    let mut b = vec![0.0; nk];
    b.extend_from_slice(theta);
    b
}

fn stable(mut p: Vec<f64>) -> Option<Vec<f64>> {
    reflect_into_unit_circle(&mut p)?;
    Some(p)
}

/// Split ARX parameters into monic A, each B_i (with its delay zeros) and the rest.
fn split_ab<'t>(
    theta: &'t [f64],
    na: usize,
    nb: &[usize],
    nk: &[usize],
) -> (Vec<f64>, Vec<Vec<f64>>, &'t [f64]) {
    let (a, mut rest) = monic(theta, na);
    let mut b = Vec::with_capacity(nb.len());
    for (&n, &k) in nb.iter().zip(nk) {
        b.push(with_delay(&rest[..n], k));
        rest = &rest[n..];
    }
    (a, b, rest)
}

/// `(A_h, [B_h,i], residuals)` of a high-order ARX fit.
type ArxFit = (Vec<f64>, Vec<Vec<f64>>, Vec<f64>);

/// High-order ARX `A_h y = sum B_h,i u_i + e` of order `nh`, and its residuals.
fn high_order_arx(data: &IdData, nk: &[usize], nh: usize) -> Option<ArxFit> {
    let nb = vec![nh; nk.len()];
    let regs = regressor::arx_lags(&data.output, &data.inputs, nh, &nb, nk);
    let theta = ls(&data.output, &regs)?;
    let e = residual(&data.output, &regs, &theta);
    let (a, b, _) = split_ab(&theta, nh, &nb, nk);
    Some((a, b, e))
}

/// `(C, D)` of the ARMA noise `v = C/D e`.
fn arma(v: &[f64], nc: usize, nd: usize, nh: usize) -> Option<(Vec<f64>, Vec<f64>)> {
    if nc == 0 {
        let theta = ls(
            v,
            &[Lags {
                signal: v,
                sign: -1.0,
                first: 1,
                count: nd,
            }],
        )?;
        return Some((vec![1.0], stable(monic(&theta, nd).0)?));
    }
    let ar = [Lags {
        signal: v,
        sign: -1.0,
        first: 1,
        count: nh,
    }];
    let e = residual(v, &ar, &ls(v, &ar)?);
    let theta = ls(
        v,
        &[
            Lags {
                signal: v,
                sign: -1.0,
                first: 1,
                count: nd,
            },
            Lags {
                signal: &e,
                sign: 1.0,
                first: 1,
                count: nc,
            },
        ],
    )?;
    let (d, rest) = monic(&theta, nd);
    let (c, _) = monic(rest, nc);
    Some((stable(c)?, stable(d)?))
}

/// Starting polynomials for `structure` (not ARX/FIR), `nh` the high-order ARX order, with a
/// note saying which method was used. `None` if a regression was rank deficient.
pub(crate) fn initial(
    structure: Structure,
    data: &IdData,
    orders: &Orders,
    nh: usize,
) -> Option<(Polys, String)> {
    match structure {
        Structure::Armax | Structure::Arma => hannan_rissanen(data, orders, nh),
        Structure::Ararx | Structure::Ararmax => instrumental_variables(data, orders, nh),
        Structure::Oe | Structure::Bj => per_input_output_error(data, orders, nh),
        Structure::Arx | Structure::Fir => None,
    }
}

/// ARMAX/ARMA start: pseudo-linear regression of y on its lags, the inputs' and the
/// innovations of a high-order ARX model.
fn hannan_rissanen(data: &IdData, orders: &Orders, nh: usize) -> Option<(Polys, String)> {
    let ones = vec![vec![1.0]; data.n_inputs()];
    let (_, _, e) = high_order_arx(data, &orders.nk, nh)?;
    let mut regs = regressor::arx_lags(
        &data.output,
        &data.inputs,
        orders.na,
        &orders.nb,
        &orders.nk,
    );
    regs.push(Lags {
        signal: &e,
        sign: 1.0,
        first: 1,
        count: orders.nc,
    });
    let theta = ls(&data.output, &regs)?;
    let (a, b, rest) = split_ab(&theta, orders.na, &orders.nb, &orders.nk);
    let c = stable(monic(rest, orders.nc).0)?;
    let p = Polys {
        a,
        b,
        c,
        d: vec![1.0],
        f: ones,
    };
    Some((
        p,
        format!("start: Hannan-Rissanen pseudo-linear regression on ARX({nh}) innovations"),
    ))
}

/// ARARX/ARARMAX start: A, B by instrumental variables with ARX-simulated instruments, then
/// C, D by an ARMA fit of `A y - B u`.
fn instrumental_variables(data: &IdData, orders: &Orders, nh: usize) -> Option<(Polys, String)> {
    let ones = vec![vec![1.0]; data.n_inputs()];
    let regs = regressor::arx_lags(
        &data.output,
        &data.inputs,
        orders.na,
        &orders.nb,
        &orders.nk,
    );
    let theta = ls(&data.output, &regs)?;
    // Noise-free output of the ARX model (denominator kept stable for the simulation).
    let (a0, b0, _) = split_ab(&theta, orders.na, &orders.nb, &orders.nk);
    let a0 = stable(a0)?;
    let mut x = vec![0.0; data.len()];
    for (bi, u) in b0.iter().zip(&data.inputs) {
        for (xt, v) in x.iter_mut().zip(BfFilter::filter(bi, &a0, u)) {
            *xt += v;
        }
    }
    let inst = regressor::arx_lags(&x, &data.inputs, orders.na, &orders.nb, &orders.nk);
    let theta = iv(&data.output, &regs, &inst)?;
    let v = residual(&data.output, &regs, &theta);
    let (a, b, _) = split_ab(&theta, orders.na, &orders.nb, &orders.nk);
    let (c, d) = arma(&v, orders.nc, orders.nd, nh)?;
    let p = Polys {
        a,
        b,
        c,
        d,
        f: ones,
    };
    Some((p, "start: instrumental variables (ARX-simulated instruments) for A, B; ARMA fit of A y - B u for C, D".into()))
}

/// OE/BJ start: per-input least squares on the high-order ARX model's simulated
/// contributions, then C, D by an ARMA fit of the output error.
fn per_input_output_error(data: &IdData, orders: &Orders, nh: usize) -> Option<(Polys, String)> {
    let (ah, bh, _) = high_order_arx(data, &orders.nk, nh)?;
    let ah = stable(ah)?;
    let mut b = Vec::new();
    let mut f = Vec::new();
    let mut v = data.output.clone();
    for (i, u) in data.inputs.iter().enumerate() {
        let x = BfFilter::filter(&bh[i], &ah, u);
        let nf = orders.nf_of(i);
        let regs = [
            Lags {
                signal: &x,
                sign: -1.0,
                first: 1,
                count: nf,
            },
            Lags {
                signal: u,
                sign: 1.0,
                first: orders.nk[i],
                count: orders.nb[i],
            },
        ];
        let theta = ls(&x, &regs)?;
        let (fi, rest) = monic(&theta, nf);
        let fi = stable(fi)?;
        let bi = with_delay(rest, orders.nk[i]);
        for (vt, w) in v.iter_mut().zip(BfFilter::filter(&bi, &fi, u)) {
            *vt -= w;
        }
        b.push(bi);
        f.push(fi);
    }
    let (c, d) = arma(&v, orders.nc, orders.nd, nh)?;
    let p = Polys {
        a: vec![1.0],
        b,
        c,
        d,
        f,
    };
    Some((p, format!("start: per-input least squares F_i x_i = B_i u_i on the ARX({nh}) simulated contributions; ARMA fit of the output error for C, D")))
}
