//! Reports: SVG plots written beside `report.md` and `COMPARISON.md`.

pub mod plots;
