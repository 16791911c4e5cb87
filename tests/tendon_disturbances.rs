//! The tendon chain's disturbance sources: off they change nothing, on they have their
//! documented size, and they are reproducible by seed.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::plant::Plant;
use plantbench::scenario::robot::tendon::{TendonDescription, TendonInput};
use plantbench::sim::tendon_disturbances::{GaussMarkov, TorqueRipple};
use plantbench::sim::{TendonOptions, TendonPlant};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

const ZERO_G: [f64; 3] = [0.0; 3];

/// The shipped chain of `springs` springs with `extra` appended to its robot file.
fn robot(springs: usize, extra: &str) -> TendonDescription {
    let path = common::root().join(format!("robots/tendon/tendon{springs}.toml"));
    let text = std::fs::read_to_string(&path).expect("reads");
    TendonDescription::from_text(&path, format!("{text}\n{extra}")).expect("valid robot")
}

fn plant(d: TendonDescription, seed: u64) -> TendonPlant {
    TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: [0.0, 0.0, 9.81],
            seed,
            record: "estimation".into(),
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

/// A short, repeatable command: tendon 1 pulled 2-8 mm, switching every 0.2 s; tendon 2
/// pulled by half as much every other 0.28 s.
fn commands(rest: f64, n: usize) -> Vec<[f64; 3]> {
    (0..n)
        .map(|k| {
            let phase = (k / 5) % 4;
            let pull = [0.004, 0.008, 0.006, 0.002][phase];
            [rest - pull, rest - 0.5 * pull * ((k / 7) % 2) as f64, rest]
        })
        .collect()
}

/// Every output of every sample.
fn run(p: &mut TendonPlant, u: &[[f64; 3]]) -> Vec<Vec<f64>> {
    let mut out = vec![p.observe()];
    for c in u {
        out.push(p.step(c).expect("step"));
    }
    out
}

const OFF: &str = r#"
[disturbances.eyelet_friction]
enabled = false
coefficient = 0.15
[disturbances.torque_ripple]
enabled = false
amplitude_nm = 0.015
noise_std_nm = 0.005
[disturbances.camera_drift]
enabled = false
std_rad = 0.005
time_constant_secs = 60.0
"#;

#[test]
fn sources_switched_off_give_exactly_the_numbers_without_them() {
    let base = robot(3, "");
    let rest = plant(base.clone(), 7).rest_length();
    let u = commands(rest, 40);
    let reference = run(&mut plant(base, 7), &u);
    let off = run(&mut plant(robot(3, OFF), 7), &u);
    let empty = run(&mut plant(robot(3, "[disturbances]\n"), 7), &u);
    assert_eq!(reference, off, "enabled = false is off");
    assert_eq!(reference, empty, "an empty [disturbances] table is off");
    // A drift of zero size leaves even the camera noise realisation alone: the drift has a
    // stream of its own.
    let zero = "[disturbances.camera_drift]\nstd_rad = 0.0\ntime_constant_secs = 1.0\n";
    assert_eq!(reference, run(&mut plant(robot(3, zero), 7), &u));
}

#[test]
fn unknown_keys_and_bad_values_are_errors_naming_the_key() {
    let path = common::root().join("robots/tendon/tendon3.toml");
    let text = std::fs::read_to_string(&path).expect("reads");
    for (extra, key) in [
        (
            "[disturbances.camera_drift]\nstd_rad = 0.01\ntime_constant = 3.0\n",
            "time_constant",
        ),
        (
            "[disturbances.camera_drift]\nstd_rad = 0.01\ntime_constant_secs = 0.0\n",
            "time_constant_secs",
        ),
        (
            "[disturbances.eyelet_friction]\ncoefficient = 0.2\nstatic_coefficient = 0.1\n",
            "static_coefficient",
        ),
        ("[disturbances.backlash]\nangle_deg = 1.0\n", "backlash"),
    ] {
        let err = TendonDescription::from_text(&path, format!("{text}\n{extra}"))
            .expect_err("rejected")
            .to_string();
        println!("{err}");
        assert!(err.contains(key), "{err}");
    }
}

#[test]
fn gauss_markov_has_its_closed_form_variance_and_correlation() {
    // std 2, time constant 1 s, steps of 0.1 s: variance 4 at every step (stationary start),
    // correlation a^k with a = exp(-0.1).
    let (std, tau, dt) = (2.0, 1.0, 0.1);
    let (runs, steps, lag) = (4000, 60, 10);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut first = Vec::with_capacity(runs);
    let mut last = Vec::with_capacity(runs);
    let mut lagged = Vec::with_capacity(runs);
    for _ in 0..runs {
        let mut x = GaussMarkov::new(std, tau, dt, &mut rng);
        first.push(x.value());
        let mut series = vec![x.value()];
        for _ in 0..steps {
            series.push(x.advance(&mut rng));
        }
        last.push(series[steps]);
        lagged.push((series[steps - lag], series[steps]));
    }
    let var = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64;
    let corr = lagged.iter().map(|(a, b)| a * b).sum::<f64>() / runs as f64 / (std * std);
    let expected = (-(lag as f64) * dt / tau).exp();
    println!(
        "variance at step 0 {:.3}, at step {steps} {:.3} (closed form 4); lag-{lag} correlation {corr:.3} (closed form {expected:.3})",
        var(&first),
        var(&last)
    );
    // Standard error of a variance over 4000 draws: sqrt(2 / 4000) = 2.2 %.
    assert!((var(&first) / 4.0 - 1.0).abs() < 0.08);
    assert!((var(&last) / 4.0 - 1.0).abs() < 0.08);
    assert!((corr - expected).abs() < 0.05);
}

/// A fast 1-spring chain (2 links), camera noise off, with camera drift of `tau` seconds.
fn drifting(seed: u64, std: f64, tau: f64) -> TendonPlant {
    let mut d = robot(
        1,
        &format!("[disturbances.camera_drift]\nstd_rad = {std}\ntime_constant_secs = {tau}\n"),
    );
    d.file.links_per_spring = 2;
    d.file.camera = Default::default();
    d.file.outputs = ["theta", "phi", "theta_true", "phi_true"]
        .map(String::from)
        .to_vec();
    plant(d, seed)
}

#[test]
fn camera_drift_has_its_std_and_time_constant_and_turns_the_readout() {
    let (std, tau) = (0.005, 0.4);
    let mut p = drifting(11, std, tau);
    let rest = p.rest_length();
    // A held bend toward tendon 1, then 200 s of readouts (500 time constants).
    let pull = [rest - 0.006, rest, rest];
    for _ in 0..50 {
        p.step(&pull).expect("step");
    }
    let n = 5000;
    let mut bias = Vec::with_capacity(n);
    let (mut worst_readout, mut first_order) = (0.0f64, 0.0f64);
    for _ in 0..n {
        let y = p.step(&pull).expect("step");
        let b = p.disturbances().drift.as_ref().expect("on").bias_rad();
        // The tip's axis n(theta, phi) turned by the bias b reads theta = acos(n'_z).
        let (theta, phi) = (y[2], y[3]);
        let n = nalgebra::Vector3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        let turned = nalgebra::Rotation3::from_scaled_axis(nalgebra::Vector3::from(b)) * n;
        let predicted = turned.z.clamp(-1.0, 1.0).acos();
        worst_readout = worst_readout.max((y[0] - predicted).abs());
        // To first order theta moves by b_y cos phi - b_x sin phi.
        first_order = first_order.max((y[0] - y[2] - (b[1] * phi.cos() - b[0] * phi.sin())).abs());
        bias.push(b);
    }
    let a = (-0.04 / tau).exp();
    for axis in 0..3 {
        let x: Vec<f64> = bias.iter().map(|b| b[axis]).collect();
        let s = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        let r1 = x.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1) as f64 / (s * s);
        println!("axis {axis}: std {s:.5} rad (set {std}), lag-1 correlation {r1:.4} (closed form {a:.4})");
        // Over 500 time constants the std estimate's error is about sqrt(tau / T) = 4.5 %.
        assert!((s / std - 1.0).abs() < 0.15, "axis {axis}: {s}");
        assert!((r1 - a).abs() < 0.02, "axis {axis}: {r1}");
    }
    println!("theta readout vs the turned tip axis: worst {worst_readout:.2e} rad; vs the first-order tilt: {first_order:.2e} rad");
    assert!(worst_readout < 1e-9, "{worst_readout}");
}

#[test]
fn camera_drift_is_reproducible_by_seed_and_leaves_the_physics_alone() {
    let series = |seed: u64, std: f64| {
        let mut p = drifting(seed, std, 2.0);
        let rest = p.rest_length();
        run(&mut p, &commands(rest, 60))
    };
    let (a, b, c) = (series(4, 0.01), series(4, 0.01), series(5, 0.01));
    assert_eq!(a, b, "same seed, same numbers");
    assert_ne!(a, c, "another seed, another drift");
    let none = series(4, 0.0);
    for (with, without) in a.iter().zip(&none) {
        assert_eq!(with[2], without[2], "theta_true untouched");
        assert_eq!(with[3], without[3], "phi_true untouched");
    }
}

#[test]
fn torque_ripple_has_its_amplitude_period_and_noise() {
    let spec = robot(
        1,
        "[disturbances.torque_ripple]\namplitude_nm = 0.015\nperiods_per_rev = 180.0\nnoise_std_nm = 0.0\n",
    );
    let r = spec.file.disturbances.torque_ripple().expect("on").clone();
    let streams = TendonOptions {
        seed: 1,
        record: "estimation".into(),
        ..TendonOptions::default()
    }
    .streams();
    let mut ripple = TorqueRipple::new(&r, 1e-3, &streams);
    // One pulley revolution in 36000 steps: 180 periods, 360 sign changes per motor.
    let n = 36_000;
    let mut peak = 0.0f64;
    let mut changes = 0;
    let mut previous = [0.0f64; 3];
    for k in 0..n {
        let angle = std::f64::consts::TAU * k as f64 / n as f64;
        let t = ripple.step([angle, angle + 0.1, angle + 0.2]);
        peak = t.iter().fold(peak, |m, v| m.max(v.abs()));
        if k > 0 && t[0].signum() != previous[0].signum() {
            changes += 1;
        }
        previous = t;
    }
    println!("ripple peak {peak:.5} N m (set 0.015), sign changes per revolution {changes} (360)");
    assert!((peak / 0.015 - 1.0).abs() < 1e-4);
    assert!((changes as i64 - 360).abs() <= 1);

    // The random torque alone: stationary std and correlation time.
    let noisy = robot(
        1,
        "[disturbances.torque_ripple]\namplitude_nm = 0.0\nnoise_std_nm = 0.005\nnoise_time_constant_secs = 0.02\n",
    );
    let r = noisy.file.disturbances.torque_ripple().expect("on").clone();
    let mut ripple = TorqueRipple::new(&r, 1e-3, &streams);
    let n = 200_000;
    let x: Vec<f64> = (0..n).map(|_| ripple.step([0.0; 3])[1]).collect();
    let s = (x.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
    let lag = 20;
    let r20 = x.windows(lag + 1).map(|w| w[0] * w[lag]).sum::<f64>() / (n - lag) as f64 / (s * s);
    println!(
        "random torque std {s:.5} N m (set 0.005), lag-20 ms correlation {r20:.3} (closed form {:.3})",
        (-1.0f64).exp()
    );
    assert!((s / 0.005 - 1.0).abs() < 0.05);
    assert!((r20 - (-1.0f64).exp()).abs() < 0.05);
}

#[test]
fn torque_ripple_is_held_by_the_cable_at_rest() {
    // Torque input: at rest the cable carries the motor's torque plus its ripple (a cogging
    // detent), tension r = u + ripple(angle).
    let mut d = robot(
        1,
        "[disturbances.torque_ripple]\namplitude_nm = 0.015\nperiods_per_rev = 180.0\n",
    );
    d.file.motor.input = TendonInput::Torque;
    d.file.camera = Default::default();
    let r = d.file.motor.pulley_radius_m;
    let mut p = TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: ZERO_G,
            seed: 2,
            ..TendonOptions::default()
        },
    )
    .expect("builds");
    let u = 0.05;
    for _ in 0..150 {
        p.step(&[u, 0.0, 0.0]).expect("step");
    }
    let ripple = p.disturbances().ripple.as_ref().expect("on").torque_nm()[0];
    let held = p.tensions()[0] * r;
    println!("motor torque {u} N m, ripple {ripple:+.5} N m, cable holds {held:.5} N m");
    assert!(ripple.abs() <= 0.015 + 1e-12);
    assert!((held - u - ripple).abs() < 1e-6, "{held} vs {}", u + ripple);
}

/// A 3-spring chain in zero gravity, camera noise off, with eyelet friction `mu`.
fn rubbing(mu: f64) -> TendonPlant {
    let mut d = robot(
        3,
        &format!("[disturbances.eyelet_friction]\ncoefficient = {mu}\n"),
    );
    d.file.camera = Default::default();
    TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: ZERO_G,
            seed: 3,
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

/// Ramp tendon 1's pull at 2 mm/s through `pulls` (metres); returns the pull reached.
fn ramp(p: &mut TendonPlant, pulls: &[f64]) -> f64 {
    let rest = p.rest_length();
    let step = 0.002 * p.sample_time_secs();
    let mut at = 0.0f64;
    for &target in pulls {
        while (target - at).abs() > 1e-12 {
            at += (target - at).clamp(-step, step);
            p.step(&[rest - at, rest, rest]).expect("step");
        }
    }
    at
}

/// Hold tendon 1's pull for 1 s; the bend [rad].
fn hold(p: &mut TendonPlant, pull: f64) -> f64 {
    let rest = p.rest_length();
    for _ in 0..25 {
        p.step(&[rest - pull, rest, rest]).expect("step");
    }
    p.true_pcc().theta
}

/// Tip-to-base tension ratio of tendon 1, its capstan value and the Dahl states.
fn capstan(p: &TendonPlant, mu: f64, sign: f64) -> (f64, f64, Vec<f64>) {
    let f = p.disturbances().friction.as_ref().expect("on");
    let (seg, wraps) = (f.segments_n(0), f.wraps_rad(0));
    let inner: f64 = wraps[1..].iter().sum();
    println!(
        "pieces {seg:.4?} N, wraps {wraps:.4?} rad, Dahl states {:.3?}",
        f.states(0)
    );
    (
        seg[seg.len() - 1] / seg[0],
        (sign * mu * inner).exp(),
        f.states(0).to_vec(),
    )
}

#[test]
fn eyelet_friction_follows_the_capstan_law_and_leaves_tension_hysteresis() {
    let mu = 0.15;
    // Pulled in slowly: the tension falls from base to tip by exp(-mu sum beta) over the
    // intermediate eyelets (the base eyelet's friction is the motor's).
    let mut pulled = rubbing(mu);
    let pull = ramp(&mut pulled, &[0.006]);
    let (ratio, law, states) = capstan(&pulled, mu, -1.0);
    println!("pulling: tip/base {ratio:.4}, capstan {law:.4}");
    assert!(states.iter().all(|&s| s > 0.95), "{states:?}");
    assert!((ratio.ln() / law.ln() - 1.0).abs() < 0.05);
    let theta_pull = hold(&mut pulled, pull);

    // Let out from a larger pull: the tip side now carries more.
    let mut released = rubbing(mu);
    let pull = ramp(&mut released, &[0.009, 0.006]);
    let (ratio, law, states) = capstan(&released, mu, 1.0);
    println!("releasing: tip/base {ratio:.4}, capstan {law:.4}");
    assert!(states.iter().all(|&s| s < -0.95), "{states:?}");
    assert!((ratio.ln() / law.ln() - 1.0).abs() < 0.05);
    let theta_release = hold(&mut released, pull);

    // With length input the cable's path is set by the motor, so the section's bend barely
    // moves; what friction leaves is in the tensions: the motor holds more after pulling.
    let (t_pull, t_release) = (pulled.tensions()[0], released.tensions()[0]);
    println!(
        "6 mm pull held: theta {:.3} / {:.3} deg, motor-side tension {t_pull:.4} / {t_release:.4} N (pulled / released)",
        theta_pull.to_degrees(),
        theta_release.to_degrees()
    );
    assert!(t_pull > t_release);
    let mut a = rubbing(0.0);
    let p = ramp(&mut a, &[0.006]);
    hold(&mut a, p);
    let mut b = rubbing(0.0);
    let p = ramp(&mut b, &[0.009, 0.006]);
    hold(&mut b, p);
    let (f_pull, f_release) = (a.tensions()[0], b.tensions()[0]);
    println!("without friction: {f_pull:.4} / {f_release:.4} N");
    assert!((f_pull - f_release).abs() < 0.1 * (t_pull - t_release));
}

/// The 3-spring chain with torque input, zero gravity, camera off, eyelet friction `mu`.
fn torqued(mu: f64) -> TendonPlant {
    let mut d = robot(
        3,
        &format!("[disturbances.eyelet_friction]\ncoefficient = {mu}\n"),
    );
    d.file.camera = Default::default();
    d.file.motor.input = TendonInput::Torque;
    TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: ZERO_G,
            seed: 3,
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

/// Ramp motor 1's torque through `torques` at 0.02 N m/s, hold 1 s; the bend [rad].
fn torque_through(p: &mut TendonPlant, torques: &[f64]) -> f64 {
    let step = 0.02 * p.sample_time_secs();
    let mut at = 0.0f64;
    for &target in torques {
        while (target - at).abs() > 1e-12 {
            at += (target - at).clamp(-step, step);
            p.step(&[at, 0.0, 0.0]).expect("step");
        }
    }
    for _ in 0..25 {
        p.step(&[at, 0.0, 0.0]).expect("step");
    }
    p.true_pcc().theta
}

#[test]
fn eyelet_friction_gives_torque_driven_bends_hysteresis() {
    // With torque input the motor sets the tension at the base and friction takes
    // exp(-+mu sum beta) of it before the tip: loading then unloading to the same torque the
    // section rests at two bends.
    let mu = 0.15;
    let loaded = torque_through(&mut torqued(mu), &[0.02]);
    let unloaded = torque_through(&mut torqued(mu), &[0.03, 0.02]);
    let free_loaded = torque_through(&mut torqued(0.0), &[0.02]);
    let free_unloaded = torque_through(&mut torqued(0.0), &[0.03, 0.02]);
    let hysteresis = unloaded - loaded;
    println!(
        "theta at 0.02 N m: {:.3} deg loaded, {:.3} deg unloaded ({:.1} % of the bend, friction {mu}); {:.4} / {:.4} deg without",
        loaded.to_degrees(),
        unloaded.to_degrees(),
        100.0 * hysteresis / loaded,
        free_loaded.to_degrees(),
        free_unloaded.to_degrees()
    );
    assert!(hysteresis > 0.01 * loaded);
    assert!((free_unloaded - free_loaded).abs() < 0.1 * hysteresis);
}

#[test]
fn eyelet_friction_stays_stable_under_aprbs() {
    // The shipped 3-spring chain with every source on, 20 s of APRBS-like switching: finite,
    // and the tendons switch between slack and taut about as often as without the sources
    // (tendon 3 rests at its slack length, so ringing toggles it), far from the one switch
    // per physics step of chatter.
    let switches = |file: &str| {
        let d = TendonDescription::load(&common::root().join(file)).expect("loads");
        let mut p = plant(d, 9);
        let rest = p.rest_length();
        let out = run(&mut p, &commands(rest, 500));
        assert!(out.iter().flatten().all(|v| v.is_finite()));
        p.tension_switches().map(|n| n as f64 / 20.0)
    };
    let on = switches("robots/tendon/tendon3_disturbed.toml");
    let off = switches("robots/tendon/tendon3.toml");
    println!("20 s, slack/taut switches per second: {on:.2?} with friction, ripple and drift, {off:.2?} without");
    for (a, b) in on.iter().zip(&off) {
        assert!(*a < 25.0 && *a <= 2.0 * b + 2.0, "{on:?} vs {off:?}");
    }
}
