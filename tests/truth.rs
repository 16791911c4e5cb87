//! The truth measurement (`run::truth`): the best linear approximation from multisines on a
//! noise-free twin, against plants whose frequency response is known in closed form.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use nalgebra::Complex;
use plantbench::channel::{Channel, Unit};
use plantbench::engine::RecordStreams;
use plantbench::error::Result;
use plantbench::plant::Plant;
use plantbench::run::truth::{drives_of, measure, TruthDrive};
use plantbench::scenario::controller::PidSpec;
use plantbench::scenario::identify::TruthSpec;
use plantbench::scenario::robot::Robot;

/// First-order blocks `b q^-1 / (1 - a q^-1)` from input j to output i.
const BLOCKS: [[(f64, f64); 2]; 2] = [[(0.9, 0.2), (0.6, 0.05)], [(0.5, -0.1), (0.8, 0.3)]];

/// A coupled two-input two-output linear plant: `y_i = sum_j G_ij u_j`.
struct Coupled {
    x: [[f64; 2]; 2],
    inputs: Vec<Channel>,
    outputs: Vec<Channel>,
}

impl Coupled {
    fn new() -> Self {
        Self {
            x: [[0.0; 2]; 2],
            inputs: vec![Channel::new("u1", Unit::V), Channel::new("u2", Unit::V)],
            outputs: vec![Channel::new("y1", Unit::Rad), Channel::new("y2", Unit::Rad)],
        }
    }
    fn y(&self) -> Vec<f64> {
        (0..2).map(|i| self.x[i][0] + self.x[i][1]).collect()
    }
}

impl Plant for Coupled {
    fn name(&self) -> &str {
        "coupled"
    }
    fn inputs(&self) -> &[Channel] {
        &self.inputs
    }
    fn outputs(&self) -> &[Channel] {
        &self.outputs
    }
    fn sample_time_secs(&self) -> f64 {
        0.01
    }
    fn observe(&mut self) -> Vec<f64> {
        self.y()
    }
    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        for (i, row) in BLOCKS.iter().enumerate() {
            for (j, (a, b)) in row.iter().enumerate() {
                self.x[i][j] = a * self.x[i][j] + b * u[j];
            }
        }
        Ok(self.y())
    }
}

fn closed_form(i: usize, j: usize, f_hz: f64, ts: f64) -> Complex<f64> {
    let (a, b) = BLOCKS[i][j];
    let z1 = Complex::from_polar(1.0, -std::f64::consts::TAU * f_hz * ts);
    b * z1 / (1.0 - a * z1)
}

fn pi(kp: f64, ki: f64) -> PidSpec {
    PidSpec {
        kp,
        ki,
        kd: 0.0,
        derivative_filter_secs: 0.01,
        output_limit: 1e6,
        anti_windup: true,
    }
}

#[test]
fn the_truth_recovers_a_coupled_two_by_two_plant_under_feedback() {
    let drives: Vec<TruthDrive> = (0..2)
        .map(|k| TruthDrive {
            input: k,
            track: Some((k, pi(0.8, 2.0))),
            channel: format!("y{}", k + 1),
            offset: 0.1 * k as f64,
            rms: 1.0,
            band_hz: (0.0, 20.0),
        })
        .collect();
    let make = || -> Result<Box<dyn Plant>> { Ok(Box::new(Coupled::new())) };
    let spec = TruthSpec::default();
    let run = measure(&make, &drives, 4000, &spec, &RecordStreams::default()).unwrap();
    assert_eq!(
        run.period_samples, 1000,
        "3 x 4000 samples over 4 x 3 periods"
    );
    let inputs = vec!["u1".to_string(), "u2".to_string()];
    let mut worst: f64 = 0.0;
    for (i, y) in ["y1", "y2"].iter().enumerate() {
        let r = run.realisations(y, &inputs, &[0.0, 0.0]).unwrap();
        let g = run.bla(&r).unwrap();
        assert!(
            g.frequencies_hz.len() > 100,
            "{} bins",
            g.frequencies_hz.len()
        );
        for (j, resp) in g.response.iter().enumerate() {
            for (f, z) in g.frequencies_hz.iter().zip(resp) {
                let c = closed_form(i, j, *f, 0.01);
                worst = worst.max((z - c).norm() / c.norm());
            }
        }
    }
    // Measured: 3.1e-8 (noise-free; what is left is the loop's transient after the one
    // settling period, decayed to that level).
    assert!(worst < 3e-7, "worst relative error {worst:e}");
}

/// `G(z) = (1 - z^-1) Z{H(s)/s}` of `H = (r4 s + r5)/(r1 s^4 + ... + r5)` by partial fractions
/// over the poles of H (an independent path from the plant's matrix exponential).
fn servo_zoh(r: [f64; 5], f_hz: f64, ts: f64) -> Complex<f64> {
    let [r1, r2, r3, r4, r5] = r;
    let den = [r1, r2, r3, r4, r5];
    // Roots of the quartic, highest power first -> q^-1 convention: p(s) = den . s^(4-k).
    let monic: Vec<f64> = den.iter().map(|c| c / r1).collect();
    let poles = plantbench::linsys::analysis::roots(&monic).unwrap();
    let eval = |p: &[f64], s: Complex<f64>| {
        p.iter().fold(Complex::new(0.0, 0.0), |acc, c| {
            acc * s + Complex::new(*c, 0.0)
        })
    };
    let d_den = [4.0 * r1, 3.0 * r2, 2.0 * r3, r4];
    let num = [r4, r5];
    let z1 = Complex::from_polar(1.0, -std::f64::consts::TAU * f_hz * ts);
    let mut sum = Complex::new(1.0, 0.0) / (1.0 - z1); // residue 1 at s = 0
    for p in poles {
        let res = eval(&num, p) / (p * eval(&d_den, p));
        sum += res / (1.0 - (p * ts).exp() * z1);
    }
    (1.0 - z1) * sum
}

#[test]
fn the_servomotor_truth_equals_equation_9_with_its_zero_order_hold() {
    let path = common::root().join("scenarios/servomotor_excitation.toml");
    let scenario = plantbench::run::Scenario::load(&path).unwrap();
    let experiment = scenario
        .experiments
        .iter()
        .find(|e| e.name == "prbs")
        .unwrap();
    let mut plant = scenario.build_plant(experiment).unwrap();
    let record =
        plantbench::run::run_experiment(plant.as_mut(), experiment, 3, |_, _| Ok(())).unwrap();
    let names = |c: &[Channel]| c.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    let drives = drives_of(
        experiment,
        &record,
        &names(plant.inputs()),
        &names(plant.outputs()),
    )
    .unwrap();
    assert_eq!(drives.len(), 1);
    assert!(
        (drives[0].rms - 0.5).abs() < 0.05,
        "PRBS +-0.5: {}",
        drives[0].rms
    );
    let make = || scenario.build_twin(experiment);
    let streams = scenario.streams().experiment(&experiment.name);
    let run = measure(
        &make,
        &drives,
        experiment.samples,
        &TruthSpec::default(),
        &streams,
    )
    .unwrap();
    let g = run
        .bla(&run.realisations("theta", &["r".into()], &[0.0]).unwrap())
        .unwrap();
    let Some(Robot::Servomotor(desc)) = &scenario.robot else {
        panic!("the scenario's robot is the servomotor")
    };
    let r = desc.closed_loop_coefficients();
    let ts = scenario.file.simulation.sample_time_secs;
    let worst = g
        .frequencies_hz
        .iter()
        .zip(&g.response[0])
        .map(|(f, z)| {
            let c = servo_zoh(r, *f, ts);
            (z - c).norm() / c.norm()
        })
        .fold(0.0, f64::max);
    // Measured: 2.5e-7 over the 148 excited bins (the plant is linear and noise-free; the
    // rest is the transient left after one settling period).
    assert!(
        worst < 2.5e-6,
        "worst relative error {worst:e} over {} bins",
        g.frequencies_hz.len()
    );
}

fn run(name: &str) -> plantbench::record::Summary {
    let path = common::root().join(format!("scenarios/{name}.toml"));
    let scenario = plantbench::run::Scenario::load(&path).unwrap();
    let out = common::tempdir();
    let options = plantbench::run::RunOptions {
        out_dir: out.path().to_path_buf(),
        sink: Some(plantbench::record::Sink::None),
        progress: false,
    };
    plantbench::run::run_scenario(&scenario, &options)
        .unwrap()
        .summary
}

#[test]
fn every_identification_is_judged_by_residuals_spa_and_the_truth() {
    let s = run("servomotor_excitation");
    for i in &s.identify {
        let truth = i.truth.as_ref().expect("simulated: a truth");
        // 3x the 20 s estimation record by default.
        assert!(
            (truth.simulated_secs - 60.0).abs() < 1e-9,
            "{}",
            truth.simulated_secs
        );
        assert!(truth.frf.frequencies_hz.len() >= 10);
        assert_eq!(i.spa.as_ref().unwrap().frequencies_hz.len(), 128);
        let sel = i.selected.as_ref().unwrap();
        assert_eq!(sel.truth_frf_error.len(), 1);
        assert!(sel.truth_frf_error[0].frequencies > 0);
        assert!(sel.truth_frf_error[0].mean_relative_error.is_finite());
        for v in &sel.validation {
            let r = v
                .residuals
                .as_ref()
                .expect("residuals per validation record");
            assert_eq!(r.autocorrelation.len(), 26);
            assert_eq!(r.cross_correlation["r"].len(), 51);
            assert!((r.autocorrelation[0] - 1.0).abs() < 1e-12);
            assert!(
                !r.closed_loop,
                "the servo's set-point is an open-loop input"
            );
        }
    }
    let measured = run("measured_data");
    let dryer = measured
        .identify
        .iter()
        .find(|i| i.name == "dryer")
        .unwrap();
    assert!(dryer.truth.is_none(), "measured data has no true plant");
    assert_eq!(dryer.structure_bests.len(), 3, "ARX, ARMAX and OE");
    for b in &dryer.structure_bests {
        assert_eq!(b.spa_frf_error.len(), 1, "{}", b.label);
        assert!(b.truth_frf_error.is_empty());
        let r = b.validation[0].residuals.as_ref().unwrap();
        assert_eq!(r.whiteness_expected, b.structure != "OE", "{}", b.structure);
    }
}
