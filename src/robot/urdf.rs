//! URDF loading (urdf-rs) into a validated kinematic tree in f64, independent of Rapier, so
//! tests can compute reference dynamics from the same numbers the simulator uses.

use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::plant::Shape;

/// Kind of a joint we can simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    Revolute,
    /// Revolute without limits.
    Continuous,
    Prismatic,
    Fixed,
}

impl JointKind {
    /// Whether the joint has one degree of freedom.
    pub fn is_actuable(self) -> bool {
        !matches!(self, Self::Fixed)
    }
}

/// Mass properties of a link in its own frame.
#[derive(Clone, Debug)]
pub struct Inertial {
    /// Mass [kg].
    pub mass_kg: f64,
    /// Centre of mass in the link frame [m].
    pub com_m: Vector3<f64>,
    /// Inertia about the centre of mass, in link-frame axes [kg m^2].
    pub inertia_kg_m2: Matrix3<f64>,
}

/// A collision shape of a link, placed in the link frame.
#[derive(Clone, Debug)]
pub struct LinkShape {
    pub origin: Isometry3<f64>,
    pub shape: Shape,
}

/// A link of the tree.
#[derive(Clone, Debug)]
pub struct Link {
    pub name: String,
    pub inertial: Inertial,
    pub shapes: Vec<LinkShape>,
}

/// A joint between a parent and a child link (indices into `RobotModel::links`).
#[derive(Clone, Debug)]
pub struct Joint {
    pub name: String,
    pub kind: JointKind,
    pub parent: usize,
    pub child: usize,
    /// Child joint frame in the parent link frame at zero joint position.
    pub origin: Isometry3<f64>,
    /// Unit joint axis in the joint (= child link) frame.
    pub axis: Vector3<f64>,
    /// Position limits [rad or m], if any.
    pub limits: Option<[f64; 2]>,
}

/// A validated kinematic tree. Joints are ordered so that a parent always comes first.
#[derive(Clone, Debug)]
pub struct RobotModel {
    pub name: String,
    pub links: Vec<Link>,
    pub joints: Vec<Joint>,
    /// Index of the root link (fixed to the world).
    pub root: usize,
}

impl RobotModel {
    /// Load and validate a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading URDF", e))?;
        Self::from_urdf_str(&text, path)
    }

    /// Parse and validate URDF text; `path` is only used in messages.
    pub fn from_urdf_str(text: &str, path: &Path) -> Result<Self> {
        let bad = |message: String| Error::Urdf {
            path: path.to_path_buf(),
            message,
        };
        let robot = urdf_rs::read_from_string(text).map_err(|source| Error::UrdfParse {
            path: path.to_path_buf(),
            source,
        })?;
        if robot.links.is_empty() {
            return Err(bad("no <link> elements".into()));
        }
        let index_of = |name: &str, what: &str, joint: &str| {
            robot
                .links
                .iter()
                .position(|l| l.name == name)
                .ok_or_else(|| {
                    bad(format!(
                        "joint `{joint}`: {what} link `{name}` is not defined"
                    ))
                })
        };
        let mut links = Vec::with_capacity(robot.links.len());
        for l in &robot.links {
            links.push(convert_link(l).map_err(|m| bad(format!("link `{}`: {m}", l.name)))?);
        }
        let mut joints = Vec::with_capacity(robot.joints.len());
        for j in &robot.joints {
            let parent = index_of(&j.parent.link, "parent", &j.name)?;
            let child = index_of(&j.child.link, "child", &j.name)?;
            joints.push(
                convert_joint(j, parent, child)
                    .map_err(|m| bad(format!("joint `{}`: {m}", j.name)))?,
            );
        }
        let mut has_parent = vec![false; links.len()];
        for j in &joints {
            if has_parent[j.child] {
                return Err(bad(format!(
                    "link `{}` has two parent joints",
                    links[j.child].name
                )));
            }
            has_parent[j.child] = true;
        }
        let roots: Vec<usize> = (0..links.len()).filter(|&i| !has_parent[i]).collect();
        let [root] = roots[..] else {
            let names: Vec<&str> = roots.iter().map(|&i| links[i].name.as_str()).collect();
            return Err(bad(format!(
                "expected exactly one root link (a link that is no joint's child), found {names:?}"
            )));
        };
        let joints = topological_order(joints, root, links.len())
            .ok_or_else(|| bad("the joints form a cycle or leave links unconnected".into()))?;
        Ok(Self {
            name: robot.name,
            links,
            joints,
            root,
        })
    }

    /// Index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }

    /// World pose of every link at the given joint positions (one per joint, fixed ignored).
    pub fn forward_kinematics(&self, q: &[f64]) -> Vec<Isometry3<f64>> {
        let mut poses = vec![Isometry3::identity(); self.links.len()];
        for (j, &qj) in self
            .joints
            .iter()
            .zip(q.iter().chain(std::iter::repeat(&0.0)))
        {
            let motion = match j.kind {
                JointKind::Revolute | JointKind::Continuous => Isometry3::from_parts(
                    Translation3::identity(),
                    UnitQuaternion::from_scaled_axis(j.axis * qj),
                ),
                JointKind::Prismatic => {
                    Isometry3::translation(j.axis.x * qj, j.axis.y * qj, j.axis.z * qj)
                }
                JointKind::Fixed => Isometry3::identity(),
            };
            poses[j.child] = poses[j.parent] * j.origin * motion;
        }
        poses
    }
}

fn finite3(v: &[f64; 3], what: &str) -> Result<Vector3<f64>, String> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(format!("{what} has a non-finite value {v:?}"))
    }
}

fn pose(p: &urdf_rs::Pose, what: &str) -> Result<Isometry3<f64>, String> {
    let xyz = finite3(&p.xyz.0, &format!("{what} xyz"))?;
    let rpy = finite3(&p.rpy.0, &format!("{what} rpy"))?;
    let rot = UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z);
    Ok(Isometry3::from_parts(Translation3::from(xyz), rot))
}

fn convert_link(l: &urdf_rs::Link) -> Result<Link, String> {
    let i = &l.inertial;
    let mass_kg = i.mass.value;
    if !(mass_kg.is_finite() && mass_kg >= 0.0) {
        return Err(format!("mass {mass_kg} must be a finite number >= 0"));
    }
    let origin = pose(&i.origin, "inertial origin")?;
    let t = &i.inertia;
    let m = Matrix3::new(
        t.ixx, t.ixy, t.ixz, t.ixy, t.iyy, t.iyz, t.ixz, t.iyz, t.izz,
    );
    if m.iter().any(|x| !x.is_finite()) {
        return Err("inertia has a non-finite entry".into());
    }
    let r = origin.rotation.to_rotation_matrix();
    let inertia_kg_m2 = r.matrix() * m * r.matrix().transpose();
    if mass_kg > 0.0 {
        let eig = inertia_kg_m2.symmetric_eigenvalues();
        let (a, b, c) = (eig[0], eig[1], eig[2]);
        let tol = 1e-12 + 1e-9 * (a.abs() + b.abs() + c.abs());
        if eig.iter().any(|&e| e <= 0.0) || a + b + tol < c || b + c + tol < a || a + c + tol < b {
            return Err(format!(
                "inertia (principal moments {a:.3e}, {b:.3e}, {c:.3e}) must be positive and satisfy the triangle inequality"
            ));
        }
    }
    let mut shapes = Vec::new();
    for c in &l.collision {
        let origin = pose(&c.origin, "collision origin")?;
        let shape = match &c.geometry {
            urdf_rs::Geometry::Box { size } => {
                let s = finite3(&size.0, "box size")?;
                Shape::Box {
                    half_extents: [(s.x / 2.0) as f32, (s.y / 2.0) as f32, (s.z / 2.0) as f32],
                }
            }
            urdf_rs::Geometry::Cylinder { radius, length }
            | urdf_rs::Geometry::Capsule { radius, length } => Shape::Cylinder {
                radius: *radius as f32,
                length: *length as f32,
            },
            urdf_rs::Geometry::Sphere { radius } => Shape::Sphere {
                radius: *radius as f32,
            },
            // Meshes are not drawn (recording stays light); the dynamics never use them.
            urdf_rs::Geometry::Mesh { .. } => continue,
        };
        shapes.push(LinkShape { origin, shape });
    }
    Ok(Link {
        name: l.name.clone(),
        inertial: Inertial {
            mass_kg,
            com_m: origin.translation.vector,
            inertia_kg_m2,
        },
        shapes,
    })
}

fn convert_joint(j: &urdf_rs::Joint, parent: usize, child: usize) -> Result<Joint, String> {
    let kind = match j.joint_type {
        urdf_rs::JointType::Revolute => JointKind::Revolute,
        urdf_rs::JointType::Continuous => JointKind::Continuous,
        urdf_rs::JointType::Prismatic => JointKind::Prismatic,
        urdf_rs::JointType::Fixed => JointKind::Fixed,
        ref other => {
            return Err(format!(
                "type {other:?} is not supported (use revolute, continuous, prismatic or fixed)"
            ))
        }
    };
    let axis = finite3(&j.axis.xyz.0, "axis")?;
    let norm = axis.norm();
    if kind.is_actuable() && norm < 1e-9 {
        return Err("axis must not be zero".into());
    }
    let limits = match kind {
        JointKind::Revolute | JointKind::Prismatic => {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(format!(
                    "limit lower {lo} / upper {hi} must be finite with lower <= upper"
                ));
            }
            Some([lo, hi])
        }
        _ => None,
    };
    Ok(Joint {
        name: j.name.clone(),
        kind,
        parent,
        child,
        origin: pose(&j.origin, "origin")?,
        axis: if norm > 0.0 {
            axis / norm
        } else {
            Vector3::z()
        },
        limits,
    })
}

/// Order joints parent-first from the root; `None` if some link is unreachable.
fn topological_order(mut joints: Vec<Joint>, root: usize, n_links: usize) -> Option<Vec<Joint>> {
    let mut reached = vec![false; n_links];
    reached[root] = true;
    let mut ordered = Vec::with_capacity(joints.len());
    while !joints.is_empty() {
        let pos = joints.iter().position(|j| reached[j.parent])?;
        let j = joints.remove(pos);
        reached[j.child] = true;
        ordered.push(j);
    }
    reached.iter().all(|&r| r).then_some(ordered)
}
