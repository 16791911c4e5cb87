//! Frequency-response estimates against closed forms: `spa` and `etfe` on a known discrete transfer function, and the best linear approximation of a coupled 2x2 plant under feedback.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::f64::consts::TAU;
use std::time::Instant;

use nalgebra::Complex;
use plantbench::freq::{
    bla, etfe, multisine_bins, random_phase_multisine, spa, Frf, Periodic, Realisation,
};
use plantbench::linsys::{poly, BfFilter};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// `G(q) = 0.5 q^-1 / (1 - 1.5 q^-1 + 0.7 q^-2)`.
const B: [f64; 2] = [0.0, 0.5];
const F: [f64; 3] = [1.0, -1.5, 0.7];
const TS: f64 = 0.01;

fn closed_form(b: &[f64], f: &[f64], hz: f64) -> Complex<f64> {
    let q_inv = Complex::from_polar(1.0, -TAU * hz * TS);
    poly::eval(b, q_inv) / poly::eval(f, q_inv)
}

fn gaussian(n: usize, std: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let d = Normal::new(0.0, std).unwrap();
    (0..n).map(|_| d.sample(rng)).collect()
}

fn plus(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + y).collect()
}

/// `|G_est - G| / |G|` at each of the estimate's frequencies, for input `input`.
fn relative_errors(frf: &Frf, input: usize) -> Vec<f64> {
    frf.frequencies_hz
        .iter()
        .zip(&frf.response[input])
        .map(|(hz, g)| {
            let truth = closed_form(&B, &F, *hz);
            (g - truth).norm() / truth.norm()
        })
        .collect()
}

/// The errors at the frequencies where `coherence` exceeds 0.9.
fn where_coherent(errors: &[f64], coherence: &[f64]) -> Vec<f64> {
    errors
        .iter()
        .zip(coherence)
        .filter(|(_, c)| **c > 0.9)
        .map(|(e, _)| *e)
        .collect()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

#[test]
fn spa_and_etfe_agree_with_the_closed_form_on_white_noise() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let u = gaussian(4000, 1.0, &mut rng);
    let clean = BfFilter::filter(&B, &F, &u);
    let y = plus(&clean, &gaussian(4000, 0.05, &mut rng));

    let s = spa(&y, &[&u], TS, None).unwrap();
    assert_eq!(s.frequencies_hz.len(), 128);
    assert!((s.frequencies_hz[0] - 50.0 / 128.0).abs() < 1e-12);
    assert!((s.frequencies_hz[127] - 50.0).abs() < 1e-12);
    assert!(s.method.contains("M = 30"));
    let coherent = where_coherent(&relative_errors(&s, 0), &s.coherence[0]);
    // Measured: 114 of 128 frequencies coherent (the lag window's bias lowers the coherence at
    // the resonance), median error 0.019 there, worst 0.097.
    assert!(coherent.len() >= 100);
    assert!(median(coherent.clone()) < 0.1);
    assert!(max(&coherent) < 0.5);

    // The raw ratio is not smoothed: its error is the noise over the input's DFT (measured
    // median 0.106, 0.017 without noise, from the record's ends).
    let e = etfe(&y, &[&u], TS, None).unwrap();
    assert_eq!(e.frequencies_hz, s.frequencies_hz);
    assert!(e.coherence.is_empty());
    assert!(median(relative_errors(&e, 0)) < 0.5);
    let e = etfe(&clean, &[&u], TS, None).unwrap();
    assert!(median(relative_errors(&e, 0)) < 0.1);
}

#[test]
fn spa_separates_three_inputs_in_a_few_milliseconds() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let u: Vec<Vec<f64>> = (0..3).map(|_| gaussian(4000, 1.0, &mut rng)).collect();
    let y = u.iter().fold(gaussian(4000, 0.05, &mut rng), |acc, ui| {
        plus(&acc, &BfFilter::filter(&B, &F, ui))
    });
    let inputs: Vec<&[f64]> = u.iter().map(Vec::as_slice).collect();
    let mut frf = None;
    let best = (0..5)
        .map(|_| {
            let start = Instant::now();
            frf = Some(spa(&y, &inputs, TS, None).unwrap());
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min);
    // Measured 0.33 ms on a loaded 2-core machine (an ARX grid na, nb 1..10 on the same
    // record takes 4 to 10 ms there).
    assert!(best < 0.005, "{best} s");
    let frf = frf.unwrap();
    for i in 0..3 {
        let coherent = where_coherent(&relative_errors(&frf, i), &frf.coherence[i]);
        // Measured per input: 114 coherent frequencies, median 0.015 to 0.021, worst 0.12.
        assert!(coherent.len() >= 100, "input {i}: {}", coherent.len());
        assert!(median(coherent.clone()) < 0.2, "input {i}");
        assert!(max(&coherent) < 0.6, "input {i}");
    }
}

#[test]
fn periodic_etfe_is_exact_at_the_excited_bins() {
    let (period, periods) = (512, 8);
    let bins = multisine_bins(period, TS, (0.5, 40.0));
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let one = random_phase_multisine(period, &bins, 1.0, 0.0, &mut rng);
    let u: Vec<f64> = one.iter().copied().cycle().take(period * periods).collect();
    let clean = BfFilter::filter(&B, &F, &u);
    let settings = Periodic {
        period_samples: period,
        settle_samples: period,
    };

    let e = etfe(&clean, &[&u], TS, Some(settings)).unwrap();
    assert_eq!(e.frequencies_hz.len(), bins.len());
    for (hz, k) in e.frequencies_hz.iter().zip(&bins) {
        assert!((hz - *k as f64 / (period as f64 * TS)).abs() < 1e-9);
    }
    // Measured: worst relative error 2.8e-15, coherence 1 - 9e-16 (7 periods).
    assert!(max(&relative_errors(&e, 0)) < 3e-14);
    assert!(e.coherence[0].iter().all(|c| *c > 1.0 - 1e-14));

    let noisy = plus(&clean, &gaussian(clean.len(), 0.05, &mut rng));
    let e = etfe(&noisy, &[&u], TS, Some(settings)).unwrap();
    let errors = relative_errors(&e, 0);
    // Measured: median 0.022, worst 0.19 (7 periods averaged).
    assert!(median(errors.clone()) < 0.2);
    assert!(max(&errors) < 1.0);
}

/// A strictly proper SISO transfer function `b / f` (`b[0] = 0`) stepped by hand, so its
/// output at t is known before its input at t (which the controller computes from it).
struct Lag {
    b: Vec<f64>,
    f: Vec<f64>,
    u: Vec<f64>,
    y: Vec<f64>,
}

impl Lag {
    fn new(b: &[f64], f: &[f64]) -> Self {
        Self {
            b: b.to_vec(),
            f: f.to_vec(),
            u: Vec::new(),
            y: Vec::new(),
        }
    }

    /// `y(t)` from the inputs before t.
    fn output(&mut self) -> f64 {
        let t = self.y.len();
        let mut y = 0.0;
        for (k, b) in self.b.iter().enumerate().skip(1).filter(|(k, _)| *k <= t) {
            y += b * self.u[t - k];
        }
        for (k, f) in self.f.iter().enumerate().skip(1).filter(|(k, _)| *k <= t) {
            y -= f * self.y[t - k];
        }
        self.y.push(y);
        y
    }

    fn input(&mut self, u: f64) {
        self.u.push(u);
    }
}

/// `y_i = sum_j G_ij u_j`.
fn plant() -> [[(Vec<f64>, Vec<f64>); 2]; 2] {
    [
        [
            (vec![0.0, 0.4], vec![1.0, -0.6]),
            (vec![0.0, 0.0, 0.1], vec![1.0, -0.8]),
        ],
        [
            (vec![0.0, 0.15], vec![1.0, -0.7]),
            (vec![0.0, 0.3, 0.1], vec![1.0, -1.2, 0.5]),
        ],
    ]
}

/// The plant under PI control per loop, `u_i = C_i (r_i - y_i)`, driven by references `r`,
/// with `noise` added to the measured (and fed back) outputs: the inputs and outputs.
fn closed_loop(r: &[Vec<f64>; 2], noise: &[Vec<f64>; 2]) -> ([Vec<f64>; 2], [Vec<f64>; 2]) {
    let (kp, ki) = ([0.5, 0.4], [0.1, 0.08]);
    let mut g = plant().map(|row| row.map(|(b, f)| Lag::new(&b, &f)));
    let n = r[0].len();
    let (mut u, mut y) = ([vec![0.0; n], vec![0.0; n]], [vec![0.0; n], vec![0.0; n]]);
    let mut last_e = [0.0; 2];
    for t in 0..n {
        for i in 0..2 {
            y[i][t] = g[i][0].output() + g[i][1].output() + noise[i][t];
        }
        for i in 0..2 {
            let e = r[i][t] - y[i][t];
            let previous = if t > 0 { u[i][t - 1] } else { 0.0 };
            u[i][t] = previous + kp[i] * (e - last_e[i]) + ki[i] * e;
            last_e[i] = e;
        }
        for row in &mut g {
            for (j, lag) in row.iter_mut().enumerate() {
                lag.input(u[j][t]);
            }
        }
    }
    (u, y)
}

const PERIOD: usize = 512;
const SETTLE_PERIODS: usize = 2;

/// Per output, the realisations of `count` closed-loop runs with independent random-phase
/// multisine references on both loops.
fn experiments(count: usize, noise_std: f64, seed: u64) -> ([Vec<Realisation>; 2], Vec<usize>) {
    let periods = SETTLE_PERIODS + 3;
    let bins = multisine_bins(PERIOD, TS, (0.2, 30.0));
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = [Vec::new(), Vec::new()];
    for _ in 0..count {
        let r = [0, 1].map(|_| {
            let one = random_phase_multisine(PERIOD, &bins, 1.0, 0.0, &mut rng);
            one.iter()
                .copied()
                .cycle()
                .take(PERIOD * periods)
                .collect::<Vec<f64>>()
        });
        let noise = [0, 1].map(|_| gaussian(PERIOD * periods, noise_std, &mut rng));
        let (u, y) = closed_loop(&r, &noise);
        for (i, o) in out.iter_mut().enumerate() {
            o.push(Realisation {
                references: r.to_vec(),
                inputs: u.to_vec(),
                output: y[i].clone(),
            });
        }
    }
    (out, bins)
}

/// `|G_est - G_ij| / |G_ij|` over the bins and the four responses.
fn bla_errors(realisations: &[Vec<Realisation>; 2], bins: &[usize]) -> Vec<f64> {
    let plant = plant();
    let mut errors = Vec::new();
    for (i, per_output) in realisations.iter().enumerate() {
        let frf = bla(per_output, PERIOD, SETTLE_PERIODS, bins, TS).unwrap();
        assert_eq!(frf.response.len(), 2);
        for (j, (b, f)) in plant[i].iter().enumerate() {
            for (hz, g) in frf.frequencies_hz.iter().zip(&frf.response[j]) {
                let truth = closed_form(b, f, *hz);
                errors.push((g - truth).norm() / truth.norm());
            }
        }
    }
    errors
}

#[test]
fn the_bla_recovers_a_coupled_plant_under_feedback() {
    let (runs, bins) = experiments(3, 0.0, 21);
    // The loop is closed: the inputs answer the outputs, and are far from the references.
    let (u0, r0) = (&runs[0][0].inputs[0], &runs[0][0].references[0]);
    assert!(u0.iter().zip(r0).any(|(u, r)| (u - r).abs() > 0.1));
    // Measured: worst 1.4e-13 over 152 bins x 4 responses. The round-off grows with the
    // conditioning of Phi_ur at a bin (with 2 realisations, 2e-12 to 6e-11 over 5 seeds).
    let exact = max(&bla_errors(&runs, &bins));
    assert!(exact < 2e-12, "{exact}");

    // With output noise (fed back through the controllers): measured median 0.024.
    let (runs, bins) = experiments(4, 0.02, 22);
    assert!(median(bla_errors(&runs, &bins)) < 0.2);

    // One realisation cannot separate two inputs.
    assert!(bla(&runs[0][..1], PERIOD, SETTLE_PERIODS, &bins, TS).is_err());
}
