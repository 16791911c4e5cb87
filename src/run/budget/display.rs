//! The estimate in words: amounts for people, and the `plantbench check` summary.

use std::fmt;

use super::{IdentifyEstimate, Limits, RecordEstimate, ResourceEstimate};

/// Bytes in binary units, one decimal.
pub(super) fn human_bytes(b: u64) -> String {
    if b == u64::MAX {
        return "more than 16 EiB".into();
    }
    const UNITS: [&str; 7] = ["B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
    let mut v = b as f64;
    let mut i = 0;
    while v >= 1024.0 && i + 1 < UNITS.len() {
        v /= 1024.0;
        i += 1;
    }
    if i == 0 {
        format!("{b} B")
    } else {
        format!("{v:.1} {}", UNITS[i])
    }
}

/// A count, in scientific notation from 1e5.
pub(super) fn human_count(n: u64) -> String {
    if n == u64::MAX {
        "more than 1.8e19".into()
    } else if n < 100_000 {
        n.to_string()
    } else {
        format!("{:.1e}", n as f64)
    }
}

/// A limit in bytes or as a count; `no limit` when off.
pub(super) fn human_limit(limit: u64, bytes: bool) -> String {
    match (limit, bytes) {
        (u64::MAX, _) => "no limit".into(),
        (l, true) => human_bytes(l),
        (l, false) => human_count(l),
    }
}

impl ResourceEstimate {
    /// The estimate against `limits`, for printing.
    pub fn display_with<'a>(&'a self, limits: &'a Limits) -> impl fmt::Display + 'a {
        Shown {
            estimate: self,
            limits,
        }
    }
}

/// [`ResourceEstimate::display_with`].
struct Shown<'a> {
    estimate: &'a ResourceEstimate,
    limits: &'a Limits,
}

impl Shown<'_> {
    /// The totals against their limits, one line each.
    fn totals(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (e, l) = (self.estimate, self.limits);
        writeln!(f, "resources (estimated; limits in brackets):")?;
        write!(
            f,
            "  memory     {} at the peak [{}]: {} of series kept",
            human_bytes(e.peak_memory_bytes),
            human_limit(l.max_memory_bytes, true),
            human_bytes(e.kept_series_bytes),
        )?;
        if e.working_bytes > 0 {
            write!(
                f,
                " + {} for {}",
                human_bytes(e.working_bytes),
                e.working_for
            )?;
        }
        writeln!(f)?;
        writeln!(
            f,
            "  physics    {} steps [{}]",
            human_count(e.physics_steps),
            human_limit(l.max_physics_steps, false)
        )?;
        writeln!(
            f,
            "  signals    {} operations [{}] (excitations, preprocessing filters)",
            human_count(e.signal_operations),
            human_limit(l.max_signal_operations, false)
        )?;
        writeln!(
            f,
            "  identify   {} operations [{}]; largest search {} candidates [{}]",
            human_count(e.identify_operations),
            human_limit(l.max_identify_operations, false),
            human_count(e.max_candidates),
            human_limit(l.max_candidates, false)
        )?;
        write!(
            f,
            "  recording  {} [{}]",
            human_bytes(e.recording_bytes),
            human_limit(l.max_recording_bytes, true)
        )
    }
}

/// One record's line.
fn record_line(f: &mut fmt::Formatter<'_>, r: &RecordEstimate) -> fmt::Result {
    write!(
        f,
        "\n  {} `{}`: {} samples x {} channels = {}",
        r.key,
        r.name,
        human_count(r.samples),
        r.channels,
        human_bytes(r.series_bytes)
    )?;
    if r.runs > 1 {
        write!(f, " per run, {} runs", r.runs)?;
    }
    if r.physics_steps > 0 {
        write!(f, ", {} physics steps", human_count(r.physics_steps))?;
    }
    Ok(())
}

/// One `[[identify]]` entry's line.
fn identify_line(f: &mut fmt::Formatter<'_>, i: &IdentifyEstimate) -> fmt::Result {
    write!(
        f,
        "\n  {} `{}`: {} rows (+ {} validation), {} candidates of up to {} parameters, regressor {}, {} operations",
        i.key,
        i.name,
        human_count(i.rows),
        human_count(i.validation_rows),
        human_count(i.candidates),
        i.max_parameters,
        human_bytes(i.regressor_bytes),
        human_count(i.operations)
    )?;
    if i.filter_taps > 0 {
        write!(
            f,
            "; filters of {} taps, {} operations",
            i.filter_taps,
            human_count(i.filter_operations)
        )?;
    }
    if i.hw_parameters > 0 {
        write!(
            f,
            "; Hammerstein-Wiener {} parameters, Jacobian {}",
            i.hw_parameters,
            human_bytes(i.hw_jacobian_bytes)
        )?;
    }
    Ok(())
}

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.totals(f)?;
        for r in &self.estimate.records {
            record_line(f, r)?;
        }
        for i in &self.estimate.identify {
            identify_line(f, i)?;
        }
        Ok(())
    }
}

impl fmt::Display for ResourceEstimate {
    /// The estimate against the default limits.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.display_with(&Limits::default()))
    }
}
