//! Controllers behind the `Controller` seam and the metrics that score them. Their scenario
//! entries (`ControllerSpec` and the `*Spec` of each kind) are in `scenario::controller`.

mod build;
pub mod feed_forward;
pub mod gain_schedule;
pub mod lyapunov;
mod measured_rate;
pub mod metrics;
pub mod mrac;
pub mod pid;
pub mod reference_model;

pub use build::ControllerBuild;
pub use feed_forward::FeedForward;
pub use gain_schedule::GainSchedule;
pub use lyapunov::{lyapunov_2x2, LyapunovMrac};
pub use metrics::{step_info, tracking_metrics, StepInfo, TrackingMetrics};
pub use mrac::MitMrac;
pub use pid::Pid;
pub use reference_model::ReferenceModel;

/// What an internal controller signal is, for the runner to record and use it without
/// reading its name.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalKind {
    /// A gain the controller applies (fixed, scheduled or adapted); the gains a run ends
    /// with are reported and can start a later run (`initial_gains_from`).
    Gain,
    /// The reference model's output: what the loop is meant to follow. At most one per
    /// controller.
    Model,
    /// The variable a gain schedule interpolates over.
    Schedule,
    /// Anything else: model-following error, feed-forward terms, rates.
    Other,
}

/// The unit of a controller signal, relative to the loop it runs in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SignalUnit {
    /// The unit of the loop's output (a model output, a following error).
    Output,
    /// Recorded as unit 1 (gains, scheduling variables, feed-forward terms).
    One,
}

/// One internal signal of a controller as it stands after an update.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSignal {
    /// Short name; recorded as `<output>_<name>`.
    pub name: &'static str,
    /// What the signal is.
    pub kind: SignalKind,
    /// Whether it is in the loop output's unit or unit 1.
    pub unit: SignalUnit,
    /// Value after the last update, in `unit`.
    pub value: f64,
}

impl ControllerSignal {
    /// A signal of any kind.
    pub fn new(name: &'static str, kind: SignalKind, unit: SignalUnit, value: f64) -> Self {
        Self {
            name,
            kind,
            unit,
            value,
        }
    }

    /// A gain, recorded as unit 1.
    pub fn gain(name: &'static str, value: f64) -> Self {
        Self::new(name, SignalKind::Gain, SignalUnit::One, value)
    }
}

/// A discrete controller, called once per sample.
pub trait Controller {
    /// Actuation for this sample from the reference and the measurement.
    fn update(&mut self, reference: f64, measurement: f64) -> f64;

    /// Internal signals (model output, adapted gains, schedule variable...) as they stand
    /// after the last `update`, for recording next to the plant channels. The same names and
    /// kinds in the same order at every sample.
    fn signals(&self) -> Vec<ControllerSignal> {
        Vec::new()
    }

    /// Symmetric actuator limit the output is clamped to, so an evaluator can count
    /// saturated samples; infinite when the controller does not clamp.
    fn output_limit(&self) -> f64 {
        f64::INFINITY
    }
}
