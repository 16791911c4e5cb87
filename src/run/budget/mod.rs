//! What running a scenario would take, estimated from its file and the shape of its plant
//! before anything per sample is allocated, and the limits a load refuses beyond.
//!
//! The estimate counts what a run keeps and what its biggest step needs at once: the f64
//! series of every record (8 bytes per sample and channel), the transient buffers of the
//! largest record, search or model fit, the Rapier physics steps, the operations of the
//! excitation generators and FIR filters (taps x samples), of the identification searches
//! (candidates x regressor) and of the Hammerstein-Wiener fits, and the size of the Rerun
//! recording. The figures are upper-end estimates of the costs that can grow without bound:
//! they are there to refuse a scenario that would abort on allocation or run for hours, with
//! an error naming the key at fault, not to predict run times. All arithmetic saturates, so
//! absurd values give huge estimates instead of overflows.

mod check;
mod display;
mod identify;
mod record;
mod search;
mod signal;

pub(crate) use check::check_data_file;

use crate::data::Dataset;
use crate::scenario::schema::ScenarioFile;

const GIB: u64 = 1 << 30;

/// Default [`Limits::max_memory_bytes`]: 2 GiB for the estimated peak (series kept plus the
/// largest working set). A laptop or a CI runner shared between jobs has that to spare; the
/// shipped scenarios are estimated at 7 MiB at most (`scara_identification`).
pub const MAX_MEMORY_BYTES: u64 = 2 * GIB;

/// Default [`Limits::max_physics_steps`]: 1e9 Rapier steps over all records, 6 to 7 hours at
/// the 20-25 us per step the shipped arm and tendon chains take on one core; the shipped
/// scenarios need at most 3.6e5 (`tendon3_disturbance_colour`, its truth measurement
/// included).
pub const MAX_PHYSICS_STEPS: u64 = 1_000_000_000;

/// Default [`Limits::max_candidates`]: 1e5 models in one `[[identify]]` search. Each is a fit
/// (a PEM fit takes milliseconds to seconds) and a row of the search table; the largest
/// shipped searches have 11000 (the `tendon*_study` ARMAX orders 1..10).
pub const MAX_CANDIDATES: u64 = 100_000;

/// Default [`Limits::max_identify_operations`]: 1e13 multiply-adds (estimated at the most
/// iterations) over all searches, correlation windows and Hammerstein-Wiener fits, about an
/// hour of CPU: `tendon1_study`, the largest shipped, is estimated at 3.8e12 and took 1100 s
/// of CPU here (3.4e9 estimated operations per second).
pub const MAX_IDENTIFY_OPERATIONS: u64 = 10_000_000_000_000;

/// Default [`Limits::max_signal_operations`]: 1e11 multiply-adds generating excitations
/// (filtered noise: taps x samples; multisines: harmonics x samples, ...) and filtering
/// records before identification (low-pass and decimation FIRs: taps x samples), about a
/// minute; the shipped scenarios need at most 1e8.
pub const MAX_SIGNAL_OPERATIONS: u64 = 100_000_000_000;

/// Default [`Limits::max_recording_bytes`]: 4 GiB of Rerun recording, beyond what a viewer
/// loads comfortably. The estimate is within 20 % of the written files (0.8 MB for
/// `scara_quickstart`, 2.3 MB for `tendon1_aprbs`); the largest shipped is 24 MiB.
pub const MAX_RECORDING_BYTES: u64 = 4 * GIB;

/// Limits a scenario load refuses beyond, each naming the key at fault. `Limits::default()`
/// holds the documented constants of this module; [`Limits::unlimited`] turns every check off.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Estimated peak memory: the series every record keeps plus the largest working set.
    pub max_memory_bytes: u64,
    /// Rapier steps over all records.
    pub max_physics_steps: u64,
    /// Candidates of one `[[identify]]` search.
    pub max_candidates: u64,
    /// Multiply-adds of all identification searches and model fits.
    pub max_identify_operations: u64,
    /// Multiply-adds generating excitations and filtering records.
    pub max_signal_operations: u64,
    /// Estimated size of the Rerun recording; `u64::MAX` for runs that record nothing.
    pub max_recording_bytes: u64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            max_memory_bytes: MAX_MEMORY_BYTES,
            max_physics_steps: MAX_PHYSICS_STEPS,
            max_candidates: MAX_CANDIDATES,
            max_identify_operations: MAX_IDENTIFY_OPERATIONS,
            max_signal_operations: MAX_SIGNAL_OPERATIONS,
            max_recording_bytes: MAX_RECORDING_BYTES,
        }
    }
}

impl Limits {
    /// No limit at all (`--no-limits`).
    pub fn unlimited() -> Self {
        Self {
            max_memory_bytes: u64::MAX,
            max_physics_steps: u64::MAX,
            max_candidates: u64::MAX,
            max_identify_operations: u64::MAX,
            max_signal_operations: u64::MAX,
            max_recording_bytes: u64::MAX,
        }
    }

    /// These limits with another memory limit (`--max-memory`).
    pub fn with_max_memory_bytes(self, bytes: u64) -> Self {
        Self {
            max_memory_bytes: bytes,
            ..self
        }
    }

    /// These limits for a run that writes no recording (`--no-rrd`).
    pub fn without_recording(self) -> Self {
        Self {
            max_recording_bytes: u64::MAX,
            ..self
        }
    }
}

/// What the estimate needs of the plant the experiments and robot control runs drive.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PlantShape {
    pub inputs: u64,
    pub outputs: u64,
    /// Rapier steps per sample (0 for a plant discretised exactly).
    pub steps_per_sample: u64,
    /// What the recording draws per sample: link poses, overlay polylines and their points.
    pub scene_links: u64,
    pub scene_overlays: u64,
    pub scene_points: u64,
}

/// One record: a simulated experiment, all controller sets of a `[[control]]` entry, or a
/// loaded dataset.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordEstimate {
    /// Where it is defined: `experiments[0]`, `control[1]` or `datasets[0]`.
    pub key: String,
    /// Name of the experiment, control entry or dataset.
    pub name: String,
    /// Runs of this record (the controller sets of a control entry; 1 otherwise).
    pub runs: u64,
    /// Samples per run.
    pub samples: u64,
    /// Series per run: inputs, outputs, references (and controller signals, at most).
    pub channels: u64,
    /// f64 series of one run [bytes].
    pub series_bytes: u64,
    /// Whether the series stay in memory for identification (experiments and datasets).
    pub kept: bool,
    /// Transient buffers while it runs and is written (signals, trace, CSV text) [bytes].
    pub working_bytes: u64,
    /// Rapier steps over all runs (samples x steps per sample x runs).
    pub physics_steps: u64,
    /// Multiply-adds generating the record's excitation signals, over all runs.
    pub signal_operations: u64,
    /// Estimated Rerun recording size of all runs: scalar series plus scene [bytes].
    pub recording_bytes: u64,
}

/// One `[[identify]]` entry.
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyEstimate {
    /// `identify[i]`.
    pub key: String,
    /// Name of the `[[identify]]` entry.
    pub name: String,
    /// Estimation samples after any split and decimation.
    pub rows: u64,
    /// Samples of all validation records, after any split and decimation.
    pub validation_rows: u64,
    /// Models the search fits.
    pub candidates: u64,
    /// Parameters of the largest candidate.
    pub max_parameters: u64,
    /// Largest regressor (or PEM gradients, over the worker threads) [bytes].
    pub regressor_bytes: u64,
    /// Taps of the longest preprocessing FIR (low-pass or decimation), 0 without.
    pub filter_taps: u64,
    /// Parameters of the Hammerstein-Wiener model (0 without).
    pub hw_parameters: u64,
    /// Jacobian of the Hammerstein-Wiener fit [bytes] (0 without).
    pub hw_jacobian_bytes: u64,
    /// Record copies, regressor or Jacobian and filter buffers at once [bytes].
    pub working_bytes: u64,
    /// Search, correlation and Hammerstein-Wiener multiply-adds.
    pub operations: u64,
    /// Preprocessing FIR multiply-adds (counted with the signal operations).
    pub filter_operations: u64,
}

/// How an amount grows, to tell a long record from a fine sampling when naming the key.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Grain {
    Fixed,
    Samples,
    PhysicsSteps,
}

/// One contribution to a limited total, with the key to blame and what to do about it.
#[derive(Clone, Debug, PartialEq)]
struct Part {
    key: String,
    what: String,
    fix: &'static str,
    amount: u64,
    grain: Grain,
}

impl Part {
    fn new(key: impl Into<String>, what: impl Into<String>, fix: &'static str) -> Self {
        Self {
            key: key.into(),
            what: what.into(),
            fix,
            amount: 0,
            grain: Grain::Fixed,
        }
    }

    fn of(mut self, amount: u64, grain: Grain) -> Self {
        self.amount = amount;
        self.grain = grain;
        self
    }
}

/// What running a scenario would take (see the module documentation). Printed by
/// `plantbench check`; checked against [`Limits`] when the scenario loads.
#[derive(Clone, Debug, PartialEq)]
pub struct ResourceEstimate {
    /// One estimate per experiment, control entry and dataset.
    pub records: Vec<RecordEstimate>,
    /// One estimate per `[[identify]]` entry.
    pub identify: Vec<IdentifyEstimate>,
    /// f64 series kept through the run: experiments and datasets [bytes].
    pub kept_series_bytes: u64,
    /// The largest transient working set [bytes].
    pub working_bytes: u64,
    /// What needs the largest working set, e.g. a record's run and CSV buffers.
    pub working_for: String,
    /// `kept_series_bytes + working_bytes`.
    pub peak_memory_bytes: u64,
    /// Rapier steps over all records.
    pub physics_steps: u64,
    /// Multiply-adds generating excitations and filtering records before identification.
    pub signal_operations: u64,
    /// Multiply-adds of all searches, correlation windows and Hammerstein-Wiener fits.
    pub identify_operations: u64,
    /// Candidates of the largest search.
    pub max_candidates: u64,
    /// Estimated size of the Rerun recording [bytes].
    pub recording_bytes: u64,
    sample_time_secs: f64,
    physics_dt_secs: f64,
    kept: Vec<Part>,
    working: Vec<Part>,
    steps: Vec<Part>,
    signal_ops: Vec<Part>,
    identify_ops: Vec<Part>,
    candidates: Vec<Part>,
    recording: Vec<Part>,
    /// The (record, truth settings) pairs whose truth measurement is counted: entries
    /// sharing one share its measurement.
    truths: Vec<(String, String)>,
}

/// Saturating product.
fn mul(factors: &[u64]) -> u64 {
    factors.iter().fold(1, |a, &b| a.saturating_mul(b))
}

/// Saturating sum.
fn sum(terms: impl IntoIterator<Item = u64>) -> u64 {
    terms.into_iter().fold(0, u64::saturating_add)
}

/// Samples of a record, as the loader counts them; 0 for values the validation refuses.
fn samples_of(duration_secs: f64, sample_time_secs: f64) -> u64 {
    let n = duration_secs / sample_time_secs;
    if n.is_finite() && n > 0.0 {
        // Saturating float-to-int conversion.
        n.round() as u64
    } else if n == f64::INFINITY && duration_secs.is_finite() {
        u64::MAX
    } else {
        0
    }
}

fn u(v: usize) -> u64 {
    u64::try_from(v).unwrap_or(u64::MAX)
}

impl ResourceEstimate {
    /// Estimate `file` run on a plant of shape `plant` (none for a scenario of datasets only),
    /// with its datasets loaded. Allocates per record and entry, never per sample.
    pub(crate) fn of(
        file: &ScenarioFile,
        plant: Option<&PlantShape>,
        datasets: &[Dataset],
    ) -> Self {
        let sim = &file.simulation;
        let mut e = Self::empty(sim.sample_time_secs, sim.physics_dt_secs);
        // The records an identification can name: experiments, then datasets.
        let mut sources = Vec::new();
        if let Some(p) = plant {
            e.add_simulated(file, p, &mut sources);
        }
        e.add_datasets(datasets, &mut sources);
        for (i, spec) in file.identify.iter().enumerate() {
            e.add_identify(i, spec, &sources);
        }
        e.add_up();
        e
    }

    /// Nothing yet, at sample time `ts` and physics step `physics_dt`.
    fn empty(ts: f64, physics_dt: f64) -> Self {
        Self {
            records: Vec::new(),
            identify: Vec::new(),
            kept_series_bytes: 0,
            working_bytes: 0,
            working_for: String::new(),
            peak_memory_bytes: 0,
            physics_steps: 0,
            signal_operations: 0,
            identify_operations: 0,
            max_candidates: 0,
            recording_bytes: 0,
            sample_time_secs: ts,
            physics_dt_secs: physics_dt,
            kept: Vec::new(),
            working: Vec::new(),
            steps: Vec::new(),
            signal_ops: Vec::new(),
            identify_ops: Vec::new(),
            candidates: Vec::new(),
            recording: Vec::new(),
            truths: Vec::new(),
        }
    }

    /// The totals of the parts.
    fn add_up(&mut self) {
        self.kept_series_bytes = sum(self.kept.iter().map(|p| p.amount));
        if let Some(w) = self.working.iter().max_by_key(|p| p.amount) {
            self.working_bytes = w.amount;
            self.working_for = w.what.clone();
        }
        self.peak_memory_bytes = self.kept_series_bytes.saturating_add(self.working_bytes);
        self.physics_steps = sum(self.steps.iter().map(|p| p.amount));
        self.signal_operations = sum(self.signal_ops.iter().map(|p| p.amount));
        self.identify_operations = sum(self.identify_ops.iter().map(|p| p.amount));
        self.max_candidates = self.candidates.iter().map(|p| p.amount).max().unwrap_or(0);
        self.recording_bytes = sum(self.recording.iter().map(|p| p.amount));
    }
}

#[cfg(test)]
mod tests {
    use super::display::{human_bytes, human_count};
    use super::*;

    #[test]
    fn samples_and_units_saturate() {
        assert_eq!(samples_of(1.0, 0.01), 100);
        assert_eq!(samples_of(-1.0, 0.01), 0);
        assert_eq!(samples_of(f64::NAN, 0.01), 0);
        assert_eq!(samples_of(1e300, 1e-300), u64::MAX);
        assert_eq!(mul(&[u64::MAX, 3]), u64::MAX);
        assert_eq!(human_bytes(3 * 1024), "3.0 KiB");
        assert_eq!(human_bytes(2 * GIB), "2.0 GiB");
        assert_eq!(human_count(1_000_000_000), "1.0e9");
    }
}
