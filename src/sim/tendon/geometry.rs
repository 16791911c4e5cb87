//! The chain's geometry and bodies at rest: where links, joints and disks sit, their mass
//! properties, the eyelets, and the scene's disk shapes. Shared by the plant and the joints.

use rapier3d::math::{Pose, Vector};
use rapier3d::prelude::*;

use super::TendonOptions;
use crate::plant::{Shape, VisualShape};
use crate::scenario::robot::tendon::TendonFile;
use crate::scenario::units::deg_to_rad;

/// A main body of the chain (not the tiny links between revolute pairs).
pub(super) struct Body {
    pub(super) name: String,
    pub(super) handle: RigidBodyHandle,
}

/// A disk: its body and its centre in that body's frame [m].
pub(super) struct Disk {
    pub(super) body: RigidBodyHandle,
    pub(super) center_local: Vector,
}

pub(super) fn v(x: f64, y: f64, z: f64) -> Vector {
    Vector::new(x as f32, y as f32, z as f32)
}

/// Where the links and joints of the chain sit, shared by the builder steps.
pub(super) struct Geometry {
    /// Rigid links per spring.
    pub(super) links_per_spring: usize,
    /// Bending joints in the chain.
    pub(super) joints: usize,
    /// Link length [m].
    pub(super) link_m: f64,
    /// Section length at rest [m].
    pub(super) section_m: f64,
}

impl Geometry {
    pub(super) fn new(f: &TendonFile) -> Self {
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
    pub(super) fn has_disk(&self, b: usize) -> bool {
        b == 0 || b.is_multiple_of(self.links_per_spring)
    }

    /// Height of body `b`'s disk in its frame [m].
    pub(super) fn disk_z(&self, b: usize) -> f64 {
        if b == 0 {
            0.0
        } else {
            0.5 * self.link_m
        }
    }
}

/// Name of body `b`.
pub(super) fn link_name(b: usize) -> String {
    if b == 0 {
        "base".to_string()
    } else {
        format!("link{b}")
    }
}

/// A fresh world with the options' gravity, time step and solver iterations.
pub(super) fn new_world(options: &TendonOptions) -> PhysicsWorld {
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
pub(super) fn insert_bodies(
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
pub(super) fn eyelets(f: &TendonFile) -> ([f64; 3], [Vector; 3]) {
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

/// The scene's disks: a cylinder on every disk body.
pub(super) fn disk_shapes(f: &TendonFile, geo: &Geometry) -> Vec<VisualShape> {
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
