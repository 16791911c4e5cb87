//! Running a sweep's cases: in parallel on one machine, a deterministic share of them per
//! shard (the same command is a Slurm array task or a Kubernetes Indexed Job pod), each case
//! into its own folder, written atomically, so a killed job leaves only complete cases.

use std::path::{Path, PathBuf};
use std::str::FromStr;
use std::sync::atomic::{AtomicUsize, Ordering};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;

use super::plan::{Case, SweepPlan};
use super::table::{merge, CaseRecord, CaseStatus, SweepTable, CASE_FILE};
use crate::error::{Error, Result};
use crate::record::{write_atomic, Sink};
use crate::run::{run_scenario, RunOptions};
use crate::run::{Limits, Scenario};

/// Shard `index` of `count` (0-based): the cases whose index is `index` modulo `count`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards, > 0.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Self { index: 0, count: 1 }
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/N` with 0 <= K < N.
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("`{s}`: write the shard as K/N, e.g. 0/4"))?;
        let parse = |x: &str, what: &str| {
            x.trim()
                .parse::<usize>()
                .map_err(|_| format!("`{s}`: {what} `{x}` is not a whole number"))
        };
        let (index, count) = (parse(k, "K")?, parse(n, "N")?);
        if count == 0 {
            return Err(format!("`{s}`: N must be at least 1"));
        }
        if index >= count {
            return Err(format!(
                "`{s}`: K must lie in 0..{count} (shards are 0-based: {}/{count} is the last)",
                count - 1
            ));
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether this shard runs case `index`.
    pub fn takes(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// How a sweep runs.
#[derive(Clone, Debug)]
pub struct SweepOptions {
    /// Cases go to `<out_dir>/<scenario name>/cases/<case id>/`.
    pub out_dir: PathBuf,
    /// Cases run at once (each case uses one thread).
    pub jobs: usize,
    /// Which cases this process runs.
    pub shard: Shard,
    /// Skip cases whose folder is complete.
    pub resume: bool,
    /// Write each case's recording into its folder.
    pub record: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// Run at most this many cases, then stop (as a job killed midway would).
    pub limit: Option<usize>,
    /// Folders beyond the project and the scenario's own whose files the cases may read
    /// (`--allow-path`).
    pub allow_paths: Vec<PathBuf>,
}

/// What a sweep did.
#[derive(Clone, Debug)]
pub struct SweepOutcome {
    /// `<out_dir>/<scenario name>/`, holding `cases/`, `sweep.csv` and `sweep.md`.
    pub dir: PathBuf,
    /// Cases of this shard.
    pub selected: usize,
    /// Cases run now.
    pub ran: usize,
    /// Cases skipped because their folder was complete (`--resume`).
    pub skipped: usize,
    /// Cases of this shard that failed.
    pub failed: usize,
    /// The merged table over every case folder present.
    pub table: SweepTable,
}

/// Run the cases of `plan` that this shard takes, then merge every case folder present
/// into `sweep.csv` and `sweep.md`.
pub fn run_sweep(plan: &SweepPlan, options: &SweepOptions) -> Result<SweepOutcome> {
    let dir = options.out_dir.join(&plan.name);
    let cases_dir = dir.join("cases");
    std::fs::create_dir_all(&cases_dir).map_err(|e| Error::io(&cases_dir, "creating", e))?;
    let mine: Vec<&Case> = plan
        .cases
        .iter()
        .filter(|c| options.shard.takes(c.index))
        .collect();
    let (done, todo): (Vec<&Case>, Vec<&Case>) = mine
        .iter()
        .partition(|c| options.resume && CaseRecord::read(&cases_dir.join(&c.id)).is_some());
    let todo: Vec<&Case> = match options.limit {
        Some(m) => todo.into_iter().take(m).collect(),
        None => todo,
    };
    let bar = case_bar(todo.len() as u64, options.progress);
    let failed = AtomicUsize::new(0);
    let finished = AtomicUsize::new(0);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.jobs.max(1))
        .build()
        .map_err(|e| Error::Io {
            path: dir.clone(),
            action: "starting the sweep's worker threads",
            source: std::io::Error::other(e),
        })?;
    let results: Vec<Result<()>> = pool.install(|| {
        todo.par_iter()
            .map(|case| {
                let status = run_case(plan, case, &cases_dir, options)?;
                let n_failed = match status {
                    CaseStatus::Failed => failed.fetch_add(1, Ordering::Relaxed) + 1,
                    CaseStatus::Ok => failed.load(Ordering::Relaxed),
                };
                let n_done = finished.fetch_add(1, Ordering::Relaxed) + 1;
                bar.inc(1);
                bar.set_message(format!(
                    "ok {}, failed {n_failed}, left {}",
                    n_done.saturating_sub(n_failed),
                    todo.len().saturating_sub(n_done)
                ));
                if options.progress && bar.is_hidden() {
                    eprintln!(
                        "[{n_done}/{}] {} {}",
                        todo.len(),
                        case.id,
                        if status == CaseStatus::Ok {
                            "ok"
                        } else {
                            "failed"
                        }
                    );
                }
                Ok(())
            })
            .collect()
    });
    bar.finish_and_clear();
    for r in results {
        r?;
    }
    let table = write_tables(plan, &dir)?;
    Ok(SweepOutcome {
        dir,
        selected: mine.len(),
        ran: todo.len(),
        skipped: done.len(),
        failed: failed.load(Ordering::Relaxed),
        table,
    })
}

/// Merge the case folders into `sweep.csv` and `sweep.md` (also after every shard, so the
/// table always shows what is complete).
pub fn write_tables(plan: &SweepPlan, dir: &Path) -> Result<SweepTable> {
    let table = merge(plan, dir)?;
    write_atomic(&dir.join("sweep.csv"), &table.to_csv()?)?;
    write_atomic(
        &dir.join("sweep.md"),
        table.to_markdown(&plan.name).as_bytes(),
    )?;
    Ok(table)
}

fn case_bar(total: u64, show: bool) -> ProgressBar {
    use std::io::IsTerminal;
    let bar = ProgressBar::new(total);
    if show && std::io::stderr().is_terminal() {
        bar.set_style(
            ProgressStyle::with_template("cases [{bar:40}] {pos}/{len} {msg} ({eta})")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(ProgressDrawTarget::hidden());
    }
    bar
}

/// Run one case into `cases_dir/<id>/`. A case that fails to load or run is recorded as
/// failed with its error; only I/O on the case folder itself is an error of the sweep.
fn run_case(
    plan: &SweepPlan,
    case: &Case,
    cases_dir: &Path,
    options: &SweepOptions,
) -> Result<CaseStatus> {
    let record = options.record;
    let staging = cases_dir.join(format!(".{}.staging", case.id));
    if staging.exists() {
        std::fs::remove_dir_all(&staging)
            .map_err(|e| Error::io(&staging, "clearing a stale staging folder", e))?;
    }
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let scenario = Scenario::load_with_access(
            &plan.scenario,
            &case.overrides,
            &Limits::default(),
            &options.allow_paths,
        )?;
        run_scenario(
            &scenario,
            &RunOptions {
                out_dir: staging.clone(),
                sink: if record { None } else { Some(Sink::None) },
                progress: false,
            },
        )
    }))
    .unwrap_or_else(|panic| {
        let what = panic
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| panic.downcast_ref::<String>().cloned())
            .unwrap_or_default();
        Err(Error::Signal {
            step: "case",
            message: format!("panicked: {what}"),
        })
    });
    let folder = staging.join(&plan.name);
    let (status, error) = match outcome {
        Ok(_) => (CaseStatus::Ok, None),
        Err(e) => {
            // A failed run's partial files are not kept in a sweep: the error says why.
            let e = match e {
                Error::RunFailed { source, .. } => *source,
                e => e,
            };
            let _ = std::fs::remove_dir_all(&staging);
            std::fs::create_dir_all(&folder).map_err(|e| Error::io(&folder, "creating", e))?;
            (CaseStatus::Failed, Some(e.report()))
        }
    };
    let record = CaseRecord {
        scenario: plan.name.clone(),
        case: case.id.clone(),
        overrides: case.values.clone(),
        status,
        error,
    };
    let json =
        serde_json::to_vec_pretty(&record).map_err(|e| Error::encode(folder.join(CASE_FILE), e))?;
    write_atomic(&folder.join(CASE_FILE), &json)?;
    let target = cases_dir.join(&case.id);
    if target.exists() {
        std::fs::remove_dir_all(&target)
            .map_err(|e| Error::io(&target, "replacing the previous case", e))?;
    }
    std::fs::rename(&folder, &target)
        .map_err(|e| Error::io(&target, "moving the case into place", e))?;
    let _ = std::fs::remove_dir_all(&staging);
    Ok(status)
}

#[cfg(test)]
mod tests {
    use super::Shard;

    #[test]
    fn shards_parse_and_refuse_what_is_not_k_of_n() {
        assert_eq!("2/5".parse::<Shard>(), Ok(Shard { index: 2, count: 5 }));
        for bad in ["3/2", "2/2", "1/0", "a/2", "1", "-1/2", ""] {
            let e = bad.parse::<Shard>().unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
    }

    #[test]
    fn every_case_is_in_exactly_one_shard() {
        for n in [1, 2, 3, 7, 50] {
            for case in 0..20 {
                let owners = (0..n)
                    .filter(|&k| Shard { index: k, count: n }.takes(case))
                    .count();
                assert_eq!(owners, 1, "case {case} with N = {n}");
            }
        }
    }
}
