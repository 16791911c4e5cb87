//! The closed-loop engine: one sample loop for experiments and control runs (plant,
//! open-loop signals, controllers, disturbances, payload changes), and the random streams
//! every signal and noise source draws from.

pub mod closed_loop;
pub mod streams;

pub use closed_loop::{
    run, ClosedLoop, Disturbance, LoopTrace, OpenLoop, Plan, SignalTrace, Trace,
};
pub use streams::{RandomStreams, RecordStreams};
