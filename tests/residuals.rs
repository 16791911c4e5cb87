//! Residual analysis (`ident::resid`) of fitted ARX models: least-squares orthogonality of the residuals to the fitted input lags, Ljung-Box whiteness telling the right order from too low a one, and Ljung-Box p-values against hand-computed values.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use plantbench::ident::resid::{analyse, ljung_box, residuals, ResidOptions, DEFAULT_LAGS};
use plantbench::ident::{Arx, Estimator, IdData, Orders};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// `A y = sum_i B_i u_i + e` from rest, with white Gaussian inputs of mean `u_mean` and unit
/// variance, and white Gaussian noise of standard deviation `noise_std`; each `b[i]` holds
/// B_i's delay zeros.
fn arx_record(
    a: &[f64],
    b: &[&[f64]],
    n: usize,
    (u_mean, noise_std): (f64, f64),
    seed: u64,
) -> IdData {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let unit = Normal::new(0.0, 1.0).unwrap();
    let inputs: Vec<Vec<f64>> = b
        .iter()
        .map(|_| (0..n).map(|_| u_mean + unit.sample(&mut rng)).collect())
        .collect();
    let mut y = vec![0.0; n];
    for t in 0..n {
        let mut v = noise_std * unit.sample(&mut rng);
        for (k, ak) in a.iter().enumerate().skip(1).take(t) {
            v -= ak * y[t - k];
        }
        for (bi, ui) in b.iter().zip(&inputs) {
            for (k, bk) in bi.iter().enumerate().take(t + 1) {
                v += bk * ui[t - k];
            }
        }
        y[t] = v;
    }
    let named = inputs
        .into_iter()
        .enumerate()
        .map(|(i, u)| (format!("u{}", i + 1), u))
        .collect();
    IdData::new("y", y, named, 1.0)
}

/// The least-squares normal equations say the residuals are orthogonal to every regressor
/// over the rows of the fit, so the uncentred cross-correlation with input i vanishes at
/// the fitted lags tau = nk_i..nk_i + nb_i - 1, inputs with a non-zero mean included.
#[test]
fn arx_residuals_are_orthogonal_to_the_fitted_input_lags() {
    let a = [1.0, -1.2, 0.5];
    let b: [&[f64]; 2] = [&[0.0, 1.0, 0.5], &[0.0, 0.0, 0.8, -0.3, 0.2]];
    let data = arx_record(&a, &b, 1000, (1.0, 0.2), 1);
    let orders = Orders::arx(2, &[2, 3], &[1, 2]);
    let fit = Arx::default().estimate(&data, &orders).unwrap();
    let predicted = fit.model.predict(&data.output, &data.inputs, 1).unwrap();
    let errors: Vec<f64> = data
        .output
        .iter()
        .zip(&predicted)
        .map(|(y, p)| y - p)
        .collect();
    let inputs: Vec<(String, &[f64])> = data
        .input_names
        .iter()
        .cloned()
        .zip(data.inputs.iter().map(Vec::as_slice))
        .collect();
    let options = ResidOptions::default();
    let r = analyse(
        &errors,
        &inputs,
        fit.first_row,
        2,
        true,
        "ARX".into(),
        options,
    )
    .unwrap();
    let m = DEFAULT_LAGS;
    for (i, name) in data.input_names.iter().enumerate() {
        let cross = &r.cross_correlation[name];
        let fitted = orders.nk[i]..orders.nk[i] + orders.nb[i];
        let worst = fitted
            .clone()
            .map(|tau| cross[m + tau].abs())
            .fold(0.0, f64::max);
        // Measured 5.1e-16 (u1) and 2.4e-15 (u2): round-off.
        assert!(
            worst < 3e-14,
            "{name}: |r_eu| = {worst:e} at the fitted lags"
        );
        // The other lags are not forced to zero: largest measured 0.056 (u1) and 0.061 (u2).
        let fitted_lags = fitted.start as isize..fitted.end as isize;
        let others = (-(m as isize)..=m as isize)
            .zip(cross)
            .filter(|(tau, _)| !fitted_lags.contains(tau))
            .map(|(_, r)| r.abs())
            .fold(0.0, f64::max);
        assert!(others > 0.01, "{name}: {others}");
    }
    // `residuals` drops the same start-up rows the fit skipped, so it agrees exactly.
    assert_eq!(fit.first_row, orders.max_arx_lag());
    let direct = residuals(&fit.model, &data, options).unwrap();
    assert_eq!(direct.cross_correlation, r.cross_correlation);
    assert_eq!((direct.samples, direct.dropped_samples), (1000 - 4, 4));
}

/// White innovations make the right ARX's residuals white; an ARX(1,1) of a second-order
/// system leaves its unmodelled dynamics in them.
#[test]
fn ljung_box_passes_the_right_order_and_fails_too_low_an_order() {
    let (a, b): ([f64; 3], [&[f64]; 1]) = ([1.0, -1.5, 0.7], [&[0.0, 1.0, 0.5]]);
    let (mut right_passed, mut low_failed) = (0, 0);
    for seed in 0..100 {
        let data = arx_record(&a, &b, 500, (0.0, 0.5), seed);
        let fit = |o: &Orders| Arx::default().estimate(&data, o).unwrap().model;
        let right = residuals(
            &fit(&Orders::arx(2, &[2], &[1])),
            &data,
            ResidOptions::default(),
        );
        let low = residuals(
            &fit(&Orders::arx(1, &[1], &[1])),
            &data,
            ResidOptions::default(),
        );
        let (right, low) = (right.unwrap(), low.unwrap());
        assert_eq!((right.ljung_box_dof, low.ljung_box_dof), (23, 24));
        right_passed += usize::from(right.whiteness_passed);
        low_failed += usize::from(!low.whiteness_passed);
    }
    // Measured 99 of 100 (the 99 % test; the lowest p was 0.002).
    assert!(
        right_passed >= 95,
        "right order passed in {right_passed} of 100"
    );
    // Measured 100 of 100 (the largest p was 8e-63).
    assert!(
        low_failed >= 90,
        "too low an order failed in {low_failed} of 100"
    );
}

/// By hand, r = [1, 0.2, -0.1] over N = 50 samples:
/// `Q = 50 * 52 * (0.2^2 / 49 + 0.1^2 / 48) = 2600 * (1/1225 + 1/4800) = 3133/1176 = 2.66412`.
/// Chi-squared survival: 2 dof `p = exp(-Q/2) = 0.263934`, 4 dof
/// `p = exp(-Q/2) (1 + Q/2) = 0.615508`.
#[test]
fn ljung_box_p_values_match_the_closed_forms() {
    let r = [1.0, 0.2, -0.1];
    let q_exact = 3133.0 / 1176.0;
    let (q, p2) = ljung_box(&r, 50, 2);
    // Measured |Q - 3133/1176| = 8.9e-16; relative p errors 0 (2 dof) and 2.2e-16 (4 dof).
    assert!((q - q_exact).abs() < 1e-14, "{q}");
    let p2_exact = (-q_exact / 2.0).exp();
    assert!((p2 / p2_exact - 1.0).abs() < 2e-15, "{p2} vs {p2_exact}");
    let (q4, p4) = ljung_box(&r, 50, 4);
    let p4_exact = (-q_exact / 2.0).exp() * (1.0 + q_exact / 2.0);
    assert_eq!(q4, q);
    assert!((p4 / p4_exact - 1.0).abs() < 2e-15, "{p4} vs {p4_exact}");
    assert!((p2 - 0.263934).abs() < 1e-6 && (p4 - 0.615508).abs() < 1e-6);
}
