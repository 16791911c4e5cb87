//! Excitation signals and reference trajectories, generated as sampled sequences from the
//! validated signal entries of `scenario::signal`.

pub mod aprbs;
pub mod chirp;
pub mod compose;
pub mod gcps;
pub mod multisine;
pub mod noise;
pub mod prbs;
pub mod signal;
pub mod trajectory;

pub use multisine::crest_factor;
