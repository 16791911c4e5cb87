//! The plant's input and output channels, with the notes on held phi outputs.

use crate::channel::{Channel, Unit};
use crate::scenario::robot::tendon::{
    CameraSpec, MotorSpec, TendonFile, TendonInput, TendonOutput,
};
use crate::sim::pcc::{phi_undefined_below_rad, PhiHold, PHI_NOISE_MULTIPLE};

/// The motors' input channels: length set-points or torques.
pub(super) fn motor_inputs(motor: &MotorSpec) -> Vec<Channel> {
    match motor.input {
        TendonInput::Length => (1..=3)
            .map(|i| Channel::new(format!("l{i}"), Unit::M))
            .collect(),
        TendonInput::Torque => (1..=3)
            .map(|i| Channel::new(format!("tau{i}"), Unit::Nm))
            .collect(),
    }
}

/// The camera's phi holds: a camera phi is noise while theta is within the camera's noise,
/// so spring 1 and the whole section are read against the noise-free base, springs 2..
/// between two noisy tags.
pub(super) struct PhiHolds {
    pub(super) measured: PhiHold,
    pub(super) truth: PhiHold,
    pub(super) springs: Vec<PhiHold>,
}

/// Noisy tags behind spring `i`'s reading (index from 0): the base is noise-free.
fn noisy_tags(i: usize) -> usize {
    if i == 0 {
        1
    } else {
        2
    }
}

impl PhiHolds {
    pub(super) fn new(camera: &CameraSpec, springs: usize) -> Self {
        let sigma = camera.orientation_noise_rad;
        Self {
            measured: PhiHold::new(phi_undefined_below_rad(sigma, 1)),
            truth: PhiHold::default(),
            springs: (0..springs)
                .map(|i| PhiHold::new(phi_undefined_below_rad(sigma, noisy_tags(i))))
                .collect(),
        }
    }

    /// The note on a phi output saying when it is held, or `None` for other outputs.
    fn note(&self, output: TendonOutput, camera: &CameraSpec) -> Option<String> {
        let sigma = camera.orientation_noise_rad;
        let read = |hold: &PhiHold, theta: &str, tags: usize| {
            let why = if sigma > 0.0 {
                format!(
                    "{PHI_NOISE_MULTIPLE} x {theta}'s noise scale when straight: the camera's \
                     {sigma} rad orientation noise x sqrt({tags}) for {tags} noisy tag(s)"
                )
            } else {
                "straight; the camera has no orientation noise".to_string()
            };
            hold.note(theta, &why)
        };
        match output {
            TendonOutput::Phi => Some(read(&self.measured, "theta", 1)),
            TendonOutput::PhiTrue => Some(self.truth.note("theta_true", "straight; noise-free")),
            TendonOutput::SpringPhi(i) => {
                let hold = self.springs.get(i)?;
                Some(read(hold, &format!("theta_s{}", i + 1), noisy_tags(i)))
            }
            _ => None,
        }
    }
}

/// The output channels, with their notes.
pub(super) fn output_channels(
    f: &TendonFile,
    kinds: &[TendonOutput],
    holds: &PhiHolds,
) -> Vec<Channel> {
    f.outputs
        .iter()
        .zip(kinds)
        .map(|(name, kind)| {
            let c = Channel::new(name.clone(), kind.unit());
            match holds.note(*kind, &f.camera) {
                Some(note) => c.with_note(note),
                None => c,
            }
        })
        .collect()
}
