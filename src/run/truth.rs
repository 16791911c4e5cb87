//! The true plant's frequency response: its best linear approximation (BLA) at the
//! estimation experiment's excitation, measured on a noise-free twin of the plant with
//! random-phase multisines. Open-loop drives are replaced by multisines on the inputs; a
//! drive that tracked a reference under PID keeps its loop and gets the multisine on the
//! reference (a joint that integrates in open loop would drift away otherwise).

use rayon::prelude::*;

use crate::data::{Dataset, Role};
use crate::engine::{self, ClosedLoop, OpenLoop, Plan, RecordStreams};
use crate::error::{Error, Result};
use crate::freq::{self, Frf, Realisation};
use crate::plant::Plant;
use crate::record::frequency_summary::{ExcitedSignal, FrfSummary, TruthSummary};
use crate::scenario::controller::{ControllerSpec, PidSpec};
use crate::scenario::identify::TruthSpec;
use crate::scenario::robot::Robot;
use crate::scenario::Experiment;

/// Fraction of the estimation signal's AC power the excited band holds.
const BAND_POWER_FRACTION: f64 = 0.95;
/// Shortest period worth measuring with [samples].
const MIN_PERIOD_SAMPLES: usize = 16;

/// One signal the measurement excites, at the level the estimation record had.
#[derive(Clone, Debug)]
pub struct TruthDrive {
    /// Index into the plant's inputs of the driven input.
    pub input: usize,
    /// The output tracked under this PID, when the estimation record was closed-loop.
    pub track: Option<(usize, PidSpec)>,
    /// Channel name of the excited signal (the input, or the tracked output).
    pub channel: String,
    /// Mean of the estimation signal [channel unit].
    pub offset: f64,
    /// RMS about the mean [channel unit]; 0 holds the signal at its offset (not excited).
    pub rms: f64,
    /// Band of the estimation signal [Hz].
    pub band_hz: (f64, f64),
}

/// The twin's records of one measurement: every input and output per realisation.
#[derive(Clone, Debug)]
pub struct TruthRun {
    /// What was excited.
    pub drives: Vec<TruthDrive>,
    /// Plant input and output channel names, in trace order.
    pub input_names: Vec<String>,
    /// Plant output channel names.
    pub output_names: Vec<String>,
    /// Samples per period.
    pub period_samples: usize,
    /// Excited DFT bins of a period.
    pub bins: Vec<usize>,
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// The measurement's settings.
    pub spec: TruthSpec,
    /// Per realisation: the excited signals (drives with rms > 0, in drive order) and the
    /// trace of the plant's inputs and outputs (whole records).
    pub records: Vec<(Vec<Vec<f64>>, engine::Trace)>,
}

/// The robot with its sensor, camera and random disturbance noise off (same mechanics,
/// same quantisation, same deterministic ripple).
pub fn noise_free(robot: &Robot) -> Robot {
    use crate::scenario::robot::sensor::SensorSpec;
    let mut r = robot.clone();
    match &mut r {
        Robot::Arm(a) => {
            for j in &mut a.file.joints {
                match &mut j.sensor {
                    SensorSpec::Encoder { noise_std, .. } | SensorSpec::Ideal { noise_std } => {
                        *noise_std = 0.0
                    }
                }
            }
        }
        Robot::Tendon(t) => {
            let f = &mut t.file;
            f.camera.position_noise_m = 0.0;
            f.camera.orientation_noise_rad = 0.0;
            f.camera.drop_probability = 0.0;
            f.disturbances.camera_drift = None;
            if let Some(ripple) = &mut f.disturbances.torque_ripple {
                ripple.noise_std_nm = 0.0;
            }
        }
        Robot::Servomotor(s) => s.file.noise_std_rad = 0.0,
    }
    r
}

/// The drives of `experiment` at the level `estimation` (its record) shows; `inputs` and
/// `outputs` are the plant's channel names.
pub fn drives_of(
    experiment: &Experiment,
    estimation: &Dataset,
    inputs: &[String],
    outputs: &[String],
) -> Result<Vec<TruthDrive>> {
    let ts = estimation.sample_time_secs;
    experiment
        .drives
        .iter()
        .map(|d| {
            let (channel, role) = match &d.track {
                Some((o, _)) => (outputs.get(*o), Role::Reference),
                None => (inputs.get(d.input), Role::Input),
            };
            let channel = channel.cloned().unwrap_or_default();
            let values = estimation
                .series
                .iter()
                .find(|s| s.role == role && s.channel.name == channel)
                .map(|s| s.values.as_slice())
                .ok_or_else(|| {
                    truth_err(&experiment.name, format!("no {role:?} series `{channel}`"))
                })?;
            let offset = crate::linsys::mean(values);
            let rms = values.iter().map(|v| (v - offset).powi(2)).sum::<f64>()
                / values.len().max(1) as f64;
            let rms = if rms.is_finite() { rms.sqrt() } else { 0.0 };
            let band_hz = if rms > 0.0 {
                freq::excitation_band(values, ts, BAND_POWER_FRACTION)?
            } else {
                (0.0, 0.0)
            };
            Ok(TruthDrive {
                input: d.input,
                track: d.track.clone(),
                channel,
                offset,
                rms,
                band_hz,
            })
        })
        .collect()
}

fn truth_err(record: &str, message: impl Into<String>) -> Error {
    Error::ident(
        format!("truth of `{record}`"),
        format!(
            "{}; set `truth = {{ enabled = false }}` in the [[identify]] entry to skip the measurement",
            message.into()
        ),
    )
}

/// The period that makes `spec`'s measurement cost `spec.cost_ratio` estimation records.
fn period_samples(spec: &TruthSpec, estimation_samples: usize, record: &str) -> Result<usize> {
    let periods = spec.realisations * (spec.settling_periods + spec.periods);
    let budget = spec.cost_ratio * estimation_samples as f64;
    let p = (budget / periods.max(1) as f64).floor() as usize;
    if p < MIN_PERIOD_SAMPLES {
        return Err(truth_err(
            record,
            format!(
                "{estimation_samples} estimation samples give a period of {p} samples (< {MIN_PERIOD_SAMPLES}) for {periods} periods at cost ratio {}; raise truth.cost_ratio or lower truth.realisations",
                spec.cost_ratio
            ),
        ));
    }
    Ok(p)
}

/// Measure `drives` on fresh plants from `make_plant` (a noise-free twin, same initial
/// state each time), `estimation_samples` setting the cost. Realisations run in parallel;
/// each draws its phases from `streams`, purpose `truth/<realisation>/<channel>`.
pub fn measure(
    make_plant: &(dyn Fn() -> Result<Box<dyn Plant>> + Sync),
    drives: &[TruthDrive],
    estimation_samples: usize,
    spec: &TruthSpec,
    streams: &RecordStreams,
) -> Result<TruthRun> {
    let record = streams.record().to_string();
    let excited = drives.iter().filter(|d| d.rms > 0.0).count();
    if excited == 0 {
        return Err(truth_err(
            &record,
            "the estimation record excites no signal (every drive is constant)",
        ));
    }
    if excited > spec.realisations {
        return Err(truth_err(
            &record,
            format!(
                "{excited} excited signals need at least as many realisations, got {}; raise truth.realisations",
                spec.realisations
            ),
        ));
    }
    let probe = make_plant()?;
    let ts = probe.sample_time_secs();
    let p = period_samples(spec, estimation_samples, &record)?;
    let resolution_hz = 1.0 / (p as f64 * ts);
    let hi = drives.iter().map(|d| d.band_hz.1).fold(0.0, f64::max);
    let mut bins = freq::multisine_bins(p, ts, (resolution_hz, hi.max(resolution_hz)));
    if bins.is_empty() {
        bins.push(1);
    }
    let n = p * (spec.settling_periods + spec.periods);
    let records = (0..spec.realisations)
        .into_par_iter()
        .map(|r| {
            let signals: Vec<Vec<f64>> = drives
                .iter()
                .map(|d| {
                    if d.rms <= 0.0 {
                        return vec![d.offset; n];
                    }
                    let mut rng = streams.rng(&format!("truth/{r}/{}", d.channel));
                    let one = freq::random_phase_multisine(p, &bins, d.rms, d.offset, &mut rng);
                    one.iter().cycle().take(n).copied().collect()
                })
                .collect();
            let mut plant = make_plant()?;
            let plan = plan(drives, &signals, n, ts)?;
            let trace = engine::run(
                plant.as_mut(),
                plan,
                |_, _| Ok(()),
                |k, e| truth_err(&record, format!("realisation {r}, sample {k}: {e}")),
            )?;
            // Only the excited signals are references of the BLA.
            let references = drives
                .iter()
                .zip(signals)
                .filter(|(d, _)| d.rms > 0.0)
                .map(|(_, s)| s)
                .collect();
            Ok((references, trace))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(TruthRun {
        drives: drives.to_vec(),
        input_names: probe.inputs().iter().map(|c| c.name.clone()).collect(),
        output_names: probe.outputs().iter().map(|c| c.name.clone()).collect(),
        period_samples: p,
        bins,
        sample_time_secs: ts,
        spec: spec.clone(),
        records,
    })
}

/// The estimation experiment's structure with the multisines in place of its signals.
fn plan(drives: &[TruthDrive], signals: &[Vec<f64>], n: usize, ts: f64) -> Result<Plan> {
    let mut open_loops = Vec::new();
    let mut loops = Vec::new();
    for (d, values) in drives.iter().zip(signals) {
        match &d.track {
            Some((output, pid)) => loops.push(ClosedLoop {
                input: d.input,
                output: *output,
                reference: values.clone(),
                controller: crate::control::ControllerBuild::build(
                    &ControllerSpec::Pid(pid.clone()),
                    ts,
                )?,
            }),
            None => open_loops.push(OpenLoop {
                input: d.input,
                values: values.clone(),
            }),
        }
    }
    Ok(Plan {
        samples: n,
        open_loops,
        loops,
        disturbances: Vec::new(),
        payload: None,
    })
}

impl TruthRun {
    /// The realisations as the BLA sees them for one output and the named inputs, with
    /// `input_offsets` subtracted from the inputs (a model fitted on centred data).
    pub fn realisations(
        &self,
        output: &str,
        inputs: &[String],
        input_offsets: &[f64],
    ) -> Result<Vec<Realisation>> {
        let index = |names: &[String], name: &str| {
            names.iter().position(|n| n == name).ok_or_else(|| {
                Error::ident(
                    "truth",
                    format!("`{name}` is no channel of the plant; it has {names:?}"),
                )
            })
        };
        let yi = index(&self.output_names, output)?;
        let ui = inputs
            .iter()
            .map(|n| index(&self.input_names, n))
            .collect::<Result<Vec<_>>>()?;
        Ok(self
            .records
            .iter()
            .map(|(r, trace)| Realisation {
                references: r.clone(),
                inputs: ui
                    .iter()
                    .enumerate()
                    .map(|(k, &i)| {
                        let off = input_offsets.get(k).copied().unwrap_or(0.0);
                        trace.inputs[i].iter().map(|v| v - off).collect()
                    })
                    .collect(),
                output: trace.outputs[yi].clone(),
            })
            .collect())
    }

    /// The BLA from the named inputs to `output`, on the excited bins.
    pub fn bla(&self, realisations: &[Realisation]) -> Result<Frf> {
        freq::bla(
            realisations,
            self.period_samples,
            self.spec.settling_periods,
            &self.bins,
            self.sample_time_secs,
        )
    }

    /// Lowest and highest excited frequency [Hz].
    pub fn band_hz(&self) -> (f64, f64) {
        let f = |k: usize| k as f64 / (self.period_samples as f64 * self.sample_time_secs);
        (
            self.bins.first().map_or(0.0, |k| f(*k)),
            self.bins.last().map_or(0.0, |k| f(*k)),
        )
    }

    /// Simulated time of the whole measurement [s].
    pub fn simulated_secs(&self) -> f64 {
        let periods = self.spec.realisations * (self.spec.settling_periods + self.spec.periods);
        (periods * self.period_samples) as f64 * self.sample_time_secs
    }

    /// The summary of the BLA `frf` of the named inputs.
    pub fn summary(&self, frf: &Frf, inputs: &[String]) -> TruthSummary {
        let (lo, hi) = self.band_hz();
        TruthSummary {
            frf: FrfSummary::from_frf(frf, inputs),
            band_hz: [lo, hi],
            excited: self
                .drives
                .iter()
                .filter(|d| d.rms > 0.0)
                .map(|d| ExcitedSignal {
                    channel: d.channel.clone(),
                    kind: if d.track.is_some() {
                        "reference"
                    } else {
                        "input"
                    }
                    .into(),
                    rms: d.rms,
                    offset: d.offset,
                })
                .collect(),
            realisations: self.spec.realisations,
            periods: self.spec.periods,
            settling_periods: self.spec.settling_periods,
            period_samples: self.period_samples,
            simulated_secs: self.simulated_secs(),
            note: NOTE.into(),
        }
    }
}

/// What the truth is, for the report.
const NOTE: &str = "the plant's best linear approximation (Pintelon and Schoukens), measured with random-phase multisines of the estimation signals' RMS, offset and band on a noise-free twin (same initial state, sensor and camera noise off), the estimation record's loops kept closed, G = Phi_yr Phi_ur^-1 over the excited signals. A nonlinear plant (friction, tendons) has a best linear approximation at every level, so this one holds at the estimation excitation's level.";

/// The truth runs of one scenario run, measured once per estimation experiment and shared
/// by every identification fitted on it.
#[derive(Default)]
pub(super) struct TwinRuns {
    runs: std::collections::BTreeMap<String, TruthRun>,
}

impl TwinRuns {
    /// The run for `spec`'s estimation record: `None` for measured data or when the entry
    /// turns the measurement off.
    pub fn measure(
        &mut self,
        scenario: &super::Scenario,
        spec: &crate::scenario::identify::IdentifySpec,
        records: &[&Dataset],
    ) -> Result<Option<&TruthRun>> {
        let Some(truth) = spec.truth_spec() else {
            return Ok(None);
        };
        let Some(experiment) = scenario.experiments.iter().find(|e| e.name == spec.dataset) else {
            return Ok(None);
        };
        let key = format!("{}/{truth:?}", experiment.name);
        if !self.runs.contains_key(&key) {
            let estimation = records
                .iter()
                .find(|d| d.name == experiment.name)
                .ok_or_else(|| truth_err(&experiment.name, "the record was not kept"))?;
            let names = |c: &[crate::channel::Channel]| -> Vec<String> {
                c.iter().map(|c| c.name.clone()).collect()
            };
            let probe = scenario.build_twin(experiment)?;
            let drives = drives_of(
                experiment,
                estimation,
                &names(probe.inputs()),
                &names(probe.outputs()),
            )?;
            let make = || scenario.build_twin(experiment);
            let streams = scenario.streams().experiment(&experiment.name);
            let run =
                measure(&make, &drives, experiment.samples, truth, &streams).map_err(|e| {
                    Error::context(
                        format!("truth measurement for [[identify]] `{}`", spec.name),
                        e,
                    )
                })?;
            self.runs.insert(key.clone(), run);
        }
        Ok(self.runs.get(&key))
    }
}

/// The estimation input's period when every drive of the estimation experiment is a
/// multisine of one period and the records keep their sample time (no decimation).
pub(super) fn periodic_input(
    scenario: &super::Scenario,
    spec: &crate::scenario::identify::IdentifySpec,
) -> Option<freq::Periodic> {
    use crate::scenario::signal::SignalSpec;
    if spec
        .preprocess
        .as_ref()
        .is_some_and(|p| p.decimate.unwrap_or(1) > 1)
    {
        return None;
    }
    let experiment = scenario
        .experiments
        .iter()
        .find(|e| e.name == spec.dataset)?;
    let ts = scenario.file.simulation.sample_time_secs;
    let mut period = None;
    for d in &experiment.drives {
        let SignalSpec::Multisine(m) = d.signal.spec() else {
            return None;
        };
        let p = match (m.period_samples, m.base_frequency_hz) {
            (Some(p), _) => p,
            (None, Some(f)) if f > 0.0 => (1.0 / (f * ts)).round() as usize,
            _ => return None,
        };
        if period.is_some_and(|q| q != p) {
            return None;
        }
        period = Some(p);
    }
    period
        .filter(|p| *p > 0 && experiment.samples >= 2 * p)
        .map(|p| freq::Periodic {
            period_samples: p,
            settle_samples: p,
        })
}
