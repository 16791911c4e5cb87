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

use std::fmt;
use std::path::Path;

use crate::config::Check;
use crate::data::{Dataset, Window};
use crate::error::Result;
use crate::ident::{LmOptions, Structure};
use crate::scenario::hammerstein_wiener::{HwStageSpec, NonlinearitySpec};
use crate::scenario::identify::IdentifySpec;
use crate::scenario::schema::ScenarioFile;
use crate::scenario::signal::Multisine;
use crate::scenario::signal::SignalSpec;

const GIB: u64 = 1 << 30;

/// Default [`Limits::max_memory_bytes`]: 2 GiB for the estimated peak (series kept plus the
/// largest working set). A laptop or a CI runner shared between jobs has that to spare; the
/// shipped scenarios are estimated at 7 MiB at most (`scara_identification`).
pub const MAX_MEMORY_BYTES: u64 = 2 * GIB;

/// Default [`Limits::max_physics_steps`]: 1e9 Rapier steps over all records, 6 to 7 hours at
/// the 20-25 us per step the shipped arm and tendon chains take on one core; the shipped
/// scenarios need at most 1.8e5 (`scara_control`).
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

// A record that fits at the default sample time (or physics step) but not at the scenario's
// finer one is over the limit because of that key, not its duration.
use crate::config::{DEFAULT_PHYSICS_DT_SECS, DEFAULT_SAMPLE_TIME_SECS};

/// Bytes of one value in a results CSV (a full-precision f64 and its separator).
const CSV_BYTES_PER_VALUE: u64 = 24;

/// Recording bytes of one scalar sample (value, time and row bookkeeping).
const RECORDING_SCALAR_BYTES: u64 = 16;

/// Recording bytes of one link pose per sample.
const RECORDING_POSE_BYTES: u64 = 64;

/// Recording bytes of one overlay polyline per sample, besides its points.
const RECORDING_OVERLAY_BYTES: u64 = 64;

/// Signals a controller reports per loop at most (gains, reference model, schedule).
const CONTROLLER_SIGNALS_PER_LOOP: u64 = 8;

/// A per-sample factor (taps, harmonics, knots, way-points) at or above this is blamed for
/// a signal's cost instead of the record's duration.
const PER_SAMPLE_BLAME: u64 = 1000;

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
}

fn mul(factors: &[u64]) -> u64 {
    factors.iter().fold(1, |a, &b| a.saturating_mul(b))
}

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

/// Cost of generating one signal of `n` samples: buffers besides its output, operations,
/// and the key of what drives them.
struct SignalCost {
    bytes: u64,
    ops: u64,
    key: String,
}

impl SignalCost {
    /// `per_sample` operations per sample driven by the field `factor_key`, plus `extra`.
    fn per_sample(n: u64, per_sample: u64, extra: u64, factor_key: String, duration: &str) -> Self {
        Self {
            bytes: 0,
            ops: sum([mul(&[n, per_sample.max(1)]), extra]),
            key: if per_sample >= PER_SAMPLE_BLAME {
                factor_key
            } else {
                duration.to_string()
            },
        }
    }

    fn with_bytes(mut self, bytes: u64) -> Self {
        self.bytes = bytes;
        self
    }
}

/// Harmonic count of a multisine and the key that sets it, without listing them.
fn harmonic_count(m: &Multisine, key: &str) -> (u64, String) {
    match (&m.harmonics, m.odd_up_to, m.up_to) {
        (Some(h), _, _) => (u(h.len()), format!("{key}.harmonics")),
        (None, Some(top), _) => (u64::from(top).div_ceil(2), format!("{key}.odd_up_to")),
        (None, None, Some(top)) => (u64::from(top), format!("{key}.up_to")),
        _ => (0, format!("{key}.harmonics")),
    }
}

fn signal_cost(s: &SignalSpec, n: u64, ts: f64, key: &str, duration: &str) -> SignalCost {
    let field = |f: &str| format!("{key}.{f}");
    let simple = || SignalCost::per_sample(n, 1, 0, String::new(), duration);
    match s {
        SignalSpec::Constant { .. }
        | SignalSpec::Step { .. }
        | SignalSpec::Rbs { .. }
        | SignalSpec::Chirp(_)
        | SignalSpec::Gcps(_)
        | SignalSpec::Steps(_) => simple(),
        SignalSpec::Levels { levels: p } | SignalSpec::Cubic { points: p } => {
            let name = if matches!(s, SignalSpec::Levels { .. }) {
                "levels"
            } else {
                "points"
            };
            SignalCost::per_sample(n, u(p.len()), 0, field(name), duration)
        }
        SignalSpec::Trapezoid(t) => {
            SignalCost::per_sample(n, u(t.points.len()), 0, field("points"), duration)
                .with_bytes(mul(&[u(t.points.len()), 32]))
        }
        SignalSpec::Prbs(p) => {
            let period = 1u64.checked_shl(p.order).unwrap_or(u64::MAX);
            SignalCost::per_sample(n, 1, p.shift_clocks.min(period), String::new(), duration)
                .with_bytes(n)
        }
        SignalSpec::Aprbs(p) => {
            let period = 1u64.checked_shl(p.order).unwrap_or(u64::MAX);
            SignalCost::per_sample(n, 2, period, String::new(), duration).with_bytes(n)
        }
        SignalSpec::Staircase(st) => {
            let count = u(st.count);
            let mut c = SignalCost::per_sample(n, 1, count, String::new(), duration)
                .with_bytes(mul(&[count, 8]));
            if count >= n.max(PER_SAMPLE_BLAME) {
                c.key = field("count");
            }
            c
        }
        SignalSpec::Multisine(m) => {
            let (h, h_key) = harmonic_count(m, key);
            let period = m.period_samples.map_or(0, u);
            // A period longer than the record is generated whole to find its peak.
            let extra = if period > n { period } else { 0 };
            let mut c = SignalCost::per_sample(n, h, mul(&[extra, h]), h_key, duration)
                .with_bytes(sum([mul(&[h, 12]), mul(&[extra, 8])]));
            if extra > n && extra >= PER_SAMPLE_BLAME && extra >= h {
                c.key = field("period_samples");
            }
            c
        }
        SignalSpec::FilteredNoise(f) => {
            let taps = u(f.taps);
            SignalCost::per_sample(n, taps, taps, field("taps"), duration)
                .with_bytes(mul(&[sum([n, mul(&[taps, 3])]), 8]))
        }
        SignalSpec::CubicChain(c) => {
            let segments = u(c.segments).saturating_add(1);
            let covering = if c.min_duration_secs > 0.0 {
                samples_of(n as f64 * ts, c.min_duration_secs).saturating_add(1)
            } else {
                0
            };
            let knots = segments.max(covering);
            let knot_key = if segments >= covering {
                field("segments")
            } else {
                field("min_duration_secs")
            };
            // Each sample searches the knots from the first.
            SignalCost::per_sample(n, knots, knots, knot_key, duration)
                .with_bytes(mul(&[knots, 16]))
        }
        SignalSpec::Sum(sm) => {
            let parts: Vec<SignalCost> = sm
                .signals
                .iter()
                .enumerate()
                .map(|(i, c)| signal_cost(c, n, ts, &field(&format!("signals[{i}]")), duration))
                .collect();
            combine(parts, n, duration)
        }
        SignalSpec::Concat(cc) => {
            let (mut t, mut done) = (0.0, 0u64);
            let mut parts = Vec::with_capacity(cc.parts.len());
            for (i, p) in cc.parts.iter().enumerate() {
                t += p.duration_secs;
                let end = samples_of(t, ts).min(n);
                let len = end.saturating_sub(done);
                done = done.max(end);
                let k = field(&format!("parts[{i}].signal"));
                parts.push(signal_cost(&p.signal, len, ts, &k, duration));
            }
            combine(parts, n, duration)
        }
    }
}

/// A composite signal: its parts' costs added, blamed on its most expensive part.
fn combine(parts: Vec<SignalCost>, n: u64, duration: &str) -> SignalCost {
    let key = parts
        .iter()
        .max_by_key(|c| c.ops)
        .map_or_else(|| duration.to_string(), |c| c.key.clone());
    SignalCost {
        bytes: sum(parts.iter().map(|c| c.bytes).chain([mul(&[n, 8])])),
        ops: sum(parts.iter().map(|c| c.ops).chain([n])),
        key,
    }
}

/// A float count as an integer, saturating (and 0 for NaN).
fn to_count(v: f64) -> u64 {
    v as u64
}

/// Mean of the parameter count `d` and of `d^2` over the candidates of one structure, the
/// orders independent and uniform over their ranges (`nb` and `nf` count once per input).
fn parameter_moments(s: Structure, spec: &IdentifySpec, m: u64) -> (f64, f64) {
    let m = m as f64;
    let (mut mean, mut var) = (0.0, 0.0);
    for (used, weight, [lo, hi]) in [
        (s.uses_a(), 1.0, spec.na),
        (true, m, spec.nb),
        (s.uses_c(), 1.0, spec.nc),
        (s.uses_d(), 1.0, spec.nd),
        (s.uses_f(), m, spec.nf),
    ] {
        if used && lo <= hi {
            let (lo, hi) = (lo as f64, hi as f64);
            mean += weight * (lo + hi) / 2.0;
            var += weight * weight * ((hi - lo + 1.0).powi(2) - 1.0) / 12.0;
        }
    }
    (mean, var + mean * mean)
}

/// Estimated parameters of a nonlinearity (as `Nonlinearity::n_params` counts them).
fn nonlinearity_parameters(nl: &NonlinearitySpec) -> u64 {
    match *nl {
        NonlinearitySpec::Identity => 0,
        NonlinearitySpec::Saturation | NonlinearitySpec::DeadZone => 2,
        NonlinearitySpec::PiecewiseLinear { breakpoints } => u(breakpoints),
        NonlinearitySpec::Polynomial { degree } => u(degree).saturating_add(1),
        NonlinearitySpec::Network {
            units, linear_term, ..
        } => sum([mul(&[u(units), 3]), 1, u64::from(linear_term)]),
    }
}

/// The key of a nonlinearity's size.
fn nonlinearity_key(nl: &NonlinearitySpec, key: &str) -> String {
    match nl {
        NonlinearitySpec::Network { .. } => format!("{key}.units"),
        NonlinearitySpec::PiecewiseLinear { .. } => format!("{key}.breakpoints"),
        NonlinearitySpec::Polynomial { .. } => format!("{key}.degree"),
        _ => key.to_string(),
    }
}

/// A record an identification can name: samples, channels, sample time.
struct Source {
    name: String,
    samples: u64,
    channels: u64,
    ts: f64,
}

fn human_bytes(b: u64) -> String {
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

fn human_count(n: u64) -> String {
    if n == u64::MAX {
        "more than 1.8e19".into()
    } else if n < 100_000 {
        n.to_string()
    } else {
        format!("{:.1e}", n as f64)
    }
}

fn human_limit(limit: u64, bytes: bool) -> String {
    match (limit, bytes) {
        (u64::MAX, _) => "no limit".into(),
        (l, true) => human_bytes(l),
        (l, false) => human_count(l),
    }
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
        let ts = sim.sample_time_secs;
        let mut e = Self {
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
            physics_dt_secs: sim.physics_dt_secs,
            kept: Vec::new(),
            working: Vec::new(),
            steps: Vec::new(),
            signal_ops: Vec::new(),
            identify_ops: Vec::new(),
            candidates: Vec::new(),
            recording: Vec::new(),
        };
        let mut sources = Vec::new();
        if let Some(p) = plant {
            let scene = sum([
                mul(&[p.scene_links, RECORDING_POSE_BYTES]),
                mul(&[p.scene_overlays, RECORDING_OVERLAY_BYTES]),
                mul(&[p.scene_points, 12]),
            ]);
            for (i, x) in file.experiments.iter().enumerate() {
                let key = format!("experiments[{i}]");
                let duration = format!("{key}.duration_secs");
                let n = samples_of(x.duration_secs, ts);
                let closed = u(x.channels.iter().filter(|c| c.track.is_some()).count());
                let channels = sum([p.inputs, p.outputs, closed]);
                let signals: Vec<SignalCost> = x
                    .channels
                    .iter()
                    .enumerate()
                    .map(|(j, c)| {
                        let k = format!("{key}.channels[{j}].signal");
                        signal_cost(&c.signal, n, ts, &k, &duration)
                    })
                    .collect();
                let buffers = sum([u(x.channels.len()), p.inputs, p.outputs, closed]);
                e.add_record(
                    RecordInput {
                        key,
                        name: x.name.clone(),
                        duration,
                        runs: 1,
                        samples: n,
                        channels,
                        buffers,
                        kept: true,
                        steps_per_sample: p.steps_per_sample,
                        scene_bytes_per_sample: scene,
                    },
                    signals,
                );
                sources.push(Source {
                    name: x.name.clone(),
                    samples: n,
                    channels,
                    ts,
                });
            }
            for (i, c) in file.control.iter().enumerate() {
                let key = format!("control[{i}]");
                let duration = format!("{key}.duration_secs");
                let n = samples_of(c.duration_secs, ts);
                let loops = c
                    .controllers
                    .iter()
                    .filter_map(|name| file.controllers.iter().find(|s| &s.name == name))
                    .map(|s| u(s.loops.len()))
                    .max()
                    .unwrap_or(0)
                    .saturating_add(u(c.hold.len()));
                let channels = sum([
                    p.inputs,
                    p.outputs,
                    loops,
                    mul(&[loops, CONTROLLER_SIGNALS_PER_LOOP]),
                ]);
                let runs = u(c.controllers.len()).max(1);
                let mut signals: Vec<SignalCost> = Vec::new();
                for (j, r) in c.references.iter().enumerate() {
                    let k = format!("{key}.references[{j}].signal");
                    signals.push(signal_cost(&r.signal, n, ts, &k, &duration));
                }
                for (j, d) in c.disturbances.iter().enumerate() {
                    let k = format!("{key}.disturbances[{j}].signal");
                    signals.push(signal_cost(&d.signal, n, ts, &k, &duration));
                }
                let robot = c.plant == crate::scenario::control::ControlPlantSpec::Robot;
                let buffers = sum([
                    channels,
                    p.inputs,
                    p.outputs,
                    loops,
                    u(c.disturbances.len()),
                ]);
                e.add_record(
                    RecordInput {
                        key,
                        name: c.name.clone(),
                        duration,
                        runs,
                        samples: n,
                        channels,
                        buffers,
                        kept: false,
                        steps_per_sample: if robot { p.steps_per_sample } else { 0 },
                        scene_bytes_per_sample: if robot { scene } else { 0 },
                    },
                    signals,
                );
            }
        }
        for (i, d) in datasets.iter().enumerate() {
            let key = format!("datasets[{i}]");
            let (n, channels) = (u(d.len()), u(d.series.len()));
            let series = mul(&[n, channels, 8]);
            let recording = mul(&[n, channels, RECORDING_SCALAR_BYTES]);
            let what = format!("dataset `{}`: {n} rows x {channels} columns", d.name);
            let fix = "use fewer rows (`rows = [start, end]`) or a smaller file";
            e.kept
                .push(Part::new(format!("{key}.file"), what.clone(), fix).of(series, Grain::Fixed));
            e.recording
                .push(Part::new(format!("{key}.file"), what, fix).of(recording, Grain::Fixed));
            e.records.push(RecordEstimate {
                key,
                name: d.name.clone(),
                runs: 1,
                samples: n,
                channels,
                series_bytes: series,
                kept: true,
                working_bytes: 0,
                physics_steps: 0,
                signal_operations: 0,
                recording_bytes: recording,
            });
            sources.push(Source {
                name: d.name.clone(),
                samples: n,
                channels,
                ts: d.sample_time_secs,
            });
        }
        for (i, spec) in file.identify.iter().enumerate() {
            e.add_identify(i, spec, &sources);
        }
        e.kept_series_bytes = sum(e.kept.iter().map(|p| p.amount));
        if let Some(w) = e.working.iter().max_by_key(|p| p.amount) {
            e.working_bytes = w.amount;
            e.working_for = w.what.clone();
        }
        e.peak_memory_bytes = e.kept_series_bytes.saturating_add(e.working_bytes);
        e.physics_steps = sum(e.steps.iter().map(|p| p.amount));
        e.signal_operations = sum(e.signal_ops.iter().map(|p| p.amount));
        e.identify_operations = sum(e.identify_ops.iter().map(|p| p.amount));
        e.max_candidates = e.candidates.iter().map(|p| p.amount).max().unwrap_or(0);
        e.recording_bytes = sum(e.recording.iter().map(|p| p.amount));
        e
    }

    fn add_record(&mut self, r: RecordInput, signals: Vec<SignalCost>) {
        let n = r.samples;
        let what = |s: &str| {
            format!(
                "{} `{}`: {n} samples x {} channels{s}",
                r.kind(),
                r.name,
                r.channels
            )
        };
        let runs_note = if r.runs > 1 {
            format!(" ({} controller sets)", r.runs)
        } else {
            String::new()
        };
        let fix = "shorten the record";
        let series = mul(&[n, r.channels, 8]);
        let signal_bytes = sum(signals.iter().map(|c| c.bytes));
        let signal_ops = mul(&[sum(signals.iter().map(|c| c.ops)), r.runs]);
        // The run holds every signal, its trace and the dataset built from it; writing the
        // dataset then holds its CSV text.
        let run_bytes = sum([mul(&[n, r.buffers, 8]), series, signal_bytes]);
        let csv_bytes = sum([series, mul(&[n, r.channels, CSV_BYTES_PER_VALUE])]);
        let working = run_bytes.max(csv_bytes);
        let heavy_signal = signals
            .iter()
            .filter(|c| c.key != r.duration)
            .max_by_key(|c| c.bytes)
            .filter(|c| c.bytes > mul(&[n, r.buffers, 8]));
        let working_part = match heavy_signal {
            Some(c) => Part::new(c.key.clone(), what(" (signal buffers)"), "lower this value")
                .of(working, Grain::Fixed),
            None => Part::new(r.duration.clone(), what(" (run and CSV buffers)"), fix)
                .of(working, Grain::Samples),
        };
        self.working.push(working_part);
        if r.kept {
            self.kept
                .push(Part::new(r.duration.clone(), what(""), fix).of(series, Grain::Samples));
        }
        let steps = mul(&[n, r.steps_per_sample, r.runs]);
        self.steps.push(
            Part::new(r.duration.clone(), what(&runs_note), fix).of(steps, Grain::PhysicsSteps),
        );
        if let Some(worst) = signals.iter().max_by_key(|c| c.ops) {
            let fix = if worst.key == r.duration {
                fix
            } else {
                "lower this value"
            };
            self.signal_ops.push(
                Part::new(worst.key.clone(), what(" (signal generation)"), fix).of(
                    signal_ops,
                    if worst.key == r.duration {
                        Grain::Samples
                    } else {
                        Grain::Fixed
                    },
                ),
            );
        }
        let recording = mul(&[
            n,
            r.runs,
            sum([
                mul(&[r.channels, RECORDING_SCALAR_BYTES]),
                r.scene_bytes_per_sample,
            ]),
        ]);
        self.recording.push(
            Part::new(r.duration.clone(), what(&runs_note), fix).of(recording, Grain::Samples),
        );
        self.records.push(RecordEstimate {
            key: r.key.clone(),
            name: r.name.clone(),
            runs: r.runs,
            samples: n,
            channels: r.channels,
            series_bytes: series,
            kept: r.kept,
            working_bytes: working,
            physics_steps: steps,
            signal_operations: signal_ops,
            recording_bytes: recording,
        });
    }

    fn add_identify(&mut self, i: usize, spec: &IdentifySpec, sources: &[Source]) {
        let key = format!("identify[{i}]");
        let k = |f: &str| format!("{key}.{f}");
        let find = |name: &str| sources.iter().find(|s| s.name == name);
        let Some(est) = find(&spec.dataset) else {
            return;
        };
        let what = |s: &str| format!("identification `{}`{s}", spec.name);
        let m = u(spec.inputs.len()).max(1);
        let preprocess = spec.preprocess.as_ref();
        let factor = preprocess.and_then(|p| p.decimate).map_or(1, u).max(1);
        let whole = est.samples.div_ceil(factor);
        let (rows, tail) = match spec.estimation_fraction {
            Some(f) if (0.0..=1.0).contains(&f) => {
                let r = (whole as f64 * f).floor() as u64;
                (r, whole.saturating_sub(r))
            }
            _ => (whole, 0),
        };
        let validation: Vec<&Source> = spec.validation.iter().filter_map(|v| find(v)).collect();
        let validation_rows = sum(validation
            .iter()
            .map(|s| s.samples.div_ceil(factor))
            .chain([tail]));
        let used: Vec<&Source> = std::iter::once(est)
            .chain(validation.iter().copied())
            .collect();
        let copies = sum(used.iter().map(|s| mul(&[s.samples, s.channels, 8])));
        let id_data = mul(&[m.saturating_add(1), sum([rows, validation_rows]), 8, 4]);

        let search = search_cost(spec, rows, validation_rows, m);
        let (candidates, max_d, regressor) = (
            search.candidates,
            search.max_parameters,
            search.regressor_bytes,
        );
        let ops_key = k(search.operations_field);
        self.candidates.push(
            Part::new(
                k(search.widest),
                what(""),
                "narrow the order ranges or search fewer structures",
            )
            .of(candidates, Grain::Fixed),
        );
        self.identify_ops.push(
            Part::new(
                ops_key.clone(),
                what(" (search)"),
                "narrow the order ranges, lower the orders or use a shorter record",
            )
            .of(search.operations, Grain::Fixed),
        );

        // Correlation delays: every input-output pair of the record over the lag window.
        if let Some(w) = spec.correlation_window_secs {
            let lags = samples_of(w, est.ts.max(f64::MIN_POSITIVE) * factor as f64).min(rows);
            let pairs = mul(&[est.channels, est.channels]);
            let ops = mul(&[pairs, lags.saturating_add(1), rows]);
            self.identify_ops.push(
                Part::new(
                    k("correlation_window_secs"),
                    what(" (correlation delays)"),
                    "use a shorter lag window",
                )
                .of(ops, Grain::Fixed),
            );
        }

        // Preprocessing FIRs over every series of the records used.
        let (mut filter_taps, mut filter_ops, mut filter_bytes) = (0u64, 0u64, 0u64);
        let mut filter_key = k("preprocess");
        let mut fir = |taps: u64, passes: u64, field: String, filter_ops: &mut u64| {
            let ops = sum(used
                .iter()
                .map(|s| mul(&[s.channels, passes, sum([s.samples, mul(&[taps, 2])]), taps])));
            *filter_ops = sum([*filter_ops, ops]);
            let longest = used.iter().map(|s| s.samples).max().unwrap_or(0);
            filter_bytes = filter_bytes.max(mul(&[sum([longest, mul(&[taps, 2])]), 8, 3]));
            if taps > filter_taps {
                filter_taps = taps;
                filter_key = field;
            }
        };
        if let Some(lp) = preprocess.and_then(|p| p.lowpass.as_ref()) {
            let (taps, field) = match (lp.taps, lp.transition_hz) {
                (Some(t), _) => (u(t), k("preprocess.lowpass.taps")),
                (None, df) => {
                    let width = df.unwrap_or(lp.cutoff_hz) * est.ts;
                    let taps = if width.is_finite() && width > 0.0 {
                        u(lp.window().taps_for_transition(width))
                    } else {
                        0
                    };
                    let field = if df.is_some() {
                        "preprocess.lowpass.transition_hz"
                    } else {
                        "preprocess.lowpass.cutoff_hz"
                    };
                    (taps, k(field))
                }
            };
            fir(
                taps,
                if lp.zero_phase { 2 } else { 1 },
                field,
                &mut filter_ops,
            );
        }
        if factor >= 2 {
            let taps = u(Window::Hamming.taps_for_transition(0.2 / factor as f64));
            fir(taps, 2, k("preprocess.decimate"), &mut filter_ops);
        }
        if filter_ops > 0 {
            self.signal_ops.push(
                Part::new(
                    filter_key.clone(),
                    what(" (preprocessing filters)"),
                    "use fewer taps (a wider transition) or a smaller decimation factor",
                )
                .of(filter_ops, Grain::Fixed),
            );
        }

        // The Hammerstein-Wiener fit: a dense Jacobian of every parameter over the record.
        let (mut hw_parameters, mut hw_bytes) = (0u64, 0u64);
        let mut hw_key = k("hammerstein_wiener");
        if let Some(hw) = &spec.hammerstein_wiener {
            let (p, bytes, ops, blame) = hw_cost(hw, &k("hammerstein_wiener"), spec, rows, m);
            hw_parameters = p;
            hw_bytes = bytes;
            hw_key = blame;
            self.identify_ops.push(
                Part::new(
                    hw_key.clone(),
                    what(" (Hammerstein-Wiener fit)"),
                    "use smaller nonlinearities, fewer iterations or restarts",
                )
                .of(ops, Grain::Fixed),
            );
        }

        let transient = regressor.max(hw_bytes).max(filter_bytes);
        let transient_key = if transient == hw_bytes {
            (hw_key, "use smaller nonlinearities")
        } else if transient == filter_bytes {
            (filter_key, "use fewer taps (a wider transition)")
        } else {
            (ops_key, "lower the orders or use a shorter record")
        };
        let working = sum([copies, id_data, transient]);
        let (key_at, fix) = if copies.saturating_add(id_data) >= transient {
            (k("dataset"), "use a shorter record")
        } else {
            transient_key
        };
        self.working
            .push(Part::new(key_at, what(""), fix).of(working, Grain::Fixed));
        let operations = sum(self
            .identify_ops
            .iter()
            .filter(|p| p.key.starts_with(&format!("{key}.")))
            .map(|p| p.amount));
        self.identify.push(IdentifyEstimate {
            key,
            name: spec.name.clone(),
            rows,
            validation_rows,
            candidates,
            max_parameters: max_d,
            regressor_bytes: regressor,
            filter_taps,
            hw_parameters,
            hw_jacobian_bytes: hw_bytes,
            working_bytes: working,
            operations,
            filter_operations: filter_ops,
        });
    }

    /// Refuse what exceeds `limits`, naming the key at fault and what to do.
    pub(crate) fn check(&self, limits: &Limits, check: &Check) -> Result<()> {
        let over = |what: &str, total: u64, limit: u64, bytes: bool, part: &Part, how: &str| {
            let (key, cause, fix) = self.blame(part, total, limit);
            let amount = |v: u64| {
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
            };
            check.error(
                &key,
                format!(
                    "{cause}: the run would need {} {what}, over the limit of {}; {fix}, or {how}",
                    amount(total),
                    human_limit(limit, bytes),
                ),
            )
        };
        const RAISE: &str = "lift the limits (plantbench --no-limits)";
        if self.peak_memory_bytes > limits.max_memory_bytes {
            let largest_kept = self.kept.iter().max_by_key(|p| p.amount);
            let largest_working = self.working.iter().max_by_key(|p| p.amount);
            let part = match (largest_kept, largest_working) {
                (Some(k), Some(w)) if self.kept_series_bytes >= w.amount => k,
                (_, Some(w)) => w,
                (Some(k), None) => k,
                (None, None) => return Ok(()),
            };
            let what = format!(
                "of memory ({} of series kept + {} for {})",
                human_bytes(self.kept_series_bytes),
                human_bytes(self.working_bytes),
                self.working_for
            );
            return Err(over(
                &what,
                self.peak_memory_bytes,
                limits.max_memory_bytes,
                true,
                part,
                "raise the limit (plantbench --max-memory BYTES, --no-limits)",
            ));
        }
        let checks: [(&str, u64, u64, bool, &[Part]); 4] = [
            (
                "physics steps",
                self.physics_steps,
                limits.max_physics_steps,
                false,
                &self.steps,
            ),
            (
                "operations generating and filtering signals",
                self.signal_operations,
                limits.max_signal_operations,
                false,
                &self.signal_ops,
            ),
            (
                "operations identifying models",
                self.identify_operations,
                limits.max_identify_operations,
                false,
                &self.identify_ops,
            ),
            (
                "of recording",
                self.recording_bytes,
                limits.max_recording_bytes,
                true,
                &self.recording,
            ),
        ];
        if let Some(part) = self
            .candidates
            .iter()
            .find(|p| p.amount > limits.max_candidates)
        {
            return Err(over(
                "candidate models in one search",
                part.amount,
                limits.max_candidates,
                false,
                part,
                RAISE,
            ));
        }
        for (what, total, limit, bytes, parts) in checks {
            if total > limit {
                if let Some(part) = parts.iter().max_by_key(|p| p.amount) {
                    let how = if what == "of recording" {
                        "run without a recording (--no-rrd), or lift the limits (plantbench --no-limits)"
                    } else {
                        RAISE
                    };
                    return Err(over(what, total, limit, bytes, part, how));
                }
            }
        }
        Ok(())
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

    /// The estimate against `limits`, for printing.
    pub fn display_with<'a>(&'a self, limits: &'a Limits) -> impl fmt::Display + 'a {
        Shown {
            estimate: self,
            limits,
        }
    }
}

/// A record's figures as `add_record` needs them.
struct RecordInput {
    key: String,
    name: String,
    duration: String,
    runs: u64,
    samples: u64,
    channels: u64,
    /// Per-sample buffers of the run: signals, trace channels.
    buffers: u64,
    kept: bool,
    steps_per_sample: u64,
    scene_bytes_per_sample: u64,
}

impl RecordInput {
    fn kind(&self) -> &'static str {
        if self.key.starts_with("control") {
            "control run"
        } else {
            "experiment"
        }
    }
}

/// What an `[[identify]]` search costs on `rows` estimation and `validation_rows` validation
/// samples of `m` inputs, and the order field to blame (without the `identify[i].` prefix).
struct SearchCost {
    candidates: u64,
    operations: u64,
    regressor_bytes: u64,
    max_parameters: u64,
    /// The widest order range (for the candidate count).
    widest: &'static str,
    /// What the operations grow with: the widest range, the largest order or the record.
    operations_field: &'static str,
}

fn search_cost(spec: &IdentifySpec, rows: u64, validation_rows: u64, m: u64) -> SearchCost {
    let space = spec.space();
    let candidates = u(space.candidate_count(spec.inputs.len()));
    let hi = |r: [usize; 2]| u(r[1]);
    let (na, nb, nc, nd, nf, nk) = (
        hi(spec.na),
        hi(spec.nb),
        hi(spec.nc),
        hi(spec.nd),
        hi(spec.nf),
        hi(spec.nk),
    );
    let lag = [na, nk.saturating_add(nb), nc, nd, nf]
        .into_iter()
        .max()
        .unwrap_or(0);
    let threads = u(rayon::current_num_threads()).max(1);
    let lm_iterations = u(LmOptions::default().max_iterations);
    let horizon = spec
        .prediction_steps
        .map_or(1, u)
        .max(1)
        .min(sum([rows, validation_rows]).max(1));
    let (mut search_ops, mut regressor, mut max_d) = (0u64, 0u64, 0u64);
    for &s in &spec.structures {
        let cand = u(space.structure_candidates(s));
        let pick = |used: bool, v: u64| if used { v } else { 0 };
        let d = sum([
            pick(s.uses_a(), na),
            mul(&[m, nb]),
            pick(s.uses_c(), nc),
            pick(s.uses_d(), nd),
            mul(&[m, pick(s.uses_f(), nf)]),
        ]);
        max_d = max_d.max(d);
        // Sums over the candidates of d and d^2 (the fits cost ~ d^2 per row).
        let (mean_d, mean_d2) = parameter_moments(s, spec, m);
        let (d_sum, d2_sum) = (
            to_count(cand as f64 * mean_d),
            to_count(cand as f64 * mean_d2),
        );
        let p1 = d.saturating_add(1);
        let (ops, bytes) = match s {
            // One QR per delay, then a small QR per candidate.
            Structure::Arx => (
                sum([
                    mul(&[
                        nk.saturating_sub(u(spec.nk[0])).saturating_add(1),
                        rows,
                        p1,
                        p1,
                    ]),
                    mul(&[sum([p1, lag]), d2_sum]),
                ]),
                mul(&[rows, p1, 8]),
            ),
            Structure::Fir => (mul(&[rows, d2_sum]), mul(&[rows, d, 8, threads])),
            _ => {
                // High-order ARX start, then Levenberg-Marquardt on filtered regressors.
                let largest = [na, nb, nc, nd, nf].into_iter().max().unwrap_or(0);
                let nh = largest
                    .saturating_add(2)
                    .max(20.min(rows / mul(&[10, m.saturating_add(1)])));
                let start = mul(&[nh, m.saturating_add(1)]);
                (
                    mul(&[
                        rows,
                        sum([
                            mul(&[cand, start, start]),
                            mul(&[lm_iterations, sum([d2_sum, d_sum])]),
                        ]),
                    ]),
                    mul(&[rows, start.max(mul(&[d, 2])), 8, threads]),
                )
            }
        };
        let scoring = mul(&[d_sum.max(1), sum([rows, validation_rows]), horizon]);
        search_ops = sum([search_ops, ops, scoring]);
        regressor = regressor.max(bytes);
    }
    // Blame the widest range for many candidates, the largest order for big models,
    // else the record.
    let ranges: Vec<(&'static str, [usize; 2], u64)> = [
        ("na", spec.na, spec.structures.iter().any(|s| s.uses_a())),
        ("nb", spec.nb, true),
        ("nc", spec.nc, spec.structures.iter().any(|s| s.uses_c())),
        ("nd", spec.nd, spec.structures.iter().any(|s| s.uses_d())),
        ("nf", spec.nf, spec.structures.iter().any(|s| s.uses_f())),
        ("nk", spec.nk, true),
    ]
    .into_iter()
    .filter(|(_, _, used)| *used)
    .map(|(f, r, _)| {
        let weight = if f == "nb" || f == "nf" { m } else { 1 };
        (f, r, weight)
    })
    .collect();
    let widest = ranges
        .iter()
        .max_by_key(|(_, r, _)| u(r[1].saturating_sub(r[0])))
        .map_or("structures", |(f, _, _)| f);
    let largest = ranges
        .iter()
        .filter(|(f, _, _)| *f != "nk")
        .max_by_key(|(_, r, w)| mul(&[u(r[1]), *w]))
        .map_or("structures", |(f, _, _)| f);
    let operations_field = if candidates >= 1000 {
        widest
    } else if max_d >= 50 {
        largest
    } else {
        "dataset"
    };
    SearchCost {
        candidates,
        operations: search_ops,
        regressor_bytes: regressor,
        max_parameters: max_d,
        widest,
        operations_field,
    }
}

/// Parameters, Jacobian bytes, operations and the key to blame of a Hammerstein-Wiener fit
/// on `rows` samples of `m` inputs.
fn hw_cost(
    hw: &HwStageSpec,
    key: &str,
    spec: &IdentifySpec,
    rows: u64,
    m: u64,
) -> (u64, u64, u64, String) {
    let mut blame = (0u64, format!("{key}.max_iterations"));
    let mut params = 0u64;
    for i in 0..spec.inputs.len().max(1) {
        let nl = hw.input(i);
        let p = nonlinearity_parameters(nl);
        params = params.saturating_add(p);
        let at = if hw.input_nonlinearity.len() == 1 {
            0
        } else {
            i
        };
        if p > blame.0 {
            blame = (
                p,
                nonlinearity_key(nl, &format!("{key}.input_nonlinearity[{at}]")),
            );
        }
    }
    let p = nonlinearity_parameters(&hw.output_nonlinearity);
    if p > blame.0 {
        blame = (
            p,
            nonlinearity_key(
                &hw.output_nonlinearity,
                &format!("{key}.output_nonlinearity"),
            ),
        );
    }
    params = params.saturating_add(p);
    // The linear block: the largest B and F (or A) the search may select.
    let linear_order = sum([u(spec.nb[1]), u(spec.nf[1]), u(spec.na[1])]);
    params = params.saturating_add(mul(&[m, linear_order]));
    let rows_p = sum([rows, params]);
    let bytes = sum([mul(&[rows_p, params, 8]), mul(&[params, params, 8])]);
    let starts = u(hw.restarts).saturating_add(1);
    let ops = mul(&[
        starts,
        u(hw.max_iterations),
        rows_p,
        params,
        sum([params, linear_order, 1]),
    ]);
    let key = if blame.0 >= 20 {
        blame.1
    } else {
        format!("{key}.max_iterations")
    };
    (params, bytes, ops, key)
}

/// [`ResourceEstimate::display_with`].
struct Shown<'a> {
    estimate: &'a ResourceEstimate,
    limits: &'a Limits,
}

impl fmt::Display for Shown<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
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
        )?;
        for r in &e.records {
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
        }
        for i in &e.identify {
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

#[cfg(test)]
mod tests {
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

    #[test]
    fn filtered_noise_blames_its_taps_and_a_plain_signal_the_duration() {
        let noise: SignalSpec = toml::from_str(
            "kind = \"filtered_noise\"\nstd = 1.0\ncutoff_hz = 1.0\ntaps = 1000000001",
        )
        .unwrap();
        let c = signal_cost(&noise, 1000, 0.01, "s", "d");
        assert_eq!(c.key, "s.taps");
        assert!(c.ops >= 1_000_000_001_000);
        let c = signal_cost(&SignalSpec::Constant { value: 1.0 }, 1000, 0.01, "s", "d");
        assert_eq!((c.key.as_str(), c.ops), ("d", 1000));
    }
}
