//! plantbench: a physics-simulation benchmark harness for robot system identification and
//! control. Scenario files drive experiments on Rapier-simulated robots; results stream to
//! Rerun and land as tables under `results/`.
//!
//! The seams: [`plant::Plant`] (anything sampled with named channels), [`control::Controller`]
//! and, in later stages, identified models.

#![warn(missing_docs)]

pub mod bounded;
pub mod channel;
pub mod compare;
pub mod config;
pub mod control;
pub mod csv_table;
pub mod data;
pub mod engine;
pub mod error;
pub mod excite;
pub mod freq;
pub mod ident;
pub mod linsys;
pub mod plant;
pub mod record;
pub mod report;
pub mod robot;
pub mod run;
pub mod scenario;
pub mod shape;
pub mod sim;
pub mod sweep;

pub use error::{Error, Result};
