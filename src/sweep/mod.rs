//! Sweeps: many cases of one scenario (seeds x overrides), run in parallel on one machine or
//! sharded over a batch scheduler's array job, each case in its own folder, merged into one
//! table. `plantbench run` is the one-case sweep.

pub mod plan;
pub mod run;
pub mod table;

pub use plan::{Case, SweepPlan};
pub use run::{run_sweep, write_tables, Shard, SweepOptions, SweepOutcome};
pub use table::{merge, CaseRecord, CaseStatus, SweepTable, CASE_FILE};
