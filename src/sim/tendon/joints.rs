//! The joints of the tendon chain: how one bending point between two rigid links is built,
//! and the implicit joint springs and damping that give it the coil spring's stiffness.
//!
//! Two models of the same mechanics:
//! - [`BendingJoint::Ball`] (the default): one joint with three free angular DoFs per bending
//!   point, bending about x and y and torsion about z, each held by its implicit spring; the
//!   middle joint of each spring also frees the axial compression (linear z). One link per
//!   bending point.
//! - [`BendingJoint::RevolutePair`]: revolute X, then revolute Y through a 0.1 g link; the
//!   middle joint of each spring also carries the axial compression and, through one more
//!   tiny link, the torsion (one torsion joint per spring). About twice the links, kept as the
//!   reference the ball-joint chain is tested against.
//!
//! Rapier integrates a ball joint's coordinates as the integral of its angular velocity, which
//! is not a rotation for finite, non-commuting rotations, so a spring on them would not be
//! conservative. [`hold_ball_springs_on_rotation`] moves each spring's rest point every step
//! so that the spring acts on the rotation vector of the joint's actual rotation.

use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;

use super::geometry::{Body, Geometry};
use crate::error::{Error, Result};
use crate::scenario::robot::tendon::{SpringSpec, TendonDescription};

/// How a bending point of the chain is jointed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BendingJoint {
    /// One joint with three free angular DoFs (plus axial on each spring's middle joint).
    #[default]
    Ball,
    /// Revolute X and revolute Y through a tiny link; torsion once per spring.
    RevolutePair,
}

/// Mass of the tiny links between revolute pairs [kg] (1e-4 kg is accurate and stable in Rapier 0.36).
const SPECK_KG: f32 = 1e-4;

/// An implicit joint spring and damper to set once the multibody exists.
#[derive(Clone, Copy, Debug)]
pub(super) struct JointSpring {
    /// The joint's child body.
    body: RigidBodyHandle,
    /// Spatial axis index: 0..3 linear, 3..6 angular.
    axis: usize,
    /// Stiffness [N/m or N m/rad].
    stiffness: f32,
    /// Damping [N s/m or N m s/rad].
    damping: f32,
}

/// The joints to insert at one bending point: (parent, child, joint).
type Joints = Vec<(RigidBodyHandle, RigidBodyHandle, GenericJoint)>;

fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// A tiny dynamic body between two revolute joints at `pose`.
fn insert_speck(world: &mut PhysicsWorld, pose: Pose) -> RigidBodyHandle {
    let mass = MassProperties::new(Vector::ZERO, SPECK_KG, Vector::splat(1e-9));
    world.insert_body(
        RigidBodyBuilder::dynamic()
            .additional_mass_properties(mass)
            .can_sleep(false)
            .pose(pose),
    )
}

/// Per-joint stiffnesses and damping of a spring cut into `links_per_spring` bending points [SI],
/// the same for every bending point of the chain.
struct PointSprings {
    bend: f32,
    twist: f32,
    axial: f32,
    angular_c: f32,
    axial_c: f32,
}

impl PointSprings {
    fn new(spring: &SpringSpec, geo: &Geometry) -> Self {
        // m bending joints in series make one spring: each is m times stiffer.
        let m = geo.links_per_spring as f64;
        Self {
            bend: (spring.bending_stiffness() * m) as f32,
            twist: spring.torsional_stiffness() as f32,
            axial: spring.axial_stiffness() as f32,
            angular_c: spring.angular_damping_nm_s_per_rad as f32,
            axial_c: spring.axial_damping_n_s_per_m as f32,
        }
    }
}

/// Whether bending point `j` is its spring's middle joint, which carries the axial DoF.
fn is_axial(geo: &Geometry, j: usize) -> bool {
    j % geo.links_per_spring == geo.links_per_spring / 2
}

fn lock_all_but(free: JointAxesMask) -> JointAxesMask {
    JointAxesMask::all() & !free
}

/// The axial travel of a joint's linear z [m]: from solid length to twice the free length.
fn axial_limits(spring: &SpringSpec) -> [f32; 2] {
    let ls = spring.free_length_m;
    [-(ls - spring.solid_length_m()) as f32, ls as f32]
}

/// Parent body j, child body j + 1 of bending point `j`, and the joint's frame on the parent.
fn point_frame(
    geo: &Geometry,
    bodies: &[Body],
    j: usize,
) -> (RigidBodyHandle, RigidBodyHandle, Pose) {
    let at = Pose::from_translation(v(0.0, 0.0, geo.z_joint(j) - geo.origin_z(j)));
    (bodies[j].handle, bodies[j + 1].handle, at)
}

/// Bending point `j` as one ball joint. Torsion: the m ball joints of a spring are m torsion
/// springs in series, each m times stiffer and damped.
fn ball_point(
    spring: &SpringSpec,
    s: &PointSprings,
    geo: &Geometry,
    bodies: &[Body],
    j: usize,
) -> (Joints, Vec<JointSpring>) {
    let m = geo.links_per_spring as f32;
    let (parent, child, at) = point_frame(geo, bodies, j);
    let axial = is_axial(geo, j);
    let mut free = JointAxesMask::ANG_AXES;
    if axial {
        free |= JointAxesMask::LIN_Z;
    }
    let mut joint = GenericJointBuilder::new(lock_all_but(free)).local_frame1(at);
    let mut springs = vec![
        JointSpring::new(child, 3, s.bend, s.angular_c),
        JointSpring::new(child, 4, s.bend, s.angular_c),
        JointSpring::new(child, 5, s.twist * m, s.angular_c * m),
    ];
    if axial {
        joint = joint.limits(JointAxis::LinZ, axial_limits(spring));
        springs.push(JointSpring::new(child, 2, s.axial, s.axial_c));
    }
    (vec![(parent, child, joint.build())], springs)
}

/// Bending point `j` as revolute X, then revolute Y through a speck; the middle joint of each
/// spring also carries the axial compression (prismatic z, with the revolute X) and the
/// torsion (revolute z, through one more speck).
fn revolute_pair_point(
    world: &mut PhysicsWorld,
    spring: &SpringSpec,
    s: &PointSprings,
    geo: &Geometry,
    bodies: &[Body],
    j: usize,
) -> (Joints, Vec<JointSpring>) {
    let (parent, child, at) = point_frame(geo, bodies, j);
    let axial = is_axial(geo, j);
    let world_pose = Pose::from_translation(v(0.0, 0.0, geo.z_joint(j)));
    let mut springs = Vec::new();
    let inter_x = insert_speck(world, world_pose);
    let mut free = JointAxesMask::ANG_X;
    if axial {
        free |= JointAxesMask::LIN_Z;
    }
    let mut first = GenericJointBuilder::new(lock_all_but(free)).local_frame1(at);
    if axial {
        first = first.limits(JointAxis::LinZ, axial_limits(spring));
        springs.push(JointSpring::new(inter_x, 2, s.axial, s.axial_c));
    }
    springs.push(JointSpring::new(inter_x, 3, s.bend, s.angular_c));
    let mut chain = vec![(parent, inter_x, first.build())];
    let revolute = |mask| GenericJointBuilder::new(lock_all_but(mask)).build();
    if axial {
        let inter_y = insert_speck(world, world_pose);
        chain.push((inter_x, inter_y, revolute(JointAxesMask::ANG_Y)));
        chain.push((inter_y, child, revolute(JointAxesMask::ANG_Z)));
        springs.push(JointSpring::new(inter_y, 4, s.bend, s.angular_c));
        springs.push(JointSpring::new(child, 5, s.twist, s.angular_c));
    } else {
        chain.push((inter_x, child, revolute(JointAxesMask::ANG_Y)));
        springs.push(JointSpring::new(child, 4, s.bend, s.angular_c));
    }
    (chain, springs)
}

impl JointSpring {
    fn new(body: RigidBodyHandle, axis: usize, stiffness: f32, damping: f32) -> Self {
        Self {
            body,
            axis,
            stiffness,
            damping,
        }
    }
}

/// Join the bodies into one multibody; returns it and the springs to set on its joints.
pub(super) fn join_bodies(
    world: &mut PhysicsWorld,
    desc: &TendonDescription,
    geo: &Geometry,
    bodies: &[Body],
    model: BendingJoint,
) -> Result<(MultibodyJointHandle, Vec<JointSpring>)> {
    let urdf_error = |message: &str| Error::Urdf {
        path: desc.path.clone(),
        message: message.into(),
    };
    let spring = &desc.file.spring;
    let point_springs = PointSprings::new(spring, geo);
    let mut multibody = None;
    let mut springs = Vec::new();
    for j in 0..geo.joints {
        let (chain, joint_springs) = match model {
            BendingJoint::Ball => ball_point(spring, &point_springs, geo, bodies, j),
            BendingJoint::RevolutePair => {
                revolute_pair_point(world, spring, &point_springs, geo, bodies, j)
            }
        };
        springs.extend(joint_springs);
        for (p, c, joint) in chain {
            let handle = world
                .multibody_joints
                .insert(p, c, joint, true)
                .ok_or_else(|| urdf_error("the chain could not be built as one multibody"))?;
            multibody = Some(handle);
        }
    }
    let multibody = multibody.ok_or_else(|| urdf_error("no joints"))?;
    Ok((multibody, springs))
}

/// Index of spatial `axis` among a joint's free DoFs (linear first, then angular, as Rapier
/// orders them), or `None` if the axis is locked.
fn dof_offset(locked: JointAxesMask, axis: usize) -> Option<usize> {
    let bits = locked.bits();
    if (bits >> axis) & 1 == 1 {
        return None;
    }
    Some((0..axis).filter(|a| (bits >> a) & 1 == 0).count())
}

/// Collapse the fixed root's free joint before addressing DoFs (see ArmPlant::new), then set
/// the joints' implicit springs and damping. DoFs without a spring of their own keep the
/// angular damping.
pub(super) fn set_joint_springs(
    world: &mut PhysicsWorld,
    physics_dt_secs: f64,
    multibody: MultibodyJointHandle,
    springs: &[JointSpring],
    spring: &SpringSpec,
) {
    world.integration_parameters.dt = 0.0;
    world.step();
    world.integration_parameters.dt = physics_dt_secs as f32;
    let Some((mb, _)) = world.multibody_joints.get_mut(multibody) else {
        return;
    };
    let mut damping = vec![spring.angular_damping_nm_s_per_rad as f32; mb.ndofs()];
    for s in springs {
        let Some(id) = mb
            .links()
            .find(|l| l.rigid_body_handle() == s.body)
            .map(|l| l.link_id())
        else {
            continue;
        };
        if let Some(link) = mb.link_mut(id) {
            link.joint.set_spring(s.axis, s.stiffness, 0.0);
            if let Some(offset) = dof_offset(link.joint.data.locked_axes, s.axis) {
                damping[link.assembly_id() + offset] = s.damping;
            }
        }
    }
    mb.damping_mut().copy_from_slice(&damping);
}

/// Point every ball joint's angular springs at the rotation vector of its actual rotation:
/// Rapier's spring force is `-k (coords - rest)`, so `rest = coords - log(R)` gives `-k log(R)`.
pub(super) fn hold_ball_springs_on_rotation(
    world: &mut PhysicsWorld,
    multibody: MultibodyJointHandle,
) {
    let Some((mb, _)) = world.multibody_joints.get_mut(multibody) else {
        return;
    };
    for link in mb.links_mut() {
        let joint = &mut link.joint;
        if !(joint.data.locked_axes & JointAxesMask::ANG_AXES).is_empty() {
            continue;
        }
        let coords = joint.coords();
        let r = joint.joint_rot().to_scaled_axis();
        for (a, r) in [(3, r.x), (4, r.y), (5, r.z)] {
            let (k, _) = joint.spring(a);
            joint.set_spring(a, k, coords[a] - r);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dof_offsets_follow_rapiers_order() {
        let ball_axial = lock_all_but(JointAxesMask::ANG_AXES | JointAxesMask::LIN_Z);
        assert_eq!(dof_offset(ball_axial, 2), Some(0));
        assert_eq!(dof_offset(ball_axial, 3), Some(1));
        assert_eq!(dof_offset(ball_axial, 5), Some(3));
        assert_eq!(dof_offset(ball_axial, 0), None);
        let revolute_y = lock_all_but(JointAxesMask::ANG_Y);
        assert_eq!(dof_offset(revolute_y, 4), Some(0));
        assert_eq!(dof_offset(revolute_y, 3), None);
    }
}
