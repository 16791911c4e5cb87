//! Excitation signals and reference trajectories, generated as sampled sequences.

pub mod signal;

pub use signal::SignalSpec;
