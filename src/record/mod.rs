//! Recording: the Rerun stream and the durable result files.

pub mod blueprint;
mod common;
pub mod control_summary;
mod diagnostics;
pub mod frequency_summary;
pub mod hw_summary;
pub mod inspect;
pub mod layout;
pub mod plan;
pub mod rerun_log;
pub mod results;
pub mod stages;
pub mod structure_comparison;
pub mod summary;

pub use rerun_log::{Recorder, Sink};
pub use results::{write_atomic, ResultsDir};
pub use summary::{ExperimentSummary, Summary};
