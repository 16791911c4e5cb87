//! The tendon chain against beam theory, PCC geometry and cable physics.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use plantbench::plant::Plant;
use plantbench::scenario::robot::tendon::TendonDescription;
use plantbench::sim::pcc::Pcc;
use plantbench::sim::{TendonOptions, TendonPlant};

fn chain(springs: usize) -> TendonDescription {
    let mut d = TendonDescription::load(
        &common::root().join(format!("robots/tendon/tendon{springs}.toml")),
    )
    .expect("loads");
    d.file.camera = Default::default();
    d.file.outputs = [
        "theta",
        "phi",
        "arc_length",
        "tension1",
        "tension2",
        "tension3",
        "length1",
        "length2",
        "length3",
    ]
    .map(String::from)
    .to_vec();
    d
}

fn plant(d: TendonDescription, gravity: [f64; 3]) -> TendonPlant {
    TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: gravity,
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

/// Hold length commands for `secs`; returns the last output.
fn hold(p: &mut TendonPlant, l: [f64; 3], secs: f64) -> Vec<f64> {
    let n = (secs / p.sample_time_secs()).round() as usize;
    let mut y = p.observe();
    for _ in 0..n {
        y = p.step(&l).expect("step");
    }
    y
}

const ZERO_G: [f64; 3] = [0.0; 3];

#[test]
fn unpulled_chain_stays_straight_under_axial_gravity() {
    for (springs, g) in [(1, -9.81), (5, 9.81), (3, 9.81)] {
        let mut p = plant(chain(springs), [0.0, 0.0, g]);
        let rest = p.rest_length();
        hold(&mut p, [rest; 3], 2.0);
        let theta = p.true_pcc().theta.to_degrees();
        println!("{springs} springs, gravity {g} along z: theta {theta:.2e} deg");
        // Measured: 0 exactly (the load is symmetric); the bar sits above f32 rounding.
        assert!(theta < 1e-4, "theta {theta} deg");
    }
}

/// Cantilever tip deflection: distributed spring weight w over L plus the disks as point
/// loads P_k at a_k: w L^4 / (8 EI) + sum P_k a_k^2 (3 L - a_k) / (6 EI), with EI = k_b L_s.
fn cantilever_tip(d: &TendonDescription, g: f64) -> f64 {
    let f = &d.file;
    let ls = f.spring.free_length_m;
    let l = ls * f.springs as f64;
    let ei = f.spring.bending_stiffness() * ls;
    let w = f.spring.mass_kg() / ls * g;
    let mut delta = w * l.powi(4) / (8.0 * ei);
    for k in 1..=f.springs {
        let a = ls * k as f64;
        delta += f.disk.mass_kg * g * a * a * (3.0 * l - a) / (6.0 * ei);
    }
    delta
}

#[test]
fn lateral_gravity_sag_matches_cantilever_formula() {
    for springs in [1, 3] {
        let d = chain(springs);
        let expected = cantilever_tip(&d, 1.0);
        let mut p = plant(d, [1.0, 0.0, 0.0]);
        let slack = p.rest_length() + 0.01;
        hold(&mut p, [slack; 3], 8.0);
        let tip = p.disk_pose(springs).translation.vector;
        let section = p.description().section_length_m();
        println!(
            "{springs} springs: tip sag {:.4e} m, cantilever {expected:.4e} m ({:.1} % of L)",
            tip.x,
            100.0 * expected / section
        );
        assert!(expected / section < 0.05, "small-deflection regime");
        // Measured: -1.95 % (1 spring), -0.36 % (3 springs): four rigid links per spring
        // bend by the midpoint rule, 1.6 % stiffer than the beam under a tip load. The chain's
        // own rigid-link closed form holds to 2e-6 (tests/tendon_joint_models.rs).
        assert!(
            (tip.x / expected - 1.0).abs() < 0.03,
            "sag {} vs {expected}",
            tip.x
        );
        assert!(
            p.tensions().iter().all(|&t| t == 0.0),
            "slack tendons pull nothing"
        );
    }
}

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

#[test]
fn pulling_one_tendon_bends_toward_it_monotonically() {
    for tendon in 0..3 {
        let mut p = plant(chain(3), ZERO_G);
        let rest = p.rest_length();
        let azimuth = [0.0, 120.0, 240.0][tendon];
        let mut last_theta = 0.0;
        for pull_mm in [2.0, 4.0, 6.0, 8.0] {
            let mut l = [rest; 3];
            l[tendon] = rest - pull_mm / 1000.0;
            hold(&mut p, l, 1.5);
            let pcc = p.true_pcc();
            let phi_err = wrap_deg(pcc.phi.to_degrees() - azimuth);
            println!(
                "tendon {} pulled {pull_mm} mm: theta {:.2} deg, phi {:.4} deg (azimuth {azimuth})",
                tendon + 1,
                pcc.theta.to_degrees(),
                pcc.phi.to_degrees()
            );
            assert!(pcc.theta > last_theta, "theta grows with the pull");
            // Measured: below 5e-5 deg (prints 0.0000) for every pull; the revolute-pair
            // chain was up to 0.09 deg off, from its X-then-Y order.
            assert!(
                phi_err.abs() < 5e-4,
                "bends toward the pulled tendon: {phi_err} deg"
            );
            last_theta = pcc.theta;
        }
    }
}

#[test]
fn equal_pulls_compress_without_bending() {
    let d = chain(3);
    // Closed form: the three tensions T = k_c (pull - s) compress the N springs in series,
    // s = N 3 T / k_a, so s = pull 3 N k_c / (k_a + 3 N k_c).
    let (n, ka, kc) = (
        d.file.springs as f64,
        d.file.spring.axial_stiffness(),
        d.file.tendons.stiffness_n_per_m,
    );
    let pull = 0.004;
    let s_expected = pull * 3.0 * n * kc / (ka + 3.0 * n * kc);
    let t_expected = kc * (pull - s_expected);
    let mut p = plant(d, ZERO_G);
    let rest = p.rest_length();
    let y = hold(&mut p, [rest - pull; 3], 1.5);
    let pcc = p.true_pcc();
    let shortening = rest - pcc.length;
    println!(
        "equal 4 mm pulls: theta {:.3e} deg, shortening {:.4} mm (closed form {:.4} mm, {:+.2e}), tensions {:?} N (closed form {t_expected:.5} N, {:+.2e})",
        pcc.theta.to_degrees(),
        1e3 * shortening,
        1e3 * s_expected,
        shortening / s_expected - 1.0,
        &y[3..6],
        y[3] / t_expected - 1.0
    );
    // Measured: theta 0 exactly; shortening 3.6875 mm, -7.6e-7 off the closed form; tension
    // 0.62509 N, +9.0e-6 (pull - s is a small difference); the tensions are equal to the bit.
    assert!(pcc.theta.to_degrees() < 1e-4);
    assert!(
        (shortening / s_expected - 1.0).abs() < 5e-6,
        "shortening {shortening} m vs {s_expected} m"
    );
    for t in &y[3..6] {
        assert!(
            (t / t_expected - 1.0).abs() < 5e-5,
            "tension {t} N vs {t_expected} N"
        );
        assert!((t - y[3]).abs() < 1e-9 * y[3]);
    }
}

#[test]
fn steady_bend_follows_pcc_tendon_lengths_and_arc() {
    for springs in [3, 5] {
        let mut p = plant(chain(springs), ZERO_G);
        let rest = p.rest_length();
        hold(&mut p, [rest - 0.008, rest - 0.002, rest], 2.0);
        let pcc = p.true_pcc();
        let d = 0.012;
        let lengths = p.tendon_lengths();
        let section = p.description().section_length_m();
        let mut worst_plain: f64 = 0.0;
        let mut worst_chord: f64 = 0.0;
        for (i, sigma) in [0.0f64, 120.0, 240.0].iter().enumerate() {
            let c = (pcc.phi - sigma.to_radians()).cos();
            let plain = pcc.length - pcc.theta * d * c;
            let n = springs as f64;
            let chord = 2.0 * n * (pcc.length / pcc.theta - d * c) * (pcc.theta / (2.0 * n)).sin();
            worst_plain = worst_plain.max((lengths[i] - plain).abs());
            worst_chord = worst_chord.max((lengths[i] - chord).abs());
        }
        let change = pcc.theta * d;
        println!(
            "{springs} springs, theta {:.1} deg: tendon length error {:.1} % (plain arc formula), {:.3} % (straight chords) of the length change",
            pcc.theta.to_degrees(),
            100.0 * worst_plain / change,
            100.0 * worst_chord / change
        );
        assert!(pcc.theta.to_degrees() > 20.0, "a real bend");
        // Measured: 2.6 / 1.8 % (plain arc), 0.003 / 0.214 % (straight chords), 3 / 5 springs.
        assert!(worst_plain < 0.05 * change);
        let chord_bar = if springs == 3 { 3e-4 } else { 5e-3 };
        assert!(worst_chord < chord_bar * change, "{worst_chord}");
        // Every disk lies on the arc fitted to the tip, within 0.1 / 2 % of the section length.
        let fit = Pcc {
            length: pcc.length,
            ..pcc
        };
        let mut worst_disk: f64 = 0.0;
        for k in 1..=springs {
            let disk = p.disk_pose(k).translation.vector;
            let nearest = (0..=2000)
                .map(|s| (fit.point_at(s as f64 / 2000.0) - disk).norm())
                .fold(f64::INFINITY, f64::min);
            worst_disk = worst_disk.max(nearest);
        }
        let tip_err = (fit.point_at(1.0) - p.disk_pose(springs).translation.vector).norm();
        println!(
            "  disks off the arc by at most {:.3} % of L, tip {:.3} % of L",
            100.0 * worst_disk / section,
            100.0 * tip_err / section
        );
        // Measured: 0.017 % (3 springs), 0.83 % (5 springs) of L.
        let bar = if springs == 3 { 1e-3 } else { 0.02 };
        assert!(worst_disk < bar * section && tip_err < bar * section);
    }
}

#[test]
fn slack_tendons_pull_nothing_and_tension_is_never_negative() {
    let mut p = plant(chain(3), [0.0, 0.0, 9.81]);
    let rest = p.rest_length();
    let mut min_t = f64::INFINITY;
    for k in 0..150 {
        let pull = 0.006 * ((k as f64) * 0.2).sin().abs();
        p.step(&[rest - pull, rest + 0.01, rest - 0.5 * pull])
            .expect("step");
        let t = p.tensions();
        assert_eq!(t[1], 0.0, "the slack tendon carries no tension");
        min_t = min_t.min(t[0]).min(t[2]);
    }
    assert!(min_t >= 0.0);
}

#[test]
fn too_large_a_time_step_for_the_stiffness_is_reported() {
    let mut d = chain(3);
    d.file.tendons.stiffness_n_per_m = 5e6;
    let mut p = TendonPlant::new(
        d,
        TendonOptions {
            physics_dt_secs: 0.004,
            sample_time_secs: 0.04,
            gravity_m_s2: ZERO_G,
            ..TendonOptions::default()
        },
    )
    .expect("builds");
    let rest = p.rest_length();
    let err = (0..500)
        .find_map(|_| p.step(&[rest - 0.01, rest, rest]).err())
        .expect("diverges");
    let msg = err.to_string();
    println!("{msg}");
    assert!(
        msg.contains("diverged at t =") && msg.contains("time step") && msg.contains("stiffness")
    );
}

#[test]
fn sixty_seconds_of_the_shipped_5_spring_aprbs_stay_finite_without_chatter() {
    use plantbench::run::Scenario;
    let s = Scenario::load(&common::root().join("scenarios/tendon5_aprbs.toml")).expect("loads");
    let e = &s.experiments[0];
    assert!(e.samples as f64 * s.file.simulation.sample_time_secs >= 60.0);
    let Some(plantbench::scenario::robot::Robot::Tendon(desc)) = &s.robot else {
        panic!("a tendon robot")
    };
    let options = TendonOptions {
        physics_dt_secs: s.file.simulation.physics_dt_secs,
        sample_time_secs: s.file.simulation.sample_time_secs,
        gravity_m_s2: s.file.simulation.gravity_m_s2,
        seed: s.file.seed,
        ..TendonOptions::default()
    };
    let mut p = TendonPlant::new(desc.clone(), options).expect("builds");
    let ds = plantbench::run::run_experiment(&mut p, e, s.file.seed, |_, _| Ok(()))
        .expect("60 s run without divergence");
    for series in &ds.series {
        assert!(
            series.values.iter().all(|v| v.is_finite()),
            "{} has non-finite samples",
            series.channel.name
        );
    }
    let theta = &ds
        .get("theta_true", plantbench::data::Role::Output)
        .expect("theta")
        .values;
    let max_theta = theta.iter().copied().fold(0.0, f64::max);
    // Real slack/taut changes happen at the APRBS switching instants (every 8 samples at
    // most); chatter would toggle every physics step.
    let switches = p.tension_switches();
    let per_second: Vec<f64> = switches.iter().map(|&n| n as f64 / 60.0).collect();
    println!("5 springs, 60 s APRBS: max theta {:.1} deg, slack/taut switches per second {per_second:.2?}", max_theta.to_degrees());
    assert!(max_theta.to_degrees() > 20.0, "the input bends the chain");
    assert!(
        per_second.iter().all(|&r| r < 5.0),
        "tension chatter: {per_second:?}"
    );
}

#[test]
fn camera_noise_and_dropped_frames_are_as_configured() {
    let mut d = chain(1);
    d.file.camera.position_noise_m = 0.001;
    d.file.camera.drop_probability = 0.3;
    d.file.outputs = vec!["tip_x".into(), "theta_true".into()];
    let mut p = TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: ZERO_G,
            seed: 5,
            ..TendonOptions::default()
        },
    )
    .expect("builds");
    let rest = p.rest_length();
    let n = 4000;
    let mut xs = Vec::with_capacity(n);
    for _ in 0..n {
        xs.push(p.step(&[rest; 3]).expect("step")[0]);
    }
    let repeats = xs.windows(2).filter(|w| w[0] == w[1]).count() as f64 / (n - 1) as f64;
    let fresh: Vec<f64> = xs
        .windows(2)
        .filter(|w| w[0] != w[1])
        .map(|w| w[1])
        .collect();
    let std = (fresh.iter().map(|x| x * x).sum::<f64>() / fresh.len() as f64).sqrt();
    println!("dropped-frame rate {repeats:.3} (configured 0.3), position noise std {std:.5} m (configured 0.001)");
    let sigma = (0.3f64 * 0.7 / n as f64).sqrt();
    assert!((repeats - 0.3).abs() < 4.0 * sigma);
    assert!((std / 0.001 - 1.0).abs() < 0.05);
}

#[test]
fn torque_input_holds_tension_equal_to_torque_over_pulley_radius() {
    let mut d = chain(1);
    d.file.motor.input = plantbench::scenario::robot::tendon::TendonInput::Torque;
    let r = d.file.motor.pulley_radius_m;
    let mut p = plant(d, ZERO_G);
    assert_eq!(p.inputs()[0].name, "tau1");
    let tau = 0.03;
    for _ in 0..100 {
        p.step(&[tau, 0.0, 0.0]).expect("step");
    }
    let t = p.tensions();
    let pcc = p.true_pcc();
    println!("motor torque {tau} N m on a {r} m pulley: tension {:.4} N (statics {:.4}), theta {:.2} deg, phi {:.2} deg", t[0], tau / r, pcc.theta.to_degrees(), pcc.phi.to_degrees());
    let rel = t[0] / (tau / r) - 1.0;
    println!("tension / (torque / radius) - 1 = {rel:.2e}");
    // Measured: 8.9e-16 (the stalled motor's torque over the cable, in f64).
    assert!(
        rel.abs() < 1e-14,
        "at rest the motor torque balances the cable: {rel}"
    );
    assert!(pcc.theta.to_degrees() > 5.0 && wrap_deg(pcc.phi.to_degrees()).abs() < 5.0);
}

/// A 3-spring chain with the shipped camera noise (0.5 mm, 0.005 rad per axis) and the phi
/// outputs of the section, its truth and every spring.
fn noisy_chain(seed: u64) -> TendonPlant {
    let mut d =
        TendonDescription::load(&common::root().join("robots/tendon/tendon3.toml")).expect("loads");
    d.file.camera.position_noise_m = 0.0005;
    d.file.camera.orientation_noise_rad = 0.005;
    d.file.outputs = [
        "theta",
        "phi",
        "theta_true",
        "phi_true",
        "phi_s1",
        "phi_s2",
        "phi_s3",
    ]
    .map(String::from)
    .to_vec();
    TendonPlant::new(
        d,
        TendonOptions {
            gravity_m_s2: ZERO_G,
            seed,
            ..TendonOptions::default()
        },
    )
    .expect("builds")
}

#[test]
fn noisy_camera_reads_no_phi_on_a_straight_chain() {
    for seed in [1, 2, 3] {
        let mut p = noisy_chain(seed);
        let rest = p.rest_length();
        let first = p.observe();
        let mut worst = [first[1], first[4], first[5], first[6]].map(f64::abs);
        let mut max_theta: f64 = first[0];
        for _ in 0..1000 {
            let y = p.step(&[rest; 3]).expect("step");
            for (w, v) in worst.iter_mut().zip([y[1], y[4], y[5], y[6]]) {
                *w = w.max(v.abs());
            }
            max_theta = max_theta.max(y[0]);
        }
        println!(
            "seed {seed}, straight for 40 s: measured theta up to {:.3} deg (threshold 1.43 deg), |phi| up to {worst:?} rad (section, springs 1-3)",
            max_theta.to_degrees()
        );
        // Without the threshold the first sample alone reads phi anywhere in +-pi.
        assert!(max_theta > 0.005, "the camera is noisy: {max_theta}");
        assert_eq!(worst, [0.0; 4], "phi moved on a straight chain");
    }
}

#[test]
fn noisy_camera_phi_tracks_phi_true_once_bent() {
    let mut p = noisy_chain(4);
    let rest = p.rest_length();
    let sigma = 0.005;
    // Ramp tendon 2 (azimuth 120 deg) in over 4 s, hold 2 s: the bend passes the threshold.
    let (n_ramp, n_hold) = (100, 50);
    let mut defined_at = None;
    let mut worst_ratio: f64 = 0.0;
    let mut worst_deg: f64 = 0.0;
    let mut worst_step_deg: f64 = 0.0;
    let mut last = p.observe();
    for k in 0..n_ramp + n_hold {
        let pull = 0.006 * ((k + 1).min(n_ramp) as f64 / n_ramp as f64);
        let y = p.step(&[rest, rest - pull, rest]).expect("step");
        let (phi, theta_true, phi_true) = (y[1], y[2], y[3]);
        if defined_at.is_none() && phi != 0.0 {
            defined_at = Some((k, y[0]));
        }
        // Beyond 10 sigma the camera's phi is the bend's direction to within its noise,
        // about sigma / theta.
        if theta_true > 10.0 * sigma {
            let err = wrap_deg((phi - phi_true).to_degrees()).abs();
            worst_ratio = worst_ratio.max(err.to_radians() * theta_true / sigma);
            worst_deg = worst_deg.max(err);
        }
        // Once defined, phi moves only with the bend and its noise: no jumps.
        if defined_at.is_some_and(|(at, _)| at < k) {
            worst_step_deg = worst_step_deg.max((phi - last[1]).to_degrees().abs());
        }
        last = y;
    }
    let (k, theta_at) = defined_at.expect("phi becomes defined once bent");
    println!(
        "phi defined from sample {k} (measured theta {:.3} deg), then steps of at most {worst_step_deg:.2} deg; beyond 10 sigma |phi - phi_true| <= {worst_deg:.2} deg = {worst_ratio:.2} sigma / theta_true; final theta_true {:.1} deg, phi {:.2} deg, phi_true {:.2} deg",
        theta_at.to_degrees(),
        last[2].to_degrees(),
        last[1].to_degrees(),
        last[3].to_degrees()
    );
    assert!(theta_at >= 0.025, "defined only above 5 sigma: {theta_at}");
    assert!(last[2].to_degrees() > 10.0, "a real bend");
    assert!(
        worst_ratio < 5.0,
        "phi off phi_true by {worst_ratio} sigma / theta"
    );
    assert!(worst_step_deg < 30.0, "phi jumped by {worst_step_deg} deg");
    assert!(wrap_deg(last[3].to_degrees() - 120.0).abs() < 1.0);
}

#[test]
fn dataset_metadata_says_how_undefined_phi_is_handled() {
    use plantbench::data::{Dataset, Role, Series};
    let p = noisy_chain(0);
    let series = p
        .outputs()
        .iter()
        .map(|c| Series {
            channel: c.clone(),
            role: Role::Output,
            values: vec![0.0],
        })
        .collect();
    let meta = Dataset {
        name: "straight".into(),
        sample_time_secs: 0.04,
        series,
    }
    .meta();
    let note = |name: &str| {
        meta.columns
            .iter()
            .find(|c| c.name == name)
            .and_then(|c| c.note.clone())
            .unwrap_or_default()
    };
    println!(
        "phi: {}\nphi_s2: {}\nphi_true: {}",
        note("phi"),
        note("phi_s2"),
        note("phi_true")
    );
    assert!(note("phi").starts_with("undefined while theta < 2.500e-2 rad (5 x theta's"));
    assert!(note("phi").contains("last defined value is held, 0 before any"));
    assert!(note("phi_s1").contains("theta_s1 < 2.500e-2 rad"));
    assert!(note("phi_s2").contains("theta_s2 < 3.536e-2 rad"));
    assert!(note("phi_true").contains("theta_true < 1.000e-9 rad"));
    assert!(note("theta").is_empty());
    let json = serde_json::to_string(&meta).expect("serialises");
    assert_eq!(json.matches("\"note\"").count(), 5, "{json}");
}
