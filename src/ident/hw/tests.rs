//! Checks on a known Hammerstein-Wiener system: saturation on the input, a dead zone (or
//! tanh) on the output, a second-order linear block.

use nalgebra::{DMatrix, DVector};
use rand::{Rng, SeedableRng};

use super::estimate::HwProblem;
use super::*;
use crate::ident::lm::LsProblem;
use crate::ident::{Estimator, IdData, Orders, Pem, Structure};

const B: [f64; 3] = [0.0, 0.5, 0.3];
const F: [f64; 3] = [1.0, -1.2, 0.5];

fn truth(output_nl: Nonlinearity) -> HwModel {
    HwModel {
        input_nl: vec![Nonlinearity::Saturation {
            lower: -0.8,
            upper: 1.0,
        }],
        b: vec![B.to_vec()],
        f: vec![F.to_vec()],
        nk: vec![1],
        output_nl,
        sample_time_secs: 0.01,
        input_names: vec!["u1".into()],
        output_name: "y".into(),
    }
}

/// Uniform on [-2, 2], each level held for 1..4 samples.
fn data(m: &HwModel, n: usize, seed: u64) -> IdData {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut u = Vec::with_capacity(n);
    while u.len() < n {
        let level = rng.random_range(-2.0..2.0);
        for _ in 0..rng.random_range(1..=4) {
            u.push(level);
        }
    }
    u.truncate(n);
    let y = m.simulate(&[u.clone()]).unwrap();
    IdData::new("y", y, vec![("u1".into(), u)], 0.01)
}

/// The OE(2, 2, 1) estimate of the data, as a linear start.
fn linear_start(d: &IdData) -> HwModel {
    let orders = Orders {
        nf: vec![2],
        ..Orders::fir(&[2], &[1])
    };
    let e = Pem::new(Structure::Oe).estimate(d, &orders).unwrap();
    HwModel::from_linear(&e.model).unwrap()
}

#[test]
fn jacobian_matches_finite_differences() {
    let net =
        |lo, hi| Nonlinearity::Network(OneHiddenLayer::near_identity(3, lo, hi, Activation::Tanh));
    let cases = [
        (
            Nonlinearity::Saturation {
                lower: -0.7,
                upper: 0.9,
            },
            Nonlinearity::DeadZone {
                lower: -0.15,
                upper: 0.25,
            },
        ),
        (net(-2.0, 2.0), net(-3.0, 3.0)),
        (
            {
                let mut n = OneHiddenLayer::near_identity(3, -2.0, 2.0, Activation::Tanh);
                n.linear = Some(0.3);
                Nonlinearity::Network(n)
            },
            Nonlinearity::Identity,
        ),
        (
            Nonlinearity::PiecewiseLinear {
                breakpoints: vec![-2.0, -0.5, 0.5, 2.0],
                values: vec![-1.8, -0.4, 0.6, 1.7],
            },
            Nonlinearity::Polynomial {
                coefficients: vec![0.05, 1.0, 0.1, -0.05],
            },
        ),
    ];
    let mut d = data(&truth(Nonlinearity::Identity), 300, 3);
    // Noise so the residuals are not zero at the truth.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    d.output
        .iter_mut()
        .for_each(|y| *y += 0.05 * rng.random_range(-1.0..1.0));
    for (fin, gout) in cases {
        let mut m = truth(gout.clone());
        m.input_nl = vec![fin.clone()];
        m.b = vec![vec![0.0, 0.45, 0.35]];
        m.f = vec![vec![1.0, -1.1, 0.4]];
        let mut p = HwProblem::new(&m, &d, 1e-4);
        let (nr, np) = (p.n_rows(), p.n_params());
        let theta = p.start_theta();
        let mut e = DVector::zeros(nr);
        let mut j = DMatrix::zeros(nr, np);
        p.residuals_and_jacobian(&theta, &mut e, &mut j);
        let mut worst: f64 = 0.0;
        for k in 0..np {
            let h = 1e-6 * (1.0 + theta[k].abs());
            let (mut tp, mut tm) = (theta.clone(), theta.clone());
            tp[k] += h;
            tm[k] -= h;
            let (mut ep, mut em) = (DVector::zeros(nr), DVector::zeros(nr));
            let mut scratch = DMatrix::zeros(nr, np);
            p.residuals_and_jacobian(&tp, &mut ep, &mut scratch);
            p.residuals_and_jacobian(&tm, &mut em, &mut scratch);
            let fd = (ep - em) / (2.0 * h);
            let rel = (j.column(k) - &fd).norm() / fd.norm().max(1e-12);
            worst = worst.max(rel);
        }
        println!(
            "{}: {np} parameters, worst column relative error {worst:.2e}",
            m.label()
        );
        assert!(worst < 1e-5, "{}: {worst}", m.label());
    }
}

/// How far the estimate's nonlinearities are from the truth's, each as a fraction of the
/// truth's range over the signal `val` excites: `(input, output)`. A HW model is defined up to
/// an affine change of the signals between its blocks (scale and offset trade between the
/// nonlinearities and the linear block), so each comparison first removes it by least
/// squares: `a f_est(u) + c` against `f_true(u)`, and `g_est(x_est)` against
/// `g_true(p x_est + q)` with `x_true ~ p x_est + q` over the record.
fn nonlinearity_errors(est: &HwModel, truth: &HwModel, val: &IdData) -> (f64, f64) {
    let affine = |a: &[f64], b: &[f64]| {
        // b ~ k a + m by least squares.
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let var: f64 = a.iter().map(|x| (x - ma) * (x - ma)).sum();
        let k = cov / var;
        (k, mb - k * ma)
    };
    let worst = |fit: &[f64], want: &[f64]| {
        let (lo, hi) = want
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        let err = fit
            .iter()
            .zip(want)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        err / (hi - lo)
    };
    let (te, tt) = (
        est.trace(&val.inputs).unwrap(),
        truth.trace(&val.inputs).unwrap(),
    );
    let (ulo, uhi) = val.inputs[0]
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        });
    let u: Vec<f64> = (0..=200)
        .map(|j| ulo + (uhi - ulo) * j as f64 / 200.0)
        .collect();
    let f_est: Vec<f64> = u.iter().map(|x| est.input_nl[0].eval(*x)).collect();
    let f_true: Vec<f64> = u.iter().map(|x| truth.input_nl[0].eval(*x)).collect();
    let (a, c) = affine(&f_est, &f_true);
    let f_fit: Vec<f64> = f_est.iter().map(|x| a * x + c).collect();
    let (p, q) = affine(&te.x, &tt.x);
    let (xlo, xhi) =
        te.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
    let x: Vec<f64> = (0..=200)
        .map(|j| xlo + (xhi - xlo) * j as f64 / 200.0)
        .collect();
    let g_est: Vec<f64> = x.iter().map(|x| est.output_nl.eval(*x)).collect();
    let g_true: Vec<f64> = x.iter().map(|x| truth.output_nl.eval(p * x + q)).collect();
    (worst(&f_fit, &f_true), worst(&g_est, &g_true))
}

#[test]
fn parametric_hw_is_recovered_noise_free() {
    let sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    let (est, val) = (data(&sys, 1500, 1), data(&sys, 1000, 2));
    let start = linear_start(&est)
        .with_nonlinearities(
            vec![Nonlinearity::Saturation {
                lower: -1.5,
                upper: 1.5,
            }],
            Nonlinearity::DeadZone {
                lower: -0.01,
                upper: 0.01,
            },
        )
        .unwrap();
    let r = estimate(&start, &est, Some(&val), &HwOptions::default()).unwrap();
    println!(
        "parametric: {} iterations ({}), fit {:.2} -> {:.2} %, validation {:.2} -> {:.2} %, cost {:.3e} -> {:.3e}\n{:?}",
        r.iterations,
        r.reason,
        r.fit_before,
        r.fit_after,
        r.validation_fit_before.unwrap(),
        r.validation_fit_after.unwrap(),
        r.cost_history[0],
        r.cost_history.last().unwrap(),
        r.model
    );
    let (fe, ge) = nonlinearity_errors(&r.model, &sys, &val);
    let shortfall = 100.0 - r.validation_fit_after.unwrap();
    println!(
        "parametric: validation fit 100 - {shortfall:.2e} %, nonlinearities off the truth by {fe:.2e} (input), {ge:.2e} (output) of their range"
    );
    // Measured: fit 100 - 4.0e-6 %, nonlinearities 3.2e-8 / 1.6e-8 of their range.
    assert!(shortfall < 3e-5, "validation fit {shortfall} below 100 %");
    assert!(fe < 3e-7 && ge < 3e-7, "nonlinearities off by {fe}, {ge}");
    assert!(r.cost_history.windows(2).all(|w| w[1] < w[0]));
    // serde_json's default float parsing may differ from the written value in the last ulp.
    let back = HwModel::from_json(&r.model.to_json().unwrap()).unwrap();
    let (a, b) = (
        r.model.simulate(&val.inputs).unwrap(),
        back.simulate(&val.inputs).unwrap(),
    );
    assert!(
        back.label() == r.model.label() && a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12)
    );
}

/// `1.5 tanh(x / 1.5)` as a one-unit network.
fn scaled_tanh() -> Nonlinearity {
    Nonlinearity::Network(OneHiddenLayer {
        linear: None,
        weights_in: vec![1.0 / 1.5],
        biases: vec![0.0],
        weights_out: vec![1.5],
        bias_out: 0.0,
        activation: Activation::Tanh,
    })
}

/// A start with network nonlinearities on both sides, near the identity over the ranges the
/// linear start sees.
fn network_start(est: &IdData, units: usize) -> HwModel {
    let lin = linear_start(est);
    let x = lin.simulate(&est.inputs).unwrap();
    let range = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            })
    };
    let ((ulo, uhi), (xlo, xhi)) = (range(&est.inputs[0]), range(&x));
    lin.with_nonlinearities(
        vec![Nonlinearity::Network(OneHiddenLayer::near_identity(
            units,
            ulo,
            uhi,
            Activation::Tanh,
        ))],
        Nonlinearity::Network(OneHiddenLayer::near_identity(
            units,
            xlo,
            xhi,
            Activation::Tanh,
        )),
    )
    .unwrap()
}

#[test]
fn network_hw_is_recovered_noise_free() {
    let sys = truth(scaled_tanh());
    let (est, val) = (data(&sys, 1500, 1), data(&sys, 1000, 2));
    let start = network_start(&est, 6);
    let r = estimate(&start, &est, Some(&val), &HwOptions::default()).unwrap();
    println!(
        "network: {} iterations ({}), fit {:.2} -> {:.2} %, validation {:.2} -> {:.2} %, fixed {:?}",
        r.iterations,
        r.reason,
        r.fit_before,
        r.fit_after,
        r.validation_fit_before.unwrap(),
        r.validation_fit_after.unwrap(),
        r.fixed
    );
    let (fe, ge) = nonlinearity_errors(&r.model, &sys, &val);
    println!(
        "network: nonlinearities off the truth by {fe:.2e} (input), {ge:.2e} (output) of their range"
    );
    // Measured: validation fit 99.54 %; nonlinearities 1.26e-2 (the saturation's corners) and
    // 4.3e-4 of their range.
    assert!(r.validation_fit_after.unwrap() >= 99.0);
    assert!(fe < 0.02 && ge < 4e-3, "nonlinearities off by {fe}, {ge}");
    assert!(r.cost_history.windows(2).all(|w| w[1] < w[0]));
}

#[test]
fn restarts_are_seeded_and_costs_only_fall() {
    let sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    let (est, val) = (data(&sys, 800, 5), data(&sys, 500, 6));
    let start = network_start(&est, 4);
    let opt = HwOptions {
        restarts: 2,
        seed: 42,
        lm: crate::ident::LmOptions {
            max_iterations: 30,
            ..Default::default()
        },
        ..HwOptions::default()
    };
    let a = estimate(&start, &est, Some(&val), &opt).unwrap();
    let b = estimate(&start, &est, Some(&val), &opt).unwrap();
    let c = estimate(&start, &est, Some(&val), &HwOptions { seed: 43, ..opt }).unwrap();
    println!(
        "starts: {:?}\nchosen {}; other seed: {:?}",
        a.starts, a.chosen_start, c.starts
    );
    assert_eq!(a, b);
    assert_ne!(a.starts[1], c.starts[1]);
    assert!(a.cost_history.windows(2).all(|w| w[1] < w[0]));
    assert_eq!(a.starts.len(), 3);
}

#[test]
fn networks_fit_saturation_and_dead_zone() {
    let sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    let (est, val) = (data(&sys, 1500, 1), data(&sys, 1000, 2));
    let r = estimate(
        &network_start(&est, 8),
        &est,
        Some(&val),
        &HwOptions::default(),
    )
    .unwrap();
    println!(
        "networks on saturation/dead zone: {} iterations ({}), validation {:.2} -> {:.2} %",
        r.iterations,
        r.reason,
        r.validation_fit_before.unwrap(),
        r.validation_fit_after.unwrap()
    );
    let (fe, ge) = nonlinearity_errors(&r.model, &sys, &val);
    println!(
        "networks on saturation/dead zone: nonlinearities off the truth by {fe:.2e} (input), {ge:.2e} (output) of their range"
    );
    // Measured: validation fit 99.37 %; nonlinearities 1.02e-2 and 4.6e-3 of their range.
    assert!(r.validation_fit_after.unwrap() >= 99.0);
    assert!(fe < 0.02 && ge < 0.02, "nonlinearities off by {fe}, {ge}");
}

#[test]
fn early_stopping_keeps_the_best_validation_check() {
    let sys = truth(scaled_tanh());
    let (mut est, mut val) = (data(&sys, 600, 7), data(&sys, 600, 8));
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for y in est.output.iter_mut().chain(val.output.iter_mut()) {
        *y += 0.1 * rng.random_range(-1.0..1.0);
    }
    let opt = HwOptions {
        early_stopping: Some(EarlyStopping {
            check_every: 5,
            patience: 2,
        }),
        ..HwOptions::default()
    };
    let r = estimate(&network_start(&est, 10), &est, Some(&val), &opt).unwrap();
    println!(
        "early stopping: {} iterations ({}), validation {:.2} -> {:.2} %",
        r.iterations,
        r.reason,
        r.validation_fit_before.unwrap(),
        r.validation_fit_after.unwrap()
    );
    assert!(r.validation_fit_after.unwrap() > r.validation_fit_before.unwrap());
    assert!(r.cost_history.windows(2).all(|w| w[1] < w[0]));
    assert_eq!(r.cost_history.len(), r.iterations + 1);
}

#[test]
fn identity_model_simulates_like_its_linear_block_and_bad_shapes_are_refused() {
    let sys = truth(Nonlinearity::Identity);
    let d = data(&sys, 200, 4);
    let lin = crate::ident::PolyModel::new(crate::ident::PolyParts {
        structure: Structure::Oe,
        f: vec![F.to_vec()],
        ..crate::ident::PolyParts::arx(vec![1.0], vec![B.to_vec()], vec![1], 0.01)
    })
    .unwrap();
    let hw = HwModel::from_linear(&lin).unwrap();
    let (a, b) = (
        hw.simulate(&d.inputs).unwrap(),
        lin.simulate(&d.inputs, crate::ident::Initial::Zero)
            .unwrap(),
    );
    assert!(a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-12));
    let bad = hw.clone().with_nonlinearities(
        vec![Nonlinearity::PiecewiseLinear {
            breakpoints: vec![1.0, 0.0],
            values: vec![0.0, 1.0],
        }],
        Nonlinearity::Identity,
    );
    let msg = bad.err().map(|e| e.to_string()).unwrap_or_default();
    assert!(msg.contains("strictly increasing"), "{msg}");
    assert!(HwModel::from_json("{}").is_err());
    assert!(hw.simulate(&[]).is_err());
    let unchecked = Nonlinearity::Network(OneHiddenLayer {
        linear: None,
        weights_in: vec![1.0],
        biases: vec![],
        weights_out: vec![1.0],
        bias_out: 0.0,
        activation: Activation::Tanh,
    });
    assert!(unchecked.eval(0.3).is_nan() && unchecked.check().is_err());
}

#[test]
fn two_input_jacobian_and_recovery() {
    let mut sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    sys.input_nl.push(Nonlinearity::DeadZone {
        lower: -0.4,
        upper: 0.1,
    });
    sys.b.push(vec![0.0, 0.0, 0.7]);
    sys.f.push(vec![1.0, -0.6]);
    sys.nk.push(2);
    sys.input_names.push("u2".into());
    let two = |n, seed| {
        let (a, b) = (
            data(&truth(Nonlinearity::Identity), n, seed),
            data(&truth(Nonlinearity::Identity), n, seed + 100),
        );
        let u = vec![a.inputs[0].clone(), b.inputs[0].clone()];
        let y = sys.simulate(&u).unwrap();
        IdData::new(
            "y",
            y,
            vec![("u1".into(), u[0].clone()), ("u2".into(), u[1].clone())],
            0.01,
        )
    };
    let (est, val) = (two(1500, 1), two(1000, 2));
    let mut start = sys.clone();
    start.input_nl = vec![
        Nonlinearity::Saturation {
            lower: -1.5,
            upper: 1.5,
        },
        Nonlinearity::DeadZone {
            lower: -0.05,
            upper: 0.05,
        },
    ];
    start.output_nl = Nonlinearity::DeadZone {
        lower: -0.05,
        upper: 0.05,
    };
    start.b = vec![vec![0.0, 0.4, 0.4], vec![0.0, 0.0, 0.5]];
    start.f = vec![vec![1.0, -1.0, 0.3], vec![1.0, -0.4]];
    let mut p = HwProblem::new(&start, &est, 1e-6);
    let (nr, np) = (p.n_rows(), p.n_params());
    let theta = p.start_theta();
    let (mut e, mut j) = (DVector::zeros(nr), DMatrix::zeros(nr, np));
    p.residuals_and_jacobian(&theta, &mut e, &mut j);
    let mut worst: f64 = 0.0;
    for k in 0..np {
        let h = 1e-6 * (1.0 + theta[k].abs());
        let (mut tp, mut tm) = (theta.clone(), theta.clone());
        tp[k] += h;
        tm[k] -= h;
        let (mut ep, mut em, mut s) = (
            DVector::zeros(nr),
            DVector::zeros(nr),
            DMatrix::zeros(nr, np),
        );
        p.residuals_and_jacobian(&tp, &mut ep, &mut s);
        p.residuals_and_jacobian(&tm, &mut em, &mut s);
        let fd = (ep - em) / (2.0 * h);
        worst = worst.max((j.column(k) - &fd).norm() / fd.norm().max(1e-12));
    }
    let r = estimate(&start, &est, Some(&val), &HwOptions::default()).unwrap();
    println!(
        "two inputs: {np} parameters, Jacobian worst column relative error {worst:.2e}; {} iterations, validation {:.2} -> {:.2} %",
        r.iterations,
        r.validation_fit_before.unwrap(),
        r.validation_fit_after.unwrap()
    );
    assert!(worst < 1e-5);
    // Measured: validation fit 100 - 4.7e-6 % (noise-free, the true structure).
    let shortfall = 100.0 - r.validation_fit_after.unwrap();
    println!("two inputs: validation fit 100 - {shortfall:.2e} %");
    assert!(shortfall < 3e-5, "validation fit {shortfall} below 100 %");
}

/// The second, two-input system of `two_input_jacobian_and_recovery` (u2 with nk = 2), with
/// output `y2`.
fn two_input_truth() -> HwModel {
    let mut sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    sys.input_nl.push(Nonlinearity::DeadZone {
        lower: -0.4,
        upper: 0.1,
    });
    sys.b.push(vec![0.0, 0.0, 0.7]);
    sys.f.push(vec![1.0, -0.6]);
    sys.nk.push(2);
    sys.input_names.push("u2".into());
    sys.output_name = "y2".into();
    sys
}

#[test]
fn poles_zeros_and_dc_gain_of_the_linear_block() {
    let sys = two_input_truth();
    let (p, z) = (sys.poles().unwrap(), sys.zeros().unwrap());
    // F1 = 1 - 1.2 q^-1 + 0.5 q^-2: z = 0.6 +- j sqrt(0.5 - 0.36).
    let im = (0.5f64 - 0.36).sqrt();
    assert_eq!(p[0].len(), 2);
    assert!(p[0]
        .iter()
        .all(|r| (r.re - 0.6).abs() < 1e-12 && (r.im.abs() - im).abs() < 1e-12));
    assert!(p[0][0].im * p[0][1].im < 0.0, "a conjugate pair");
    assert!(p[1].len() == 1 && (p[1][0].re - 0.6).abs() < 1e-12 && p[1][0].im == 0.0);
    // B1 = 0.5 q^-1 + 0.3 q^-2 has one zero at -0.6; B2 = 0.7 q^-2 none.
    assert!(z[0].len() == 1 && (z[0][0].re + 0.6).abs() < 1e-12 && z[0][0].im.abs() < 1e-12);
    assert!(z[1].is_empty());
    // The DC gain against the settled step response of the linear block alone.
    let mut lin = sys.clone();
    lin.input_nl = vec![Nonlinearity::Identity; 2];
    lin.output_nl = Nonlinearity::Identity;
    let n = 400;
    for (i, expected) in [(0, 0.8 / 0.3), (1, 0.7 / 0.4)] {
        let mut u = vec![vec![0.0; n]; 2];
        u[i] = vec![1.0; n];
        let settled = *lin.simulate(&u).unwrap().last().unwrap();
        let dc = sys.dc_gain(i).unwrap();
        println!(
            "input {}: dc gain {dc:.6}, settled step {settled:.6}",
            i + 1
        );
        assert!((dc - expected).abs() < 1e-12 && (settled - dc).abs() < 1e-9);
    }
    assert!(sys.dc_gain(2).is_none());
}

#[test]
fn nonlinearity_grid_evaluates_each_block_over_the_excited_range() {
    let sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    let d = data(&sys, 500, 3);
    let grid = sys.nonlinearity_grid_for(7, &d.inputs).unwrap();
    assert_eq!(grid.tables.len(), 2);
    let (f1, g) = (&grid.tables[0], &grid.tables[1]);
    assert_eq!((f1.block.as_str(), f1.signal.as_str()), ("f1", "u1"));
    assert_eq!((g.block.as_str(), g.signal.as_str()), ("g", "x"));
    // Independent references: the data's input range, and x = B/F sat(u) by direct recursion.
    let umin = d.inputs[0].iter().copied().fold(f64::INFINITY, f64::min);
    let umax = d.inputs[0]
        .iter()
        .copied()
        .fold(f64::NEG_INFINITY, f64::max);
    let mut x = vec![0.0; d.len()];
    for t in 0..d.len() {
        let w = |k: usize| d.inputs[0][k].clamp(-0.8, 1.0);
        let mut acc = 0.0;
        if t >= 1 {
            acc += 0.5 * w(t - 1) + 1.2 * x[t - 1];
        }
        if t >= 2 {
            acc += 0.3 * w(t - 2) - 0.5 * x[t - 2];
        }
        x[t] = acc;
    }
    let xmin = x.iter().copied().fold(f64::INFINITY, f64::min);
    let xmax = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert!(f1.x.len() == 7 && f1.x[0] == umin && (f1.x[6] - umax).abs() < 1e-12);
    assert!((g.x[0] - xmin).abs() < 1e-9 && (g.x[6] - xmax).abs() < 1e-9);
    for (u, v) in f1.x.iter().zip(&f1.value) {
        assert_eq!(*v, u.clamp(-0.8, 1.0));
    }
    let dead = |x: f64| {
        if x > 0.3 {
            x - 0.3
        } else if x < -0.2 {
            x + 0.2
        } else {
            0.0
        }
    };
    for (x, v) in g.x.iter().zip(&g.value) {
        assert!((v - dead(*x)).abs() < 1e-15);
    }
    // CSV: long format, one row per grid point, values round-trip.
    let text = grid.to_csv().unwrap();
    let mut r = csv::Reader::from_reader(text.as_bytes());
    assert_eq!(
        r.headers().unwrap().iter().collect::<Vec<_>>(),
        ["block", "signal", "x", "value"]
    );
    let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
    assert_eq!(rows.len(), 14);
    assert_eq!(&rows[7][0], "g");
    assert_eq!(rows[9][3].parse::<f64>().unwrap(), g.value[2]);
    assert!(serde_json::to_string(&grid)
        .unwrap()
        .contains("\"block\":\"f1\""));
    // Bad requests are refused with a message, not a panic.
    for bad in [
        sys.nonlinearity_grid(1, &[(-1.0, 1.0)], (-1.0, 1.0)),
        sys.nonlinearity_grid(5, &[(f64::NAN, 1.0)], (-1.0, 1.0)),
        sys.nonlinearity_grid(5, &[(1.0, -1.0)], (-1.0, 1.0)),
        sys.nonlinearity_grid(5, &[(-1.0, 1.0)], (-1.0, f64::INFINITY)),
        sys.nonlinearity_grid(5, &[], (-1.0, 1.0)),
        sys.nonlinearity_grid_for(5, &[vec![]]),
        sys.nonlinearity_grid_for(5, &[vec![0.0, f64::NAN]]),
    ] {
        let msg = bad.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(msg.contains("identification of HW"), "{msg}");
    }
}

/// Random held levels for one input, seeded.
fn levels(n: usize, seed: u64) -> Vec<f64> {
    data(&truth(Nonlinearity::Identity), n, seed).inputs[0].clone()
}

#[test]
fn hw_plant_steps_exactly_like_simulate() {
    use crate::channel::{Channel, Unit};
    use crate::plant::Plant;
    let y1 = truth(scaled_tanh());
    let y2 = two_input_truth();
    // Inputs deliberately in another order than the models list them.
    let inputs = vec![Channel::new("u2", Unit::V), Channel::new("u1", Unit::V)];
    let outputs = vec![Channel::new("y", Unit::Rad), Channel::new("y2", Unit::Rad)];
    let (u0, y0) = (vec![0.3, -0.2], vec![1.0, -2.0]);
    let mut plant = HwPlant::new("hw", vec![y1.clone(), y2.clone()], inputs, outputs)
        .unwrap()
        .with_operating_point(u0.clone(), y0.clone())
        .unwrap();
    let n = 600;
    let (u1, u2) = (levels(n, 21), levels(n, 22));
    // Reference: the batch simulation of each model on its own inputs minus offsets.
    let shifted = |s: &[f64], o: f64| s.iter().map(|x| x - o).collect::<Vec<f64>>();
    let r1 = y1.simulate(&[shifted(&u1, u0[1])]).unwrap();
    let r2 = y2
        .simulate(&[shifted(&u1, u0[1]), shifted(&u2, u0[0])])
        .unwrap();
    for round in 0..2 {
        let mut got = vec![plant.observe()];
        for k in 0..n - 1 {
            got.push(plant.step(&[u2[k], u1[k]]).unwrap());
        }
        let worst = (0..n)
            .map(|k| {
                (got[k][0] - y0[0] - r1[k])
                    .abs()
                    .max((got[k][1] - y0[1] - r2[k]).abs())
            })
            .fold(0.0, f64::max);
        println!("round {round}: worst |plant - simulate| = {worst:.2e} over {n} samples");
        assert!(worst < 1e-12);
        // Not a trivially equal pair of constants: the outputs move.
        assert!(r1.iter().chain(&r2).any(|v| v.abs() > 0.5));
        plant.reset();
    }
    // With a zero operating point the plant and the batch simulation run the same stepper
    // on the same numbers, so they agree to the last bit.
    let mut bare = HwPlant::new(
        "bare",
        vec![y1.clone()],
        vec![Channel::new("u1", Unit::V)],
        vec![Channel::new("y", Unit::Rad)],
    )
    .unwrap();
    let exact = y1.simulate(std::slice::from_ref(&u1)).unwrap();
    let mut stepped = vec![bare.observe()[0]];
    for x in &u1[..n - 1] {
        stepped.push(bare.step(&[*x]).unwrap()[0]);
    }
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&stepped), bits(&exact));
    // The plant contract: wrong count and non-finite inputs are refused.
    assert!(matches!(
        plant.step(&[1.0]),
        Err(crate::error::Error::InputCount {
            expected: 2,
            got: 1,
            ..
        })
    ));
    assert!(matches!(
        plant.step(&[f64::NAN, 0.0]),
        Err(crate::error::Error::Diverged { .. })
    ));
    assert_eq!(plant.sample_time_secs(), 0.01);
    assert_eq!(plant.inputs()[1].name, "u1");
}

#[test]
fn hw_plant_loads_models_from_json_files() {
    use crate::channel::{Channel, Unit};
    use crate::plant::Plant;
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("y.json"), dir.path().join("y2.json"));
    let (y1, y2) = (truth(scaled_tanh()), two_input_truth());
    std::fs::write(&a, y1.to_json().unwrap()).unwrap();
    std::fs::write(&b, y2.to_json().unwrap()).unwrap();
    let ch = |n: &str| Channel::new(n, Unit::One);
    let mut plant = HwPlant::from_json_files(
        "loaded",
        &[&a, &b],
        vec![ch("u1"), ch("u2")],
        vec![ch("y"), ch("y2")],
    )
    .unwrap();
    let (u1, u2) = (levels(300, 41), levels(300, 42));
    let (r1, r2) = (
        y1.simulate(std::slice::from_ref(&u1)).unwrap(),
        y2.simulate(&[u1.clone(), u2.clone()]).unwrap(),
    );
    let mut worst: f64 = 0.0;
    for k in 0..299 {
        let y = plant.step(&[u1[k], u2[k]]).unwrap();
        worst = worst.max((y[0] - r1[k + 1]).abs().max((y[1] - r2[k + 1]).abs()));
    }
    // JSON float parsing may differ from the written value in the last ulp.
    assert!(worst < 1e-12, "{worst}");
    std::fs::write(&b, "{\"b\": []}").unwrap();
    let missing = dir.path().join("absent.json");
    for (paths, want) in [([&a, &b], "y2.json"), ([&a, &missing], "absent.json")] {
        let r = HwPlant::from_json_files(
            "p",
            &paths,
            vec![ch("u1"), ch("u2")],
            vec![ch("y"), ch("y2")],
        );
        let msg = r.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(msg.contains(want), "{msg}");
    }
}

#[test]
fn hw_plant_refuses_bad_setups_and_reports_divergence() {
    use crate::channel::{Channel, Unit};
    use crate::plant::Plant;
    let ch = |n: &str| Channel::new(n, Unit::One);
    let sys = truth(Nonlinearity::Identity);
    let ok = |m: HwModel, i: Vec<Channel>, o: Vec<Channel>| HwPlant::new("p", vec![m], i, o);
    let mut direct = sys.clone();
    direct.b = vec![vec![0.2, 0.5]];
    direct.nk = vec![0];
    let mut slower = two_input_truth();
    slower.sample_time_secs = 0.02;
    let cases = [
        (
            ok(direct, vec![ch("u1")], vec![ch("y")]),
            "direct feedthrough",
        ),
        (ok(sys.clone(), vec![ch("u9")], vec![ch("y")]), "not among"),
        (
            ok(sys.clone(), vec![ch("u1"), ch("u2")], vec![ch("y")]),
            "feeds no model",
        ),
        (
            ok(sys.clone(), vec![ch("u1")], vec![ch("z")]),
            "list the outputs",
        ),
        (ok(sys.clone(), vec![ch("u1")], vec![]), "output channels"),
        (
            HwPlant::new(
                "p",
                vec![sys.clone(), slower],
                vec![ch("u1"), ch("u2")],
                vec![ch("y"), ch("y2")],
            ),
            "one sample time",
        ),
        (
            HwPlant::new("p", vec![], vec![], vec![]),
            "at least one model",
        ),
        (
            ok(sys.clone(), vec![ch("u1")], vec![ch("y")])
                .and_then(|p| p.with_operating_point(vec![f64::NAN], vec![0.0])),
            "operating point",
        ),
    ];
    for (r, want) in cases {
        let msg = r.err().map(|e| e.to_string()).unwrap_or_default();
        assert!(msg.contains(want), "want `{want}` in: {msg}");
    }
    // An unstable block (pole at 1e10) overflows within a few dozen samples.
    let mut wild = sys.clone();
    wild.f = vec![vec![1.0, -1e10]];
    let mut plant = ok(wild, vec![ch("u1")], vec![ch("y")]).unwrap();
    let mut diverged_at = None;
    for k in 1..=100 {
        match plant.step(&[1.0]) {
            Ok(y) => assert!(y[0].is_finite()),
            Err(crate::error::Error::Diverged { time_secs, what }) => {
                println!("diverged at sample {k}, t = {time_secs} s: {what}");
                assert!((time_secs - 0.01 * k as f64).abs() < 1e-12 && what.contains("`y`"));
                diverged_at = Some(k);
                break;
            }
            Err(e) => panic!("{e}"),
        }
    }
    assert!(diverged_at.is_some_and(|k| k > 5));
}

/// White Gaussian noise of standard deviation `std`, seeded.
fn add_noise(y: &mut [f64], std: f64, seed: u64) {
    use rand_distr::{Distribution, StandardNormal};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    for v in y {
        let z: f64 = StandardNormal.sample(&mut rng);
        *v += std * z;
    }
}

#[test]
fn noisy_estimates_reach_the_noise_floor() {
    use crate::ident::fit_percent;
    let sys = truth(Nonlinearity::DeadZone {
        lower: -0.2,
        upper: 0.3,
    });
    let (mut est, mut val) = (data(&sys, 1500, 1), data(&sys, 1000, 2));
    let clean = val.output.clone();
    let std = 0.1;
    add_noise(&mut est.output, std, 31);
    add_noise(&mut val.output, std, 32);
    // The fit the true model achieves on the noisy validation record.
    let floor = fit_percent(&val.output, &sys.simulate(&val.inputs).unwrap());
    let parametric = linear_start(&est)
        .with_nonlinearities(
            vec![Nonlinearity::Saturation {
                lower: -1.5,
                upper: 1.5,
            }],
            Nonlinearity::DeadZone {
                lower: -0.01,
                upper: 0.01,
            },
        )
        .unwrap();
    for (what, start) in [
        ("parametric", parametric),
        ("networks", network_start(&est, 8)),
    ] {
        let r = estimate(&start, &est, Some(&val), &HwOptions::default()).unwrap();
        let yhat = r.model.simulate(&val.inputs).unwrap();
        let (noisy_fit, clean_fit) = (fit_percent(&val.output, &yhat), fit_percent(&clean, &yhat));
        let resid = crate::ident::rmse(&val.output, &yhat);
        println!(
            "{what}: {} iterations, noise floor {floor:.2} %, validation fit {noisy_fit:.2} % (noisy), {clean_fit:.2} % (noise-free); residual RMS {resid:.4} vs noise std {std}",
            r.iterations
        );
        // Measured: 0.00 / 0.08 points below the floor, 99.65 / 98.96 % noise-free, residual
        // RMS 0.976 / 0.989 of the noise std (parametric / networks).
        assert!(
            noisy_fit >= floor - 0.5,
            "{what}: {noisy_fit} vs floor {floor}"
        );
        assert!(clean_fit >= 97.0, "{what}: {clean_fit}");
        assert!(resid < 1.03 * std, "{what}: {resid}");
    }
}
