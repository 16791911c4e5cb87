//! The tendon chain's disturbance sources (`[disturbances]` of the robot file), each drawing
//! from its own random stream of the plant's record so switching one on leaves every other
//! realisation (excitation, camera noise, the other sources) as it was.
//!
//! - **Eyelet friction** (deterministic): a tendon bending through an eyelet by the wrap angle
//!   `beta` (between the cable's pieces before and after it) carries `T_out = T_in e^(mu beta)`
//!   while it slides (the capstan law; for small `beta` the friction force is `mu beta T`, the
//!   normal force times mu). The sliding direction enters through a Dahl state
//!   `r in [-1, 1]`, `dr/ds = (sign(ds) - r) / s_0` over the cable's slide `s` through the eyelet
//!   (integrated exactly per step, so it is stable at any step), so friction builds up over the
//!   presliding slide `s_0` after a reversal and a cable that stops keeps the friction it had:
//!   pulled and released to the same length, the section rests at two bends (hysteresis). Each
//!   piece then carries `T_j = T_{j-1} e^(-mu r_j beta_j)` from the base outwards; the level is
//!   set by the cable's stretch, `sum_j T_j l_j / path = k (path - free)`, which is the
//!   frictionless tension when every `r_j` is 0. The motor holds `T_0 e^(mu r_0 beta_0)`.
//! - **Torque ripple** (`disturbance/torque_ripple`): `A sin(p angle + phase)` per motor, p
//!   periods per pulley revolution and a random phase, plus a first-order Gauss-Markov torque;
//!   updated every physics step.
//! - **Camera drift** (`disturbance/camera_drift`): a Gauss-Markov rotation bias per axis of
//!   the base tag's pose estimate, updated once per camera frame.

use std::f64::consts::TAU;

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::engine::streams::RecordStreams;
use crate::scenario::robot::tendon_disturbances::{
    CameraDriftSpec, DisturbanceSpec, EyeletFrictionSpec, TorqueRippleSpec,
};
use crate::scenario::units::deg_to_rad;

/// Purpose of the camera drift's random stream.
pub const CAMERA_DRIFT: &str = "disturbance/camera_drift";

/// Purpose of the motors' ripple phases and random torques.
pub const TORQUE_RIPPLE: &str = "disturbance/torque_ripple";

/// A first-order Gauss-Markov process sampled every `step_secs`:
/// `x(k+1) = a x(k) + std sqrt(1 - a^2) w(k)`, `a = exp(-step_secs / time_constant_secs)`,
/// `w` standard normal, `x(0)` drawn from the stationary distribution N(0, std^2). Its
/// variance is `std^2` at every step and its autocorrelation at lag k is `a^k`.
#[derive(Clone, Debug)]
pub struct GaussMarkov {
    a: f64,
    drive: f64,
    value: f64,
}

impl GaussMarkov {
    /// A process started from its stationary distribution (one draw from `rng`).
    pub fn new(std: f64, time_constant_secs: f64, step_secs: f64, rng: &mut impl Rng) -> Self {
        let a = (-step_secs / time_constant_secs).exp();
        let x0: f64 = rng.sample(StandardNormal);
        Self {
            a,
            drive: std * (1.0 - a * a).max(0.0).sqrt(),
            value: std * x0,
        }
    }

    /// The current value.
    pub fn value(&self) -> f64 {
        self.value
    }

    /// The one-step coefficient `a`.
    pub fn coefficient(&self) -> f64 {
        self.a
    }

    /// One step (one draw from `rng`); returns the new value.
    pub fn advance(&mut self, rng: &mut impl Rng) -> f64 {
        let w: f64 = rng.sample(StandardNormal);
        self.value = self.a * self.value + self.drive * w;
        self.value
    }
}

/// The camera's slow pose bias.
#[derive(Clone, Debug)]
pub struct CameraDrift {
    axes: [GaussMarkov; 3],
    rng: ChaCha8Rng,
}

impl CameraDrift {
    /// Drift of `spec`, stepped once per camera frame of `sample_time_secs`.
    pub fn new(spec: &CameraDriftSpec, sample_time_secs: f64, streams: &RecordStreams) -> Self {
        let mut rng = streams.rng(CAMERA_DRIFT);
        let axes = std::array::from_fn(|_| {
            GaussMarkov::new(
                spec.std_rad,
                spec.time_constant_secs,
                sample_time_secs,
                &mut rng,
            )
        });
        Self { axes, rng }
    }

    /// Bias about the base frame's x, y, z axes [rad].
    pub fn bias_rad(&self) -> [f64; 3] {
        std::array::from_fn(|i| self.axes[i].value())
    }

    /// The one-frame coefficient `a` of each axis.
    pub fn coefficient(&self) -> f64 {
        self.axes[0].coefficient()
    }

    /// Advance by one camera frame.
    pub fn advance(&mut self) {
        for axis in &mut self.axes {
            axis.advance(&mut self.rng);
        }
    }

    /// A pose relative to the base as the drifting camera reads it.
    pub fn apply(&self, pose: &Isometry3<f64>) -> Isometry3<f64> {
        let q = UnitQuaternion::from_scaled_axis(Vector3::from(self.bias_rad()));
        Isometry3::from_parts(Translation3::identity(), q) * pose
    }
}

/// The motors' torque disturbances.
#[derive(Clone, Debug)]
pub struct TorqueRipple {
    spec: TorqueRippleSpec,
    phases_rad: [f64; 3],
    noise: [GaussMarkov; 3],
    rng: ChaCha8Rng,
    torque_nm: [f64; 3],
}

impl TorqueRipple {
    /// Ripple of `spec`, its random torque stepped every `physics_dt_secs`.
    pub fn new(spec: &TorqueRippleSpec, physics_dt_secs: f64, streams: &RecordStreams) -> Self {
        let mut rng = streams.rng(TORQUE_RIPPLE);
        let phases_rad = std::array::from_fn(|_| TAU * rng.random::<f64>());
        let noise = std::array::from_fn(|_| {
            GaussMarkov::new(
                spec.noise_std_nm,
                spec.noise_time_constant_secs,
                physics_dt_secs,
                &mut rng,
            )
        });
        Self {
            spec: spec.clone(),
            phases_rad,
            noise,
            rng,
            torque_nm: [0.0; 3],
        }
    }

    /// The disturbance torques at these pulley angles (winding direction positive) [N m];
    /// then the random part advances by one physics step.
    pub fn step(&mut self, angles_rad: [f64; 3]) -> [f64; 3] {
        for (i, angle) in angles_rad.iter().enumerate() {
            let periodic = self.spec.amplitude_nm
                * (self.spec.periods_per_rev * angle + self.phases_rad[i]).sin();
            self.torque_nm[i] = periodic + self.noise[i].value();
            self.noise[i].advance(&mut self.rng);
        }
        self.torque_nm
    }

    /// The torques of the last physics step [N m].
    pub fn torque_nm(&self) -> [f64; 3] {
        self.torque_nm
    }

    /// Position-loop stiffness that turns a torque into an angle error [N m/rad].
    pub fn servo_stiffness_nm_per_rad(&self) -> f64 {
        self.spec.servo_stiffness_nm_per_rad
    }
}

/// Per-tendon state of the eyelet friction.
#[derive(Clone, Debug, Default)]
struct TendonFriction {
    /// Dahl state per eyelet (base first, tip anchor excluded): +1 sliding toward the base.
    state: Vec<f64>,
    /// Friction coefficient per eyelet at the last slide (Stribeck curve of its speed).
    mu: Vec<f64>,
    /// Cable material between each eyelet and the tip anchor at the last update [m].
    material_m: Vec<f64>,
    /// Tension of each piece, base piece first [N].
    segments_n: Vec<f64>,
    /// Wrap angle at each eyelet at the last update [rad].
    wraps_rad: Vec<f64>,
    last_time_secs: Option<f64>,
}

/// Capstan friction of the three tendons at their eyelets.
#[derive(Clone, Debug)]
pub struct EyeletFriction {
    spec: EyeletFrictionSpec,
    tendons: [TendonFriction; 3],
}

/// Lengths and unit directions of the pieces between consecutive eyelets (+z for a piece
/// of zero length).
fn pieces_of(eyelets: &[Vector3<f64>]) -> (Vec<f64>, Vec<Vector3<f64>>) {
    let lengths: Vec<f64> = eyelets.windows(2).map(|w| (w[1] - w[0]).norm()).collect();
    let dirs: Vec<Vector3<f64>> = eyelets
        .windows(2)
        .zip(&lengths)
        .map(|(w, l)| {
            if *l > 0.0 {
                (w[1] - w[0]) / *l
            } else {
                Vector3::z()
            }
        })
        .collect();
    (lengths, dirs)
}

/// The wrap angle at each eyelet [rad]: between the pieces meeting there, and at the base
/// between the motor side `base_axis` and the first piece, plus `base_wrap`.
fn wrap_angles(base_axis: &Vector3<f64>, dirs: &[Vector3<f64>], base_wrap: f64) -> Vec<f64> {
    let angle = |a: &Vector3<f64>, b: &Vector3<f64>| a.dot(b).clamp(-1.0, 1.0).acos();
    (0..dirs.len())
        .map(|j| match j {
            0 => angle(base_axis, &dirs[0]) + base_wrap,
            _ => angle(&dirs[j - 1], &dirs[j]),
        })
        .collect()
}

impl TendonFriction {
    /// Material beyond each eyelet: piece lengths less their stretch at the last tensions
    /// (strain T_j / (k path), so that uniform tension stretches the path by T / k).
    fn material_beyond(&self, lengths: &[f64], strain_scale: f64) -> Vec<f64> {
        let pieces = lengths.len();
        let mut material = vec![0.0; pieces];
        let mut beyond = 0.0;
        for j in (0..pieces).rev() {
            let strain = if strain_scale > 0.0 {
                self.segments_n[j] / strain_scale
            } else {
                0.0
            };
            beyond += lengths[j] * (1.0 - strain);
            material[j] = beyond;
        }
        material
    }

    /// Move the Dahl states and friction coefficients by the slide of `material` since the
    /// previous update (none at an unchanged time).
    fn slide(&mut self, spec: &EyeletFrictionSpec, material: Vec<f64>, time_secs: f64) {
        let pieces = material.len();
        let elapsed = self
            .last_time_secs
            .map(|last| time_secs - last)
            .filter(|dt| *dt > 0.0);
        match (elapsed, self.material_m.len() == pieces) {
            (Some(dt), true) => {
                let s0 = spec.presliding_displacement_m;
                for (j, m) in material.iter().enumerate().take(pieces) {
                    // Positive while the cable slides toward the base (pulled in).
                    let slide = self.material_m[j] - m;
                    if slide != 0.0 {
                        let target = slide.signum();
                        self.state[j] =
                            target + (self.state[j] - target) * (-slide.abs() / s0).exp();
                    }
                    self.mu[j] = coefficient(spec, slide.abs() / dt);
                }
                self.material_m = material;
                self.last_time_secs = Some(time_secs);
            }
            (None, true) => {}
            (_, false) => {
                self.material_m = material;
                self.last_time_secs = Some(time_secs);
            }
        }
    }

    /// Piece tensions from the base piece outwards (their level from the stretch), and the
    /// motor-side tension returned.
    fn tensions(
        &mut self,
        lengths: &[f64],
        wraps: Vec<f64>,
        mean_tension_n: f64,
        path_m: f64,
    ) -> f64 {
        let pieces = lengths.len();
        let mut ratio = vec![1.0; pieces];
        for j in 1..pieces {
            ratio[j] = ratio[j - 1] * (-self.mu[j] * self.state[j] * wraps[j]).exp();
        }
        let weighted: f64 = ratio.iter().zip(lengths).map(|(c, l)| c * l).sum();
        let t0 = if weighted > 0.0 {
            mean_tension_n * path_m / weighted
        } else {
            mean_tension_n
        };
        self.segments_n = ratio.iter().map(|c| t0 * c).collect();
        self.wraps_rad = wraps;
        t0 * (self.mu[0] * self.state[0] * self.wraps_rad[0]).exp()
    }
}

/// The Stribeck curve `mu_k + (mu_s - mu_k) exp(-(v / v_s)^2)`.
fn coefficient(spec: &EyeletFrictionSpec, speed_m_s: f64) -> f64 {
    let mu_k = spec.coefficient;
    let mu_s = spec.static_coefficient.unwrap_or(mu_k);
    mu_k + (mu_s - mu_k) * (-(speed_m_s / spec.stribeck_velocity_m_s).powi(2)).exp()
}

impl EyeletFriction {
    /// Friction per `spec`, with no slide recorded yet.
    pub fn new(spec: &EyeletFrictionSpec) -> Self {
        Self {
            spec: spec.clone(),
            tendons: Default::default(),
        }
    }

    /// Update tendon `i` (0..3) at time `time_secs` and return its motor-side tension [N].
    /// `eyelets` are its eyelet positions base to tip anchor, `base_axis` the direction in
    /// which the cable enters the base eyelet from its motor, `mean_tension_n` the
    /// frictionless tension `k (path - free)` (>= 0), `path_m` the eyelet-to-eyelet path and
    /// `stiffness_n_per_m` the cable's k. The slide is the change of the cable material
    /// beyond each eyelet since the previous update; an update at an unchanged time
    /// recomputes the tensions without moving the friction state.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        i: usize,
        eyelets: &[Vector3<f64>],
        base_axis: &Vector3<f64>,
        mean_tension_n: f64,
        path_m: f64,
        stiffness_n_per_m: f64,
        time_secs: f64,
    ) -> f64 {
        let spec = &self.spec;
        let Some(t) = self.tendons.get_mut(i) else {
            return mean_tension_n;
        };
        let pieces = eyelets.len().saturating_sub(1);
        if pieces == 0 {
            return mean_tension_n;
        }
        let (lengths, dirs) = pieces_of(eyelets);
        let wraps = wrap_angles(base_axis, &dirs, deg_to_rad(spec.base_wrap_angle_deg));
        if t.state.len() != pieces {
            *t = TendonFriction {
                state: vec![0.0; pieces],
                mu: vec![coefficient(spec, 0.0); pieces],
                segments_n: vec![mean_tension_n; pieces],
                ..TendonFriction::default()
            };
        }
        let material = t.material_beyond(&lengths, stiffness_n_per_m * path_m);
        t.slide(spec, material, time_secs);
        t.tensions(&lengths, wraps, mean_tension_n, path_m)
    }

    /// Tension of each piece of tendon `i`, base piece first [N] (empty before the first
    /// update).
    pub fn segments_n(&self, i: usize) -> &[f64] {
        self.tendons.get(i).map_or(&[], |t| &t.segments_n)
    }

    /// Dahl state of each eyelet of tendon `i` (base first): +1 fully sliding in, -1 out.
    pub fn states(&self, i: usize) -> &[f64] {
        self.tendons.get(i).map_or(&[], |t| &t.state)
    }

    /// Wrap angle at each eyelet of tendon `i` at the last update [rad].
    pub fn wraps_rad(&self, i: usize) -> &[f64] {
        self.tendons.get(i).map_or(&[], |t| &t.wraps_rad)
    }

    /// Friction coefficient of each eyelet of tendon `i` at its last slide.
    pub fn coefficients(&self, i: usize) -> &[f64] {
        self.tendons.get(i).map_or(&[], |t| &t.mu)
    }
}

/// The disturbance sources a tendon plant runs, each `None` when off.
#[derive(Clone, Debug, Default)]
pub struct TendonDisturbances {
    /// Capstan friction at the eyelets.
    pub friction: Option<EyeletFriction>,
    /// The motors' torque disturbances.
    pub ripple: Option<TorqueRipple>,
    /// The camera's slow pose bias.
    pub drift: Option<CameraDrift>,
}

impl TendonDisturbances {
    /// The sources `spec` switches on, drawing from `streams` (the plant's record).
    pub fn new(
        spec: &DisturbanceSpec,
        streams: &RecordStreams,
        physics_dt_secs: f64,
        sample_time_secs: f64,
    ) -> Self {
        Self {
            friction: spec.eyelet_friction().map(EyeletFriction::new),
            ripple: spec
                .torque_ripple()
                .map(|r| TorqueRipple::new(r, physics_dt_secs, streams)),
            drift: spec
                .camera_drift()
                .map(|d| CameraDrift::new(d, sample_time_secs, streams)),
        }
    }
}
