//! Every shipped scenario validates, and the results committed under `results/` are exactly
//! what a fresh run produces (re-run `plantbench run` on a scenario after changing physics).

mod common;

use plantbench::record::Sink;
use plantbench::run::{run_scenario, RunOptions};
use plantbench::scenario::Scenario;

fn shipped() -> Vec<std::path::PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(common::root().join("scenarios"))
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    assert!(!v.is_empty());
    v
}

/// Every file below `dir`, as paths relative to it.
fn collect_files(dir: &std::path::Path, rel: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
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

#[test]
fn committed_results_match_a_fresh_run() {
    let shared = common::root().join("../shared/data");
    for path in shipped() {
        let text = std::fs::read_to_string(&path).expect("scenario text");
        if text.contains("shared/data") && !shared.is_dir() {
            println!(
                "skipping {}: it reads measured data from {}, which is absent",
                path.display(),
                shared.display()
            );
            continue;
        }
        let s = Scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        let committed = common::root().join("results").join(&s.file.name);
        let out = common::tempdir();
        run_scenario(
            &s,
            &RunOptions {
                out_dir: out.path().to_path_buf(),
                sink: Some(Sink::None),
                progress: false,
            },
        )
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let fresh = out.path().join(&s.file.name);
        let mut files = Vec::new();
        collect_files(&fresh, std::path::Path::new(""), &mut files);
        files.sort();
        assert!(!files.is_empty());
        for f in files {
            let want = std::fs::read(committed.join(&f)).unwrap_or_else(|_| {
                panic!("results/{}/{} is not committed", s.file.name, f.display())
            });
            let got = std::fs::read(fresh.join(&f)).expect("fresh file");
            assert!(
                want == got,
                "results/{}/{} differs from a fresh run of {}",
                s.file.name,
                f.display(),
                path.display()
            );
        }
    }
}
