//! Every shipped scenario validates and runs, and the results committed under `results/`
//! are what a fresh run produces: every file is there, and every figure (fits, errors,
//! control metrics, tracking errors) lies within the tolerances of `compare --baseline`, so
//! the guard holds on another CPU or libm too. Bit-for-bit determinism is its own test, on
//! one machine. After changing physics, re-run `plantbench run` on the scenario.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::{Path, PathBuf};

use plantbench::compare::baseline::{check_baseline, Tolerances};
use plantbench::record::Sink;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions};

fn shipped() -> Vec<PathBuf> {
    scenarios_in("scenarios")
}

/// The scenario files of one folder of the repository, sorted.
fn scenarios_in(folder: &str) -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(common::root().join(folder))
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(!v.is_empty());
    v
}

/// Every file below `dir`, as paths relative to it.
fn collect_files(dir: &Path, rel: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir.join(rel))
        .expect("readable folder")
        .filter_map(|e| e.ok())
    {
        let path = rel.join(entry.file_name());
        if entry.path().is_dir() {
            collect_files(dir, &path, out);
        } else {
            out.push(path);
        }
    }
}

fn run_into(path: &Path, out: &Path) -> String {
    let s = Scenario::load(path).unwrap_or_else(|e| panic!("{e}"));
    run_scenario(
        &s,
        &RunOptions {
            out_dir: out.to_path_buf(),
            sink: Some(Sink::None),
            progress: false,
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    s.file.name
}

#[test]
fn committed_results_match_a_fresh_run_within_tolerance() {
    results_match(&shipped(), 500, &[]);
}

/// The tendon study as published (`scenarios/study/`: ARX and ARMAX over the full 1..10
/// grids) costs about 20 minutes of CPU per chain, too long for every CI run:
/// `cargo test --release --test shipped -- --ignored`.
#[test]
#[ignore = "about an hour of CPU; run with --ignored"]
fn committed_study_results_match_a_fresh_run_within_tolerance() {
    let study = scenarios_in("scenarios/study");
    assert_eq!(study.len(), 3, "the 1-, 3- and 5-spring studies");
    // Their 2 MB search tables are not committed (.gitignore).
    results_match(&study, 50, &["_search.csv"]);
}

fn results_match(scenarios: &[PathBuf], min_figures: usize, uncommitted: &[&str]) {
    let out = common::tempdir();
    for path in scenarios {
        let name = run_into(path, out.path());
        let fresh = out.path().join(&name);
        let committed = common::root().join("results").join(&name);
        let mut files = Vec::new();
        collect_files(&fresh, Path::new(""), &mut files);
        assert!(!files.is_empty());
        let kept = |f: &PathBuf| !uncommitted.iter().any(|s| f.to_string_lossy().ends_with(s));
        for f in files.into_iter().filter(kept) {
            assert!(
                committed.join(&f).is_file(),
                "results/{name}/{} is not committed (re-run `plantbench run {}`)",
                f.display(),
                path.display()
            );
        }
    }
    let report = check_baseline(
        &[out.path().to_path_buf()],
        &common::root().join("results"),
        &Tolerances::default(),
    )
    .expect("baseline check runs");
    let regressions = report.regressions();
    for r in &regressions {
        println!(
            "{} {}: committed {:?}, fresh {:?}",
            r.folder, r.figure, r.baseline, r.fresh
        );
    }
    assert!(
        regressions.is_empty(),
        "{} committed figures moved past their tolerance:\n{}",
        regressions.len(),
        report.to_markdown()
    );
    let checked = report.checks.len();
    println!("{checked} figures within tolerance");
    assert!(checked > min_figures, "only {checked} figures checked");
}

#[test]
fn same_machine_runs_are_byte_identical() {
    for name in [
        "scara_quickstart",
        "servomotor_excitation",
        "scara_identification",
    ] {
        let path = common::root().join(format!("scenarios/{name}.toml"));
        let (a, b) = (common::tempdir(), common::tempdir());
        run_into(&path, a.path());
        run_into(&path, b.path());
        let mut files = Vec::new();
        collect_files(&a.path().join(name), Path::new(""), &mut files);
        for f in files {
            let x = std::fs::read(a.path().join(name).join(&f)).unwrap();
            let y = std::fs::read(b.path().join(name).join(&f)).unwrap();
            assert!(x == y, "{name}/{} differs between two runs", f.display());
        }
    }
}
