//! The servomotor plant. The model is linear, so it is simulated exactly: the continuous
//! state space (`robot::servomotor`) is discretised with a zero-order hold on the input
//! (matrix exponential), with no integration error at any sample time.

use nalgebra::{Matrix4, Vector4};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::channel::{Channel, Unit};
use crate::engine::streams::{sensor_noise, RecordStreams};
use crate::error::{Error, Result};
use crate::linsys::zoh;
use crate::plant::{check_inputs, Plant};
use crate::scenario::robot::servomotor::{ServoInput, ServomotorDescription};

/// The plant's one output: the output-shaft angle.
const OUTPUT: &str = "theta";

/// The servomotor plant: exact ZOH discretisation of the state space.
pub struct ServomotorPlant {
    desc: ServomotorDescription,
    phi: Matrix4<f64>,
    gamma: Vector4<f64>,
    x: Vector4<f64>,
    sample_time_secs: f64,
    inputs: Vec<Channel>,
    outputs: Vec<Channel>,
    rng: ChaCha8Rng,
    time_secs: f64,
}

impl ServomotorPlant {
    /// The plant at `sample_time_secs`; its output noise draws from the stream
    /// `sensor_noise/theta` of `streams`.
    pub fn new(
        desc: ServomotorDescription,
        sample_time_secs: f64,
        streams: &RecordStreams,
    ) -> Result<Self> {
        let (a, b) = desc.state_space();
        let (phi, gamma) = zoh(&a, &b, sample_time_secs);
        if !phi.iter().chain(gamma.iter()).all(|v| v.is_finite()) {
            return Err(Error::invalid(
                &desc.path,
                "sample_time_secs",
                "the discretised servomotor is not finite",
            ));
        }
        let input = match desc.file.input {
            ServoInput::ClosedLoop => Channel::new("r", Unit::Rad),
            ServoInput::Voltage => Channel::new("v", Unit::V),
        };
        Ok(Self {
            desc,
            phi,
            gamma,
            x: Vector4::zeros(),
            sample_time_secs,
            inputs: vec![input],
            outputs: vec![Channel::new(OUTPUT, Unit::Rad)],
            rng: streams.rng(&sensor_noise(OUTPUT)),
            time_secs: 0.0,
        })
    }

    /// Noise-free output angle [rad].
    pub fn angle(&self) -> f64 {
        self.desc.file.gear_ratio * self.x[0]
    }
}

impl Plant for ServomotorPlant {
    fn name(&self) -> &str {
        &self.desc.file.name
    }

    fn inputs(&self) -> &[Channel] {
        &self.inputs
    }

    fn outputs(&self) -> &[Channel] {
        &self.outputs
    }

    fn sample_time_secs(&self) -> f64 {
        self.sample_time_secs
    }

    fn observe(&mut self) -> Vec<f64> {
        let std = self.desc.file.noise_std_rad;
        let noise = if std > 0.0 {
            Normal::new(0.0, std).map_or(0.0, |n| n.sample(&mut self.rng))
        } else {
            0.0
        };
        vec![self.angle() + noise]
    }

    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        check_inputs(self, u, self.time_secs)?;
        self.x = self.phi * self.x + self.gamma * u[0];
        self.time_secs += self.sample_time_secs;
        if !self.x.iter().all(|v| v.is_finite()) {
            return Err(Error::Diverged {
                time_secs: self.time_secs,
                what: format!("servomotor state {:?}", self.x.as_slice()),
            });
        }
        Ok(self.observe())
    }
}
