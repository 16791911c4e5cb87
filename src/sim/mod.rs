//! Rapier worlds and the `Plant` implementations.

pub mod arm;

pub use arm::{ArmOptions, ArmPlant, Drive};
