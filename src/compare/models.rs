//! Which models of an identification the tables count, and the row and column each falls
//! in: the best of each structure of a search, the selection otherwise, the
//! Hammerstein-Wiener model.

use super::collect::CaseResult;
use super::structures::Figure;
use crate::freq::FrfError;
use crate::record::summary::{IdentifySummary, ValidationScore};

/// Where a structure sorts among the columns: the polynomial family in MATLAB's order,
/// then the rest, then Hammerstein-Wiener variants.
pub fn rank(column: &str) -> (usize, String) {
    let head = column.split_whitespace().next().unwrap_or("");
    let r = ["ARX", "ARMAX", "ARIMAX", "OE", "BJ", "FIR"]
        .iter()
        .position(|s| *s == head)
        .unwrap_or(if head == "HW" { 8 } else { 7 });
    (r, column.to_string())
}

/// `HW dead_zone/identity` from `HW nb=[..] nf=[..] nk=[..] in=[dead_zone, identity] out=identity`.
pub fn hw_variant(label: &str) -> (String, String) {
    let (inputs, output) = match (label.find("in=["), label.find("out=")) {
        (Some(i), Some(o)) => {
            let ins = &label[i + 4..];
            let ins = &ins[..ins.find(']').unwrap_or(ins.len())];
            let out = label[o + 4..].split_whitespace().next().unwrap_or("");
            (ins.to_string(), out.to_string())
        }
        _ => (String::new(), String::new()),
    };
    let mut kinds: Vec<&str> = inputs
        .split(',')
        .map(str::trim)
        .filter(|k| !k.is_empty() && *k != "identity")
        .collect();
    kinds.dedup();
    let ins = if kinds.is_empty() {
        "identity".to_string()
    } else {
        kinds.join("+")
    };
    let body = label.strip_prefix("HW").unwrap_or(label);
    let orders = body[..body.find("in=[").unwrap_or(body.len())]
        .trim()
        .to_string();
    (format!("HW {ins}/{output}"), orders)
}

/// The mean of `v`, `None` when empty.
pub fn mean(v: &[f64]) -> Option<f64> {
    (!v.is_empty()).then(|| crate::linsys::mean(v))
}

/// The row of an identification: robot (or the dataset, for measured data), output, and
/// the case's configuration.
pub fn row_of(case: &CaseResult, robot: &str, id: &IdentifySummary) -> String {
    let who = if robot == "none" { &id.dataset } else { robot };
    if case.group.is_empty() {
        format!("{who} {}", id.output)
    } else {
        format!("{who} {} [{}]", id.output, case.group)
    }
}

/// One identification of one case, with its row and the suffix that tells its columns from
/// those of the same output and structure fitted on another estimation record.
pub struct Located<'a> {
    /// The case folder.
    pub folder: String,
    /// Its row label.
    pub row: String,
    /// ` on <dataset>`, or empty.
    pub suffix: String,
    /// The identification.
    pub id: &'a IdentifySummary,
}

/// Every identification of every completed case, in case and summary order.
pub fn located(cases: &[CaseResult]) -> Vec<Located<'_>> {
    let mut out = Vec::new();
    for case in cases {
        let Some(s) = &case.summary else { continue };
        let folder = case.folder.display().to_string();
        // Fits of one output and structure on several estimation records are told apart.
        let structure = |id: &IdentifySummary| {
            id.selected
                .as_ref()
                .map(|m| m.label.split_whitespace().next().unwrap_or("").to_string())
        };
        let several = |id: &IdentifySummary| {
            s.identify.iter().any(|o| {
                o.output == id.output && structure(o) == structure(id) && o.dataset != id.dataset
            })
        };
        for id in &s.identify {
            out.push(Located {
                folder: folder.clone(),
                row: row_of(case, &s.robot, id),
                suffix: if several(id) {
                    format!(" on {}", id.dataset)
                } else {
                    String::new()
                },
                id,
            });
        }
    }
    out
}

/// 100 x the mean over inputs of the mean relative error; `None` when not computed.
pub fn frf_percent(errors: &[FrfError]) -> Option<f64> {
    let v: Vec<f64> = errors
        .iter()
        .map(|e| 100.0 * e.mean_relative_error)
        .collect();
    mean(&v).filter(|v| v.is_finite())
}

/// (column head, orders, value) of every model of `id` that has `figure`: the best of each
/// structure of a search over several (its selection is one of them) or else the selection,
/// then the Hammerstein-Wiener model.
pub fn models(id: &IdentifySummary, figure: Figure) -> Vec<(String, String, f64)> {
    let mut out = Vec::new();
    // The error % is the selection's alone, as it always was.
    let bests = figure != Figure::ErrorPercent && !id.structure_bests.is_empty();
    if bests {
        for b in &id.structure_bests {
            let v = match figure {
                Figure::FitPercent => b.validation_fit_percent,
                Figure::ErrorPercent => None,
                Figure::TruthFrfError => frf_percent(&b.truth_frf_error),
                Figure::SpaFrfError => frf_percent(&b.spa_frf_error),
            };
            if let Some(v) = v.filter(|v| v.is_finite()) {
                let orders = b.label.split_once(' ').map_or("", |(_, o)| o);
                out.push((b.structure.clone(), orders.to_string(), v));
            }
        }
    } else if let Some(m) = &id.selected {
        let of = |f: fn(&ValidationScore) -> f64| {
            mean(&m.validation.iter().map(f).collect::<Vec<f64>>())
        };
        let v = match figure {
            Figure::FitPercent => of(|v| v.fit_percent),
            Figure::ErrorPercent => of(|v| v.error_percent),
            Figure::TruthFrfError => frf_percent(&m.truth_frf_error),
            Figure::SpaFrfError => frf_percent(&m.spa_frf_error),
        };
        if let Some(v) = v {
            let mut parts = m.label.splitn(2, ' ');
            let head = parts.next().unwrap_or("").to_string();
            out.push((head, parts.next().unwrap_or("").to_string(), v));
        }
    }
    if let Some(hw) = &id.hammerstein_wiener {
        let v = match figure {
            Figure::FitPercent => mean(
                &hw.validation
                    .iter()
                    .map(|v| v.hw_fit_percent)
                    .collect::<Vec<_>>(),
            ),
            Figure::ErrorPercent => None,
            Figure::TruthFrfError => frf_percent(&hw.truth_frf_error),
            Figure::SpaFrfError => frf_percent(&hw.spa_frf_error),
        };
        if let Some(v) = v {
            let (variant, orders) = hw_variant(&hw.label);
            out.push((variant, orders, v));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hw_columns_name_their_nonlinearities() {
        let (v, o) =
            hw_variant("HW nb=[2, 2] nf=[4, 4] nk=[2, 2] in=[dead_zone, identity] out=identity");
        assert_eq!(v, "HW dead_zone/identity");
        assert_eq!(o, "nb=[2, 2] nf=[4, 4] nk=[2, 2]");
        let (v, _) = hw_variant("HW nb=[1] nf=[1] nk=[1] in=[identity] out=saturation");
        assert_eq!(v, "HW identity/saturation");
    }

    #[test]
    fn columns_sort_as_the_polynomial_family() {
        let mut c = vec![
            "HW network/identity",
            "OE",
            "ARMAX",
            "BJ",
            "ARX",
            "ARX on rbs",
        ];
        c.sort_by_key(|c| rank(c));
        assert_eq!(
            c,
            [
                "ARX",
                "ARX on rbs",
                "ARMAX",
                "OE",
                "BJ",
                "HW network/identity"
            ]
        );
    }
}
