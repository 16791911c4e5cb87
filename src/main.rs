//! The `plantbench` command line: a thin layer over the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use plantbench::compare::{Comparison, Format};
use plantbench::record::Sink;
use plantbench::run::{report, run_scenario, RunOptions, Scenario};
use plantbench::scenario::robot::Robot;
use plantbench::scenario::ScenarioFile;
use plantbench::sweep::{Shard, SweepOptions, SweepPlan};

/// Physics-simulation benchmark harness for robot system identification and control.
#[derive(Parser)]
#[command(name = "plantbench", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Run a scenario: simulate every experiment, record it, write results/<name>/.
    Run {
        /// Scenario file (TOML).
        scenario: PathBuf,
        /// Folder that receives results/<name>/.
        #[arg(long, default_value = "results")]
        out: PathBuf,
        #[command(flatten)]
        sink: SinkArgs,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// Load and validate a scenario; print what would run and what it will cost.
    Check {
        /// Scenario file (TOML).
        scenario: PathBuf,
        #[command(flatten)]
        limits: LimitArgs,
    },
    /// List the shipped scenarios and robots, one line each.
    List {
        /// Project folder holding scenarios/ and robots/ (default: the current folder).
        #[arg(long, default_value = ".")]
        root: PathBuf,
    },
    /// Print the JSON Schema of scenario files (for editors with TOML schema support).
    Schema,
    /// Say what a recording holds: scenario and seed, timelines, entities with their sample
    /// counts (no viewer needed).
    Inspect {
        /// The .rrd file.
        file: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Run every case of each scenario's `[sweep]` (seeds x overrides), in parallel or as
    /// one shard of a batch array job, and merge the cases into sweep.csv and sweep.md.
    Sweep {
        /// Scenario files (TOML) with a `[sweep]` table (without one: a single case).
        #[arg(required = true)]
        scenarios: Vec<PathBuf>,
        /// Folder that receives <scenario>/cases/<case>/, sweep.csv and sweep.md.
        #[arg(long, default_value = "results/sweeps")]
        out: PathBuf,
        /// Cases run at once (default: all cores); each case runs on one thread.
        #[arg(long)]
        jobs: Option<usize>,
        /// Run only shard K of N (0-based), e.g. `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
        #[arg(long, default_value = "0/1")]
        shard: Shard,
        /// Skip cases whose folder is already complete.
        #[arg(long)]
        resume: bool,
        /// Write each case's Rerun recording into its folder.
        #[arg(long)]
        rrd: bool,
        /// Only merge the case folders present into the tables (e.g. after all shards).
        #[arg(long)]
        merge_only: bool,
        /// Then compare all the scenarios' cases into this Markdown file (and a .csv beside it).
        #[arg(long)]
        compare: Option<PathBuf>,
        /// Also read files the scenarios name in this folder (repeatable), as for `run`.
        #[arg(long = "allow-path", value_name = "DIR")]
        allow_path: Vec<PathBuf>,
    },
    /// One table of model structures across robots (and one of controllers), with means,
    /// 95 % intervals over cases and paired differences; or, with --baseline, a regression
    /// check of fresh results against committed ones.
    Compare {
        /// Result folders: runs (results/<name>), sweeps, shards, in any mix.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long, value_enum, default_value = "md")]
        format: Format,
        /// Write the report here instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Committed results to check the fresh ones (DIRS) against, figure by figure.
        #[arg(long)]
        baseline: Option<PathBuf>,
        /// TOML file of tolerances per figure kind (with --baseline).
        #[arg(long, requires = "baseline")]
        tolerance: Option<PathBuf>,
        /// Write the baseline check as JUnit XML here.
        #[arg(long, requires = "baseline")]
        junit: Option<PathBuf>,
        /// Write the baseline check as a Markdown summary here (e.g. $GITHUB_STEP_SUMMARY).
        #[arg(long, requires = "baseline")]
        summary: Option<PathBuf>,
    },
}

/// Resource limits a scenario is checked against before it runs.
#[derive(Args)]
struct LimitArgs {
    /// Refuse a run whose estimated peak memory exceeds this many bytes (default 2 GiB).
    #[arg(long, value_name = "BYTES")]
    max_memory: Option<u64>,
    /// Run whatever the estimate says (memory, physics steps, search size, recording).
    #[arg(long, conflicts_with = "max_memory")]
    no_limits: bool,
    /// Also read files the scenario names in this folder (repeatable; the project and the
    /// scenario's folder are always allowed; see PLANTBENCH_ALLOW_PATH).
    #[arg(long = "allow-path", value_name = "DIR")]
    allow_path: Vec<PathBuf>,
}

impl LimitArgs {
    fn limits(&self, recording: bool) -> plantbench::run::Limits {
        use plantbench::run::Limits;
        let l = if self.no_limits {
            Limits::unlimited()
        } else {
            match self.max_memory {
                Some(b) => Limits::default().with_max_memory_bytes(b),
                None => Limits::default(),
            }
        };
        if recording {
            l
        } else {
            l.without_recording()
        }
    }
}

#[derive(Args)]
#[group(multiple = false)]
struct SinkArgs {
    /// Write the recording to this .rrd file (default: results/<name>/<name>.rrd).
    #[arg(long)]
    rrd: Option<PathBuf>,
    /// Stream to a Rerun viewer spawned from `rerun` on PATH.
    #[arg(long)]
    spawn: bool,
    /// Stream to a running viewer, e.g. rerun+http://127.0.0.1:9876/proxy.
    #[arg(long)]
    connect: Option<String>,
    /// Record nothing.
    #[arg(long)]
    no_rrd: bool,
}

impl SinkArgs {
    fn sink(&self) -> Option<Sink> {
        if let Some(p) = &self.rrd {
            Some(Sink::File(p.clone()))
        } else if self.spawn {
            Some(Sink::Spawn)
        } else if let Some(url) = &self.connect {
            Some(Sink::Connect(url.clone()))
        } else if self.no_rrd {
            Some(Sink::None)
        } else {
            None
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}

fn execute(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Run {
            scenario,
            out,
            sink,
            limits,
        } => run(scenario, out, &sink, &limits),
        Command::Check { scenario, limits } => check(scenario, &limits),
        Command::List { root } => list(&root),
        Command::Schema => schema(),
        Command::Inspect { file, json } => inspect(&file, json),
        Command::Sweep {
            scenarios,
            out,
            jobs,
            shard,
            resume,
            rrd,
            merge_only,
            compare,
            allow_path,
        } => sweep(
            &scenarios,
            &out,
            SweepFlags {
                jobs,
                shard,
                resume,
                rrd,
                merge_only,
                allow_path,
            },
            compare.as_deref(),
        ),
        Command::Compare {
            dirs,
            format,
            out,
            baseline,
            tolerance,
            junit,
            summary,
        } => match baseline {
            None => compare(&dirs, format, out.as_deref()),
            Some(baseline) => check_against(
                &dirs,
                &baseline,
                tolerance.as_deref(),
                BaselineOutputs {
                    junit,
                    summary,
                    out,
                },
            ),
        },
    }
}

fn run(scenario: PathBuf, out: PathBuf, sink: &SinkArgs, limits: &LimitArgs) -> anyhow::Result<()> {
    let recording = !matches!(sink.sink(), Some(Sink::None));
    let loaded = Scenario::load_with_access(
        &scenario,
        &Default::default(),
        &limits.limits(recording),
        &limits.allow_path,
    )?;
    let started = std::time::Instant::now();
    let outcome = run_scenario(
        &loaded,
        &RunOptions {
            out_dir: out,
            sink: sink.sink(),
            progress: true,
        },
    )?;
    print!("{}", outcome.report(started.elapsed().as_secs_f64()));
    Ok(())
}

fn check(scenario: PathBuf, limits: &LimitArgs) -> anyhow::Result<()> {
    let allowed = &limits.allow_path;
    let limits = limits.limits(true);
    let s = Scenario::load_with_access(&scenario, &Default::default(), &limits, allowed)?;
    print!("{}", report::CheckSetup(&s));
    let plan = plantbench::sweep::SweepPlan::load_with_access(&scenario, allowed)?;
    print!(
        "{}",
        report::CheckVerdict {
            scenario: &s,
            plan: &plan,
            limits: &limits
        }
    );
    Ok(())
}

fn schema() -> anyhow::Result<()> {
    let schema = schemars::schema_for!(ScenarioFile);
    println!("{}", serde_json::to_string_pretty(&schema)?);
    Ok(())
}

fn inspect(file: &Path, json: bool) -> anyhow::Result<()> {
    let info = plantbench::record::inspect::inspect(file)?;
    let text = if json {
        serde_json::to_string_pretty(&info).context("encoding the listing")? + "\n"
    } else {
        info.to_text()
    };
    // A closed pipe (`| head`) ends the listing quietly.
    use std::io::Write as _;
    match std::io::stdout().write_all(text.as_bytes()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(e).context("writing the listing")
        }
        _ => Ok(()),
    }
}

/// The `sweep` subcommand's switches.
struct SweepFlags {
    jobs: Option<usize>,
    shard: Shard,
    resume: bool,
    rrd: bool,
    merge_only: bool,
    allow_path: Vec<PathBuf>,
}

fn sweep(
    scenarios: &[PathBuf],
    out: &Path,
    flags: SweepFlags,
    compare: Option<&Path>,
) -> anyhow::Result<()> {
    let jobs = flags.jobs.unwrap_or_else(|| {
        std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
    });
    if jobs == 0 {
        anyhow::bail!("--jobs must be at least 1");
    }
    let mut plans = Vec::with_capacity(scenarios.len());
    for path in scenarios {
        plans.push(SweepPlan::load_with_access(path, &flags.allow_path)?);
    }
    let options = SweepOptions {
        out_dir: out.to_path_buf(),
        jobs,
        shard: flags.shard,
        resume: flags.resume,
        record: flags.rrd,
        progress: true,
        limit: None,
        allow_paths: flags.allow_path.clone(),
    };
    let mut failed = 0;
    for plan in &plans {
        for w in plan.warnings() {
            eprintln!("warning: {w}");
        }
        let dir = out.join(&plan.name);
        if flags.merge_only {
            let t = plantbench::sweep::write_tables(plan, &dir)?;
            println!("{}", report::merged_line(plan, t.rows.len(), &dir));
            continue;
        }
        let started = std::time::Instant::now();
        let o = plantbench::sweep::run_sweep(plan, &options)?;
        failed += o.failed;
        let elapsed = started.elapsed().as_secs_f64();
        println!("{}", report::sweep_line(plan, &o, flags.shard, elapsed));
    }
    if let Some(file) = compare {
        let dirs: Vec<PathBuf> = plans.iter().map(|p| out.join(&p.name)).collect();
        let c = Comparison::from_dirs(&dirs)?;
        plantbench::compare::write_markdown(&c, file)?;
        write_report(&file.with_extension("csv"), &c.render(Format::Csv)?)?;
        println!(
            "comparison of {} result folders -> {}",
            c.cases,
            file.display()
        );
    }
    if failed > 0 {
        println!("{failed} cases failed: their errors are in sweep.csv and sweep.md");
    }
    Ok(())
}

fn compare(dirs: &[PathBuf], format: Format, out: Option<&Path>) -> anyhow::Result<()> {
    let c = Comparison::from_dirs(dirs)?;
    match out {
        // Markdown to a file gets its fit chart beside it.
        Some(file) if format == Format::Md => {
            plantbench::compare::write_markdown(&c, file)?;
        }
        Some(file) => write_report(file, &c.render(format)?)?,
        None => print!("{}", c.render(format)?),
    }
    Ok(())
}

/// Where `compare --baseline` writes its check besides standard output.
struct BaselineOutputs {
    junit: Option<PathBuf>,
    summary: Option<PathBuf>,
    out: Option<PathBuf>,
}

fn check_against(
    dirs: &[PathBuf],
    baseline: &Path,
    tolerance: Option<&Path>,
    outputs: BaselineOutputs,
) -> anyhow::Result<()> {
    use plantbench::compare::baseline::{check_baseline, Tolerances};
    let tolerances = match tolerance {
        Some(f) => Tolerances::load(f)?,
        None => Tolerances::default(),
    };
    let report = check_baseline(dirs, baseline, &tolerances)?;
    let md = report.to_markdown();
    if let Some(f) = &outputs.junit {
        write_report(f, &report.to_junit()?)?;
    }
    if let Some(f) = &outputs.summary {
        write_report(f, &md)?;
    }
    match &outputs.out {
        Some(file) => write_report(file, &md)?,
        None => print!("{md}"),
    }
    let regressions = report.regressions();
    if let Some(first) = regressions.first() {
        anyhow::bail!(
            "{} figures moved past their tolerance or went missing, first {} {} (baseline {:?}, fresh {:?})",
            regressions.len(),
            first.folder,
            first.figure,
            first.baseline,
            first.fresh
        );
    }
    Ok(())
}

/// Write a report file (atomically, creating its folder).
fn write_report(path: &Path, text: &str) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: creating", dir.display()))?;
    }
    plantbench::record::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// The `.toml` files (or, with `dirs`, the folders) directly in `dir`, sorted.
fn entries(dir: &Path, dirs: bool) -> std::io::Result<Vec<PathBuf>> {
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            if dirs {
                p.is_dir()
            } else {
                p.extension().is_some_and(|x| x == "toml")
            }
        })
        .collect();
    found.sort();
    Ok(found)
}

fn list(root: &Path) -> anyhow::Result<()> {
    let scenarios = root.join("scenarios");
    let robots = root.join("robots");
    let files = entries(&scenarios, false).with_context(|| {
        format!(
            "{}: no scenarios folder here (use --root)",
            scenarios.display()
        )
    })?;
    for f in files {
        let description =
            plantbench::config::read_toml::<ScenarioFile>(&f).map(|(s, _)| s.description);
        println!("{}", report::list_line("scenario", &f, description));
    }
    let dirs = entries(&robots, true)
        .with_context(|| format!("{}: no robots folder here (use --root)", robots.display()))?;
    for d in dirs {
        for f in entries(&d, false)? {
            let description = Robot::load(&f).map(|r| r.description().to_string());
            println!("{}", report::list_line("robot", &f, description));
        }
    }
    Ok(())
}
