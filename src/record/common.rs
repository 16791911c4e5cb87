//! What the summary modules (`summary`, `control_summary`, `hw_summary`) share, kept below
//! all three so none imports another for it.

/// The control metrics table, next to `summary.json`.
pub const CONTROL_METRICS_FILE: &str = "control_metrics.csv";

/// Roots per input as `u1: 0.9000+0.1000i, ...; u2: none`.
pub(crate) fn format_roots(roots: &[Vec<[f64; 2]>]) -> String {
    roots
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let list: Vec<String> = r
                .iter()
                .map(|[re, im]| format!("{re:.4}{im:+.4}i"))
                .collect();
            let list = if list.is_empty() {
                "none".to_string()
            } else {
                list.join(", ")
            };
            format!("u{}: {list}", i + 1)
        })
        .collect::<Vec<_>>()
        .join("; ")
}
