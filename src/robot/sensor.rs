//! Reading a joint sensor: noise, then the encoder's quantisation.

use rand::Rng;
use rand_distr::{Distribution, Normal};

use crate::scenario::robot::sensor::SensorSpec;

impl SensorSpec {
    /// Read a true position `q`. The RNG is only drawn from when noise is configured, so
    /// noise-free runs do not depend on it.
    pub fn measure(&self, q: f64, rng: &mut impl Rng) -> f64 {
        let std = self.noise_std();
        let noisy = if std > 0.0 {
            // std > 0 and finite is checked at load, so Normal::new cannot fail here.
            q + Normal::new(0.0, std).map_or(0.0, |n| n.sample(rng))
        } else {
            q
        };
        match *self {
            Self::Encoder { resolution, .. } => (noisy / resolution).round() * resolution,
            Self::Ideal { .. } => noisy,
        }
    }
}
