//! Sweep throughput and compare speed, as ratios measured in one run:
//! - a 20-case seed sweep of `scara_identification` with `--jobs 1` and `--jobs 2`
//!   (target: >= 1.8x on 2 cores);
//! - `compare` over 1000 case folders (target: under 1 s).
//!
//! `cargo bench --bench sweep` (about 4 minutes here); `SWEEP_BENCH_CASES=4` for a quick look.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

use std::path::Path;
use std::time::Instant;

use plantbench::compare::Comparison;
use plantbench::sweep::{run_sweep, Shard, SweepOptions, SweepPlan};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn main() {
    let cases: usize = std::env::var("SWEEP_BENCH_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(20);
    let tmp = tempfile::tempdir().expect("temp dir");
    let text = std::fs::read_to_string(root().join("scenarios/scara_identification.toml"))
        .expect("shipped scenario");
    // The bench's own sweep replaces the scenario's.
    let text = match text.find("\n[sweep]") {
        Some(i) => text[..i].to_string(),
        None => text,
    };
    let text = text.replace(
        "\"../robots/",
        &format!("\"{}/", root().join("robots").display()),
    );
    let scenario = tmp.path().join("scara_identification.toml");
    std::fs::write(
        &scenario,
        format!("{text}\n[sweep]\nseeds = {{ count = {cases}, first = 500 }}\n"),
    )
    .expect("write scenario");
    let plan = SweepPlan::load(&scenario).expect("plan");
    let mut secs = Vec::new();
    for jobs in [1, 2] {
        let out = tmp.path().join(format!("jobs{jobs}"));
        let started = Instant::now();
        let o = run_sweep(
            &plan,
            &SweepOptions {
                out_dir: out,
                jobs,
                shard: Shard::default(),
                resume: false,
                record: false,
                progress: false,
                limit: None,
                allow_paths: Vec::new(),
            },
        )
        .expect("sweep runs");
        let s = started.elapsed().as_secs_f64();
        assert_eq!(o.failed, 0);
        println!(
            "sweep {cases} cases of scara_identification, --jobs {jobs}: {s:.1} s ({:.3} cases/s)",
            cases as f64 / s
        );
        secs.push(s);
    }
    println!(
        "speed-up --jobs 2 / --jobs 1: {:.2}x (target >= 1.8x)",
        secs[0] / secs[1]
    );

    // 1000 case folders: the sweep's cases copied under new seeds.
    let source = tmp.path().join("jobs1/scara_identification/cases");
    let many = tmp.path().join("many/scara_identification/cases");
    let ids: Vec<String> = plan.cases.iter().map(|c| c.id.clone()).collect();
    for i in 0..1000 {
        let from = source.join(&ids[i % ids.len()]);
        let id = format!("seed={}", 10_000 + i);
        let to = many.join(&id);
        std::fs::create_dir_all(&to).expect("case folder");
        let summary = std::fs::read_to_string(from.join("summary.json")).expect("summary");
        std::fs::write(to.join("summary.json"), summary).expect("write summary");
        let case = serde_json::json!({
            "scenario": "scara_identification", "case": id,
            "overrides": [["seed", 10_000 + i]], "status": "ok", "error": null,
        });
        std::fs::write(to.join("case.json"), case.to_string()).expect("write case");
    }
    let mut times = Vec::new();
    for _ in 0..5 {
        let started = Instant::now();
        let c = Comparison::from_dirs(&[tmp.path().join("many")]).expect("compare");
        let md = c.render(plantbench::compare::Format::Md).expect("render");
        times.push(started.elapsed().as_secs_f64());
        assert_eq!(c.cases, 1000);
        assert!(!md.is_empty());
    }
    times.sort_by(f64::total_cmp);
    println!(
        "compare over 1000 case folders: median {:.3} s (min {:.3}, max {:.3}; target < 1 s)",
        times[2], times[0], times[4]
    );
}
