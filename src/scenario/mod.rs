//! Scenario files: the schema every scenario and robot file deserialises into, and its
//! validation into types that cannot be invalid. This is the spec layer: it imports only the
//! leaves (units, channel, error, config, shape) and the model-family enums of `ident` it
//! deserialises into, never the runtime (`tests/layering.rs` keeps it so).
//! `run::prepare` turns a validated file into a runnable `run::Scenario`.

pub mod access;
pub mod control;
pub mod controller;
pub mod dataset;
pub mod experiment;
pub mod hammerstein_wiener;
pub mod identify;
pub mod preprocess;
pub mod robot;
pub mod schema;
pub mod signal;
pub mod sweep;
pub mod units;
pub mod validate;

pub use experiment::{Experiment, InputDrive};
pub use schema::ScenarioFile;
