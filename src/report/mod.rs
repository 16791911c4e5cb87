//! The study's report: the series every stage produced ([`traces`]), shared by the Rerun
//! recording and the report writer, the report text built from them, and the SVG plots
//! ([`plots`]) written beside `report.md` and `COMPARISON.md`.

pub mod figures;
pub mod palette;
pub mod plots;
pub mod traces;

pub use traces::StudyTraces;

use crate::record::Summary;

/// The `report.md` text of a run, from its summary and the series its stages produced; it
/// links the plots that [`figures::Figures::render`] draws from the same series.
pub fn report_markdown(summary: &Summary, traces: &StudyTraces) -> String {
    summary.to_markdown_with(&figures::Figures::plan(traces).links)
}
