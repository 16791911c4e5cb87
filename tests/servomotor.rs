//! The exactly discretised servomotor against its own continuous-time transfer function (9),
//! integrated independently from the polynomial coefficients by RK4.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::plant::Plant;
use plantbench::scenario::robot::ServomotorDescription;
use plantbench::sim::ServomotorPlant;

/// Unit-step response of (r4 s + r5) / (r1 s^4 + r2 s^3 + r3 s^2 + r4 s + r5) in controllable
/// canonical form, by RK4 with step `h`, sampled every `ts` for `n` samples.
fn tf_step(r: [f64; 5], ts: f64, n: usize, h: f64) -> Vec<f64> {
    let [r1, r2, r3, r4, r5] = r;
    // x1' = x2, x2' = x3, x3' = x4, x4' = (u - r5 x1 - r4 x2 - r3 x3 - r2 x4) / r1; y = r5 x1 + r4 x2.
    let f = |x: [f64; 4]| {
        [
            x[1],
            x[2],
            x[3],
            (1.0 - r5 * x[0] - r4 * x[1] - r3 * x[2] - r2 * x[3]) / r1,
        ]
    };
    let mut x = [0.0; 4];
    let per = (ts / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        out.push(r5 * x[0] + r4 * x[1]);
        for _ in 0..per {
            let add = |a: [f64; 4], k: [f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * k[i]);
            let k1 = f(x);
            let k2 = f(add(x, k1, h / 2.0));
            let k3 = f(add(x, k2, h / 2.0));
            let k4 = f(add(x, k3, h));
            x = std::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
    }
    out
}

#[test]
fn step_response_matches_the_transfer_function_of_equation_9() {
    let desc =
        ServomotorDescription::load(&common::root().join("robots/servomotor/servomotor.toml"))
            .expect("loads");
    let r = desc.closed_loop_coefficients();
    for ts in [0.01, 0.002] {
        let n = (3.0 / ts) as usize;
        let streams = plantbench::engine::RecordStreams::default();
        let mut plant = ServomotorPlant::new(desc.clone(), ts, &streams).expect("builds");
        let mut y = vec![plant.observe()[0]];
        for _ in 1..n {
            y.push(plant.step(&[1.0]).expect("step")[0]);
        }
        let reference = tf_step(r, ts, n, 2e-6);
        let worst = y
            .iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        let peak = y.iter().copied().fold(0.0, f64::max);
        println!(
            "Ts {ts}: max |y - TF step| {worst:.2e} of a unit step; peak {peak:.5}, final {:.3e} off 1",
            y[n - 1] - 1.0
        );
        // Measured: 3.5e-14 (Ts 0.01), 2.9e-14 (Ts 0.002); final value 1.9e-4 off 1 after 3 s.
        assert!(worst < 3e-13, "servomotor deviates from (9) by {worst}");
        assert!(
            (y[n - 1] - 1.0).abs() < 2e-3,
            "the PI loop reaches the set-point: {}",
            y[n - 1]
        );
        assert!(y[10] > 0.0 && peak < 1.5, "a real, stable response");
    }
}
