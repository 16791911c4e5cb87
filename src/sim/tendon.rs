//! The tendon-driven chain of springs as a Rapier multibody, with cables and motors of ours
//! and a camera that reads the section in PCC parameters.
//!
//! Layout: the section stands along +z from a fixed base disk. Each spring is cut into
//! `links_per_spring` rigid links whose bending joints sit at link midpoints (half links at
//! base and tip: joints on the disk planes put the tip 1-2 % of L off the PCC arc even
//! without gravity, midpoint joints 0.01-0.02 %). A bending point is one ball joint whose
//! torsion is held by its spring, and the middle joint of each spring also carries the axial
//! compression (see `tendon_joints` for it and the revolute-pair model it is tested against).
//! Stiffness and damping are the multibody's implicit joint springs and damping.
//!
//! Cables: each tendon runs straight from eyelet to eyelet, one per disk, from the base to its
//! anchor on the tip disk. Its tension is `k (path - free)` when taut and zero when slack; at
//! each disk the tension pulls along both adjacent pieces. Motors wind the free length onto
//! pulleys: `free = rest - r * angle`.

use nalgebra::{Isometry3, Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;

use super::pcc::{phi_undefined_below_rad, Pcc, PhiHold, PHI_NOISE_MULTIPLE};
use super::tendon_disturbances::TendonDisturbances;
use super::tendon_joints::{
    hold_ball_springs_on_rotation, join_bodies, set_joint_springs, BendingJoint,
};
use crate::bounded::{saturate, Probability};
use crate::channel::{Channel, Unit};
use crate::engine::streams::{RandomStreams, RecordStreams, CAMERA_DROPPED_FRAMES, CAMERA_NOISE};
use crate::error::{Error, Result};
use crate::plant::{check_inputs, LinkPose, Overlay, Plant, Scene, Shape, VisualShape};
use crate::scenario::robot::tendon::{
    CameraSpec, MotorSpec, TendonDescription, TendonFile, TendonInput, TendonOutput,
};
use crate::scenario::units::deg_to_rad;

/// Mass properties of one body of the chain, as Rapier simulates it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass in the world frame [m].
    pub com_world_m: Vector3<f64>,
    /// Principal moments of inertia about the centre of mass [kg m^2].
    pub principal_inertia_kg_m2: Vector3<f64>,
}

/// Settings of a tendon-chain simulation.
#[derive(Clone, Debug)]
pub struct TendonOptions {
    /// Physics step [s].
    pub physics_dt_secs: f64,
    /// Rapier solver iterations (also the number of multibody substeps).
    pub solver_iterations: usize,
    /// Camera / sample period [s]; the study's camera runs at 25 Hz (0.04 s).
    pub sample_time_secs: f64,
    /// Gravity [m/s^2]; the section stands along +z, so [0, 0, -9.81] is standing up and
    /// [0, 0, 9.81] hanging down.
    pub gravity_m_s2: [f64; 3],
    /// Scenario seed of the camera noise and dropped frames.
    pub seed: u64,
    /// Record the camera's streams are scoped to: pose noise and dropped frames draw from
    /// (`seed`, `record`, `camera_noise`) and (`seed`, `record`, `camera_dropped_frames`).
    pub record: String,
    /// How each bending point is jointed: one ball joint (the default) or the revolute pair
    /// it is tested against.
    pub bending_joint: BendingJoint,
}

impl Default for TendonOptions {
    fn default() -> Self {
        Self {
            physics_dt_secs: crate::config::DEFAULT_PHYSICS_DT_SECS,
            solver_iterations: 1,
            sample_time_secs: 0.04,
            gravity_m_s2: crate::config::DEFAULT_GRAVITY_M_S2,
            seed: 0,
            record: String::new(),
            bending_joint: BendingJoint::default(),
        }
    }
}

impl TendonOptions {
    /// The random streams of the plant's record.
    pub fn streams(&self) -> RecordStreams {
        RandomStreams::new(self.seed).record(&self.record)
    }

    /// These options with the seed and record of `streams`.
    pub fn with_streams(self, streams: &RecordStreams) -> Self {
        Self {
            seed: streams.seed(),
            record: streams.record().to_string(),
            ..self
        }
    }
}

/// A main body of the chain (not the tiny links between revolute pairs).
pub(super) struct Body {
    name: String,
    pub(super) handle: RigidBodyHandle,
}

/// A disk: its body and its centre in that body's frame [m].
struct Disk {
    body: RigidBodyHandle,
    center_local: Vector,
}

/// Camera frame: tag poses of disks 1..=N relative to the base.
type Frame = Vec<Isometry3<f64>>;

/// The tendon plant.
pub struct TendonPlant {
    desc: TendonDescription,
    options: TendonOptions,
    world: PhysicsWorld,
    multibody: MultibodyJointHandle,
    bodies: Vec<Body>,
    disks: Vec<Disk>,
    /// Tendon azimuths about the axis [rad].
    azimuths_rad: [f64; 3],
    /// Eyelet offsets from a disk centre, per tendon [m].
    eyelets: [Vector; 3],
    /// Straight-chain cable path [m].
    rest_path_m: f64,
    motor_angle_rad: [f64; 3],
    motor_speed_rad_s: [f64; 3],
    tension_n: [f64; 3],
    path_m: [f64; 3],
    /// Slack/taut transitions per tendon, counted every physics step: chatter shows here long
    /// before it shows as NaN.
    tension_switches: [u64; 3],
    inputs: Vec<Channel>,
    outputs: Vec<Channel>,
    /// What each output is, parsed from its name at build time.
    output_kinds: Vec<TendonOutput>,
    substeps: usize,
    time_secs: f64,
    /// Camera pose noise.
    noise_rng: ChaCha8Rng,
    /// Camera dropped-frame draws, apart from the noise so the drop rate leaves the noise
    /// realisation alone.
    drop_rng: ChaCha8Rng,
    phi_measured: PhiHold,
    phi_true: PhiHold,
    phi_springs: Vec<PhiHold>,
    last_frame: Option<Frame>,
    shapes: Vec<VisualShape>,
    /// Eyelet friction, torque ripple, camera drift (`[disturbances]`; each off when absent).
    disturbances: TendonDisturbances,
}

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// Where the links and joints of the chain sit, shared by the builder steps.
pub(super) struct Geometry {
    /// Rigid links per spring.
    pub(super) links_per_spring: usize,
    /// Bending joints in the chain.
    pub(super) joints: usize,
    /// Link length [m].
    link_m: f64,
    /// Section length at rest [m].
    section_m: f64,
}

impl Geometry {
    fn new(f: &TendonFile) -> Self {
        let m = f.links_per_spring;
        let ls = f.spring.free_length_m;
        Self {
            links_per_spring: m,
            joints: f.springs * m,
            link_m: ls / m as f64,
            section_m: ls * f.springs as f64,
        }
    }

    /// Height of joint `j` at rest [m].
    pub(super) fn z_joint(&self, j: usize) -> f64 {
        (j as f64 + 0.5) * self.link_m
    }

    /// Height of body `b`'s origin at rest [m]: the base at 0, body b at joint b-1.
    pub(super) fn origin_z(&self, b: usize) -> f64 {
        if b == 0 {
            0.0
        } else {
            self.z_joint(b - 1)
        }
    }

    /// Whether body `b` carries a disk (the base and every spring's last link).
    fn has_disk(&self, b: usize) -> bool {
        b == 0 || b.is_multiple_of(self.links_per_spring)
    }

    /// Height of body `b`'s disk in its frame [m].
    fn disk_z(&self, b: usize) -> f64 {
        if b == 0 {
            0.0
        } else {
            0.5 * self.link_m
        }
    }
}

/// Name of body `b`.
fn link_name(b: usize) -> String {
    if b == 0 {
        "base".to_string()
    } else {
        format!("link{b}")
    }
}

/// A fresh world with the options' gravity, time step and solver iterations.
fn new_world(options: &TendonOptions) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    let g = options.gravity_m_s2;
    world.gravity = v(g[0], g[1], g[2]);
    world.integration_parameters.dt = options.physics_dt_secs as f32;
    world.integration_parameters.num_solver_iterations = options.solver_iterations.max(1);
    world
}

/// Mass properties of body `b >= 1`: its spring segment as a thin tube, plus its disk as a
/// solid cylinder.
fn link_mass(f: &TendonFile, geo: &Geometry, b: usize) -> MassProperties {
    let spring = &f.spring;
    let coil_r = spring.coil_diameter_m / 2.0;
    let (disk_r, disk_t) = (f.disk.radius_m, f.disk.thickness_m);
    let end_z = if b == geo.joints {
        geo.section_m
    } else {
        geo.z_joint(b)
    };
    let len = end_z - geo.origin_z(b);
    let disk_z = geo.disk_z(b);
    let ms = spring.mass_kg() / spring.free_length_m * len;
    let md = if geo.has_disk(b) { f.disk.mass_kg } else { 0.0 };
    let mass = ms + md;
    let com = (ms * len / 2.0 + md * disk_z) / mass;
    let ixx = ms * (coil_r * coil_r / 2.0 + len * len / 12.0)
        + ms * (len / 2.0 - com).powi(2)
        + md * (3.0 * disk_r * disk_r + disk_t * disk_t) / 12.0
        + md * (disk_z - com).powi(2);
    let izz = ms * coil_r * coil_r + md * disk_r * disk_r / 2.0;
    MassProperties::new(v(0.0, 0.0, com), mass as f32, v(ixx, ixx, izz))
}

/// The main bodies, standing at rest: 0 is the fixed base, body b >= 1 spans joint b-1 to
/// joint b (or the tip); and the disks among them.
fn insert_bodies(
    world: &mut PhysicsWorld,
    f: &TendonFile,
    geo: &Geometry,
) -> (Vec<Body>, Vec<Disk>) {
    let mut bodies = Vec::with_capacity(geo.joints + 1);
    let mut disks = Vec::with_capacity(f.springs + 1);
    for b in 0..=geo.joints {
        let builder = if b == 0 {
            RigidBodyBuilder::fixed()
        } else {
            RigidBodyBuilder::dynamic()
                .additional_mass_properties(link_mass(f, geo, b))
                .can_sleep(false)
        };
        let pose = Pose::from_translation(v(0.0, 0.0, geo.origin_z(b)));
        let handle = world.insert_body(builder.pose(pose));
        if geo.has_disk(b) {
            disks.push(Disk {
                body: handle,
                center_local: v(0.0, 0.0, geo.disk_z(b)),
            });
        }
        bodies.push(Body {
            name: link_name(b),
            handle,
        });
    }
    (bodies, disks)
}

/// Tendon azimuths [rad] and eyelet offsets from a disk centre [m].
fn eyelets(f: &TendonFile) -> ([f64; 3], [Vector; 3]) {
    let r = f.tendons.radius_m;
    // Validation asks for three azimuths; a short list reads as zeros.
    let az = [0, 1, 2].map(|i| {
        f.tendons
            .azimuths_deg
            .get(i)
            .map_or(0.0, |a| deg_to_rad(*a))
    });
    (az, az.map(|a| v(r * a.cos(), r * a.sin(), 0.0)))
}

/// The motors' input channels: length set-points or torques.
fn motor_inputs(motor: &MotorSpec) -> Vec<Channel> {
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
struct PhiHolds {
    measured: PhiHold,
    truth: PhiHold,
    springs: Vec<PhiHold>,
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
    fn new(camera: &CameraSpec, springs: usize) -> Self {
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
fn output_channels(f: &TendonFile, kinds: &[TendonOutput], holds: &PhiHolds) -> Vec<Channel> {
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

/// The scene's disks: a cylinder on every disk body.
fn disk_shapes(f: &TendonFile, geo: &Geometry) -> Vec<VisualShape> {
    (0..=geo.joints)
        .filter(|b| geo.has_disk(*b))
        .map(|b| VisualShape {
            link: link_name(b),
            translation: [0.0, 0.0, geo.disk_z(b) as f32],
            rotation_xyzw: [0.0, 0.0, 0.0, 1.0],
            shape: Shape::Cylinder {
                radius: f.disk.radius_m as f32,
                length: f.disk.thickness_m as f32,
            },
        })
        .collect()
}

impl TendonPlant {
    /// Build the plant: the multibody of springs and disks, the cables and motors, the camera
    /// and the scene, with the outputs validation parsed (see
    /// [`TendonDescription::current_outputs`]).
    pub fn new(desc: TendonDescription, options: TendonOptions) -> Result<Self> {
        let f = &desc.file;
        let output_kinds = desc.current_outputs()?;
        let geo = Geometry::new(f);
        let mut world = new_world(&options);
        let (bodies, disks) = insert_bodies(&mut world, f, &geo);
        let (multibody, springs) =
            join_bodies(&mut world, &desc, &geo, &bodies, options.bending_joint)?;
        set_joint_springs(
            &mut world,
            options.physics_dt_secs,
            multibody,
            &springs,
            &f.spring,
        );
        let (azimuths_rad, eyelets) = eyelets(f);
        let inputs = motor_inputs(&f.motor);
        let holds = PhiHolds::new(&f.camera, f.springs);
        let outputs = output_channels(f, &output_kinds, &holds);
        let shapes = disk_shapes(f, &geo);
        let substeps =
            ((options.sample_time_secs / options.physics_dt_secs).round() as usize).max(1);
        let streams = options.streams();
        let disturbances = TendonDisturbances::new(
            &f.disturbances,
            &streams,
            options.physics_dt_secs,
            options.physics_dt_secs * substeps as f64,
        );
        let mut plant = Self {
            disturbances,
            phi_springs: holds.springs,
            desc,
            options,
            world,
            multibody,
            bodies,
            disks,
            azimuths_rad,
            eyelets,
            rest_path_m: 0.0,
            motor_angle_rad: [0.0; 3],
            motor_speed_rad_s: [0.0; 3],
            tension_n: [0.0; 3],
            path_m: [0.0; 3],
            tension_switches: [0; 3],
            inputs,
            outputs,
            output_kinds,
            substeps,
            time_secs: 0.0,
            noise_rng: streams.rng(CAMERA_NOISE),
            drop_rng: streams.rng(CAMERA_DROPPED_FRAMES),
            phi_measured: holds.measured,
            phi_true: holds.truth,
            last_frame: None,
            shapes,
        };
        plant.rest_path_m = plant
            .eyelet_positions()
            .iter()
            .map(|p| path_length(p))
            .fold(0.0, f64::max);
        plant.update_cables();
        Ok(plant)
    }

    /// Tendon azimuths about the axis [rad], from the robot file's `tendons.azimuths_deg`.
    pub fn azimuths_rad(&self) -> [f64; 3] {
        self.azimuths_rad
    }

    /// The description this plant simulates.
    pub fn description(&self) -> &TendonDescription {
        &self.desc
    }

    /// The disturbance sources and their state.
    pub fn disturbances(&self) -> &TendonDisturbances {
        &self.disturbances
    }

    /// Every body of the chain's multibody, the tiny links between revolute pairs included,
    /// in the order Rapier holds them (the fixed base first).
    pub fn link_inertias(&self) -> Vec<LinkInertia> {
        let Some((mb, _)) = self.world.multibody_joints.get(self.multibody) else {
            return Vec::new();
        };
        let f = |v: Vector| Vector3::new(v.x as f64, v.y as f64, v.z as f64);
        mb.links()
            .filter_map(|l| self.world.bodies.get(l.rigid_body_handle()))
            .map(|b| {
                let m = b.mass_properties();
                LinkInertia {
                    mass_kg: m.local_mprops.mass() as f64,
                    com_world_m: f(m.world_com),
                    principal_inertia_kg_m2: f(m.local_mprops.principal_inertia()),
                }
            })
            .collect()
    }

    /// Degrees of freedom of the chain's multibody.
    pub fn ndofs(&self) -> usize {
        self.world
            .multibody_joints
            .get(self.multibody)
            .map_or(0, |(mb, _)| mb.ndofs())
    }

    /// Tendon tensions at the motors [N].
    pub fn tensions(&self) -> [f64; 3] {
        self.tension_n
    }

    /// Slack/taut transitions of each tendon since the start (counted per physics step).
    pub fn tension_switches(&self) -> [u64; 3] {
        self.tension_switches
    }

    /// Tendon path lengths, eyelet to eyelet [m].
    pub fn tendon_lengths(&self) -> [f64; 3] {
        self.path_m
    }

    /// Cable path of the straight chain [m] (free length at zero winding).
    pub fn rest_length(&self) -> f64 {
        self.rest_path_m
    }

    /// World pose of disk `k` (0 = base, N = tip) [m].
    pub fn disk_pose(&self, k: usize) -> Isometry3<f64> {
        let d = &self.disks[k];
        let Some(body) = self.world.bodies.get(d.body) else {
            return Isometry3::identity();
        };
        let p = body.position();
        let c = p.transform_point(d.center_local);
        let q = p.rotation;
        Isometry3::from_parts(
            Vector3::new(c.x as f64, c.y as f64, c.z as f64).into(),
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
                q.w as f64, q.x as f64, q.y as f64, q.z as f64,
            )),
        )
    }

    /// Noise-free PCC parameters of the whole section (phi NaN when straight).
    pub fn true_pcc(&self) -> Pcc {
        let rel = self.disk_pose(0).inverse() * self.disk_pose(self.disks.len() - 1);
        Pcc::from_tip(&rel.rotation.to_rotation_matrix(), &rel.translation.vector)
    }

    /// Eyelet world positions per tendon, base to tip.
    fn eyelet_positions(&self) -> [Vec<Vector3<f64>>; 3] {
        let poses: Vec<Pose> = self
            .disks
            .iter()
            .map(|d| {
                self.world
                    .bodies
                    .get(d.body)
                    .map_or(Pose::IDENTITY, |b| *b.position())
            })
            .collect();
        [0, 1, 2].map(|i| {
            self.disks
                .iter()
                .zip(&poses)
                .map(|(d, p)| {
                    let w = p.transform_point(d.center_local + self.eyelets[i]);
                    Vector3::new(w.x as f64, w.y as f64, w.z as f64)
                })
                .collect()
        })
    }

    /// Recompute path lengths and one-sided tensions from the current pose and motor angles.
    fn update_cables(&mut self) -> [Vec<Vector3<f64>>; 3] {
        let eyelets = self.eyelet_positions();
        let k = self.desc.file.tendons.stiffness_n_per_m;
        let r = self.desc.file.motor.pulley_radius_m;
        let base_axis = self.disk_pose(0).rotation * Vector3::z();
        for (i, points) in eyelets.iter().enumerate() {
            self.path_m[i] = path_length(points);
            let free = self.rest_path_m - r * self.motor_angle_rad[i];
            let mut tension = (k * (self.path_m[i] - free)).max(0.0);
            if let Some(f) = self.disturbances.friction.as_mut() {
                tension = f.update(
                    i,
                    points,
                    &base_axis,
                    tension,
                    self.path_m[i],
                    k,
                    self.time_secs,
                );
            }
            if (tension > 0.0) != (self.tension_n[i] > 0.0) {
                self.tension_switches[i] += 1;
            }
            self.tension_n[i] = tension;
        }
        eyelets
    }

    fn physics_step(&mut self, u: &[f64]) {
        let dt = self.options.physics_dt_secs;
        for b in &self.bodies {
            if let Some(body) = self.world.bodies.get_mut(b.handle) {
                body.reset_forces(false);
                // add_force_at_point also adds a torque, which reset_forces keeps.
                body.reset_torques(false);
            }
        }
        let eyelets = self.update_cables();
        for (i, points) in eyelets.iter().enumerate() {
            let t = self.tension_n[i];
            if t <= 0.0 {
                continue;
            }
            // With eyelet friction each piece has its own tension; else all carry t.
            let pieces = self.disturbances.friction.as_ref().map(|f| f.segments_n(i));
            let piece = |j: usize| pieces.and_then(|p| p.get(j)).copied().unwrap_or(t);
            for k in 1..points.len() {
                let mut force = (points[k - 1] - points[k]).normalize() * piece(k - 1);
                if k + 1 < points.len() {
                    force += (points[k + 1] - points[k]).normalize() * piece(k);
                }
                if let Some(body) = self.world.bodies.get_mut(self.disks[k].body) {
                    let p = points[k];
                    body.add_force_at_point(v(force.x, force.y, force.z), v(p.x, p.y, p.z), false);
                }
            }
        }
        let m = &self.desc.file.motor;
        let ripple = self
            .disturbances
            .ripple
            .as_mut()
            .map(|r| (r.step(self.motor_angle_rad), r.servo_stiffness_nm_per_rad()));
        for i in 0..3 {
            let holding = self.tension_n[i] * m.pulley_radius_m;
            match m.input {
                TendonInput::Length => {
                    let mut target = (self.rest_path_m - u[i]) / m.pulley_radius_m;
                    // The position loop holds a disturbance torque at tau / stiffness.
                    if let Some((tau, stiffness)) = ripple {
                        target += tau[i] / stiffness;
                    }
                    // `saturate`: total where `f64::clamp` panics on a negative or NaN limit.
                    let mut w = saturate(
                        (target - self.motor_angle_rad[i]) / m.time_constant_secs,
                        m.max_speed_rad_s,
                    );
                    // A motor at its torque limit cannot wind further.
                    if w > 0.0 && holding >= m.max_torque_nm {
                        w = 0.0;
                    }
                    self.motor_speed_rad_s[i] = w;
                }
                TendonInput::Torque => {
                    let mut tau = saturate(u[i], m.max_torque_nm);
                    if let Some((ripple, _)) = ripple {
                        tau += ripple[i];
                    }
                    let w = self.motor_speed_rad_s[i];
                    let acc = (tau - holding - m.viscous_nm_s_per_rad * w) / m.inertia_kg_m2;
                    self.motor_speed_rad_s[i] = saturate(w + acc * dt, m.max_speed_rad_s);
                }
            }
            self.motor_angle_rad[i] += self.motor_speed_rad_s[i] * dt;
        }
        if self.options.bending_joint == BendingJoint::Ball {
            hold_ball_springs_on_rotation(&mut self.world, self.multibody);
        }
        self.world.step();
        self.time_secs += dt;
    }

    fn check_finite(&self) -> Result<()> {
        let section = self.desc.section_length_m();
        let tip = self.disk_pose(self.disks.len() - 1).translation.vector;
        let speed = self
            .world
            .multibody_joints
            .get(self.multibody)
            .map_or(0.0, |(mb, _)| mb.generalized_velocity().amax() as f64);
        if !tip.iter().all(|x| x.is_finite())
            || tip.norm() > 10.0 * section
            || !speed.is_finite()
            || speed > 1e4
        {
            return Err(Error::Diverged {
                time_secs: self.time_secs,
                what: format!(
                    "the chain ran away (tip at {:.3e} m, fastest joint {speed:.3e}); the time step is likely too large \
                     for the cable stiffness (tendons.stiffness_n_per_m) or the spring stiffness",
                    tip.norm()
                ),
            });
        }
        Ok(())
    }

    /// Disk tag poses relative to the base, through the camera: noise, dropped frames.
    fn camera_frame(&mut self) -> Frame {
        let cam = self.desc.file.camera.clone();
        if let Some(last) = &self.last_frame {
            // An out-of-range probability (unvalidated description) drops nothing.
            let drop = Probability::new(cam.drop_probability).filter(|p| p.get() > 0.0);
            if drop.is_some_and(|p| p.sample(&mut self.drop_rng)) {
                return last.clone();
            }
        }
        let base_inv = self.disk_pose(0).inverse();
        let mut frame = Vec::with_capacity(self.disks.len() - 1);
        for k in 1..self.disks.len() {
            let mut pose = base_inv * self.disk_pose(k);
            if cam.position_noise_m > 0.0 {
                let n: [f64; 3] =
                    std::array::from_fn(|_| self.noise_rng.sample::<f64, _>(StandardNormal));
                pose.translation.vector += Vector3::from(n) * cam.position_noise_m;
            }
            if cam.orientation_noise_rad > 0.0 {
                let n: [f64; 3] =
                    std::array::from_fn(|_| StandardNormal.sample(&mut self.noise_rng));
                pose.rotation =
                    UnitQuaternion::from_scaled_axis(Vector3::from(n) * cam.orientation_noise_rad)
                        * pose.rotation;
            }
            if let Some(drift) = &self.disturbances.drift {
                pose = drift.apply(&pose);
            }
            frame.push(pose);
        }
        self.last_frame = Some(frame.clone());
        frame
    }
}

fn path_length(points: &[Vector3<f64>]) -> f64 {
    points.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

fn pcc_of(pose: &Isometry3<f64>) -> Pcc {
    let r: Rotation3<f64> = pose.rotation.to_rotation_matrix();
    Pcc::from_tip(&r, &pose.translation.vector)
}

impl Plant for TendonPlant {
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
        self.options.physics_dt_secs * self.substeps as f64
    }

    fn observe(&mut self) -> Vec<f64> {
        let frame = self.camera_frame();
        let tip = frame[frame.len() - 1];
        let measured = pcc_of(&tip);
        let phi = self.phi_measured.update(measured.theta, measured.phi);
        let truth = self.true_pcc();
        let phi_true = self.phi_true.update(truth.theta, truth.phi);
        let mut per_spring = Vec::with_capacity(frame.len());
        let mut prev = Isometry3::identity();
        for (i, pose) in frame.iter().enumerate() {
            let p = pcc_of(&(prev.inverse() * pose));
            per_spring.push((p.theta, self.phi_springs[i].update(p.theta, p.phi)));
            prev = *pose;
        }
        let spring =
            |i: usize, pick: fn(&(f64, f64)) -> f64| per_spring.get(i).map_or(f64::NAN, pick);
        self.output_kinds
            .iter()
            .map(|kind| match *kind {
                TendonOutput::Theta => measured.theta,
                TendonOutput::Phi => phi,
                TendonOutput::Curvature => measured.curvature(),
                TendonOutput::ArcLength => measured.length,
                TendonOutput::ThetaTrue => truth.theta,
                TendonOutput::PhiTrue => phi_true,
                TendonOutput::TipX => tip.translation.x,
                TendonOutput::TipY => tip.translation.y,
                TendonOutput::TipZ => tip.translation.z,
                TendonOutput::Length(i) => self.path_m.get(i).copied().unwrap_or(f64::NAN),
                TendonOutput::Tension(i) => self.tension_n.get(i).copied().unwrap_or(f64::NAN),
                TendonOutput::SpringTheta(i) => spring(i, |s| s.0),
                TendonOutput::SpringPhi(i) => spring(i, |s| s.1),
            })
            .collect()
    }

    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        check_inputs(self, u, self.time_secs)?;
        for _ in 0..self.substeps {
            self.physics_step(u);
        }
        self.update_cables();
        self.check_finite()?;
        if let Some(drift) = self.disturbances.drift.as_mut() {
            drift.advance();
        }
        Ok(self.observe())
    }

    fn scene(&self) -> Option<&dyn Scene> {
        Some(self)
    }
}

impl Scene for TendonPlant {
    fn shapes(&self) -> Vec<VisualShape> {
        self.shapes.clone()
    }

    fn link_poses(&self) -> Vec<LinkPose> {
        self.bodies
            .iter()
            .filter_map(|b| {
                let p = self.world.bodies.get(b.handle)?.position();
                let (t, r) = (p.translation, p.rotation);
                Some(LinkPose {
                    link: b.name.clone(),
                    translation: [t.x, t.y, t.z],
                    rotation_xyzw: [r.x, r.y, r.z, r.w],
                })
            })
            .collect()
    }

    fn overlays(&self) -> Vec<Overlay> {
        let f32s = |p: &Vector3<f64>| [p.x as f32, p.y as f32, p.z as f32];
        let mut out = Vec::new();
        // The backbone through the link origins and the tip: the springs.
        let mut backbone: Vec<[f32; 3]> = self
            .bodies
            .iter()
            .filter_map(|b| self.world.bodies.get(b.handle))
            .map(|b| {
                let t = b.position().translation;
                [t.x, t.y, t.z]
            })
            .collect();
        backbone.push(f32s(
            &self.disk_pose(self.disks.len() - 1).translation.vector,
        ));
        out.push(Overlay {
            name: "springs".into(),
            points: backbone,
            color_rgb: [170, 170, 180],
            radius_m: 0.002,
        });
        // Tendons coloured from grey (slack) to red (at the motor's torque limit).
        let full = self.desc.file.motor.max_torque_nm / self.desc.file.motor.pulley_radius_m;
        for (i, points) in self.eyelet_positions().iter().enumerate() {
            let s = (self.tension_n[i] / full).clamp(0.0, 1.0);
            let color = [
                (120.0 + 135.0 * s) as u8,
                (120.0 * (1.0 - s)) as u8,
                (120.0 * (1.0 - s)) as u8,
            ];
            out.push(Overlay {
                name: format!("tendon{}", i + 1),
                points: points.iter().map(f32s).collect(),
                color_rgb: color,
                radius_m: 0.001,
            });
        }
        // The PCC arc fitted to the true tip pose.
        let mut pcc = self.true_pcc();
        if pcc.phi.is_nan() {
            pcc.phi = 0.0;
        }
        let base = self.disk_pose(0);
        let arc = (0..=24)
            .map(|k| f32s(&(base * nalgebra::Point3::from(pcc.point_at(k as f64 / 24.0))).coords))
            .collect();
        out.push(Overlay {
            name: "pcc_arc".into(),
            points: arc,
            color_rgb: [80, 200, 120],
            radius_m: 0.0015,
        });
        out
    }
}
