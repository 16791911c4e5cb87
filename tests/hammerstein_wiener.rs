//! Hammerstein-Wiener models on real data: the Silverbox benchmark (a Duffing-like
//! electronic oscillator). An HW model started from the best cheap linear model must simulate
//! the held-out records better than that linear model, scored the same way (free run from
//! zero initial conditions). The margin is small: the Duffing stiffness sits inside a feedback
//! loop, which static nonlinearities around a linear block can only approximate.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::time::Instant;

use plantbench::data::read_columns;
use plantbench::ident::hw::{
    estimate, Activation, HwModel, HwOptions, Nonlinearity, OneHiddenLayer,
};
use plantbench::ident::{rmse, Arx, Estimator, IdData, LmOptions, Orders, Pem, Structure};
use plantbench::scenario::dataset::DataFormat;

fn range_of(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        })
}

fn network(units: usize, v: &[f64]) -> Nonlinearity {
    let (lo, hi) = range_of(v);
    Nonlinearity::Network(OneHiddenLayer::near_identity(
        units,
        lo,
        hi,
        Activation::Tanh,
    ))
}

/// Simulation RMSE [mV] of `m` on `d` from zero initial conditions, the first `skip`
/// simulated samples not scored.
fn rmse_mv(m: &HwModel, d: &IdData, skip: usize) -> f64 {
    let yhat = m.simulate(&d.inputs).expect("simulates");
    1e3 * rmse(&d.output[skip..], &yhat[skip..])
}

const SILVERBOX_TS: f64 = 1.0 / 610.35;
const UNSCORED: usize = 50;

#[test]
fn silverbox_hw_beats_the_best_linear_model() {
    let path = common::root().join("scenarios/data/silverbox/SNLS80mV.csv");
    assert!(
        path.is_file(),
        "measured data file {} is missing",
        path.display()
    );
    let (names, cols) = read_columns(&path, DataFormat::Csv).expect("Silverbox CSV reads");
    let col = |n: &str| {
        cols[names
            .iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("column {n} in {names:?}"))]
        .clone()
    };
    let (u, y) = (col("V1"), col("V2"));
    assert_eq!(u.len(), 131072);
    let full = IdData::new("V2", y, vec![("V1".into(), u)], SILVERBOX_TS);
    let multisine = full.range(40650..127400);
    let n_train = multisine.len() * 3 / 4;
    let train_raw = multisine.range(0..n_train);
    let train = train_raw.remove_means();
    let ms_test = multisine
        .range(n_train..multisine.len())
        .minus_means_of(&train_raw);
    let arrow = full.range(100..40575).minus_means_of(&train_raw);
    println!(
        "Silverbox: training {} samples, multisine test {}, arrow test {}",
        train.len(),
        ms_test.len(),
        arrow.len()
    );

    // Linear candidates, chosen on the training simulation error (the tests are not used).
    let t0 = Instant::now();
    let mut best: Option<(f64, String, HwModel)> = None;
    let consider = |label: String, m: HwModel, best: &mut Option<(f64, String, HwModel)>| {
        let r = rmse_mv(&m, &train, UNSCORED);
        println!("  linear {label}: training simulation RMSE {r:.3} mV");
        if r.is_finite() && best.as_ref().is_none_or(|b| r < b.0) {
            *best = Some((r, label, m));
        }
    };
    for na in [2, 3, 4, 5] {
        for nk in [0, 1] {
            let orders = Orders::arx(na, &[na], &[nk]);
            let e = Arx::default()
                .estimate(&train, &orders)
                .expect("ARX estimates");
            consider(
                format!("ARX na={na} nb={na} nk={nk}"),
                HwModel::from_linear(&e.model).unwrap(),
                &mut best,
            );
        }
    }
    for (nb, nf, nk) in [(2, 2, 0), (3, 2, 0), (3, 3, 0), (2, 2, 1), (3, 3, 1)] {
        let orders = Orders {
            nf: vec![nf],
            ..Orders::fir(&[nb], &[nk])
        };
        match Pem::new(Structure::Oe).estimate(&train, &orders) {
            Ok(e) => consider(
                format!("OE nb={nb} nf={nf} nk={nk}"),
                HwModel::from_linear(&e.model).unwrap(),
                &mut best,
            ),
            Err(e) => println!("  OE nb={nb} nf={nf} nk={nk} failed: {e}"),
        }
    }
    let (_, lin_label, lin) = best.expect("a linear model");
    let lin_secs = t0.elapsed().as_secs_f64();
    let (lin_ms, lin_arrow) = (
        rmse_mv(&lin, &ms_test, UNSCORED),
        rmse_mv(&lin, &arrow, UNSCORED),
    );
    println!("best linear: {lin_label} ({lin_secs:.1} s for all candidates); RMSE multisine test {lin_ms:.3} mV, arrow test {lin_arrow:.3} mV");

    // HW: tanh networks on the input and the output of the linear block. The Duffing
    // stiffening makes the gain fall with amplitude, which a static output (and input)
    // nonlinearity can approximate over the excited range.
    let x = lin.simulate(&train.inputs).unwrap();
    let start = lin
        .clone()
        .with_nonlinearities(vec![network(4, &train.inputs[0])], network(6, &x))
        .unwrap();
    let t1 = Instant::now();
    let opt = HwOptions {
        lm: LmOptions {
            max_iterations: 40,
            ..LmOptions::default()
        },
        ..HwOptions::default()
    };
    let r = estimate(&start, &train, None, &opt).expect("HW estimates");
    let hw_secs = t1.elapsed().as_secs_f64();
    let (hw_ms, hw_arrow) = (
        rmse_mv(&r.model, &ms_test, UNSCORED),
        rmse_mv(&r.model, &arrow, UNSCORED),
    );
    println!(
        "HW {}: {} LM iterations ({}) in {hw_secs:.1} s, training fit {:.2} -> {:.2} %",
        r.model.label(),
        r.iterations,
        r.reason,
        r.fit_before,
        r.fit_after
    );

    // The parametric alternative: a full cubic output polynomial (Wiener model), started
    // at the identity.
    let cubic = Nonlinearity::Polynomial {
        coefficients: vec![0.0, 1.0, 0.0, 0.0],
    };
    let start = lin
        .clone()
        .with_nonlinearities(vec![Nonlinearity::Identity], cubic)
        .unwrap();
    let t2 = Instant::now();
    let p = estimate(&start, &train, None, &opt).expect("cubic Wiener estimates");
    let poly_secs = t2.elapsed().as_secs_f64();
    let (poly_ms, poly_arrow) = (
        rmse_mv(&p.model, &ms_test, UNSCORED),
        rmse_mv(&p.model, &arrow, UNSCORED),
    );
    println!(
        "HW {}: {} LM iterations ({}) in {poly_secs:.1} s",
        p.model.label(),
        p.iterations,
        p.reason
    );

    println!("Silverbox RMSE [mV]                 multisine test   arrow test   training time");
    println!("  linear {lin_label:<28} {lin_ms:10.3}   {lin_arrow:10.3}   {lin_secs:6.1} s (all candidates)");
    println!(
        "  HW tanh networks in/out             {hw_ms:10.3}   {hw_arrow:10.3}   {hw_secs:6.1} s"
    );
    println!("  HW cubic output polynomial          {poly_ms:10.3}   {poly_arrow:10.3}   {poly_secs:6.1} s");
    // Measured (README): linear 6.960 / 14.404 mV, networks 6.924 / 14.126 mV, cubic output
    // 6.910 / 14.179 mV (multisine / arrow test): gains of 0.036 / 0.28 and 0.050 / 0.225 mV;
    // each bar is about a third of its gain.
    let bars = [
        ("networks", "multisine", hw_ms, lin_ms, 0.012),
        ("networks", "arrow", hw_arrow, lin_arrow, 0.09),
        ("cubic output", "multisine", poly_ms, lin_ms, 0.017),
        ("cubic output", "arrow", poly_arrow, lin_arrow, 0.075),
    ];
    for (model, record, hw, linear, margin) in bars {
        assert!(
            hw < linear - margin,
            "HW ({model}) {record}-test RMSE {hw:.3} mV is not {margin} mV below the linear {linear:.3} mV"
        );
    }
}
