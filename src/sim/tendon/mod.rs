//! The tendon-driven chain of springs as a Rapier multibody, with cables and motors of ours
//! and a camera that reads the section in PCC parameters.
//!
//! Layout: the section stands along +z from a fixed base disk. Each spring is cut into
//! `links_per_spring` rigid links whose bending joints sit at link midpoints (half links at
//! base and tip: joints on the disk planes put the tip 1-2 % of L off the PCC arc even
//! without gravity, midpoint joints 0.01-0.02 %). A bending point is one ball joint whose
//! torsion is held by its spring, and the middle joint of each spring also carries the axial
//! compression (see `joints` for it and the revolute-pair model it is tested against).
//! Stiffness and damping are the multibody's implicit joint springs and damping.
//!
//! Cables: each tendon runs straight from eyelet to eyelet, one per disk, from the base to its
//! anchor on the tip disk. Its tension is `k (path - free)` when taut and zero when slack; at
//! each disk the tension pulls along both adjacent pieces. Motors wind the free length onto
//! pulleys: `free = rest - r * angle`.

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use rand_chacha::ChaCha8Rng;
use rapier3d::math::Vector;
use rapier3d::prelude::*;

use self::channels::{motor_inputs, output_channels, PhiHolds};
use self::geometry::{disk_shapes, eyelets, insert_bodies, new_world, Body, Disk, Geometry};
use self::joints::{join_bodies, set_joint_springs, BendingJoint};
use self::step::path_length;
use super::pcc::{Pcc, PhiHold};
use super::tendon_disturbances::TendonDisturbances;
use crate::channel::Channel;
use crate::engine::streams::{RandomStreams, RecordStreams, CAMERA_DROPPED_FRAMES, CAMERA_NOISE};
use crate::error::Result;
use crate::plant::VisualShape;
use crate::scenario::robot::tendon::{TendonDescription, TendonOutput};

mod channels;
mod geometry;
pub mod joints;
mod plant;
mod step;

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
}
