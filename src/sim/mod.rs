//! Rapier worlds and the `Plant` implementations.

pub mod arm;
pub mod pcc;
pub mod servomotor;
pub mod tendon;
pub mod tendon_disturbances;

pub use arm::{ArmOptions, ArmPlant, Drive, SolverTuning, TorqueRefresh};
pub use servomotor::ServomotorPlant;
pub use tendon::joints as tendon_joints;
pub use tendon::{LinkInertia, TendonOptions, TendonPlant};
pub use tendon_joints::BendingJoint;
