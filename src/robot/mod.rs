//! Robot models at run time: the URDF kinematic tree, actuator physics and sensor readings.
//! The robot files they come from are described under `scenario::robot`.

pub mod actuator;
pub mod sensor;
pub mod urdf;

pub use urdf::RobotModel;
