//! URDF loading (urdf-rs) into a validated kinematic tree in f64, independent of Rapier, so
//! tests can compute reference dynamics from the same numbers the simulator uses.

use std::path::{Path, PathBuf};

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::scenario::access::{Access, PACKAGE_PATH_ENVS};
use crate::shape::Shape;

/// Kind of a joint we can simulate.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis within position limits [rad].
    Revolute,
    /// Revolute without limits.
    Continuous,
    /// Translation along the axis within position limits [m].
    Prismatic,
    /// Rigid connection; no degree of freedom.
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

/// A shape drawn for a link (its `<visual>`s, or its `<collision>`s when it has none), placed
/// in the link frame.
#[derive(Clone, Debug)]
pub struct LinkShape {
    /// Pose of the shape in the link frame.
    pub origin: Isometry3<f64>,
    /// Geometry of the shape.
    pub shape: Shape,
}

/// A link of the tree.
#[derive(Clone, Debug)]
pub struct Link {
    /// URDF link name.
    pub name: String,
    /// Mass properties from the `<inertial>` element, in link-frame axes.
    pub inertial: Inertial,
    /// Shapes drawn for the link.
    pub shapes: Vec<LinkShape>,
}

/// A joint between a parent and a child link (indices into `RobotModel::links`).
#[derive(Clone, Debug)]
pub struct Joint {
    /// URDF joint name.
    pub name: String,
    /// Joint type.
    pub kind: JointKind,
    /// Index of the parent link in `RobotModel::links`.
    pub parent: usize,
    /// Index of the child link in `RobotModel::links`.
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
    /// URDF robot name.
    pub name: String,
    /// Links in URDF order.
    pub links: Vec<Link>,
    /// Joints, parents before children.
    pub joints: Vec<Joint>,
    /// Index of the root link (fixed to the world).
    pub root: usize,
    /// What loading noticed without failing, e.g. a mesh file that is missing (the link is
    /// then drawn without it).
    pub warnings: Vec<String>,
}

impl RobotModel {
    /// Load and validate a URDF file.
    pub fn from_urdf_file(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading URDF", e))?;
        Self::from_urdf_str(&text, path)
    }

    /// Parse and validate URDF text; `path` is only used in messages.
    pub fn from_urdf_str(text: &str, path: &Path) -> Result<Self> {
        Self::from_urdf_str_within(text, path, &Access::around(path, &[]))
    }

    /// [`RobotModel::from_urdf_str`] drawing only meshes that `access` allows (any other is
    /// an error naming the link and the file).
    pub fn from_urdf_str_within(text: &str, path: &Path, access: &Access) -> Result<Self> {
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
        let mut warnings = Vec::new();
        let meshes = MeshResolver::new(path).within(access.clone());
        for l in &robot.links {
            let (link, w) = convert_link(l, &robot.materials, &meshes)
                .map_err(|m| bad(format!("link `{}`: {m}", l.name)))?;
            links.push(link);
            warnings.extend(w);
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
            warnings,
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

/// Where mesh files are looked up. A relative `filename` is taken against the URDF's folder;
/// `package://<pkg>/<rest>` is searched, in order, in every ancestor folder `A` of the URDF
/// (the URDF's own folder first) as `A/<rest>` when `A` is named `<pkg>` and as
/// `A/<pkg>/<rest>`, then in every folder of `PLANTBENCH_PACKAGE_PATH` and of
/// `ROS_PACKAGE_PATH` (each a `:`-separated list) as `<folder>/<pkg>/<rest>`; `file://` is an
/// absolute path.
pub struct MeshResolver {
    urdf: PathBuf,
    folder: PathBuf,
    package_path: Vec<PathBuf>,
    /// Where a found mesh may lie; `None` reads any.
    access: Option<Access>,
}

impl MeshResolver {
    /// Resolver for meshes of the URDF at `urdf`, with the package path from the environment.
    pub fn new(urdf: &Path) -> Self {
        let package_path = PACKAGE_PATH_ENVS
            .iter()
            .filter_map(std::env::var_os)
            .flat_map(|v| std::env::split_paths(&v).collect::<Vec<_>>())
            .filter(|p| !p.as_os_str().is_empty())
            .collect();
        Self::with_package_path(urdf, package_path)
    }

    /// Resolver with an explicit package search path (no environment).
    pub fn with_package_path(urdf: &Path, package_path: Vec<PathBuf>) -> Self {
        let folder = urdf
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."))
            .to_path_buf();
        Self {
            urdf: urdf.to_path_buf(),
            folder,
            package_path,
            access: None,
        }
    }

    /// This resolver refusing meshes outside what `access` allows.
    pub fn within(self, access: Access) -> Self {
        Self {
            access: Some(access),
            ..self
        }
    }

    /// A found mesh checked against the allowed roots: an error naming the file and the rule.
    fn confine(&self, filename: &str, found: &Path) -> std::result::Result<(), String> {
        let Some(access) = &self.access else {
            return Ok(());
        };
        let judged = if filename.starts_with("package://") {
            access.confine_package(found)
        } else {
            access.confine(found)
        };
        judged
            .map(|_| ())
            .map_err(|o| format!("mesh file `{filename}` {o}"))
    }

    /// The candidate files for a URDF `filename`, in search order.
    pub fn candidates(&self, filename: &str) -> Vec<PathBuf> {
        if let Some(rest) = filename.strip_prefix("package://") {
            let (pkg, rest) = rest.split_once('/').unwrap_or((rest, ""));
            let mut out = Vec::new();
            for a in self.folder.ancestors() {
                if a.file_name().is_some_and(|n| n == pkg) {
                    out.push(a.join(rest));
                }
                out.push(a.join(pkg).join(rest));
            }
            out.extend(self.package_path.iter().map(|p| p.join(pkg).join(rest)));
            return out;
        }
        let plain = filename.strip_prefix("file://").unwrap_or(filename);
        vec![self.folder.join(plain)]
    }

    /// The first candidate that exists, or a warning naming the file, where it was looked
    /// for and what to do.
    pub fn resolve(&self, filename: &str, link: &str) -> std::result::Result<PathBuf, String> {
        let candidates = self.candidates(filename);
        if let Some(found) = candidates.iter().find(|p| p.is_file()) {
            return Ok(found.clone());
        }
        let tried: Vec<String> = candidates.iter().map(|p| p.display().to_string()).collect();
        Err(format!(
            "{}: link `{link}`: mesh file `{filename}` not found (looked for {}); the link is drawn without it{}",
            self.urdf.display(),
            tried.join(", "),
            if filename.starts_with("package://") {
                "; put the package beside the URDF or add its parent folder to PLANTBENCH_PACKAGE_PATH"
            } else {
                ""
            }
        ))
    }
}

/// Mesh formats the recording can draw (Rerun's Asset3D).
const DRAWABLE_MESHES: [&str; 4] = ["stl", "obj", "gltf", "glb"];

fn mesh_shape(
    filename: &str,
    scale: Option<&urdf_rs::Vec3>,
    color_rgba: Option<[u8; 4]>,
    link: &str,
    meshes: &MeshResolver,
) -> Result<std::result::Result<Shape, String>, String> {
    let scale = match scale {
        Some(s) => finite3(&s.0, "mesh scale")?,
        None => Vector3::new(1.0, 1.0, 1.0),
    };
    let path = match meshes.resolve(filename, link) {
        Ok(p) => {
            meshes.confine(filename, &p)?;
            p
        }
        Err(w) => return Ok(Err(w)),
    };
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase())
        .unwrap_or_default();
    if !DRAWABLE_MESHES.contains(&ext.as_str()) {
        return Ok(Err(format!(
            "{}: link `{link}`: mesh `{}` is a .{ext} file, which the recording cannot draw ({}); convert it (e.g. to .glb or .obj); the link is drawn without it",
            meshes.urdf.display(),
            path.display(),
            DRAWABLE_MESHES.join(", ")
        )));
    }
    Ok(Ok(Shape::Mesh {
        path,
        scale: [scale.x as f32, scale.y as f32, scale.z as f32],
        color_rgba,
    }))
}

/// A material's colour: its own `<color>`, or the robot-level material of that name.
fn material_rgba(
    material: Option<&urdf_rs::Material>,
    materials: &[urdf_rs::Material],
) -> Option<[u8; 4]> {
    let m = material?;
    let color = m.color.as_ref().or_else(|| {
        materials
            .iter()
            .find(|g| g.name == m.name)
            .and_then(|g| g.color.as_ref())
    })?;
    let c = color.rgba.0;
    let byte = |x: f64| (x.clamp(0.0, 1.0) * 255.0).round() as u8;
    Some([byte(c[0]), byte(c[1]), byte(c[2]), byte(c[3])])
}

fn convert_link(
    l: &urdf_rs::Link,
    materials: &[urdf_rs::Material],
    meshes: &MeshResolver,
) -> Result<(Link, Vec<String>), String> {
    let inertial = convert_inertial(&l.inertial)?;
    // What a link looks like is its <visual>; collisions are a coarse stand-in, drawn only
    // for a link without visuals.
    let drawn: Vec<Drawn> = if l.visual.is_empty() {
        l.collision
            .iter()
            .map(|c| (&c.origin, &c.geometry, None, "collision"))
            .collect()
    } else {
        l.visual
            .iter()
            .map(|v| (&v.origin, &v.geometry, v.material.as_ref(), "visual"))
            .collect()
    };
    let mut shapes = Vec::new();
    let mut warnings = Vec::new();
    for (origin, geometry, material, what) in drawn {
        let origin = pose(origin, &format!("{what} origin"))?;
        let shape = match geometry {
            urdf_rs::Geometry::Mesh { filename, scale } => {
                let rgba = material_rgba(material, materials);
                match mesh_shape(filename, scale.as_ref(), rgba, &l.name, meshes)? {
                    Ok(shape) => shape,
                    Err(warning) => {
                        warnings.push(warning);
                        continue;
                    }
                }
            }
            primitive => primitive_shape(primitive)?,
        };
        shapes.push(LinkShape { origin, shape });
    }
    let link = Link {
        name: l.name.clone(),
        inertial,
        shapes,
    };
    Ok((link, warnings))
}

/// A drawn element of a link: origin, geometry, material and which element it is.
type Drawn<'a> = (
    &'a urdf_rs::Pose,
    &'a urdf_rs::Geometry,
    Option<&'a urdf_rs::Material>,
    &'static str,
);

/// A link's `<inertial>` in its own frame: a finite mass >= 0 and, for a massive link, an
/// inertia that is positive definite and obeys the triangle inequality.
fn convert_inertial(i: &urdf_rs::Inertial) -> Result<Inertial, String> {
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
    Ok(Inertial {
        mass_kg,
        com_m: origin.translation.vector,
        inertia_kg_m2,
    })
}

/// A box, cylinder (or capsule, drawn as its cylinder) or sphere.
fn primitive_shape(geometry: &urdf_rs::Geometry) -> Result<Shape, String> {
    Ok(match geometry {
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
        urdf_rs::Geometry::Mesh { .. } => {
            return Err("a mesh is not a primitive shape".into());
        }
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
