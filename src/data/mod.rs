//! Datasets: sampled, named, unit-carrying input/output records and their files.

pub mod dataset;
pub mod load;

pub use dataset::{Dataset, Role, Series};
pub use load::{load_dataset, read_columns, DataFormat, DatasetFileSpec};
