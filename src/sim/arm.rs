//! A serial arm described by URDF + sidecar, simulated as a Rapier multibody. The SCARA is one
//! such arm; any robot in `robots/` with DC motors and servos runs through this plant.

use nalgebra::{Isometry3, Vector3};
use rand_chacha::ChaCha8Rng;
use rapier3d::math::{Matrix, Pose, Rotation, Vector};
use rapier3d::prelude::*;

use crate::channel::{Channel, Unit};
use crate::engine::streams::{sensor_noise, RandomStreams, RecordStreams};
use crate::error::{Error, Result};
use crate::plant::{check_inputs, LinkPose, Plant, Scene, VisualShape};
use crate::robot::actuator::{GearState, ServoState};
use crate::robot::urdf::{Inertial, Joint, JointKind, RobotModel};
use crate::scenario::robot::actuator::ActuatorSpec;
use crate::scenario::robot::RobotDescription;

/// How the plant's inputs reach the joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Drive {
    /// Through the described actuators (volts to motors, set-points to servos), with friction
    /// and reflected rotor inertia.
    #[default]
    Actuators,
    /// Inputs are joint torques [N m] / forces [N] applied directly: no motors, no friction,
    /// no armature. For validation against rigid-body dynamics and for torque-level control.
    Torque,
}

/// When the motor, servo and friction torques are recomputed from the joint state.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum TorqueRefresh {
    /// Before every integration substep: a physics step is `solver_iterations` Rapier steps
    /// of `physics_dt_secs / solver_iterations` with one solver iteration each, so the
    /// torques follow the state at the rate it is integrated.
    #[default]
    EverySubstep,
    /// Once per physics step, then held over Rapier's `solver_iterations` internal substeps
    /// (one Rapier step with that many iterations). Kept to chart against `EverySubstep`.
    EveryPhysicsStep,
}

/// Rapier solver settings besides the iteration count. Without contacts they only touch the
/// joint-limit constraints of the multibody; the defaults are Rapier's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolverTuning {
    /// Projected Gauss-Seidel iterations per solver iteration.
    pub internal_pgs_iterations: usize,
    /// Unbiased (stabilization) passes per solver iteration.
    pub internal_stabilization_iterations: usize,
    /// Share of last step's constraint impulses the solver starts from, in `[0, 1]`.
    pub warmstart_coefficient: f32,
}

impl Default for SolverTuning {
    fn default() -> Self {
        Self {
            internal_pgs_iterations: 1,
            internal_stabilization_iterations: 1,
            warmstart_coefficient: 1.0,
        }
    }
}

/// Settings of an arm simulation.
#[derive(Clone, Debug)]
pub struct ArmOptions {
    /// Physics step [s].
    pub physics_dt_secs: f64,
    /// Integration substeps per physics step, each of `physics_dt_secs / solver_iterations`
    /// (error about proportional to that length). With [`TorqueRefresh::EverySubstep`] each
    /// substep is its own Rapier step and recomputes the torques; with
    /// [`TorqueRefresh::EveryPhysicsStep`] they are Rapier's solver iterations.
    ///
    /// Default 1 at 1 ms: 1.4e-3 rad from the closed-form two-link arm over 1 s, the accuracy
    /// of MuJoCo's Euler at the same step, for 8.4 us of CPU per simulated ms. The error only
    /// depends on the substep length (down to a floor of 1.2e-4 rad near 60 us) and the cost
    /// grows with the number of Rapier steps, so 2 substeps halve the error for 1.9x the cost
    /// (`results/physics/scara_accuracy_per_cost.csv`). Held torques cost less per substep
    /// but with motors and friction they stop converging at the physics step (1.6e-3 rad at
    /// 1 ms whatever the iterations, against 7.9e-4 at 2 refreshed substeps).
    pub solver_iterations: usize,
    /// When the actuator and friction torques are recomputed.
    pub torque_refresh: TorqueRefresh,
    /// Rapier solver settings besides the iteration count.
    pub solver_tuning: SolverTuning,
    /// Sample time of `Plant::step` [s]; an integer multiple of the physics step.
    pub sample_time_secs: f64,
    /// Gravity in the world frame [m/s^2].
    pub gravity_m_s2: [f64; 3],
    /// How inputs reach the joints: through the actuator models or as torques.
    pub drive: Drive,
    /// Joints held fixed at their initial position (by URDF joint name).
    pub locked_joints: Vec<String>,
    /// Initial joint positions by URDF joint name [rad or m]; others start at 0.
    pub initial_positions: Vec<(String, f64)>,
    /// Also output joint velocities (true, not differentiated).
    pub output_velocities: bool,
    /// Scenario seed of the sensor noise.
    pub seed: u64,
    /// Record the noise streams are scoped to: each joint's encoder draws from the stream
    /// (`seed`, `record`, `sensor_noise/<output>`).
    pub record: String,
    /// A joint faster than this counts as diverged [rad/s or m/s].
    pub max_joint_speed: f64,
}

impl Default for ArmOptions {
    fn default() -> Self {
        Self {
            physics_dt_secs: crate::config::DEFAULT_PHYSICS_DT_SECS,
            solver_iterations: 1,
            torque_refresh: TorqueRefresh::EverySubstep,
            solver_tuning: SolverTuning::default(),
            sample_time_secs: crate::config::DEFAULT_SAMPLE_TIME_SECS,
            gravity_m_s2: crate::config::DEFAULT_GRAVITY_M_S2,
            drive: Drive::Actuators,
            locked_joints: Vec::new(),
            initial_positions: Vec::new(),
            output_velocities: false,
            seed: 0,
            record: String::new(),
            max_joint_speed: 1e3,
        }
    }
}

impl ArmOptions {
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

/// One actuated joint of the multibody.
struct Actuated {
    /// Index into `RobotDescription::file.joints`.
    spec: usize,
    kind: JointKind,
    link_id: usize,
    child: RigidBodyHandle,
    parent: RigidBodyHandle,
    /// Joint axis in the child body frame.
    axis_local: Vector,
    /// Multibody DoF index (its damping carries a motor's speed-proportional torque).
    dof: usize,
    gear: GearState,
    servo: ServoState,
    locked: bool,
    /// Index into `ArmPlant::bodies` of the child and parent links.
    child_index: usize,
    parent_index: usize,
}

/// The arm plant.
pub struct ArmPlant {
    robot: RobotDescription,
    options: ArmOptions,
    world: PhysicsWorld,
    /// A handle of any joint of the (single) multibody, to reach it.
    multibody_handle: MultibodyJointHandle,
    /// Rigid body of each URDF link.
    bodies: Vec<RigidBodyHandle>,
    joints: Vec<Actuated>,
    inputs: Vec<Channel>,
    outputs: Vec<Channel>,
    substeps: usize,
    time_secs: f64,
    /// Encoder noise generator per entry of `joints`.
    noise: Vec<ChaCha8Rng>,
    /// Rapier steps per physics step and their length [s].
    rapier_steps: usize,
    rapier_dt_secs: f64,
    /// Joint positions and velocities of `joints`, refreshed before each torque update
    /// (reused, so a step allocates nothing).
    q: Vec<f64>,
    qd: Vec<f64>,
    /// Which entries of `bodies` carry joint torques (their forces are reset every step).
    driven: Vec<bool>,
}

fn pose_of(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.coords; // (x, y, z, w)
    Pose::from_parts(
        Vector::new(t.x as f32, t.y as f32, t.z as f32),
        Rotation::from_xyzw(q.x as f32, q.y as f32, q.z as f32, q.w as f32).normalize(),
    )
}

fn vec_of(v: &Vector3<f64>) -> Vector {
    Vector::new(v.x as f32, v.y as f32, v.z as f32)
}

/// A link's mass properties plus `extra_kg` at its centre of mass. Rapier needs positive
/// mass; a massless URDF link (a frame) gets a speck.
fn link_mass_properties(inertial: &Inertial, extra_kg: f64) -> MassProperties {
    let (mass, inertia) = if inertial.mass_kg > 0.0 {
        (inertial.mass_kg, inertial.inertia_kg_m2)
    } else {
        (1e-6, nalgebra::Matrix3::identity() * 1e-12)
    };
    let col = |c: usize| vec_of(&inertia.column(c).into_owned());
    MassProperties::with_inertia_matrix(
        vec_of(&inertial.com_m),
        (mass + extra_kg) as f32,
        Matrix::from_cols(col(0), col(1), col(2)),
    )
}

/// Joint positions at the start, by URDF joint index (0 unless `initial_positions` names the
/// joint); checks that every initial and locked joint exists.
fn start_positions(robot: &RobotDescription, options: &ArmOptions) -> Result<Vec<f64>> {
    let model = &robot.model;
    let mut q0 = vec![0.0; model.joints.len()];
    for (name, q) in &options.initial_positions {
        let i = model.joint_index(name).ok_or_else(|| {
            Error::invalid(
                &robot.path,
                "initial_positions",
                format!("no joint named `{name}`"),
            )
        })?;
        q0[i] = *q;
    }
    for name in &options.locked_joints {
        if model.joint_index(name).is_none() {
            return Err(Error::invalid(
                &robot.path,
                "locked_joints",
                format!("no joint named `{name}`"),
            ));
        }
    }
    Ok(q0)
}

/// Rapier steps per physics step, their length [s] and their solver iterations.
fn rapier_stepping(options: &ArmOptions) -> (usize, f64, usize) {
    let n = options.solver_iterations.max(1);
    match options.torque_refresh {
        TorqueRefresh::EverySubstep => (n, options.physics_dt_secs / n as f64, 1),
        TorqueRefresh::EveryPhysicsStep => (1, options.physics_dt_secs, n),
    }
}

/// A fresh world with the options' gravity, time step and solver settings. A colliderless
/// multibody has nothing for CCD to sweep, so it is off (the same motion, less work).
fn new_world(options: &ArmOptions) -> PhysicsWorld {
    let mut world = PhysicsWorld::new();
    let g = options.gravity_m_s2;
    world.gravity = Vector::new(g[0] as f32, g[1] as f32, g[2] as f32);
    let (_, dt, iterations) = rapier_stepping(options);
    let p = &mut world.integration_parameters;
    p.dt = dt as f32;
    p.num_solver_iterations = iterations;
    p.num_internal_pgs_iterations = options.solver_tuning.internal_pgs_iterations;
    p.num_internal_stabilization_iterations =
        options.solver_tuning.internal_stabilization_iterations;
    p.warmstart_coefficient = options.solver_tuning.warmstart_coefficient;
    p.max_ccd_substeps = 0;
    world
}

/// One rigid body per URDF link, posed by forward kinematics at `q0`; the root is fixed.
fn insert_links(world: &mut PhysicsWorld, model: &RobotModel, q0: &[f64]) -> Vec<RigidBodyHandle> {
    let poses = model.forward_kinematics(q0);
    model
        .links
        .iter()
        .enumerate()
        .map(|(i, link)| {
            let builder = if i == model.root {
                RigidBodyBuilder::fixed()
            } else {
                let mprops = link_mass_properties(&link.inertial, 0.0);
                RigidBodyBuilder::dynamic()
                    .additional_mass_properties(mprops)
                    .can_sleep(false)
            };
            world.insert_body(builder.pose(pose_of(&poses[i])))
        })
        .collect()
}

/// The Rapier joint of URDF `joint`, its motion along local X; a locked joint is fixed at
/// `q0_locked` (baked into its frame).
fn joint_of(joint: &Joint, locked: bool, q0_locked: f64) -> GenericJoint {
    let align = Rotation::from_rotation_arc(Vector::X, vec_of(&joint.axis));
    let mut origin = pose_of(&joint.origin);
    if locked {
        let m = match joint.kind {
            JointKind::Prismatic => Pose::from_translation(vec_of(&joint.axis) * q0_locked as f32),
            _ => Pose::from_rotation(Rotation::from_axis_angle(
                vec_of(&joint.axis),
                q0_locked as f32,
            )),
        };
        origin *= m;
    }
    let axes = match (locked, joint.kind) {
        (true, _) | (_, JointKind::Fixed) => JointAxesMask::LOCKED_FIXED_AXES,
        (_, JointKind::Prismatic) => JointAxesMask::LOCKED_PRISMATIC_AXES,
        _ => JointAxesMask::LOCKED_REVOLUTE_AXES,
    };
    let mut builder = GenericJointBuilder::new(axes)
        .local_frame1(Pose::from_parts(
            origin.translation,
            origin.rotation * align,
        ))
        .local_frame2(Pose::from_rotation(align));
    if let (false, Some([lo, hi])) = (locked, joint.limits) {
        let axis = if joint.kind == JointKind::Prismatic {
            JointAxis::LinX
        } else {
            JointAxis::AngX
        };
        builder = builder.limits(axis, [lo as f32, hi as f32]);
    }
    builder.build()
}

/// Join the links into one multibody, then take a zero-length step: a fixed root starts as a
/// free 6-DoF joint and collapses on the first step, and DoF indices must be final before
/// damping and armature are touched.
fn join_links(
    world: &mut PhysicsWorld,
    robot: &RobotDescription,
    options: &ArmOptions,
    bodies: &[RigidBodyHandle],
    q0: &[f64],
) -> Result<MultibodyJointHandle> {
    let mut handle = None;
    for (ji, joint) in robot.model.joints.iter().enumerate() {
        let locked = joint.kind == JointKind::Fixed || options.locked_joints.contains(&joint.name);
        let q0_locked = if locked { q0[ji] } else { 0.0 };
        let parent_child = (bodies[joint.parent], bodies[joint.child]);
        let h = world
            .multibody_joints
            .insert(
                parent_child.0,
                parent_child.1,
                joint_of(joint, locked, q0_locked),
                true,
            )
            .ok_or_else(|| Error::Urdf {
                path: robot.path.clone(),
                message: format!("joint `{}` closes a kinematic loop", joint.name),
            })?;
        handle = Some(h);
    }
    let multibody_handle = handle.ok_or_else(|| Error::Urdf {
        path: robot.path.clone(),
        message: "the robot has no joints".into(),
    })?;
    let dt = world.integration_parameters.dt;
    world.integration_parameters.dt = 0.0;
    world.step();
    world.integration_parameters.dt = dt;
    Ok(multibody_handle)
}

/// The actuated joints (the sidecar's, in its order): their motors' armature set on the
/// multibody, their DoFs moved to `q0`.
fn actuate(
    world: &mut PhysicsWorld,
    robot: &RobotDescription,
    options: &ArmOptions,
    bodies: &[RigidBodyHandle],
    multibody_handle: MultibodyJointHandle,
    q0: &[f64],
) -> Result<Vec<Actuated>> {
    let urdf_error = |message: String| Error::Urdf {
        path: robot.path.clone(),
        message,
    };
    let (mb, _) = world
        .multibody_joints
        .get_mut(multibody_handle)
        .ok_or_else(|| urdf_error("the joints did not form one multibody".into()))?;
    mb.damping_mut().fill(0.0);
    let mut displacement = vec![0.0f32; mb.ndofs()];
    let mut joints = Vec::new();
    for (spec_i, spec) in robot.file.joints.iter().enumerate() {
        let ji = robot.joint_index[spec_i];
        let joint = &robot.model.joints[ji];
        let locked = options.locked_joints.contains(&joint.name);
        let link_id = mb
            .links()
            .find(|l| l.rigid_body_handle() == bodies[joint.child])
            .map(|l| l.link_id())
            .ok_or_else(|| {
                urdf_error(format!(
                    "joint `{}` is not connected to the base",
                    joint.name
                ))
            })?;
        let dof = mb.link(link_id).map_or(0, |l| l.assembly_id());
        if !locked {
            displacement[dof] = q0[ji] as f32;
            if options.drive == Drive::Actuators {
                let armature = match &spec.actuator {
                    ActuatorSpec::DcMotor(m) => m.reflected_inertia(),
                    ActuatorSpec::Servo(s) => s.armature,
                };
                mb.armature_mut()[dof] = armature as f32;
            }
        }
        joints.push(Actuated {
            spec: spec_i,
            kind: joint.kind,
            link_id,
            child: bodies[joint.child],
            parent: bodies[joint.parent],
            child_index: joint.child,
            parent_index: joint.parent,
            axis_local: vec_of(&joint.axis),
            dof,
            gear: GearState::default(),
            servo: ServoState::default(),
            locked,
        });
    }
    mb.apply_displacements(&displacement);
    mb.forward_kinematics(&world.bodies, false);
    mb.update_rigid_bodies(&mut world.bodies, false);
    Ok(joints)
}

/// Input and output channels of the actuated joints: one input (volts, set-point or torque)
/// and one position output each, then the velocities when asked for.
fn arm_channels(
    robot: &RobotDescription,
    options: &ArmOptions,
    joints: &[Actuated],
) -> (Vec<Channel>, Vec<Channel>) {
    let mut inputs = Vec::new();
    let mut outputs = Vec::new();
    for j in joints {
        let spec = &robot.file.joints[j.spec];
        let pos_unit = if j.kind == JointKind::Prismatic {
            Unit::M
        } else {
            Unit::Rad
        };
        let input_unit = match (options.drive, &spec.actuator) {
            (Drive::Torque, _) if j.kind == JointKind::Prismatic => Unit::N,
            (Drive::Torque, _) => Unit::Nm,
            (Drive::Actuators, ActuatorSpec::DcMotor(_)) => Unit::V,
            (Drive::Actuators, ActuatorSpec::Servo(_)) => pos_unit,
        };
        inputs.push(Channel::new(spec.input.clone(), input_unit));
        outputs.push(Channel::new(spec.output.clone(), pos_unit));
    }
    if options.output_velocities {
        let vel: Vec<Channel> = outputs
            .iter()
            .map(|c| Channel::new(format!("{}_dot", c.name), c.unit.per_second()))
            .collect();
        outputs.extend(vel);
    }
    (inputs, outputs)
}

impl ArmPlant {
    /// Build the multibody from a loaded robot description: links and joints, then the
    /// actuators, then the channels and the encoders' noise streams.
    pub fn new(robot: RobotDescription, options: ArmOptions) -> Result<Self> {
        let substeps = (options.sample_time_secs / options.physics_dt_secs).round() as usize;
        let q0 = start_positions(&robot, &options)?;
        let mut world = new_world(&options);
        let bodies = insert_links(&mut world, &robot.model, &q0);
        let multibody_handle = join_links(&mut world, &robot, &options, &bodies, &q0)?;
        let joints = actuate(&mut world, &robot, &options, &bodies, multibody_handle, &q0)?;
        let (inputs, outputs) = arm_channels(&robot, &options, &joints);
        let streams = options.streams();
        let noise = joints
            .iter()
            .map(|j| streams.rng(&sensor_noise(&robot.file.joints[j.spec].output)))
            .collect();
        let (rapier_steps, rapier_dt_secs, _) = rapier_stepping(&options);
        let mut driven = vec![false; bodies.len()];
        for j in joints.iter().filter(|j| !j.locked) {
            driven[j.child_index] = true;
            driven[j.parent_index] = true;
        }
        let n = joints.len();
        Ok(Self {
            robot,
            options,
            world,
            multibody_handle,
            bodies,
            joints,
            inputs,
            outputs,
            substeps: substeps.max(1),
            time_secs: 0.0,
            noise,
            rapier_steps,
            rapier_dt_secs,
            q: vec![0.0; n],
            qd: vec![0.0; n],
            driven,
        })
    }

    /// The robot description this plant simulates.
    pub fn robot(&self) -> &RobotDescription {
        &self.robot
    }

    /// Simulated time [s].
    pub fn time_secs(&self) -> f64 {
        self.time_secs
    }

    /// True positions and velocities of the actuated joints (locked ones read 0).
    pub fn joint_state(&self) -> (Vec<f64>, Vec<f64>) {
        let mut q = vec![0.0; self.joints.len()];
        let mut qd = vec![0.0; self.joints.len()];
        self.read_state(&mut q, &mut qd);
        (q, qd)
    }

    /// The joint state into `q` and `qd` (one entry per actuated joint).
    fn read_state(&self, q: &mut [f64], qd: &mut [f64]) {
        let Some((mb, _)) = self.world.multibody_joints.get(self.multibody_handle) else {
            q.fill(f64::NAN);
            qd.fill(f64::NAN);
            return;
        };
        for ((j, q), qd) in self.joints.iter().zip(q).zip(qd) {
            (*q, *qd) = if j.locked {
                (0.0, 0.0)
            } else if let Some(link) = mb.link(j.link_id) {
                let coords = link.joint().coords();
                let pos = if j.kind == JointKind::Prismatic {
                    coords[0]
                } else {
                    coords[3]
                };
                (pos as f64, mb.joint_velocity(link)[0] as f64)
            } else {
                (f64::NAN, f64::NAN)
            };
        }
    }

    /// Refresh the `q`, `qd` buffers from the multibody.
    fn refresh_state(&mut self) {
        let (mut q, mut qd) = (std::mem::take(&mut self.q), std::mem::take(&mut self.qd));
        self.read_state(&mut q, &mut qd);
        (self.q, self.qd) = (q, qd);
    }

    fn dynamic_bodies(&self) -> impl Iterator<Item = &RigidBody> {
        self.bodies
            .iter()
            .filter_map(|&h| self.world.bodies.get(h))
            .filter(|b| b.is_dynamic())
    }

    /// Kinetic energy of all links (rotor inertia not included) [J].
    pub fn kinetic_energy(&self) -> f64 {
        self.dynamic_bodies()
            .map(|b| b.kinetic_energy() as f64)
            .sum()
    }

    /// Kinetic plus gravitational potential energy of all links [J].
    pub fn mechanical_energy(&self) -> f64 {
        let g = self.world.gravity;
        let potential: f64 = self
            .dynamic_bodies()
            .map(|b| -(b.mass() * g.dot(b.center_of_mass())) as f64)
            .sum();
        self.kinetic_energy() + potential
    }

    /// Advance one physics step with inputs `u` held: each Rapier step of it recomputes the
    /// torques from the state it starts from.
    fn physics_step(&mut self, u: &[f64]) {
        for _ in 0..self.rapier_steps {
            self.refresh_state();
            self.apply_torques(u, self.rapier_dt_secs);
            self.world.step();
        }
        self.time_secs += self.options.physics_dt_secs;
    }

    /// Set every joint's actuator and friction torque for a step of `dt` [s] from the state
    /// in the `q`, `qd` buffers.
    fn apply_torques(&mut self, u: &[f64], dt: f64) {
        let (q, qd) = (&self.q, &self.qd);
        for (&h, _) in self.bodies.iter().zip(&self.driven).filter(|(_, &d)| d) {
            if let Some(b) = self.world.bodies.get_mut(h) {
                b.reset_forces(false);
                b.reset_torques(false);
            }
        }
        for (i, j) in self.joints.iter_mut().enumerate() {
            if j.locked {
                continue;
            }
            let spec = &self.robot.file.joints[j.spec];
            let mut damping = 0.0;
            let tau = match self.options.drive {
                Drive::Torque => u[i],
                Drive::Actuators => {
                    let drive = match &spec.actuator {
                        ActuatorSpec::DcMotor(m) => {
                            // Implicit, so the steep back-drive and stick branches are stable.
                            let d = m.drive_step(&mut j.gear, u[i], qd[i]);
                            damping = d.damping_nm_s;
                            d.torque_nm
                        }
                        ActuatorSpec::Servo(s) => {
                            s.joint_torque(&mut j.servo, u[i], q[i], qd[i], dt)
                        }
                    };
                    drive + spec.friction.as_ref().map_or(0.0, |f| f.torque(qd[i]))
                }
            } as f32;
            if let Some((mb, _)) = self.world.multibody_joints.get_mut(self.multibody_handle) {
                if let Some(d) = mb.damping_mut().get_mut(j.dof) {
                    *d = damping as f32;
                }
            }
            let bodies = &mut self.world.bodies;
            let Some(child) = bodies.get(j.child) else {
                continue;
            };
            let axis = child.rotation() * j.axis_local;
            let point = child.center_of_mass();
            if j.kind == JointKind::Prismatic {
                // Equal and opposite forces at one point: a pure joint force.
                if let Some(c) = bodies.get_mut(j.child) {
                    c.add_force(axis * tau, false);
                }
                if let Some(p) = bodies.get_mut(j.parent) {
                    p.add_force_at_point(-axis * tau, point, false);
                }
            } else {
                if let Some(c) = bodies.get_mut(j.child) {
                    c.add_torque(axis * tau, false);
                }
                if let Some(p) = bodies.get_mut(j.parent) {
                    p.add_torque(-axis * tau, false);
                }
            }
        }
    }

    /// The encoder readings (and true velocities when asked for) of the `q`, `qd` buffers.
    fn measure(&mut self) -> Vec<f64> {
        let mut y: Vec<f64> = self
            .joints
            .iter()
            .zip(&self.q)
            .zip(self.noise.iter_mut())
            .map(|((j, &q), rng)| self.robot.file.joints[j.spec].sensor.measure(q, rng))
            .collect();
        if self.options.output_velocities {
            y.extend_from_slice(&self.qd);
        }
        y
    }

    fn check_finite(&self) -> Result<()> {
        for (i, (q, qd)) in self.q.iter().zip(&self.qd).enumerate() {
            let name = &self.robot.file.joints[self.joints[i].spec].joint;
            if !q.is_finite() || !qd.is_finite() || qd.abs() > self.options.max_joint_speed {
                return Err(Error::Diverged {
                    time_secs: self.time_secs,
                    what: format!("joint `{name}` reached q = {q:.4e}, qd = {qd:.4e}"),
                });
            }
        }
        Ok(())
    }
}

impl Plant for ArmPlant {
    fn name(&self) -> &str {
        &self.robot.file.name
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
        self.refresh_state();
        self.measure()
    }

    fn step(&mut self, u: &[f64]) -> Result<Vec<f64>> {
        check_inputs(self, u, self.time_secs)?;
        for _ in 0..self.substeps {
            self.physics_step(u);
        }
        self.refresh_state();
        self.check_finite()?;
        Ok(self.measure())
    }

    fn set_payload_kg(&mut self, mass_kg: f64) -> Result<()> {
        if !(mass_kg.is_finite() && mass_kg >= 0.0) {
            return Err(Error::Control {
                run: self.name().to_string(),
                message: format!("payload must be a mass >= 0 kg, got {mass_kg}"),
            });
        }
        // The payload rides on the last link of the chain (the clamp).
        let link = self.robot.model.links.len() - 1;
        let props = link_mass_properties(&self.robot.model.links[link].inertial, mass_kg);
        if let Some(rb) = self.world.bodies.get_mut(self.bodies[link]) {
            rb.set_additional_mass_properties(props, true);
        }
        Ok(())
    }

    fn scene(&self) -> Option<&dyn Scene> {
        Some(self)
    }
}

impl Scene for ArmPlant {
    fn shapes(&self) -> Vec<VisualShape> {
        self.robot
            .model
            .links
            .iter()
            .flat_map(|l| {
                l.shapes.iter().map(move |s| {
                    let t = s.origin.translation.vector;
                    let r = s.origin.rotation.coords;
                    VisualShape {
                        link: l.name.clone(),
                        translation: [t.x as f32, t.y as f32, t.z as f32],
                        rotation_xyzw: [r.x as f32, r.y as f32, r.z as f32, r.w as f32],
                        shape: s.shape.clone(),
                    }
                })
            })
            .collect()
    }

    fn link_poses(&self) -> Vec<LinkPose> {
        self.robot
            .model
            .links
            .iter()
            .zip(&self.bodies)
            .filter_map(|(l, h)| {
                let p = self.world.bodies.get(*h)?.position();
                let (t, r) = (p.translation, p.rotation);
                Some(LinkPose {
                    link: l.name.clone(),
                    translation: [t.x, t.y, t.z],
                    rotation_xyzw: [r.x, r.y, r.z, r.w],
                })
            })
            .collect()
    }
}
