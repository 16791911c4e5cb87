//! Identification throughput, the figures issue 5 asks for:
//! (a) the ARX grid na, nb in 1..=10 (100 models) on N = 4000 samples, 3 inputs, one thread,
//!     against fresh per-candidate QR fits measured in the same run;
//! (b) one ARMAX(4,4,4) prediction-error fit on the same data;
//! (c) the tendon study's full grid (ARMAX na, nb, nc in 1..=10, nk in 1..=3: 3000 fits) for one
//!     output of the shipped 3-spring record, on the machine's threads (2 here).
//!
//!   cargo bench --bench ident

use std::time::Instant;

use plantbench::ident::search::{search, SearchSpace, Selection};
use plantbench::ident::{Arx, ArxGrid, Estimator, Horizon, IdData, Orders, Pem, Structure};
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

fn main() {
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

    let record =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("results/tendon3_aprbs/aprbs.csv");
    let spec = plantbench::data::DatasetFileSpec {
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
