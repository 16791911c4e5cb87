//! Refusing what exceeds the limits, naming the key at fault and what to do.

use std::path::Path;

use super::display::{human_bytes, human_count, human_limit};
use super::{Grain, Limits, Part, ResourceEstimate};
use crate::config::{Check, DEFAULT_PHYSICS_DT_SECS, DEFAULT_SAMPLE_TIME_SECS};
use crate::error::{Error, Result};

/// The way out of any limit.
const RAISE: &str = "lift the limits (plantbench --no-limits)";

/// A limited total as a refusal names it.
struct Over<'a> {
    /// What is counted, after the amount: `physics steps`, `of recording`.
    what: &'a str,
    total: u64,
    limit: u64,
    /// Whether the amounts are bytes (else counts).
    bytes: bool,
    /// How to lift the limit.
    how: &'a str,
}

/// `about` an amount, or the saturated amount alone.
fn about(v: u64, bytes: bool) -> String {
    let shown = if bytes {
        human_bytes(v)
    } else {
        human_count(v)
    };
    if v == u64::MAX {
        shown
    } else {
        format!("about {shown}")
    }
}

impl ResourceEstimate {
    /// Refuse what exceeds `limits`, naming the key at fault and what to do.
    pub(crate) fn check(&self, limits: &Limits, check: &Check) -> Result<()> {
        if self.peak_memory_bytes > limits.max_memory_bytes {
            return self.memory_refusal(limits, check).map_or(Ok(()), Err);
        }
        if let Some(part) = self
            .candidates
            .iter()
            .find(|p| p.amount > limits.max_candidates)
        {
            let over = Over {
                what: "candidate models in one search",
                total: part.amount,
                limit: limits.max_candidates,
                bytes: false,
                how: RAISE,
            };
            return Err(self.refuse(check, &over, part));
        }
        for (over, parts) in self.limited_totals(limits) {
            if over.total > over.limit {
                if let Some(part) = parts.iter().max_by_key(|p| p.amount) {
                    return Err(self.refuse(check, &over, part));
                }
            }
        }
        Ok(())
    }

    /// The peak memory over its limit, blamed on the series kept or the largest working
    /// set, whichever is larger (none without either).
    fn memory_refusal(&self, limits: &Limits, check: &Check) -> Option<Error> {
        let largest_kept = self.kept.iter().max_by_key(|p| p.amount);
        let largest_working = self.working.iter().max_by_key(|p| p.amount);
        let part = match (largest_kept, largest_working) {
            (Some(k), Some(w)) if self.kept_series_bytes >= w.amount => k,
            (_, Some(w)) => w,
            (Some(k), None) => k,
            (None, None) => return None,
        };
        let what = format!(
            "of memory ({} of series kept + {} for {})",
            human_bytes(self.kept_series_bytes),
            human_bytes(self.working_bytes),
            self.working_for
        );
        let over = Over {
            what: &what,
            total: self.peak_memory_bytes,
            limit: limits.max_memory_bytes,
            bytes: true,
            how: "raise the limit (plantbench --max-memory BYTES, --no-limits)",
        };
        Some(self.refuse(check, &over, part))
    }

    /// The totals checked after memory and candidates, in order, with their parts.
    fn limited_totals(&self, limits: &Limits) -> [(Over<'static>, &[Part]); 4] {
        let count = |what: &'static str, total: u64, limit: u64| Over {
            what,
            total,
            limit,
            bytes: false,
            how: RAISE,
        };
        let recording = Over {
            what: "of recording",
            total: self.recording_bytes,
            limit: limits.max_recording_bytes,
            bytes: true,
            how: "run without a recording (--no-rrd), or lift the limits (plantbench --no-limits)",
        };
        [
            (
                count(
                    "physics steps",
                    self.physics_steps,
                    limits.max_physics_steps,
                ),
                self.steps.as_slice(),
            ),
            (
                count(
                    "operations generating and filtering signals",
                    self.signal_operations,
                    limits.max_signal_operations,
                ),
                self.signal_ops.as_slice(),
            ),
            (
                count(
                    "operations identifying models",
                    self.identify_operations,
                    limits.max_identify_operations,
                ),
                self.identify_ops.as_slice(),
            ),
            (recording, self.recording.as_slice()),
        ]
    }

    /// The error for `part` of a total `over` its limit.
    fn refuse(&self, check: &Check, over: &Over, part: &Part) -> Error {
        let (key, cause, fix) = self.blame(part, over.total, over.limit);
        check.error(
            &key,
            format!(
                "{cause}: the run would need {} {}, over the limit of {}; {fix}, or {}",
                about(over.total, over.bytes),
                over.what,
                human_limit(over.limit, over.bytes),
                over.how,
            ),
        )
    }

    /// The key at fault for `part` of a `total` over `limit`: the sample time (or physics
    /// step) when the scenario would fit at the default one, else the part's own key.
    fn blame(&self, part: &Part, total: u64, limit: u64) -> (String, String, &'static str) {
        let finer = |value: f64, default: f64| {
            value < default && (total as f64) * (value / default) <= limit as f64
        };
        match part.grain {
            Grain::Samples if finer(self.sample_time_secs, DEFAULT_SAMPLE_TIME_SECS) => (
                "simulation.sample_time_secs".into(),
                format!(
                    "a sample time of {} s ({})",
                    self.sample_time_secs, part.what
                ),
                "sample less often (the records fit at the default 0.01 s)",
            ),
            Grain::PhysicsSteps if finer(self.physics_dt_secs, DEFAULT_PHYSICS_DT_SECS) => (
                "simulation.physics_dt_secs".into(),
                format!(
                    "a physics step of {} s ({})",
                    self.physics_dt_secs, part.what
                ),
                "use a longer physics step (the records fit at the default 0.001 s)",
            ),
            _ => (part.key.clone(), part.what.clone(), part.fix),
        }
    }
}

/// Refuse a data file larger than the memory limit before reading it whole; a missing or
/// unreadable file is left to the loader, which names its error.
pub(crate) fn check_data_file(
    check: &Check,
    key: &str,
    path: &Path,
    limits: &Limits,
) -> Result<()> {
    let Ok(meta) = std::fs::metadata(path) else {
        return Ok(());
    };
    if meta.len() > limits.max_memory_bytes {
        return Err(check.error(
            key,
            format!(
                "{} is {}, over the memory limit of {} (it is read whole); use a smaller file, or raise the limit (plantbench --max-memory BYTES, --no-limits)",
                path.display(),
                human_bytes(meta.len()),
                human_limit(limits.max_memory_bytes, true)
            ),
        ));
    }
    Ok(())
}
