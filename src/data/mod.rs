//! Datasets: sampled, named, unit-carrying input/output records and their files.

pub mod dataset;

pub use dataset::{Dataset, Role, Series};
