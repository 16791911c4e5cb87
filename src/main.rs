//! The `plantbench` command line: a thin layer over the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use plantbench::record::Sink;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions};
use plantbench::scenario::robot::Robot;
use plantbench::scenario::ScenarioFile;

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
        shard: plantbench::sweep::Shard,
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
    },
    /// One table of model structures across robots (and one of controllers), with means,
    /// 95 % intervals over cases and paired differences; or, with --baseline, a regression
    /// check of fresh results against committed ones.
    Compare {
        /// Result folders: runs (results/<name>), sweeps, shards, in any mix.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        #[arg(long, value_enum, default_value = "md")]
        format: plantbench::compare::Format,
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
        } => {
            let recording = !matches!(sink.sink(), Some(Sink::None));
            let loaded = Scenario::load_with_limits(
                &scenario,
                &Default::default(),
                &limits.limits(recording),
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
            for e in &outcome.summary.experiments {
                let tracking: Vec<String> = e
                    .tracking
                    .iter()
                    .map(|t| format!("{} final error {:.4} {}", t.output, t.final_error, t.unit))
                    .collect();
                println!(
                    "  {:<24} {:>6} samples  {}",
                    e.name,
                    e.samples,
                    tracking.join(", ")
                );
            }
            for id in &outcome.summary.identify {
                let linear = id
                    .selected
                    .as_ref()
                    .map_or("no model".to_string(), |m| m.label.clone());
                let hw = id.hammerstein_wiener.as_ref().map_or(String::new(), |h| {
                    let fits: Vec<String> = h
                        .validation
                        .iter()
                        .map(|v| {
                            format!("{:.1} -> {:.1} %", v.linear_fit_percent, v.hw_fit_percent)
                        })
                        .collect();
                    format!(", Hammerstein-Wiener fit {}", fits.join(", "))
                });
                println!("  identify {:<15} {linear}{hw}", id.name);
            }
            for m in &outcome.summary.control {
                println!(
                    "  control  {:<32} {} -> {}  IAE {:.4}  TV {:.2}",
                    m.run, m.input, m.output, m.iae, m.total_variation
                );
            }
            println!(
                "{}: {} datasets, {} identifications, {} control loops in {:.2} s -> {}",
                outcome.summary.scenario,
                outcome.summary.experiments.len(),
                outcome.summary.identify.len(),
                outcome.summary.control.len(),
                started.elapsed().as_secs_f64(),
                outcome.results_dir.display()
            );
            if let Some(rrd) = &outcome.recording {
                println!(
                    "recording: {}  (view: rerun {})",
                    rrd.display(),
                    rrd.display()
                );
            }
            Ok(())
        }
        Command::Check { scenario, limits } => {
            let limits = limits.limits(true);
            let s = Scenario::load_with_limits(&scenario, &Default::default(), &limits)?;
            let sim = &s.file.simulation;
            println!("{}: {}", s.file.name, s.file.description);
            let channels = |chs: &[plantbench::channel::Channel]| {
                chs.iter()
                    .map(|c| format!("{} [{}]", c.name, c.unit.symbol()))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            if let Some(robot) = &s.robot {
                println!(
                    "robot {}, seed {}, physics dt {} s x {} iterations, sample time {} s",
                    robot.name(),
                    s.file.seed,
                    sim.physics_dt_secs,
                    sim.solver_iterations,
                    sim.sample_time_secs,
                );
                println!(
                    "  inputs:  {}\n  outputs: {}",
                    channels(&s.inputs),
                    channels(&s.outputs)
                );
            }
            for (e, spec) in s.experiments.iter().zip(&s.file.experiments) {
                println!(
                    "  experiment {} ({} samples, {} s)",
                    e.name, e.samples, spec.duration_secs
                );
                for c in &spec.channels {
                    match &c.track {
                        Some(out) => println!(
                            "    {} <- PID tracking {} ({})",
                            c.input,
                            out,
                            kind(&c.signal)
                        ),
                        None => println!("    {} <- {}", c.input, kind(&c.signal)),
                    }
                }
            }
            for c in &s.controls {
                let loops: Vec<String> = c
                    .loops
                    .iter()
                    .map(|l| {
                        format!(
                            "{} <- {} on {}",
                            l.input_name,
                            l.controller.label(),
                            l.output_name
                        )
                    })
                    .collect();
                println!(
                    "  control {} ({} samples): {}",
                    c.name,
                    c.samples,
                    loops.join(", ")
                );
            }
            for d in &s.datasets {
                let chs: Vec<_> = d.series.iter().map(|x| x.channel.clone()).collect();
                println!(
                    "  dataset {} ({} samples, Ts {} s): {}",
                    d.name,
                    d.len(),
                    d.sample_time_secs,
                    channels(&chs)
                );
            }
            let plan = plantbench::sweep::SweepPlan::load(&scenario)?;
            if plan.cases.len() > 1 || !plan.axes.is_empty() || plan.seeds.is_some() {
                println!(
                    "  sweep: {} cases ({} axes{}), e.g. {}",
                    plan.cases.len(),
                    plan.axes.len(),
                    plan.seeds
                        .as_ref()
                        .map_or(String::new(), |v| format!(" x {} seeds", v.len())),
                    plan.cases.first().map_or("", |c| c.id.as_str())
                );
            }
            println!("{}", s.resources.display_with(&limits));
            for w in s.warnings().into_iter().chain(plan.warnings()) {
                println!("  warning: {w}");
            }
            println!("ok");
            Ok(())
        }
        Command::List { root } => list(&root),
        Command::Inspect { file, json } => {
            let info = plantbench::record::inspect::inspect(&file)?;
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
        Command::Sweep {
            scenarios,
            out,
            jobs,
            shard,
            resume,
            rrd,
            merge_only,
            compare,
        } => {
            let jobs = jobs.unwrap_or_else(|| {
                std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get)
            });
            if jobs == 0 {
                anyhow::bail!("--jobs must be at least 1");
            }
            let mut plans = Vec::with_capacity(scenarios.len());
            for path in &scenarios {
                plans.push(plantbench::sweep::SweepPlan::load(path)?);
            }
            let mut failed = 0;
            for plan in &plans {
                for w in plan.warnings() {
                    eprintln!("warning: {w}");
                }
                let dir = out.join(&plan.name);
                if merge_only {
                    let t = plantbench::sweep::write_tables(plan, &dir)?;
                    println!(
                        "{}: merged {} cases -> {}",
                        plan.name,
                        t.rows.len(),
                        dir.display()
                    );
                    continue;
                }
                let started = std::time::Instant::now();
                let o = plantbench::sweep::run_sweep(
                    plan,
                    &plantbench::sweep::SweepOptions {
                        out_dir: out.clone(),
                        jobs,
                        shard,
                        resume,
                        record: rrd,
                        progress: true,
                        limit: None,
                    },
                )?;
                failed += o.failed;
                println!(
                    "{}: {} of {} cases in shard {}/{} ({} ran, {} already complete, {} failed) in {:.1} s -> {}",
                    plan.name,
                    o.selected,
                    plan.cases.len(),
                    shard.index,
                    shard.count,
                    o.ran,
                    o.skipped,
                    o.failed,
                    started.elapsed().as_secs_f64(),
                    o.dir.join("sweep.md").display()
                );
            }
            if let Some(file) = compare {
                let dirs: Vec<PathBuf> = plans.iter().map(|p| out.join(&p.name)).collect();
                let c = plantbench::compare::Comparison::from_dirs(&dirs)?;
                plantbench::compare::write_markdown(&c, &file)?;
                write_report(
                    &file.with_extension("csv"),
                    &c.render(plantbench::compare::Format::Csv)?,
                )?;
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
        Command::Compare {
            dirs,
            format,
            out,
            baseline,
            tolerance,
            junit,
            summary,
        } => {
            let Some(baseline) = baseline else {
                let c = plantbench::compare::Comparison::from_dirs(&dirs)?;
                match out {
                    // Markdown to a file gets its fit chart beside it.
                    Some(file) if format == plantbench::compare::Format::Md => {
                        plantbench::compare::write_markdown(&c, &file)?;
                    }
                    Some(file) => write_report(&file, &c.render(format)?)?,
                    None => print!("{}", c.render(format)?),
                }
                return Ok(());
            };
            use plantbench::compare::baseline::{check_baseline, Tolerances};
            let tolerances = match &tolerance {
                Some(f) => Tolerances::load(f)?,
                None => Tolerances::default(),
            };
            let report = check_baseline(&dirs, &baseline, &tolerances)?;
            let md = report.to_markdown();
            if let Some(f) = &junit {
                write_report(f, &report.to_junit()?)?;
            }
            if let Some(f) = &summary {
                write_report(f, &md)?;
            }
            match out {
                Some(file) => write_report(&file, &md)?,
                None => print!("{md}"),
            }
            let regressions = report.regressions();
            if !regressions.is_empty() {
                let first = regressions[0];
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
        Command::Schema => {
            let schema = schemars::schema_for!(ScenarioFile);
            println!("{}", serde_json::to_string_pretty(&schema)?);
            Ok(())
        }
    }
}

/// Write a report file (atomically, creating its folder).
fn write_report(path: &Path, text: &str) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: creating", dir.display()))?;
    }
    plantbench::record::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// The signal's kind as written in the file.
fn kind(signal: &plantbench::scenario::signal::SignalSpec) -> String {
    serde_json::to_value(signal)
        .ok()
        .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(String::from))
        .unwrap_or_default()
}

fn list(root: &Path) -> anyhow::Result<()> {
    let scenarios = root.join("scenarios");
    let robots = root.join("robots");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&scenarios)
        .with_context(|| {
            format!(
                "{}: no scenarios folder here (use --root)",
                scenarios.display()
            )
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for f in files {
        match plantbench::config::read_toml::<ScenarioFile>(&f) {
            Ok((s, _)) => println!("scenario  {:<40} {}", f.display(), s.description),
            Err(e) => println!("scenario  {:<40} (invalid: {})", f.display(), e.report()),
        }
    }
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(&robots)
        .with_context(|| format!("{}: no robots folder here (use --root)", robots.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_dir())
        .collect();
    dirs.sort();
    for d in dirs {
        let mut sidecars: Vec<PathBuf> = std::fs::read_dir(&d)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "toml"))
            .collect();
        sidecars.sort();
        for f in sidecars {
            match Robot::load(&f) {
                Ok(r) => println!("robot     {:<40} {}", f.display(), r.description()),
                Err(e) => println!("robot     {:<40} (invalid: {})", f.display(), e.report()),
            }
        }
    }
    Ok(())
}
