//! The table of controllers x metrics per control run, over cases, with paired differences
//! between controllers evaluated on the same run of the same case.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::collect::CaseResult;
use super::stats::{paired, Stats, Verdict};
use crate::record::control_summary::LoopMetrics;

/// The metrics tabulated, with how each reads (lower is better for all of them).
pub const METRICS: [(&str, &str); 6] = [
    ("iae", "IAE"),
    ("total_variation", "TV"),
    ("effort", "effort"),
    ("rmse", "RMSE"),
    ("settling_time_secs", "settling [s]"),
    ("overshoot_percent", "overshoot %"),
];

fn metric(m: &LoopMetrics, name: &str) -> Option<f64> {
    match name {
        "iae" => Some(m.iae),
        "total_variation" => Some(m.total_variation),
        "effort" => Some(m.effort),
        "rmse" => Some(m.rmse),
        "settling_time_secs" => m.settling_time_secs,
        "overshoot_percent" => m.overshoot_percent,
        _ => None,
    }
}

/// One (scenario, control run, output, controller set) row.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ControllerRow {
    /// Scenario, with the case configuration when not the base one.
    pub scenario: String,
    /// `[[control]]` entry name.
    pub control: String,
    /// Output channel of the loop.
    pub output: String,
    /// Controller set name.
    pub set: String,
    /// Controller kind, e.g. `mrac_mit`.
    pub controller: String,
    /// Stats per metric name (absent where the metric does not apply, e.g. settling on a
    /// trajectory).
    pub metrics: BTreeMap<String, Stats>,
}

/// `minuend - subtrahend` of one metric over the cases both ran in.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ControllerPair {
    /// Scenario, with the case configuration when not the base one.
    pub scenario: String,
    /// `[[control]]` entry name.
    pub control: String,
    /// Output channel of the loop.
    pub output: String,
    /// Controller set the difference is taken from.
    pub minuend: String,
    /// Controller set subtracted.
    pub subtrahend: String,
    /// Metric name, e.g. `iae`.
    pub metric: String,
    /// Mean and interval of the paired differences.
    pub stats: Stats,
    /// Where that interval lies against 0.
    pub verdict: Verdict,
}

/// Every controller row and pair over `cases`.
pub fn controller_table(cases: &[CaseResult]) -> (Vec<ControllerRow>, Vec<ControllerPair>) {
    // (scenario, control, output) -> set -> (controller kind, [(case, metrics)])
    type PerSet<'a> = BTreeMap<String, (String, Vec<(String, &'a LoopMetrics)>)>;
    let mut runs: BTreeMap<(String, String, String), PerSet> = BTreeMap::new();
    let mut set_order: BTreeMap<(String, String, String), Vec<String>> = BTreeMap::new();
    for case in cases {
        let Some(s) = &case.summary else { continue };
        let scenario = if case.group.is_empty() {
            s.scenario.clone()
        } else {
            format!("{} [{}]", s.scenario, case.group)
        };
        for m in &s.control {
            let key = (scenario.clone(), m.control.clone(), m.output.clone());
            let order = set_order.entry(key.clone()).or_default();
            if !order.contains(&m.set) {
                order.push(m.set.clone());
            }
            runs.entry(key)
                .or_default()
                .entry(m.set.clone())
                .or_insert_with(|| (m.controller.clone(), Vec::new()))
                .1
                .push((case.folder.display().to_string(), m));
        }
    }
    let mut rows = Vec::new();
    let mut pairs = Vec::new();
    for (key, sets) in &runs {
        let order = set_order.get(key).cloned().unwrap_or_default();
        for set in &order {
            let Some((controller, ms)) = sets.get(set) else {
                continue;
            };
            let mut metrics = BTreeMap::new();
            for (name, _) in METRICS {
                let v: Vec<f64> = ms.iter().filter_map(|(_, m)| metric(m, name)).collect();
                if let Some(s) = Stats::of(&v) {
                    metrics.insert(name.to_string(), s);
                }
            }
            rows.push(ControllerRow {
                scenario: key.0.clone(),
                control: key.1.clone(),
                output: key.2.clone(),
                set: set.clone(),
                controller: controller.clone(),
                metrics,
            });
        }
        let series = |set: &str, name: &str| -> Vec<(String, f64)> {
            sets.get(set).map_or_else(Vec::new, |(_, ms)| {
                ms.iter()
                    .filter_map(|(c, m)| metric(m, name).map(|v| (c.clone(), v)))
                    .collect()
            })
        };
        for (i, a) in order.iter().enumerate() {
            for b in &order[i + 1..] {
                for name in ["iae", "total_variation"] {
                    if let Some(stats) = paired(&series(a, name), &series(b, name)) {
                        pairs.push(ControllerPair {
                            scenario: key.0.clone(),
                            control: key.1.clone(),
                            output: key.2.clone(),
                            minuend: b.clone(),
                            subtrahend: a.clone(),
                            metric: name.to_string(),
                            verdict: stats.verdict(),
                            stats,
                        });
                    }
                }
            }
        }
    }
    (rows, pairs)
}
