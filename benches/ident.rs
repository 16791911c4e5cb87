//! Identification throughput, the figures issue 5 asks for:
//! (a) the ARX grid na, nb in 1..=10 (100 models) on N = 4000 samples, 3 inputs, one thread,
//!     against fresh per-candidate QR fits measured in the same run;
//! (b) one ARMAX(4,4,4) prediction-error fit on the same data;
//! (c) the tendon study's full grid (ARMAX na, nb, nc in 1..=10, nk in 1..=3: 3000 fits) for one
//!     output of the shipped 3-spring record, on the machine's threads (2 here);
//! (d) Hammerstein-Wiener training time: Silverbox (OE start, tanh networks on both sides)
//!     and SCARA joint 1 (q1 from v1, v2; ARX start, networks on the inputs);
//! (e) residual analysis (M = 25) and `spa` on the data of (a), each against the ARX grid it
//!     follows (target: below 5 % of it);
//! (f) the truth measurement per robot against the estimation experiment's own simulation
//!     (simulated seconds and wall time; target: within 3x by default).
//!
//!   cargo bench --bench ident            all sections
//!   cargo bench --bench ident -- hw      only the sections whose key contains `hw`
//!
//! Section keys: `arx-grid`, `armax-pem`, `tendon-grid`, `hw-silverbox`, `hw-scara`,
//! `validation`, `truth`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use std::time::Instant;

use plantbench::data::read_columns;
use plantbench::ident::hw::{self, Activation, HwModel, HwOptions, Nonlinearity, OneHiddenLayer};
use plantbench::ident::integrate::{difference, integrated_hw};
use plantbench::ident::search::{search, SearchSpace, Selection};
use plantbench::ident::{
    fit_percent, rmse, Arx, ArxGrid, Estimator, Horizon, IdData, LmOptions, Orders, Pem, Structure,
};
use plantbench::scenario::dataset::DataFormat;
use rand::SeedableRng;
use rand_distr::{Distribution, StandardNormal};

/// A 3-input ARMAX(4,4,4) system driven by white inputs, with white innovations.
fn armax_data(n: usize) -> IdData {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut draw = || -> f64 { StandardNormal.sample(&mut rng) };
    let u: Vec<Vec<f64>> = (0..3).map(|_| (0..n).map(|_| draw()).collect()).collect();
    let e: Vec<f64> = (0..n).map(|_| 0.1 * draw()).collect();
    let a = [1.0, -1.5, 0.7, -0.1, 0.02];
    let b = [
        [0.0, 1.0, 0.5, 0.2, 0.1],
        [0.0, 0.5, -0.3, 0.1, 0.05],
        [0.0, -0.4, 0.3, 0.2, -0.1],
    ];
    let c = [1.0, 0.5, 0.2, 0.1, 0.05];
    let mut y = vec![0.0; n];
    for t in 0..n {
        let mut v = e[t];
        for k in 1..5 {
            if t >= k {
                v += c[k] * e[t - k] - a[k] * y[t - k];
            }
        }
        for (bi, ui) in b.iter().zip(&u) {
            for k in 1..5 {
                if t >= k {
                    v += bi[k] * ui[t - k];
                }
            }
        }
        y[t] = v;
    }
    IdData::new(
        "y",
        y,
        u.into_iter()
            .enumerate()
            .map(|(i, x)| (format!("u{}", i + 1), x))
            .collect(),
        1.0,
    )
}

fn best_of(runs: usize, mut f: impl FnMut()) -> f64 {
    (0..runs)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// Sections to run: those whose key contains one of the command-line filters (arguments
/// not starting with `-`; cargo passes `--bench`), all without a filter.
fn selected(key: &str) -> bool {
    let filters: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    filters.is_empty() || filters.iter().any(|f| key.contains(f.as_str()))
}

fn main() {
    if selected("arx-grid") || selected("armax-pem") {
        arx_and_armax();
    }
    if selected("tendon-grid") {
        tendon_grid();
    }
    if selected("hw-silverbox") {
        hw_silverbox();
    }
    if selected("hw-scara") {
        hw_scara();
    }
    if selected("validation") {
        validation_cost();
    }
    if selected("truth") {
        truth_cost();
    }
}

fn validation_cost() {
    let data = armax_data(4000);
    let grid = ArxGrid::new(1..=10, 1..=10, &[1, 1, 1]);
    let grid_secs = best_of(5, || {
        if let Err(e) = grid.run(&data) {
            panic!("{e}");
        }
    });
    let model = Arx::default()
        .estimate(&data, &Orders::arx(4, &[4; 3], &[1; 3]))
        .unwrap()
        .model;
    let options = plantbench::ident::resid::ResidOptions::default();
    let resid_secs = best_of(20, || {
        plantbench::ident::resid::residuals(&model, &data, options).unwrap();
    });
    let u: Vec<&[f64]> = data.inputs.iter().map(Vec::as_slice).collect();
    let spa_secs = best_of(20, || {
        plantbench::freq::spa(&data.output, &u, data.sample_time_secs, None).unwrap();
    });
    // What an `[[identify]]` entry runs before judging its models: the same grid as a
    // search, every candidate fitted and scored by free-run simulation on a validation record.
    let validation = armax_data(4000);
    let space = SearchSpace {
        structures: vec![Structure::Arx],
        na: 1..=10,
        nb: 1..=10,
        nc: 0..=0,
        nd: 0..=0,
        nf: 0..=0,
        nk: 1..=1,
    };
    let search_secs = best_of(3, || {
        let v = std::slice::from_ref(&validation);
        if let Err(e) = search(
            &space,
            &data,
            v,
            Selection::ValidationFit,
            Horizon::Simulation,
            &|| (),
        ) {
            panic!("{e}");
        }
    });
    let pct = |s: f64, of: f64| 100.0 * s / of;
    println!(
        "(e) N = 4000, 3 inputs: ARX grid {:.2} ms (as a search scored on one validation record: {:.2} ms); residual analysis (M = 25) {:.3} ms = {:.2} % of the grid, {:.2} % of the search; spa (M = 30, 128 frequencies) {:.3} ms = {:.2} %, {:.2} % (target < 5 %)",
        grid_secs * 1e3,
        search_secs * 1e3,
        resid_secs * 1e3,
        pct(resid_secs, grid_secs),
        pct(resid_secs, search_secs),
        spa_secs * 1e3,
        pct(spa_secs, grid_secs),
        pct(spa_secs, search_secs)
    );
}

/// Per shipped robot: the estimation experiment's simulation against the truth measurement
/// of the identification fitted on it.
fn truth_cost() {
    use plantbench::run::truth::{drives_of, measure};
    for (file, experiment) in [
        ("scenarios/servomotor_excitation.toml", "gcps"),
        ("scenarios/scara_identification.toml", "estimation"),
        ("scenarios/tendon1_aprbs.toml", "aprbs"),
    ] {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let scenario = plantbench::run::Scenario::load(&root.join(file)).unwrap();
        let Some(exp) = scenario.experiments.iter().find(|e| e.name == experiment) else {
            panic!("{file} has no experiment `{experiment}`")
        };
        let spec = scenario
            .file
            .identify
            .iter()
            .find(|i| i.dataset == experiment)
            .map(|i| i.truth.clone())
            .unwrap_or_default();
        let t = Instant::now();
        let mut plant = scenario.build_plant(exp).unwrap();
        let record =
            plantbench::run::run_experiment(plant.as_mut(), exp, scenario.file.seed, |_, _| Ok(()))
                .unwrap();
        let sim_secs = t.elapsed().as_secs_f64();
        let names = |c: &[plantbench::channel::Channel]| -> Vec<String> {
            c.iter().map(|c| c.name.clone()).collect()
        };
        let drives = drives_of(
            exp,
            &record,
            &names(plant.inputs()),
            &names(plant.outputs()),
        )
        .unwrap();
        let t = Instant::now();
        let make = || scenario.build_twin(exp);
        let streams = scenario.streams().experiment(&exp.name);
        let run = measure(&make, &drives, exp.samples, &spec, &streams).unwrap();
        let truth_secs = t.elapsed().as_secs_f64();
        let record_secs = exp.samples as f64 * scenario.file.simulation.sample_time_secs;
        println!(
            "(f) {file} `{experiment}`: estimation {record_secs:.1} s simulated in {:.2} s wall; truth {:.1} s simulated ({:.2}x) in {:.2} s wall ({:.2}x, {} realisations in parallel)",
            sim_secs,
            run.simulated_secs(),
            run.simulated_secs() / record_secs,
            truth_secs,
            truth_secs / sim_secs,
            spec.realisations
        );
    }
}

fn arx_and_armax() {
    let data = armax_data(4000);
    let grid = ArxGrid::new(1..=10, 1..=10, &[1, 1, 1]);
    let grid_secs = best_of(5, || {
        if let Err(e) = grid.run(&data) {
            panic!("{e}");
        }
    });
    let fresh_secs = best_of(3, || {
        for na in 1..=10 {
            for nb in 1..=10 {
                if let Err(e) = Arx::default().estimate(&data, &Orders::arx(na, &[nb; 3], &[1; 3]))
                {
                    panic!("{e}");
                }
            }
        }
    });
    println!(
        "(a) ARX grid, 100 models, N = 4000, 3 inputs: {:.1} ms (target <= 50); fresh QR per candidate {:.1} ms, {:.1}x slower",
        grid_secs * 1e3,
        fresh_secs * 1e3,
        fresh_secs / grid_secs
    );
    let orders = Orders {
        na: 4,
        nb: vec![4; 3],
        nc: 4,
        nd: 0,
        nf: vec![0; 3],
        nk: vec![1; 3],
    };
    let pem = Pem::new(Structure::Armax);
    let mut iterations = 0;
    let pem_secs = best_of(5, || match pem.estimate(&data, &orders) {
        Ok(e) => iterations = e.method.iterations,
        Err(e) => panic!("{e}"),
    });
    println!("(b) ARMAX(4,4,4) PEM, N = 4000, 3 inputs: {:.1} ms, {iterations} LM iterations (target <= 20)", pem_secs * 1e3);
}

fn tendon_grid() {
    let record =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/tendon3_aprbs/aprbs.csv");
    let spec = plantbench::scenario::dataset::DatasetFileSpec {
        name: "aprbs".into(),
        file: record.clone(),
        format: None,
        columns: Vec::new(),
        inputs: vec!["l1 [m]".into(), "l2 [m]".into(), "l3 [m]".into()],
        outputs: vec!["theta [rad]".into()],
        sample_time_secs: Some(0.04),
        sample_time_column: None,
        units: Default::default(),
        rows: None,
    };
    let ds = match plantbench::data::load_dataset(&spec, std::path::Path::new(".")) {
        Ok(d) => d,
        Err(e) => panic!("{e}"),
    };
    let tendon = match IdData::from_dataset(&ds, "theta [rad]", &["l1 [m]", "l2 [m]", "l3 [m]"]) {
        Ok(d) => d.remove_means(),
        Err(e) => panic!("{e}"),
    };
    let space = SearchSpace {
        structures: vec![Structure::Armax],
        na: 1..=10,
        nb: 1..=10,
        nc: 1..=10,
        nd: 0..=0,
        nf: 0..=0,
        nk: 1..=3,
    };
    let t = Instant::now();
    let result = match search(
        &space,
        &tendon,
        &[],
        Selection::Aic,
        Horizon::Simulation,
        &|| (),
    ) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let failed = result
        .candidates
        .iter()
        .filter(|c| c.estimate.is_err())
        .count();
    println!(
        "(c) tendon grid, ARMAX na, nb, nc 1..10, nk 1..3, {} candidates ({failed} failed), N = {}, {} threads: {:.1} s (target <= 60); AIC picks {}",
        result.candidates.len(),
        tendon.len(),
        rayon::current_num_threads(),
        t.elapsed().as_secs_f64(),
        result.best().map(|c| c.orders.label(c.structure)).unwrap_or_default()
    );
}

fn range_of(v: &[f64]) -> (f64, f64) {
    v.iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(*x), b.max(*x))
        })
}

/// A tanh network near the identity over the range of `v`.
fn network(units: usize, v: &[f64]) -> Nonlinearity {
    let (lo, hi) = range_of(v);
    Nonlinearity::Network(OneHiddenLayer::near_identity(
        units,
        lo,
        hi,
        Activation::Tanh,
    ))
}

fn simulated(m: &HwModel, d: &IdData) -> Vec<f64> {
    match m.simulate(&d.inputs) {
        Ok(y) => y,
        Err(e) => panic!("{e}"),
    }
}

/// Simulation RMSE [mV] from zero initial conditions, the first `skip` samples unscored.
fn rmse_mv(m: &HwModel, d: &IdData, skip: usize) -> f64 {
    1e3 * rmse(&d.output[skip..], &simulated(m, d)[skip..])
}

/// Silverbox with the split of tests/hammerstein_wiener.rs: the multisine section
/// (samples 40650..127400), its first 3/4 for training and the last 1/4 as multisine test;
/// the arrow section (100..40575) as the extrapolation test; training means removed.
fn hw_silverbox() {
    const TS: f64 = 1.0 / 610.35;
    const UNSCORED: usize = 50;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/data/silverbox/SNLS80mV.csv");
    if !path.is_file() {
        panic!("measured data file {} is missing", path.display());
    }
    let (names, cols) = match read_columns(&path, DataFormat::Csv) {
        Ok(x) => x,
        Err(e) => panic!("{e}"),
    };
    let col = |n: &str| match names.iter().position(|x| x == n) {
        Some(i) => cols[i].clone(),
        None => panic!("no column {n} in {names:?}"),
    };
    let full = IdData::new("V2", col("V2"), vec![("V1".into(), col("V1"))], TS);
    let multisine = full.range(40650..127400);
    let n_train = multisine.len() * 3 / 4;
    let train_raw = multisine.range(0..n_train);
    let train = train_raw.remove_means();
    let ms_test = multisine
        .range(n_train..multisine.len())
        .minus_means_of(&train_raw);
    let arrow = full.range(100..40575).minus_means_of(&train_raw);

    // The OE start: the best of a few cheap candidates on the training simulation error.
    let t0 = Instant::now();
    let mut best: Option<(f64, String, HwModel)> = None;
    for (nb, nf, nk) in [(2, 2, 0), (3, 3, 0), (3, 3, 1)] {
        let orders = Orders {
            nf: vec![nf],
            ..Orders::fir(&[nb], &[nk])
        };
        let Ok(e) = Pem::new(Structure::Oe).estimate(&train, &orders) else {
            continue;
        };
        let Ok(m) = HwModel::from_linear(&e.model) else {
            continue;
        };
        let r = rmse_mv(&m, &train, UNSCORED);
        if r.is_finite() && best.as_ref().is_none_or(|b| r < b.0) {
            best = Some((r, format!("OE nb={nb} nf={nf} nk={nk}"), m));
        }
    }
    let Some((_, lin_label, lin)) = best else {
        panic!("no OE start estimated on Silverbox");
    };
    let lin_secs = t0.elapsed().as_secs_f64();
    let x = simulated(&lin, &train);
    let start = match lin
        .clone()
        .with_nonlinearities(vec![network(4, &train.inputs[0])], network(6, &x))
    {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let opt = HwOptions {
        lm: LmOptions {
            max_iterations: 40,
            ..LmOptions::default()
        },
        ..HwOptions::default()
    };
    let t1 = Instant::now();
    let r = match hw::estimate(&start, &train, None, &opt) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let hw_secs = t1.elapsed().as_secs_f64();
    println!(
        "(d) HW Silverbox, {} training samples, {} threads: start {lin_label} in {lin_secs:.1} s (3 OE candidates); {} in {hw_secs:.1} s, {} LM iterations ({}), {:.1} ms/iteration",
        train.len(),
        rayon::current_num_threads(),
        r.model.label(),
        r.iterations,
        r.reason,
        1e3 * hw_secs / r.iterations.max(1) as f64
    );
    println!(
        "    RMSE [mV]: linear start multisine test {:.3}, arrow test {:.3}; HW multisine test {:.3}, arrow test {:.3}; training fit {:.2} -> {:.2} %",
        rmse_mv(&lin, &ms_test, UNSCORED),
        rmse_mv(&lin, &arrow, UNSCORED),
        rmse_mv(&r.model, &ms_test, UNSCORED),
        rmse_mv(&r.model, &arrow, UNSCORED),
        r.fit_before,
        r.fit_after
    );
}

/// SCARA joint 1 from the shipped record: q1 from v1, v2, estimated on `estimation.csv`,
/// validated on `validation_trajectory.csv` (estimation means removed from both), started
/// from the shipped selection ARX na=3 nb=[1 1] nk=[2 2] with tanh networks on both inputs.
/// The shipped SCARA recipe (scenarios/scara_identification.toml, `joint1_oe_network`):
/// output-error start on the joint velocity, a 6-unit tanh network with a linear term on
/// the joint's own voltage, 40 LM iterations x 3 starts, the integrator put back.
fn hw_scara() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/scara_identification");
    let (u_names, y_name) = (["v1 [V]", "v2 [V]"], "q1 [rad]");
    let load = |file: &str| {
        let spec = plantbench::scenario::dataset::DatasetFileSpec {
            name: file.trim_end_matches(".csv").into(),
            file: dir.join(file),
            format: None,
            columns: Vec::new(),
            inputs: u_names.iter().map(|s| s.to_string()).collect(),
            outputs: vec![y_name.into()],
            sample_time_secs: Some(0.01),
            sample_time_column: None,
            units: Default::default(),
            rows: None,
        };
        let ds = match plantbench::data::load_dataset(&spec, std::path::Path::new(".")) {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        };
        match IdData::from_dataset(&ds, y_name, &u_names) {
            Ok(d) => d,
            Err(e) => panic!("{e}"),
        }
    };
    // Input means removed, the position kept (it starts at rest), as the scenario does.
    let est_raw = load("estimation.csv");
    let centre = |d: IdData| {
        let mut c = d.minus_means_of(&est_raw);
        c.output = d.output;
        c
    };
    let est = centre(est_raw.clone());
    let velocity = difference(&est);
    let t0 = Instant::now();
    let lin = match Pem::new(Structure::Oe).estimate(
        &velocity,
        &Orders {
            na: 0,
            nb: vec![2, 2],
            nc: 0,
            nd: 0,
            nf: vec![3, 3],
            nk: vec![2, 2],
        },
    ) {
        Ok(e) => e.model,
        Err(e) => panic!("{e}"),
    };
    let lin_secs = t0.elapsed().as_secs_f64();
    let (lo, hi) = range_of(&velocity.inputs[0]);
    let start = match HwModel::from_linear(&lin).and_then(|m| {
        m.with_nonlinearities(
            vec![
                Nonlinearity::Network(OneHiddenLayer::identity_with_linear_term(
                    6,
                    lo,
                    hi,
                    Activation::Tanh,
                )),
                Nonlinearity::Identity,
            ],
            Nonlinearity::Identity,
        )
    }) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let opt = HwOptions {
        lm: LmOptions {
            max_iterations: 40,
            ..LmOptions::default()
        },
        regularisation: 1e-4,
        restarts: 2,
        seed: 11, // the scenario's seed, so the figures are the shipped report's
        ..HwOptions::default()
    };
    let t1 = Instant::now();
    let r = match hw::estimate(&start, &velocity, None, &opt) {
        Ok(r) => r,
        Err(e) => panic!("{e}"),
    };
    let hw_secs = t1.elapsed().as_secs_f64();
    let integrate = |m: &HwModel| match integrated_hw(m) {
        Ok(m) => m,
        Err(e) => panic!("{e}"),
    };
    let (lin_pos, hw_pos) = (integrate(&start), integrate(&r.model));
    let fit = |m: &HwModel, d: &IdData| fit_percent(&d.output, &simulated(m, d));
    let mut vals = Vec::new();
    for file in [
        "validation_trajectory.csv",
        "validation_prbs_joint2.csv",
        "validation_trapezoid.csv",
    ] {
        let v = centre(load(file));
        vals.push(format!(
            "{} {:.2} -> {:.2} %",
            file.trim_end_matches(".csv"),
            fit(&lin_pos, &v),
            fit(&hw_pos, &v)
        ));
    }
    println!(
        "(d) HW SCARA q1 from v1, v2, N = {}, {} threads: OE start in {:.1} ms; {} in {hw_secs:.2} s ({} starts, {} LM iterations in the chosen one); fit estimation {:.2} -> {:.2} %; {}",
        est.len(),
        rayon::current_num_threads(),
        1e3 * lin_secs,
        hw_pos.label(),
        r.starts.len(),
        r.iterations,
        fit(&lin_pos, &est),
        fit(&hw_pos, &est),
        vals.join(", ")
    );
}
