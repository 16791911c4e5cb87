//! The primitive and mesh shapes a robot is drawn with: a leaf, read from robot files and
//! drawn by the recording.

/// Shape of one visual element, in its link's frame [m].
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// Box centred on its origin.
    Box {
        /// Half side lengths along x, y, z [m].
        half_extents: [f32; 3],
    },
    /// Cylinder along the local z axis.
    Cylinder {
        /// Radius [m].
        radius: f32,
        /// Full length along z [m].
        length: f32,
    },
    /// Sphere centred on its origin.
    Sphere {
        /// Radius [m].
        radius: f32,
    },
    /// A mesh file (STL, OBJ, glTF/GLB) drawn as is, scaled per axis.
    Mesh {
        /// The resolved file.
        path: std::path::PathBuf,
        /// Scale per axis (URDF `scale`, 1 by default).
        scale: [f32; 3],
        /// The visual's material colour, when it has one.
        color_rgba: Option<[u8; 4]>,
    },
}
