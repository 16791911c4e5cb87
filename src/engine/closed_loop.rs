//! The one sample loop of the harness: a plant driven by open-loop signals and by
//! controllers, with disturbances added to its inputs and payload changes, for experiments
//! and control runs alike. [`Plan::experiment`] and [`Plan::control`] allocate every random
//! signal from the record's streams.

use crate::channel::Channel;
use crate::control::{Controller, ControllerBuild, SignalKind, SignalUnit};
use crate::data::{Role, Series};
use crate::error::{Error, Result};
use crate::plant::Plant;
use crate::scenario::control::ControlRun;
use crate::scenario::controller::ControllerSpec;
use crate::scenario::Experiment;

use super::streams::{disturbance, reference, RecordStreams};

/// An input set to a precomputed signal.
pub struct OpenLoop {
    /// Index into the plant's inputs.
    pub input: usize,
    /// Input value per sample, in the input's unit.
    pub values: Vec<f64>,
}

/// A loop: `controller` drives `input` so that `output` follows `reference`.
pub struct ClosedLoop {
    /// Indices into the plant's inputs and outputs.
    pub input: usize,
    /// Index into the plant's outputs of the measured, controlled output.
    pub output: usize,
    /// Reference per sample, in the output's unit.
    pub reference: Vec<f64>,
    /// Controller driving `input`, updated once per sample.
    pub controller: Box<dyn Controller + Send>,
}

/// A signal added to an input after the controllers; the plant receives the sum.
pub struct Disturbance {
    /// Index into the plant's inputs.
    pub input: usize,
    /// Value added per sample, in the input's unit.
    pub values: Vec<f64>,
}

/// Everything one record applies to its plant, sample by sample.
pub struct Plan {
    /// Number of samples to run.
    pub samples: usize,
    /// Inputs set to precomputed signals.
    pub open_loops: Vec<OpenLoop>,
    /// Inputs driven by controllers.
    pub loops: Vec<ClosedLoop>,
    /// Signals added to inputs after the controllers.
    pub disturbances: Vec<Disturbance>,
    /// Sample index and the payload mass [kg] set from then on.
    pub payload: Option<(usize, f64)>,
}

/// One controller signal over a run.
#[derive(Clone, Debug)]
pub struct SignalTrace {
    /// Short name; recorded as `<output>_<name>`.
    pub name: &'static str,
    /// What the signal is.
    pub kind: SignalKind,
    /// Whether it is in the loop output's unit or unit 1.
    pub unit: SignalUnit,
    /// Value after each sample's update.
    pub values: Vec<f64>,
}

/// What one loop did over a run.
#[derive(Clone, Debug)]
pub struct LoopTrace {
    /// Index into the plant's inputs of the driven input.
    pub input: usize,
    /// Index into the plant's outputs of the controlled output.
    pub output: usize,
    /// Reference per sample, in the output's unit.
    pub reference: Vec<f64>,
    /// The controller's output, before disturbances.
    pub commanded: Vec<f64>,
    /// The controller's internal signals, in the order it reports them.
    pub signals: Vec<SignalTrace>,
    /// The controller's symmetric actuator limit (infinite when it does not clamp).
    pub output_limit: f64,
}

impl LoopTrace {
    /// The last value of each gain the controller reports, by name.
    pub fn final_gains(&self) -> Vec<(String, f64)> {
        self.signals
            .iter()
            .filter(|s| s.kind == SignalKind::Gain)
            .filter_map(|s| s.values.last().map(|v| (s.name.to_string(), *v)))
            .collect()
    }

    /// The reference model's output, when the controller has one.
    pub fn model_output(&self) -> Option<&[f64]> {
        self.signals
            .iter()
            .find(|s| s.kind == SignalKind::Model)
            .map(|s| s.values.as_slice())
    }
}

/// What a run recorded: per plant input what the plant received, per output what it
/// measured, and each loop.
#[derive(Clone, Debug)]
pub struct Trace {
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// Per plant input, the value applied at each sample (disturbances included).
    pub inputs: Vec<Vec<f64>>,
    /// Per plant output, the measurement at each sample, before that sample's step.
    pub outputs: Vec<Vec<f64>>,
    /// Each closed loop, in plan order.
    pub loops: Vec<LoopTrace>,
}

impl Trace {
    /// The applied inputs and the measured outputs as dataset series, with `plant`'s
    /// channels.
    pub fn io_series(&self, plant: &dyn Plant) -> Vec<Series> {
        let inputs = plant
            .inputs()
            .iter()
            .zip(&self.inputs)
            .map(|(c, values)| Series {
                channel: c.clone(),
                role: Role::Input,
                values: values.clone(),
            });
        let outputs = plant
            .outputs()
            .iter()
            .zip(&self.outputs)
            .map(|(c, values)| Series {
                channel: c.clone(),
                role: Role::Output,
                values: values.clone(),
            });
        inputs.chain(outputs).collect()
    }

    /// Each loop's reference as a series on its output's channel.
    pub fn reference_series(&self, plant: &dyn Plant) -> Vec<Series> {
        self.loops
            .iter()
            .map(|l| Series {
                channel: plant.outputs()[l.output].clone(),
                role: Role::Reference,
                values: l.reference.clone(),
            })
            .collect()
    }

    /// Each loop's controller signals as series named `<output>_<signal>`, in the output's
    /// unit or unit 1 as the controller declares.
    pub fn controller_series(&self, plant: &dyn Plant) -> Vec<Series> {
        let mut series = Vec::new();
        for l in &self.loops {
            let out = &plant.outputs()[l.output];
            for s in &l.signals {
                let unit = match s.unit {
                    SignalUnit::Output => out.unit,
                    SignalUnit::One => crate::channel::Unit::One,
                };
                series.push(Series {
                    channel: Channel::new(format!("{}_{}", out.name, s.name), unit),
                    role: Role::Controller,
                    values: s.values.clone(),
                });
            }
        }
        series
    }
}

impl Plan {
    /// An experiment: each drive's signal (the input itself, or the reference of its PID)
    /// from the experiment's `streams`, purpose `excitation/<input>`. `inputs` are the
    /// plant's input channels.
    pub fn experiment(
        experiment: &Experiment,
        streams: &RecordStreams,
        inputs: &[Channel],
        ts_secs: f64,
    ) -> Result<Self> {
        let signals = experiment.signals(streams, inputs, ts_secs);
        let mut open_loops = Vec::new();
        let mut loops = Vec::new();
        for (d, values) in experiment.drives.iter().zip(signals) {
            match &d.track {
                Some((output, pid)) => loops.push(ClosedLoop {
                    input: d.input,
                    output: *output,
                    reference: values,
                    controller: ControllerSpec::Pid(pid.clone()).build(ts_secs)?,
                }),
                None => open_loops.push(OpenLoop {
                    input: d.input,
                    values,
                }),
            }
        }
        Ok(Self {
            samples: experiment.samples,
            open_loops,
            loops,
            disturbances: Vec::new(),
            payload: None,
        })
    }

    /// A control run with the controller of each loop (`controllers`, in loop order). The
    /// references draw from `reference/<output>` and the disturbances from
    /// `disturbance/<input>/<i>` (`i` counts the disturbances of one input) of `streams`:
    /// those of the `[[control]]` entry, so every controller set sees the same numbers.
    pub fn control(
        run: &ControlRun,
        controllers: &[ControllerSpec],
        streams: &RecordStreams,
        inputs: &[Channel],
        ts_secs: f64,
    ) -> Result<Self> {
        let n = run.samples;
        let mut loops = Vec::with_capacity(run.loops.len());
        for (l, spec) in run.loops.iter().zip(controllers) {
            let mut rng = streams.rng(&reference(&l.output_name));
            loops.push(ClosedLoop {
                input: l.input,
                output: l.output,
                reference: l.reference.generate(n, ts_secs, l.scale, &mut rng),
                controller: spec.build(ts_secs)?,
            });
        }
        let disturbances = run
            .disturbances
            .iter()
            .enumerate()
            .map(|(i, (input, signal))| {
                let nth = run.disturbances[..i]
                    .iter()
                    .filter(|(o, _)| o == input)
                    .count();
                let name = inputs.get(*input).map_or("", |c| c.name.as_str());
                let mut rng = streams.rng(&disturbance(name, nth));
                Disturbance {
                    input: *input,
                    values: signal.generate(n, ts_secs, 1.0, &mut rng),
                }
            })
            .collect();
        Ok(Self {
            samples: n,
            open_loops: Vec::new(),
            loops,
            disturbances,
            payload: run.payload,
        })
    }

    /// The first sample at which a payload change or a disturbance upsets the loops.
    pub fn upset_at(&self) -> Option<usize> {
        self.payload
            .map(|p| p.0)
            .into_iter()
            .chain(
                self.disturbances
                    .iter()
                    .filter_map(|d| d.values.iter().position(|v| *v != 0.0)),
            )
            .min()
    }
}

/// Run `plan` on `plant` from its current state. Each sample: `on_sample(k, plant)`, the
/// payload change due at `k`, the open-loop inputs, the controllers (on the measurement at
/// `k`), the disturbances, then one plant step. Inputs nothing drives are held at 0. A
/// failed step becomes `step_error(k, error)`.
pub fn run(
    plant: &mut dyn Plant,
    plan: Plan,
    mut on_sample: impl FnMut(usize, &dyn Plant) -> Result<()>,
    step_error: impl Fn(usize, Error) -> Error,
) -> Result<Trace> {
    let n = plan.samples;
    let n_in = plant.inputs().len();
    let Plan {
        open_loops,
        mut loops,
        disturbances,
        payload,
        ..
    } = plan;
    let mut u = vec![0.0; n_in];
    let mut u_log = vec![Vec::with_capacity(n); n_in];
    let mut y_log = vec![Vec::with_capacity(n); plant.outputs().len()];
    let mut commanded = vec![Vec::with_capacity(n); loops.len()];
    let mut signals: Vec<Vec<SignalTrace>> = vec![Vec::new(); loops.len()];
    let mut y = plant.observe();
    for k in 0..n {
        on_sample(k, plant)?;
        if let Some((_, kg)) = payload.filter(|(at, _)| *at == k) {
            plant.set_payload_kg(kg)?;
        }
        for o in &open_loops {
            u[o.input] = o.values[k];
        }
        for (i, l) in loops.iter_mut().enumerate() {
            u[l.input] = l.controller.update(l.reference[k], y[l.output]);
            commanded[i].push(u[l.input]);
            let now = l.controller.signals();
            let log = &mut signals[i];
            if log.is_empty() {
                *log = now
                    .iter()
                    .map(|s| SignalTrace {
                        name: s.name,
                        kind: s.kind,
                        unit: s.unit,
                        values: Vec::with_capacity(n),
                    })
                    .collect();
            }
            for (trace, s) in log.iter_mut().zip(&now) {
                trace.values.push(s.value);
            }
        }
        let mut applied = u.clone();
        for d in &disturbances {
            applied[d.input] += d.values[k];
        }
        for (log, v) in u_log.iter_mut().zip(&applied) {
            log.push(*v);
        }
        for (log, v) in y_log.iter_mut().zip(&y) {
            log.push(*v);
        }
        y = plant.step(&applied).map_err(|e| step_error(k, e))?;
    }
    let loops = loops
        .into_iter()
        .zip(commanded.into_iter().zip(signals))
        .map(|(l, (commanded, signals))| LoopTrace {
            input: l.input,
            output: l.output,
            output_limit: l.controller.output_limit(),
            reference: l.reference,
            commanded,
            signals,
        })
        .collect();
    Ok(Trace {
        sample_time_secs: plant.sample_time_secs(),
        inputs: u_log,
        outputs: y_log,
        loops,
    })
}
