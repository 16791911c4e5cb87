//! `compare --baseline`: fresh results against committed ones, figure by figure (fits,
//! errors, control metrics, tracking errors), each within an absolute or relative tolerance
//! per figure kind. Any figure that moves past its tolerance, or disappears, is a
//! regression; the report says which and by how much.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use quick_junit::{NonSuccessKind, Report, TestCase, TestCaseStatus, TestSuite};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::collect::{collect, CaseResult};
use crate::config::read_toml;
use crate::error::{Error, Result};
use crate::record::Summary;

/// How far a figure may move: it passes when `|fresh - baseline| <= abs` or
/// `<= rel * |baseline|`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Absolute tolerance, in the figure's unit.
    #[serde(default)]
    pub abs: f64,
    /// Relative tolerance, a fraction of `|baseline|`.
    #[serde(default)]
    pub rel: f64,
}

/// Figure kinds and their default tolerances. Fits move in percentage points; control
/// metrics relative to their size; times by a sample or two.
pub const DEFAULT_TOLERANCES: [(&str, Tolerance); 8] = [
    ("fit_percent", Tolerance { abs: 0.5, rel: 0.0 }),
    (
        "error_percent",
        Tolerance {
            abs: 0.5,
            rel: 0.02,
        },
    ),
    (
        "control_metric",
        Tolerance {
            abs: 1e-9,
            rel: 0.02,
        },
    ),
    (
        "time_secs",
        Tolerance {
            abs: 0.02,
            rel: 0.02,
        },
    ),
    ("overshoot_percent", Tolerance { abs: 0.5, rel: 0.0 }),
    (
        "tracking_error",
        Tolerance {
            abs: 1e-6,
            rel: 0.05,
        },
    ),
    (
        "criterion",
        Tolerance {
            abs: 1e-9,
            rel: 0.01,
        },
    ),
    (
        "gain",
        Tolerance {
            abs: 1e-6,
            rel: 0.02,
        },
    ),
];

/// Tolerances per figure kind (`--tolerance FILE` overrides the defaults kind by kind).
#[derive(Clone, Debug, PartialEq)]
pub struct Tolerances(pub BTreeMap<String, Tolerance>);

impl Default for Tolerances {
    fn default() -> Self {
        Self(
            DEFAULT_TOLERANCES
                .iter()
                .map(|(k, t)| (k.to_string(), *t))
                .collect(),
        )
    }
}

impl Tolerances {
    /// The defaults with a TOML file's tables on top, e.g. `[fit_percent] abs = 1.0`.
    pub fn load(path: &Path) -> Result<Self> {
        let (file, text): (BTreeMap<String, Tolerance>, String) = read_toml(path)?;
        let mut t = Self::default();
        for (kind, tol) in file {
            let check = crate::config::Check {
                path,
                text: Some(&text),
            };
            if !t.0.contains_key(&kind) {
                let kinds: Vec<&str> = DEFAULT_TOLERANCES.iter().map(|(k, _)| *k).collect();
                return Err(check.error(&kind, format!("unknown figure kind; kinds are {kinds:?}")));
            }
            check.non_negative(&format!("{kind}.abs"), tol.abs)?;
            check.non_negative(&format!("{kind}.rel"), tol.rel)?;
            t.0.insert(kind, tol);
        }
        Ok(t)
    }

    fn of(&self, kind: &str) -> Tolerance {
        self.0
            .get(kind)
            .copied()
            .unwrap_or(Tolerance { abs: 0.0, rel: 0.0 })
    }
}

/// One number of a result folder, named so that the same figure of a fresh run matches it.
#[derive(Clone, Debug, PartialEq)]
pub struct FigureValue {
    /// Name within its folder, e.g. `experiment/<name>/<output>/final_error`: fresh and
    /// baseline figures are matched by it.
    pub name: String,
    /// Tolerance kind that applies (a key of the tolerance table, e.g. `fit_percent`).
    pub kind: &'static str,
    /// The number; `None` where the folder reports it as missing (a failed fit).
    pub value: Option<f64>,
}

/// Every figure of a summary, in its order.
pub fn figures(s: &Summary) -> Vec<FigureValue> {
    let mut out = Vec::new();
    let mut push = |name: String, kind: &'static str, value: Option<f64>| {
        out.push(FigureValue { name, kind, value })
    };
    for e in &s.experiments {
        for t in &e.tracking {
            push(
                format!("experiment/{}/{}/final_error", e.name, t.output),
                "tracking_error",
                Some(t.final_error),
            );
        }
    }
    for id in &s.identify {
        let base = format!("identify/{}", id.name);
        if let Some(m) = &id.selected {
            push(
                format!("{base}/estimation_fit_percent"),
                "fit_percent",
                Some(m.estimation_fit_percent),
            );
            for v in &m.validation {
                push(
                    format!("{base}/fit_percent/{}", v.record),
                    "fit_percent",
                    Some(v.fit_percent),
                );
                push(
                    format!("{base}/error_percent/{}", v.record),
                    "error_percent",
                    Some(v.error_percent),
                );
            }
            push(format!("{base}/loss_v"), "criterion", Some(m.loss_v));
        }
        if let Some(hw) = &id.hammerstein_wiener {
            for v in &hw.validation {
                push(
                    format!("{base}/hw_fit_percent/{}", v.record),
                    "fit_percent",
                    Some(v.hw_fit_percent),
                );
            }
        }
    }
    for m in &s.control {
        let base = format!("control/{}/{}", m.run, m.output);
        for (name, kind, v) in [
            ("iae", "control_metric", Some(m.iae)),
            ("ise", "control_metric", Some(m.ise)),
            ("rmse", "control_metric", Some(m.rmse)),
            ("effort", "control_metric", Some(m.effort)),
            ("total_variation", "control_metric", Some(m.total_variation)),
            ("rise_time_secs", "time_secs", m.rise_time_secs),
            ("settling_time_secs", "time_secs", m.settling_time_secs),
            (
                "overshoot_percent",
                "overshoot_percent",
                m.overshoot_percent,
            ),
        ] {
            push(format!("{base}/{name}"), kind, v);
        }
        for (g, v) in &m.final_gains {
            push(format!("{base}/final_gain/{g}"), "gain", Some(*v));
        }
    }
    out
}

/// The labels of selected models, which may change without a figure moving (a near tie
/// between two orders): reported, not failed.
fn labels(s: &Summary) -> Vec<(String, String)> {
    s.identify
        .iter()
        .filter_map(|id| {
            id.selected
                .as_ref()
                .map(|m| (format!("identify/{}/selected", id.name), m.label.clone()))
        })
        .collect()
}

/// What happened to one figure.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CheckStatus {
    /// Within its tolerance.
    Pass,
    /// Moved past its tolerance.
    Moved,
    /// In the baseline, not in the fresh results.
    Missing,
    /// In the fresh results only (not a failure).
    New,
}

/// One figure checked.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Check {
    /// `<scenario>/<case>`.
    pub folder: String,
    /// Figure name within the folder.
    pub figure: String,
    /// Tolerance kind applied.
    pub kind: String,
    /// Value in the baseline, if there.
    pub baseline: Option<f64>,
    /// Value in the fresh results, if there.
    pub fresh: Option<f64>,
    /// Outcome of the check.
    pub status: CheckStatus,
}

impl Check {
    fn delta(&self) -> Option<f64> {
        Some(self.fresh? - self.baseline?)
    }
}

/// The outcome of `compare --baseline`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BaselineReport {
    /// Every figure checked, in folder and figure order.
    pub checks: Vec<Check>,
    /// Selected-model labels that changed: (folder/figure, baseline, fresh).
    pub label_changes: Vec<(String, String, String)>,
    /// Baseline folders no fresh result matched (not a failure: a subset may be rerun).
    pub unmatched_baseline: Vec<String>,
}

fn folder_key(c: &CaseResult) -> String {
    format!("{}/{}", c.scenario, c.case)
}

/// A check per figure of the baseline summary `bs` (missing, passing or moved in the fresh
/// `fs`), then one per figure only `fs` has (new).
fn figure_checks(
    key: &str,
    fs: &Summary,
    bs: &Summary,
    tolerances: &Tolerances,
    checks: &mut Vec<Check>,
) {
    let ff = figures(fs);
    let bf = figures(bs);
    for b_fig in &bf {
        let f_fig = ff.iter().find(|x| x.name == b_fig.name);
        checks.push(Check {
            folder: key.to_string(),
            figure: b_fig.name.clone(),
            kind: b_fig.kind.to_string(),
            baseline: b_fig.value,
            fresh: f_fig.and_then(|x| x.value),
            status: figure_status(b_fig, f_fig, tolerances),
        });
    }
    for f_fig in ff.iter().filter(|x| !bf.iter().any(|b| b.name == x.name)) {
        checks.push(Check {
            folder: key.to_string(),
            figure: f_fig.name.clone(),
            kind: f_fig.kind.to_string(),
            baseline: None,
            fresh: f_fig.value,
            status: CheckStatus::New,
        });
    }
}

/// Whether the fresh figure `f_fig` (if any) matches the baseline's `b_fig` within the
/// tolerance of its kind.
fn figure_status(
    b_fig: &FigureValue,
    f_fig: Option<&FigureValue>,
    tolerances: &Tolerances,
) -> CheckStatus {
    match f_fig {
        None => CheckStatus::Missing,
        Some(x) => match (b_fig.value, x.value) {
            (None, None) => CheckStatus::Pass,
            (Some(bv), Some(fv)) => {
                let t = tolerances.of(b_fig.kind);
                let d = (fv - bv).abs();
                if d <= t.abs || d <= t.rel * bv.abs() || fv.to_bits() == bv.to_bits() {
                    CheckStatus::Pass
                } else {
                    CheckStatus::Moved
                }
            }
            _ => CheckStatus::Moved,
        },
    }
}

/// Selected-model labels of `bs` that `fs` changed: (folder/figure, baseline, fresh).
fn changed_labels(key: &str, fs: &Summary, bs: &Summary) -> Vec<(String, String, String)> {
    let fl = labels(fs);
    let mut changes = Vec::new();
    for (name, bl) in labels(bs) {
        if let Some((_, fl)) = fl.iter().find(|(n, _)| *n == name) {
            if *fl != bl {
                changes.push((format!("{key}/{name}"), bl, fl.clone()));
            }
        }
    }
    changes
}

/// Check every fresh result folder below `fresh` against the one of the same scenario and
/// case below `baseline`.
pub fn check_baseline(
    fresh: &[PathBuf],
    baseline: &Path,
    tolerances: &Tolerances,
) -> Result<BaselineReport> {
    let fresh = collect(fresh)?;
    let base = collect(&[baseline.to_path_buf()])?;
    let base_by_key: BTreeMap<String, &CaseResult> =
        base.iter().map(|c| (folder_key(c), c)).collect();
    let mut checks = Vec::new();
    let mut label_changes = Vec::new();
    let mut matched = Vec::new();
    for f in &fresh {
        let key = folder_key(f);
        let Some(b) = base_by_key.get(&key) else {
            checks.push(Check {
                folder: key,
                figure: "(result folder)".into(),
                kind: "folder".into(),
                baseline: None,
                fresh: None,
                status: CheckStatus::New,
            });
            continue;
        };
        matched.push(key.clone());
        let (Some(fs), Some(bs)) = (&f.summary, &b.summary) else {
            let status = if f.summary.is_some() == b.summary.is_some() {
                CheckStatus::Pass
            } else {
                CheckStatus::Moved
            };
            checks.push(Check {
                folder: key,
                figure: "(case status)".into(),
                kind: "status".into(),
                baseline: None,
                fresh: None,
                status,
            });
            continue;
        };
        figure_checks(&key, fs, bs, tolerances, &mut checks);
        label_changes.extend(changed_labels(&key, fs, bs));
    }
    let unmatched_baseline = base_by_key
        .keys()
        .filter(|k| !matched.contains(k))
        .cloned()
        .collect();
    Ok(BaselineReport {
        checks,
        label_changes,
        unmatched_baseline,
    })
}

impl BaselineReport {
    /// Figures that moved or went missing.
    pub fn regressions(&self) -> Vec<&Check> {
        self.checks
            .iter()
            .filter(|c| matches!(c.status, CheckStatus::Moved | CheckStatus::Missing))
            .collect()
    }

    /// Whether nothing regressed.
    pub fn passed(&self) -> bool {
        self.regressions().is_empty()
    }

    /// A Markdown summary (e.g. for a CI job summary): counts, then every regression with
    /// its baseline, fresh value and change.
    pub fn to_markdown(&self) -> String {
        let n = |s: CheckStatus| self.checks.iter().filter(|c| c.status == s).count();
        let mut md = format!(
            "# Baseline check: {}\n\n{} figures: {} within tolerance, {} moved, {} missing, {} new.\n\n",
            if self.passed() { "passed" } else { "FAILED" },
            self.checks.len(),
            n(CheckStatus::Pass),
            n(CheckStatus::Moved),
            n(CheckStatus::Missing),
            n(CheckStatus::New)
        );
        let reg = self.regressions();
        if !reg.is_empty() {
            md.push_str("| result | figure | baseline | fresh | change |\n|---|---|---|---|---|\n");
            for c in reg {
                let f = |v: Option<f64>| v.map_or("—".to_string(), |x| format!("{x:.6}"));
                md.push_str(&format!(
                    "| {} | {} | {} | {} | {} |\n",
                    c.folder,
                    c.figure,
                    f(c.baseline),
                    f(c.fresh),
                    c.delta()
                        .map_or("missing".to_string(), |d| format!("{d:+.6}"))
                ));
            }
            md.push('\n');
        }
        if !self.label_changes.is_empty() {
            md.push_str("Selected models that changed (not failures):\n\n");
            for (f, b, n) in &self.label_changes {
                md.push_str(&format!("- {f}: `{b}` -> `{n}`\n"));
            }
            md.push('\n');
        }
        md
    }

    /// The checks as JUnit XML: a suite per result folder, a test case per figure.
    pub fn to_junit(&self) -> Result<String> {
        let mut report = Report::new("plantbench-baseline");
        let mut suites: BTreeMap<&str, TestSuite> = BTreeMap::new();
        for c in &self.checks {
            let status = match c.status {
                CheckStatus::Pass | CheckStatus::New => TestCaseStatus::success(),
                CheckStatus::Moved | CheckStatus::Missing => {
                    let mut s = TestCaseStatus::non_success(NonSuccessKind::Failure);
                    s.set_message(match c.delta() {
                        Some(d) => format!(
                            "moved by {d:+e} (baseline {:?}, fresh {:?}) past the {} tolerance",
                            c.baseline, c.fresh, c.kind
                        ),
                        None => format!(
                            "baseline {:?}, fresh {:?} ({:?})",
                            c.baseline, c.fresh, c.status
                        ),
                    });
                    s
                }
            };
            let mut case = TestCase::new(c.figure.as_str(), status);
            case.set_classname(c.folder.as_str());
            suites
                .entry(&c.folder)
                .or_insert_with(|| TestSuite::new(c.folder.as_str()))
                .add_test_case(case);
        }
        report.add_test_suites(suites.into_values());
        report
            .to_string()
            .map_err(|e| Error::encode("junit.xml", e))
    }
}
