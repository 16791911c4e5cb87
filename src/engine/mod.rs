//! The closed-loop engine and the random streams it hands out.

pub mod streams;

pub use streams::{RandomStreams, RecordStreams};
