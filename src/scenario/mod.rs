//! Scenario files: schema, loading and validation into typed configuration.

pub mod budget;
pub mod control;
pub mod controller;
pub mod dataset;
mod excitation;
pub mod hammerstein_wiener;
pub mod identify;
pub mod load;
pub mod preprocess;
pub mod robot;
pub mod schema;
pub mod signal;
pub mod sweep;
pub mod units;

pub use budget::{IdentifyEstimate, Limits, RecordEstimate, ResourceEstimate};
pub use load::{Experiment, InputDrive, Scenario};
pub use schema::ScenarioFile;
