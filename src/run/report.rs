//! The command line's text for a run, a check, a sweep and a listing: each a `Display` (or a
//! line) built from the library's own types, so the binary only parses and prints.

use std::fmt;
use std::path::Path;

use super::RunOutcome;
use super::{Limits, Scenario};
use crate::channel::Channel;
use crate::scenario::signal::SignalSpec;
use crate::sweep::{Shard, SweepOutcome, SweepPlan};

impl RunOutcome {
    /// What `plantbench run` prints: a line per dataset, identification and control loop,
    /// then the totals (`elapsed_secs` is the wall time of the run) and the recording.
    pub fn report(&self, elapsed_secs: f64) -> RunReport<'_> {
        RunReport {
            outcome: self,
            elapsed_secs,
        }
    }
}

/// A run's outcome as the command line prints it (see [`RunOutcome::report`]).
pub struct RunReport<'a> {
    outcome: &'a RunOutcome,
    elapsed_secs: f64,
}

impl fmt::Display for RunReport<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let summary = &self.outcome.summary;
        for e in &summary.experiments {
            let tracking: Vec<String> = e
                .tracking
                .iter()
                .map(|t| format!("{} final error {:.4} {}", t.output, t.final_error, t.unit))
                .collect();
            writeln!(
                f,
                "  {:<24} {:>6} samples  {}",
                e.name,
                e.samples,
                tracking.join(", ")
            )?;
        }
        for id in &summary.identify {
            let linear = id
                .selected
                .as_ref()
                .map_or("no model".to_string(), |m| m.label.clone());
            let hw = id.hammerstein_wiener.as_ref().map_or(String::new(), |h| {
                let fits: Vec<String> = h
                    .validation
                    .iter()
                    .map(|v| format!("{:.1} -> {:.1} %", v.linear_fit_percent, v.hw_fit_percent))
                    .collect();
                format!(", Hammerstein-Wiener fit {}", fits.join(", "))
            });
            writeln!(f, "  identify {:<15} {linear}{hw}", id.name)?;
        }
        for m in &summary.control {
            writeln!(
                f,
                "  control  {:<32} {} -> {}  IAE {:.4}  TV {:.2}",
                m.run, m.input, m.output, m.iae, m.total_variation
            )?;
        }
        writeln!(
            f,
            "{}: {} datasets, {} identifications, {} control loops in {:.2} s -> {}",
            summary.scenario,
            summary.experiments.len(),
            summary.identify.len(),
            summary.control.len(),
            self.elapsed_secs,
            self.outcome.results_dir.display()
        )?;
        if let Some(rrd) = &self.outcome.recording {
            writeln!(
                f,
                "recording: {}  (view: rerun {})",
                rrd.display(),
                rrd.display()
            )?;
        }
        Ok(())
    }
}

/// What `plantbench check` prints first: the scenario, its robot and channels, and what
/// each experiment, control run and dataset holds.
pub struct CheckSetup<'a>(pub &'a Scenario);

impl fmt::Display for CheckSetup<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.0;
        let sim = &s.file.simulation;
        writeln!(f, "{}: {}", s.file.name, s.file.description)?;
        if let Some(robot) = &s.robot {
            writeln!(
                f,
                "robot {}, seed {}, physics dt {} s x {} iterations, sample time {} s",
                robot.name(),
                s.file.seed,
                sim.physics_dt_secs,
                sim.solver_iterations,
                sim.sample_time_secs,
            )?;
            writeln!(
                f,
                "  inputs:  {}\n  outputs: {}",
                channels(&s.inputs),
                channels(&s.outputs)
            )?;
        }
        write_experiments(f, s)?;
        write_controls(f, s)?;
        for d in &s.datasets {
            let chs: Vec<_> = d.series.iter().map(|x| x.channel.clone()).collect();
            writeln!(
                f,
                "  dataset {} ({} samples, Ts {} s): {}",
                d.name,
                d.len(),
                d.sample_time_secs,
                channels(&chs)
            )?;
        }
        Ok(())
    }
}

/// Channels as `name [unit], ...`.
fn channels(chs: &[Channel]) -> String {
    chs.iter()
        .map(|c| format!("{} [{}]", c.name, c.unit.symbol()))
        .collect::<Vec<_>>()
        .join(", ")
}

fn write_experiments(f: &mut fmt::Formatter<'_>, s: &Scenario) -> fmt::Result {
    for (e, spec) in s.experiments.iter().zip(&s.file.experiments) {
        writeln!(
            f,
            "  experiment {} ({} samples, {} s)",
            e.name, e.samples, spec.duration_secs
        )?;
        for c in &spec.channels {
            match &c.track {
                Some(out) => writeln!(
                    f,
                    "    {} <- PID tracking {} ({})",
                    c.input,
                    out,
                    kind(&c.signal)
                )?,
                None => writeln!(f, "    {} <- {}", c.input, kind(&c.signal))?,
            }
        }
    }
    Ok(())
}

fn write_controls(f: &mut fmt::Formatter<'_>, s: &Scenario) -> fmt::Result {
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
        writeln!(
            f,
            "  control {} ({} samples): {}",
            c.name,
            c.samples,
            loops.join(", ")
        )?;
    }
    Ok(())
}

/// The signal's kind as written in the file.
fn kind(signal: &SignalSpec) -> String {
    serde_json::to_value(signal)
        .ok()
        .and_then(|v| v.get("kind").and_then(|k| k.as_str()).map(String::from))
        .unwrap_or_default()
}

/// What `plantbench check` prints last: the sweep, the resource estimate against the
/// limits, the warnings and `ok`.
pub struct CheckVerdict<'a> {
    /// The loaded scenario.
    pub scenario: &'a Scenario,
    /// Its sweep.
    pub plan: &'a SweepPlan,
    /// The limits it was checked against.
    pub limits: &'a Limits,
}

impl fmt::Display for CheckVerdict<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (s, plan, limits) = (self.scenario, self.plan, self.limits);
        if plan.cases.len() > 1 || !plan.axes.is_empty() || plan.seeds.is_some() {
            writeln!(
                f,
                "  sweep: {} cases ({} axes{}), e.g. {}",
                plan.cases.len(),
                plan.axes.len(),
                plan.seeds
                    .as_ref()
                    .map_or(String::new(), |v| format!(" x {} seeds", v.len())),
                plan.cases.first().map_or("", |c| c.id.as_str())
            )?;
        }
        writeln!(f, "{}", s.resources.display_with(limits))?;
        for w in s.warnings().into_iter().chain(plan.warnings()) {
            writeln!(f, "  warning: {w}")?;
        }
        writeln!(f, "ok")
    }
}

/// The line `plantbench sweep` prints for one scenario's shard (`elapsed_secs` its wall time).
pub fn sweep_line(plan: &SweepPlan, o: &SweepOutcome, shard: Shard, elapsed_secs: f64) -> String {
    format!(
        "{}: {} of {} cases in shard {}/{} ({} ran, {} already complete, {} failed) in {:.1} s -> {}",
        plan.name,
        o.selected,
        plan.cases.len(),
        shard.index,
        shard.count,
        o.ran,
        o.skipped,
        o.failed,
        elapsed_secs,
        o.dir.join("sweep.md").display()
    )
}

/// The line `plantbench sweep --merge-only` prints for one scenario.
pub fn merged_line(plan: &SweepPlan, rows: usize, dir: &Path) -> String {
    format!("{}: merged {} cases -> {}", plan.name, rows, dir.display())
}

/// A line of `plantbench list`: `kind` (`scenario` or `robot`), the file and its
/// description, or why it does not load.
pub fn list_line(kind: &str, file: &Path, description: Result<String, crate::Error>) -> String {
    match description {
        Ok(d) => format!("{kind:<9} {:<40} {d}", file.display()),
        Err(e) => format!("{kind:<9} {:<40} (invalid: {})", file.display(), e.report()),
    }
}
