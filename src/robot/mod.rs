//! Robot descriptions: URDF mechanisms, actuators, friction and sensors.

pub mod actuator;
pub mod description;
pub mod sensor;
pub mod tendon;
pub mod urdf;

pub use description::{JointSpec, RobotDescription, RobotFile};
pub use urdf::RobotModel;
