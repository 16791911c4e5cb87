//! ARX against ARMAX inside one search: the best candidate of each structure, and ARMAX minus
//! ARX at equal (na, nb, nk), all taken from the search table. ARMAX with C = 1 is ARX, so at
//! equal orders a prediction-error fit that reached its optimum never has a larger loss V;
//! the free-run validation fit carries no such guarantee, which is why both are reported.

use serde::{Deserialize, Serialize};

use super::summary::ValidationScore;
use crate::freq::FrfError;
use crate::ident::search::{Candidate, SearchResult, Selection};
use crate::ident::{Criterion, Structure};

/// Relative slack when comparing losses of two fits (their rows may differ by a few).
const LOSS_SLACK: f64 = 1e-6;

/// The best candidate of one structure in a search (by the search's selection rule).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StructureBest {
    /// e.g. `ARMAX`.
    pub structure: String,
    /// e.g. `ARMAX na=3 nb=[4 4 4] nc=2 nk=[1 1 1]`.
    pub label: String,
    /// Candidates of this structure, and how many failed.
    pub candidates: usize,
    /// How many of those candidates failed to fit.
    pub failed: usize,
    /// Its fit% on the estimation record [%].
    pub estimation_fit_percent: f64,
    /// Mean fit % over the entry's validation records (absent without any).
    #[serde(default)]
    pub validation_fit_percent: Option<f64>,
    /// Loss V on the estimation record.
    pub loss_v: f64,
    /// Per validation record: fit, error % and residual analysis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub validation: Vec<ValidationScore>,
    /// Frequency-response error against the true plant over the excited band, per input.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub truth_frf_error: Vec<FrfError>,
    /// The same error against the `spa` estimate from the estimation record.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub spa_frf_error: Vec<FrfError>,
}

/// One (na, nb, nk): the ARX fit and the best ARMAX over nc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EqualOrderPair {
    /// Order of A.
    pub na: usize,
    /// Order of each B.
    pub nb: usize,
    /// Input delay in samples.
    pub nk: usize,
    /// The nc of the best ARMAX at these orders.
    pub nc: usize,
    /// The ARX fit at these orders [%].
    pub arx_fit_percent: f64,
    /// The best ARMAX fit at these orders [%].
    pub armax_fit_percent: f64,
    /// ARMAX minus ARX [fit points].
    pub difference: f64,
}

/// ARMAX minus ARX at equal (na, nb, nk) over a search that tried both.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EqualOrders {
    /// Which fit is compared, e.g. `mean validation fit %`.
    pub figure: String,
    /// Order triples (na, nb, nk) fitted by ARX and by at least one ARMAX.
    pub triples: usize,
    /// Triples where ARMAX (its best nc) has the higher fit.
    pub armax_better: usize,
    /// ARMAX (best nc) minus ARX over the triples [fit points]. A free-run simulation that
    /// diverges has a fit far below 0 %, so the mean can be dominated by a few triples: the
    /// median and quartiles, and the mean over triples where both fits are >= 0, say more.
    pub mean_difference: f64,
    /// Smallest difference over the triples [fit points].
    pub min_difference: f64,
    /// Largest difference over the triples [fit points].
    pub max_difference: f64,
    /// Median difference over the triples [fit points].
    #[serde(default)]
    pub median_difference: f64,
    /// Lower quartile of the differences [fit points].
    #[serde(default)]
    pub lower_quartile_difference: f64,
    /// Upper quartile of the differences [fit points].
    #[serde(default)]
    pub upper_quartile_difference: f64,
    /// Triples where both fits are >= 0 %, and the mean difference over them.
    #[serde(default)]
    pub both_nonnegative: usize,
    /// Mean difference over the triples where both fits are >= 0 % [fit points].
    #[serde(default)]
    pub both_nonnegative_mean_difference: Option<f64>,
    /// ARMAX candidates (every nc) compared on the estimation loss V with the ARX of their
    /// (na, nb, nk), and how many have V no larger (within 1e-6 relative).
    pub loss_compared: usize,
    /// Of those, the ARMAX candidates whose V is no larger.
    pub loss_not_worse: usize,
    /// At the best ARX's orders, and at the best ARMAX's orders.
    #[serde(default)]
    pub at_arx_best: Option<EqualOrderPair>,
    /// At the best ARMAX's orders.
    #[serde(default)]
    pub at_armax_best: Option<EqualOrderPair>,
}

/// The structures of a search, compared (empty / `None` for a search of one structure).
pub fn compare_structures(result: &SearchResult) -> (Vec<StructureBest>, Option<EqualOrders>) {
    let mut structures: Vec<Structure> = Vec::new();
    for c in &result.candidates {
        if !structures.contains(&c.structure) {
            structures.push(c.structure);
        }
    }
    if structures.len() < 2 {
        return (Vec::new(), None);
    }
    let selection = result.selection;
    let bests: Vec<(Structure, Option<&Candidate>)> = structures
        .iter()
        .map(|&s| {
            let best = result
                .candidates
                .iter()
                .filter(|c| c.structure == s && key(c, selection).is_finite())
                .min_by(|a, b| key(a, selection).total_cmp(&key(b, selection)));
            (s, best)
        })
        .collect();
    let summaries = bests
        .iter()
        .filter_map(|(s, best)| {
            let best = (*best)?;
            let e = best.estimate.as_ref().ok()?;
            let of = result.candidates.iter().filter(|c| c.structure == *s);
            Some(StructureBest {
                structure: s.label().to_string(),
                label: e.label(),
                candidates: of.clone().count(),
                failed: of.filter(|c| c.estimate.is_err()).count(),
                estimation_fit_percent: best.estimation_fit,
                validation_fit_percent: finite(best.mean_validation_fit()),
                loss_v: e.loss_v,
                validation: Vec::new(),
                truth_frf_error: Vec::new(),
                spa_frf_error: Vec::new(),
            })
        })
        .collect();
    let best_of = |s: Structure| bests.iter().find(|(t, _)| *t == s).and_then(|(_, b)| *b);
    let equal = equal_orders(result, best_of(Structure::Arx), best_of(Structure::Armax));
    (summaries, equal)
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The selection key of a candidate (lower is better), as the search ranks them.
fn key(c: &Candidate, selection: Selection) -> f64 {
    let Ok(e) = &c.estimate else {
        return f64::INFINITY;
    };
    let k = match selection {
        Selection::ValidationFit => -c.mean_validation_fit(),
        Selection::Aic => e.criteria().get(Criterion::Aic),
        Selection::Aicc => e.criteria().get(Criterion::Aicc),
        Selection::Bic => e.criteria().get(Criterion::Bic),
        Selection::Fpe => e.criteria().get(Criterion::Fpe),
    };
    if k.is_nan() {
        f64::INFINITY
    } else {
        k
    }
}

/// The compared fit of a candidate: mean validation fit, or the estimation fit without
/// validation records.
fn figure(c: &Candidate) -> f64 {
    if c.validation_fits.is_empty() {
        c.estimation_fit
    } else {
        c.mean_validation_fit()
    }
}

/// (na, nb, nk) of a candidate whose nb and nk are common to every input.
fn triple(c: &Candidate) -> Option<(usize, usize, usize)> {
    let o = &c.orders;
    let nb = *o.nb.first()?;
    let nk = *o.nk.first()?;
    (o.nb.iter().all(|&x| x == nb) && o.nk.iter().all(|&x| x == nk)).then_some((o.na, nb, nk))
}

fn equal_orders(
    result: &SearchResult,
    arx_best: Option<&Candidate>,
    armax_best: Option<&Candidate>,
) -> Option<EqualOrders> {
    let ok = |s: Structure| {
        result
            .candidates
            .iter()
            .filter(move |c| c.structure == s && c.estimate.is_ok() && figure(c).is_finite())
    };
    let arx: Vec<&Candidate> = ok(Structure::Arx).collect();
    let armax: Vec<&Candidate> = ok(Structure::Armax).collect();
    if arx.is_empty() || armax.is_empty() {
        return None;
    }
    let pair_at = |t: (usize, usize, usize)| pair_at(&arx, &armax, t);
    let mut diffs = Vec::new();
    let mut nonnegative = Vec::new();
    for p in arx.iter().filter_map(|a| triple(a)).filter_map(pair_at) {
        diffs.push(p.difference);
        if p.arx_fit_percent >= 0.0 && p.armax_fit_percent >= 0.0 {
            nonnegative.push(p.difference);
        }
    }
    if diffs.is_empty() {
        return None;
    }
    let n = diffs.len() as f64;
    let mut sorted = diffs.clone();
    sorted.sort_by(f64::total_cmp);
    let (loss_compared, loss_not_worse) = loss_counts(&arx, &armax);
    Some(EqualOrders {
        figure: if arx[0].validation_fits.is_empty() {
            "estimation fit %".into()
        } else {
            "mean validation fit %".into()
        },
        triples: diffs.len(),
        armax_better: diffs.iter().filter(|&&d| d > 0.0).count(),
        mean_difference: diffs.iter().sum::<f64>() / n,
        min_difference: diffs.iter().copied().fold(f64::INFINITY, f64::min),
        max_difference: diffs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        median_difference: quantile(&sorted, 0.5),
        lower_quartile_difference: quantile(&sorted, 0.25),
        upper_quartile_difference: quantile(&sorted, 0.75),
        both_nonnegative: nonnegative.len(),
        both_nonnegative_mean_difference: (!nonnegative.is_empty())
            .then(|| crate::linsys::mean(&nonnegative)),
        loss_compared,
        loss_not_worse,
        at_arx_best: arx_best.and_then(triple).and_then(pair_at),
        at_armax_best: armax_best.and_then(triple).and_then(pair_at),
    })
}

/// The ARX candidate at orders `t` = (na, nb, nk) beside the best ARMAX one at them.
fn pair_at(
    arx: &[&Candidate],
    armax: &[&Candidate],
    t: (usize, usize, usize),
) -> Option<EqualOrderPair> {
    let a = arx.iter().find(|c| triple(c) == Some(t))?;
    let m = armax
        .iter()
        .filter(|c| triple(c) == Some(t))
        .max_by(|x, y| figure(x).total_cmp(&figure(y)))?;
    Some(EqualOrderPair {
        na: t.0,
        nb: t.1,
        nk: t.2,
        nc: m.orders.nc,
        arx_fit_percent: figure(a),
        armax_fit_percent: figure(m),
        difference: figure(m) - figure(a),
    })
}

/// Over every ARX-ARMAX pair at equal orders with finite losses: how many were compared,
/// and in how many ARMAX's loss V was not worse (within `LOSS_SLACK`).
fn loss_counts(arx: &[&Candidate], armax: &[&Candidate]) -> (usize, usize) {
    let loss = |c: &Candidate| c.estimate.as_ref().map_or(f64::NAN, |e| e.loss_v);
    let (mut compared, mut not_worse) = (0, 0);
    for a in arx {
        let Some(t) = triple(a) else { continue };
        for m in armax.iter().filter(|c| triple(c) == Some(t)) {
            let (va, vm) = (loss(a), loss(m));
            if va.is_finite() && vm.is_finite() {
                compared += 1;
                if vm <= va * (1.0 + LOSS_SLACK) {
                    not_worse += 1;
                }
            }
        }
    }
    (compared, not_worse)
}

/// Quantile `q` of sorted values: linear interpolation between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let at = q * (sorted.len() - 1) as f64;
    let (lo, hi) = (at.floor() as usize, at.ceil() as usize);
    sorted[lo] + (sorted[hi] - sorted[lo]) * (at - lo as f64)
}

/// The comparison as a Markdown paragraph (empty when the search tried one structure).
pub fn structures_markdown(bests: &[StructureBest], equal: Option<&EqualOrders>) -> String {
    if bests.is_empty() {
        return String::new();
    }
    let mut md = String::from(
        "\n| structure | best candidate | estimation fit % | validation fit % (mean) | V | candidates (failed) |\n|---|---|---|---|---|---|\n",
    );
    for b in bests {
        md.push_str(&format!(
            "| {} | {} | {:.2} | {} | {:.5e} | {} ({}) |\n",
            b.structure,
            b.label,
            b.estimation_fit_percent,
            b.validation_fit_percent
                .map_or("-".to_string(), |f| format!("{f:.2}")),
            b.loss_v,
            b.candidates,
            b.failed
        ));
    }
    let fit = |s: &str| {
        bests
            .iter()
            .find(|b| b.structure == s)
            .map(|b| b.validation_fit_percent.unwrap_or(b.estimation_fit_percent))
    };
    if let (Some(x), Some(m)) = (fit("ARX"), fit("ARMAX")) {
        md.push_str(&format!(
            "\nEach at its best: ARMAX minus ARX {:+.2} points.\n",
            m - x
        ));
    }
    let Some(e) = equal else {
        return md;
    };
    md.push_str(&format!(
        "At equal (na, nb, nk), ARMAX (its best nc) minus ARX on the {}, over {} order triples: median {:+.2} points (quartiles {:+.2}, {:+.2}; min {:+.3e}, max {:+.3e}); ARMAX higher in {} of {}. Over the {} triples where both fits are >= 0 %: mean {}. Estimation loss V: ARMAX no larger than the ARX of its orders in {} of {} ARMAX candidates (ARMAX with C = 1 is ARX, so a PEM fit at its optimum never loses on V).\n",
        e.figure,
        e.triples,
        e.median_difference,
        e.lower_quartile_difference,
        e.upper_quartile_difference,
        e.min_difference,
        e.max_difference,
        e.armax_better,
        e.triples,
        e.both_nonnegative,
        e.both_nonnegative_mean_difference
            .map_or("-".to_string(), |m| format!("{m:+.2} points")),
        e.loss_not_worse,
        e.loss_compared
    ));
    for (what, p) in [
        ("best ARX's", &e.at_arx_best),
        ("best ARMAX's", &e.at_armax_best),
    ] {
        if let Some(p) = p {
            md.push_str(&format!(
                "At the {what} orders na={} nb={} nk={}: ARX {:.2} %, ARMAX (nc={}) {:.2} %, ARMAX minus ARX {:+.2} points.\n",
                p.na, p.nb, p.nk, p.arx_fit_percent, p.nc, p.armax_fit_percent, p.difference
            ));
        }
    }
    md
}
