//! A parametric model's frequency response, and the error of one response against another.

use std::f64::consts::TAU;

use nalgebra::Complex;

use super::{Frf, FrfError};
use crate::ident::PolyModel;
use crate::linsys::poly;

/// The frequency response of a parametric model with its delays, per input:
/// `G_i(e^{j 2 pi f Ts}) = B_i / (A F_i)` at each of `frequencies_hz` (the noise model C/D is
/// not part of it).
pub fn model_response(model: &PolyModel, frequencies_hz: &[f64]) -> Vec<Vec<Complex<f64>>> {
    let parts = model.parts();
    let ts = parts.sample_time_secs;
    parts
        .b
        .iter()
        .zip(&parts.f)
        .map(|(b, f)| {
            frequencies_hz
                .iter()
                .map(|hz| {
                    let q_inv = Complex::from_polar(1.0, -TAU * hz * ts);
                    poly::eval(b, q_inv) / (poly::eval(&parts.a, q_inv) * poly::eval(f, q_inv))
                })
                .collect()
        })
        .collect()
}

/// Per input (those both `model` and `reference` have), the mean relative error
/// `mean |G - G_ref| / |G_ref|` and the worst gain error `|20 log10 |G| - 20 log10 |G_ref||` [dB]
/// over the reference's frequencies inside `band_hz` (inclusive). `model` holds one value per
/// reference frequency. Frequencies where `|G_ref| == 0` or either value is non-finite are
/// skipped and not counted; with none left the figures are NaN and `frequencies` is 0. A
/// model gain of exactly zero counts as the smallest positive `f64` (a huge but finite dB
/// error). Inputs without a name in `input_names` are called `u1`, `u2`, ...
pub fn frf_error(
    model: &[Vec<Complex<f64>>],
    reference: &Frf,
    band_hz: (f64, f64),
    input_names: &[String],
) -> Vec<FrfError> {
    model
        .iter()
        .zip(&reference.response)
        .enumerate()
        .map(|(i, (g, g_ref))| {
            let (mut relative, mut worst, mut count) = (0.0, 0.0_f64, 0);
            for ((f, m), r) in reference.frequencies_hz.iter().zip(g).zip(g_ref) {
                let usable = m.re.is_finite() && m.im.is_finite() && r.re.is_finite();
                if !(usable && r.im.is_finite() && r.norm() > 0.0) {
                    continue;
                }
                if *f < band_hz.0 || *f > band_hz.1 {
                    continue;
                }
                relative += (m - r).norm() / r.norm();
                let db = |z: &Complex<f64>| 20.0 * z.norm().max(f64::MIN_POSITIVE).log10();
                worst = worst.max((db(m) - db(r)).abs());
                count += 1;
            }
            let (mean, worst) = if count == 0 {
                (f64::NAN, f64::NAN)
            } else {
                (relative / count as f64, worst)
            };
            FrfError {
                input: input_names
                    .get(i)
                    .cloned()
                    .unwrap_or_else(|| format!("u{}", i + 1)),
                mean_relative_error: mean,
                worst_gain_error_db: worst,
                frequencies: count,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(re: f64, im: f64) -> Complex<f64> {
        Complex::new(re, im)
    }

    #[test]
    fn hand_values_give_hand_errors() {
        let reference = Frf {
            method: "hand".into(),
            frequencies_hz: vec![1.0, 2.0, 3.0, 4.0, 5.0],
            response: vec![
                vec![
                    c(1.0, 0.0),
                    c(0.0, 2.0),
                    c(0.0, 0.0),
                    c(f64::NAN, 0.0),
                    c(1.0, 1.0),
                ],
                vec![c(1.0, 0.0); 5],
            ],
            coherence: Vec::new(),
        };
        // Input 1: twice the reference (a 2x gain error: 6.02 dB, relative error 1) at 1 and
        // 2 Hz; 3 Hz (zero reference) and 4 Hz (NaN) skipped; 5 Hz outside the band.
        // Input 2: exact except a NaN model value.
        let model = vec![
            vec![
                c(2.0, 0.0),
                c(0.0, 4.0),
                c(1.0, 0.0),
                c(1.0, 0.0),
                c(9.0, 0.0),
            ],
            vec![
                c(1.0, 0.0),
                c(f64::NAN, 0.0),
                c(1.0, 0.0),
                c(1.0, 0.0),
                c(1.0, 0.0),
            ],
        ];
        let e = frf_error(&model, &reference, (1.0, 4.0), &["a".to_string()]);
        assert_eq!(e.len(), 2);
        assert_eq!((e[0].input.as_str(), e[0].frequencies), ("a", 2));
        assert!((e[0].mean_relative_error - 1.0).abs() < 1e-15);
        assert!((e[0].worst_gain_error_db - 6.0206).abs() < 1e-4);
        assert_eq!((e[1].input.as_str(), e[1].frequencies), ("u2", 3));
        assert_eq!(
            (e[1].mean_relative_error, e[1].worst_gain_error_db),
            (0.0, 0.0)
        );
        let none = frf_error(&model, &reference, (10.0, 20.0), &[]);
        assert!(none[0].mean_relative_error.is_nan() && none[0].frequencies == 0);
    }

    #[test]
    fn a_pure_delay_has_unit_gain_and_linear_phase() {
        let ts = 0.01;
        let m = PolyModel::arx(vec![1.0], vec![vec![0.0, 0.0, 0.0, 1.0]], vec![3], ts).unwrap();
        let freqs: Vec<f64> = (1..=20).map(|k| k as f64 * 2.0).collect();
        let g = model_response(&m, &freqs);
        assert_eq!((g.len(), g[0].len()), (1, 20));
        for (f, z) in freqs.iter().zip(&g[0]) {
            assert!((z.norm() - 1.0).abs() < 1e-14);
            // Phase -2 pi f 3 Ts, compared on the unit circle (no wrapping question).
            let expected = Complex::from_polar(1.0, -TAU * f * 3.0 * ts);
            assert!((z - expected).norm() < 1e-12, "{f} Hz");
        }
        // A first-order lag at DC: B(1) / A(1).
        let lag = PolyModel::arx(vec![1.0, -0.5], vec![vec![0.0, 0.25]], vec![1], ts).unwrap();
        assert!((model_response(&lag, &[0.0])[0][0] - 0.5).norm() < 1e-15);
    }
}
