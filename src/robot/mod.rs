//! Robot models at run time: actuator physics and sensor readings. The robot files they come
//! from, the URDF kinematic tree among them, are read under `scenario::robot`.

pub mod actuator;
pub mod sensor;

pub use crate::scenario::robot::urdf;
pub use urdf::RobotModel;
