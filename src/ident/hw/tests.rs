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
    assert!(r.validation_fit_after.unwrap() >= 98.0);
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
    assert!(r.validation_fit_after.unwrap() >= 98.0);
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
    assert!(r.validation_fit_after.unwrap() >= 98.0);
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
    assert!(r.validation_fit_after.unwrap() >= 98.0);
}
