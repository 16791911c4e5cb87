//! Controllers behind the `Controller` seam.

pub mod pid;

pub use pid::{Pid, PidSpec};

/// A discrete controller, called once per sample.
pub trait Controller {
    /// Actuation for this sample from the reference and the measurement.
    fn update(&mut self, reference: f64, measurement: f64) -> f64;
}
