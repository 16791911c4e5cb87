//! A record's memory, physics steps, signal generation and recording: the experiments, the
//! control runs and the datasets.

use super::identify::Source;
use super::signal::{signal_cost, SignalCost};
use super::{mul, samples_of, sum, u, Grain, Part, PlantShape, RecordEstimate, ResourceEstimate};
use crate::data::Dataset;
use crate::scenario::control::ControlPlantSpec;
use crate::scenario::schema::ScenarioFile;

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

/// What to do about a record too long for a limit.
const SHORTEN: &str = "shorten the record";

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

    /// The record described for an error, with `s` appended.
    fn what(&self, s: &str) -> String {
        format!(
            "{} `{}`: {} samples x {} channels{s}",
            self.kind(),
            self.name,
            self.samples,
            self.channels
        )
    }

    fn runs_note(&self) -> String {
        if self.runs > 1 {
            format!(" ({} controller sets)", self.runs)
        } else {
            String::new()
        }
    }

    /// The run holds every signal, its trace and the dataset built from it; writing the
    /// dataset then holds its CSV text. Blamed on a signal whose buffers outgrow the trace.
    fn working_part(&self, signals: &[SignalCost], series: u64) -> Part {
        let n = self.samples;
        let signal_bytes = sum(signals.iter().map(|c| c.bytes));
        let run_bytes = sum([mul(&[n, self.buffers, 8]), series, signal_bytes]);
        let csv_bytes = sum([series, mul(&[n, self.channels, CSV_BYTES_PER_VALUE])]);
        let working = run_bytes.max(csv_bytes);
        let heavy_signal = signals
            .iter()
            .filter(|c| c.key != self.duration)
            .max_by_key(|c| c.bytes)
            .filter(|c| c.bytes > mul(&[n, self.buffers, 8]));
        match heavy_signal {
            Some(c) => Part::new(
                c.key.clone(),
                self.what(" (signal buffers)"),
                "lower this value",
            )
            .of(working, Grain::Fixed),
            None => Part::new(
                self.duration.clone(),
                self.what(" (run and CSV buffers)"),
                SHORTEN,
            )
            .of(working, Grain::Samples),
        }
    }

    /// The signal generation, blamed on its most expensive signal (none without signals).
    fn signal_part(&self, signals: &[SignalCost], ops: u64) -> Option<Part> {
        let worst = signals.iter().max_by_key(|c| c.ops)?;
        let (fix, grain) = if worst.key == self.duration {
            (SHORTEN, Grain::Samples)
        } else {
            ("lower this value", Grain::Fixed)
        };
        Some(Part::new(worst.key.clone(), self.what(" (signal generation)"), fix).of(ops, grain))
    }

    /// Scalar series and scene of all runs.
    fn recording_bytes(&self) -> u64 {
        mul(&[
            self.samples,
            self.runs,
            sum([
                mul(&[self.channels, RECORDING_SCALAR_BYTES]),
                self.scene_bytes_per_sample,
            ]),
        ])
    }
}

/// Recording bytes of the scene per sample.
fn scene_bytes(p: &PlantShape) -> u64 {
    sum([
        mul(&[p.scene_links, RECORDING_POSE_BYTES]),
        mul(&[p.scene_overlays, RECORDING_OVERLAY_BYTES]),
        mul(&[p.scene_points, 12]),
    ])
}

impl ResourceEstimate {
    /// The experiments and control runs of `file` on the plant `p`; the experiments are
    /// sources an identification can name.
    pub(super) fn add_simulated(
        &mut self,
        file: &ScenarioFile,
        p: &PlantShape,
        sources: &mut Vec<Source>,
    ) {
        let scene = scene_bytes(p);
        self.add_experiments(file, p, scene, sources);
        self.add_control_runs(file, p, scene);
    }

    fn add_experiments(
        &mut self,
        file: &ScenarioFile,
        p: &PlantShape,
        scene: u64,
        sources: &mut Vec<Source>,
    ) {
        let ts = file.simulation.sample_time_secs;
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
            self.add_record(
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
    }

    fn add_control_runs(&mut self, file: &ScenarioFile, p: &PlantShape, scene: u64) {
        let ts = file.simulation.sample_time_secs;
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
            let references = c.references.iter().enumerate().map(|(j, r)| {
                let k = format!("{key}.references[{j}].signal");
                signal_cost(&r.signal, n, ts, &k, &duration)
            });
            let disturbances = c.disturbances.iter().enumerate().map(|(j, d)| {
                let k = format!("{key}.disturbances[{j}].signal");
                signal_cost(&d.signal, n, ts, &k, &duration)
            });
            let signals: Vec<SignalCost> = references.chain(disturbances).collect();
            let robot = c.plant == ControlPlantSpec::Robot;
            let buffers = sum([
                channels,
                p.inputs,
                p.outputs,
                loops,
                u(c.disturbances.len()),
            ]);
            self.add_record(
                RecordInput {
                    key,
                    name: c.name.clone(),
                    duration,
                    runs: u(c.controllers.len()).max(1),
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

    /// The loaded datasets, kept whole and recorded as scalar series; sources an
    /// identification can name.
    pub(super) fn add_datasets(&mut self, datasets: &[Dataset], sources: &mut Vec<Source>) {
        for (i, d) in datasets.iter().enumerate() {
            let key = format!("datasets[{i}]");
            let (n, channels) = (u(d.len()), u(d.series.len()));
            let series = mul(&[n, channels, 8]);
            let recording = mul(&[n, channels, RECORDING_SCALAR_BYTES]);
            let what = format!("dataset `{}`: {n} rows x {channels} columns", d.name);
            let fix = "use fewer rows (`rows = [start, end]`) or a smaller file";
            self.kept
                .push(Part::new(format!("{key}.file"), what.clone(), fix).of(series, Grain::Fixed));
            self.recording
                .push(Part::new(format!("{key}.file"), what, fix).of(recording, Grain::Fixed));
            self.records.push(RecordEstimate {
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
    }

    fn add_record(&mut self, r: RecordInput, signals: Vec<SignalCost>) {
        let n = r.samples;
        let series = mul(&[n, r.channels, 8]);
        let signal_ops = mul(&[sum(signals.iter().map(|c| c.ops)), r.runs]);
        let working = r.working_part(&signals, series);
        let working_bytes = working.amount;
        self.working.push(working);
        if r.kept {
            self.kept.push(
                Part::new(r.duration.clone(), r.what(""), SHORTEN).of(series, Grain::Samples),
            );
        }
        let steps = mul(&[n, r.steps_per_sample, r.runs]);
        self.steps.push(
            Part::new(r.duration.clone(), r.what(&r.runs_note()), SHORTEN)
                .of(steps, Grain::PhysicsSteps),
        );
        if let Some(part) = r.signal_part(&signals, signal_ops) {
            self.signal_ops.push(part);
        }
        let recording = r.recording_bytes();
        self.recording.push(
            Part::new(r.duration.clone(), r.what(&r.runs_note()), SHORTEN)
                .of(recording, Grain::Samples),
        );
        self.records.push(RecordEstimate {
            key: r.key,
            name: r.name,
            runs: r.runs,
            samples: n,
            channels: r.channels,
            series_bytes: series,
            kept: r.kept,
            working_bytes,
            physics_steps: steps,
            signal_operations: signal_ops,
            recording_bytes: recording,
        });
    }
}
