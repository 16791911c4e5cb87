//! The study's report: the series every stage produced ([`traces`]), shared by the Rerun
//! recording and the report writer, and the report text built from them.

pub mod traces;

pub use traces::StudyTraces;

use crate::record::Summary;

/// The `report.md` text of a run, from its summary and the series its stages produced.
pub fn report_markdown(summary: &Summary, _traces: &StudyTraces) -> String {
    summary.to_markdown()
}
