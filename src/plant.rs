//! The `Plant` seam: a sampled input-output system with named, unit-carrying channels.
//! The SCARA, the tendon manipulator, a servomotor and identified models all implement it.

use crate::channel::Channel;
use crate::error::{Error, Result};
pub use crate::shape::Shape;

/// A sampled plant. Sample `k` is taken at `t = k * sample_time_secs()`; `step` holds the
/// input over one sample interval and returns the measurement at the next sample.
pub trait Plant {
    /// Short name used in messages and entity paths.
    fn name(&self) -> &str;
    /// Input channels, in the order `step` expects them.
    fn inputs(&self) -> &[Channel];
    /// Output channels, in the order `step` returns them.
    fn outputs(&self) -> &[Channel];
    /// Sample time [s].
    fn sample_time_secs(&self) -> f64;
    /// Measurement at the current sample (sensors included: quantisation, noise).
    fn observe(&mut self) -> Vec<f64>;
    /// Apply `u` (zero-order hold) for one sample, then measure.
    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>>;
    /// From now on carry an extra `mass_kg` [kg] at the payload (a robot's end link, e.g.
    /// the clamp's load); plants without one refuse.
    fn set_payload_kg(&mut self, mass_kg: f64) -> Result<()> {
        Err(Error::Control {
            run: self.name().to_string(),
            message: format!(
                "plant `{}` has no payload to change ({mass_kg} kg asked)",
                self.name()
            ),
        })
    }
    /// The plant's 3D scene, if it has one to record.
    fn scene(&self) -> Option<&dyn Scene> {
        None
    }
}

/// Check an input vector against a plant's channels before stepping: the right count, all
/// finite (a NaN command would otherwise surface later as a diverged simulation).
pub fn check_inputs(plant: &dyn Plant, u: &[f64], time_secs: f64) -> Result<()> {
    let inputs = plant.inputs();
    if u.len() != inputs.len() {
        return Err(Error::InputCount {
            plant: plant.name().to_string(),
            expected: inputs.len(),
            got: u.len(),
        });
    }
    match u.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::Diverged {
            time_secs,
            what: format!("input `{}` is {}", inputs[i].name, u[i]),
        }),
        None => Ok(()),
    }
}

/// A shape attached to a link, placed by `origin` (translation, rotation quaternion xyzw).
#[derive(Clone, Debug, PartialEq)]
pub struct VisualShape {
    /// Name of the link carrying the shape.
    pub link: String,
    /// Origin of the shape in the link frame [m].
    pub translation: [f32; 3],
    /// Orientation in the link frame, unit quaternion (x, y, z, w).
    pub rotation_xyzw: [f32; 4],
    /// Geometry, in the shape's own frame.
    pub shape: Shape,
}

/// The pose of a link in the world frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkPose {
    /// Link name, as in [`VisualShape::link`].
    pub link: String,
    /// Position of the link frame in the world [m].
    pub translation: [f32; 3],
    /// Orientation in the world, unit quaternion (x, y, z, w).
    pub rotation_xyzw: [f32; 4],
}

/// A polyline that changes every sample (a tendon, a fitted arc), in world coordinates [m].
#[derive(Clone, Debug, PartialEq)]
pub struct Overlay {
    /// Entity name under the robot, e.g. `tendon1`.
    pub name: String,
    /// Vertices of the polyline in world coordinates [m].
    pub points: Vec<[f32; 3]>,
    /// Line colour, 0-255 per channel.
    pub color_rgb: [u8; 3],
    /// Line radius [m].
    pub radius_m: f32,
}

/// What a recorder needs to draw a plant: fixed shapes per link, and link poses now.
pub trait Scene {
    /// Fixed shapes of every link.
    fn shapes(&self) -> Vec<VisualShape>;
    /// Current pose of every link, in the same link names as `shapes`.
    fn link_poses(&self) -> Vec<LinkPose>;
    /// Polylines to draw at the current sample.
    fn overlays(&self) -> Vec<Overlay> {
        Vec::new()
    }
}
