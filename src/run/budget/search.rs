//! What an `[[identify]]` search costs: its candidates, the fits' operations and regressors,
//! and the order field to blame.

use super::{mul, sum, u};
use crate::ident::{IdentifyPlan, LmOptions, Structure};
use crate::scenario::identify::IdentifySpec;

/// What an `[[identify]]` search costs on `rows` estimation and `validation_rows` validation
/// samples of `m` inputs, and the order field to blame (without the `identify[i].` prefix).
pub(super) struct SearchCost {
    pub(super) candidates: u64,
    pub(super) operations: u64,
    pub(super) regressor_bytes: u64,
    pub(super) max_parameters: u64,
    /// The widest order range (for the candidate count).
    pub(super) widest: &'static str,
    /// What the operations grow with: the widest range, the largest order or the record.
    pub(super) operations_field: &'static str,
}

/// A float count as an integer, saturating (and 0 for NaN).
fn to_count(v: f64) -> u64 {
    v as u64
}

/// Mean of the parameter count `d` and of `d^2` over the candidates of one structure, the
/// orders independent and uniform over their ranges (`nb` and `nf` count once per input).
fn parameter_moments(s: Structure, spec: &IdentifySpec, m: u64) -> (f64, f64) {
    let m = m as f64;
    let (mut mean, mut var) = (0.0, 0.0);
    for (used, weight, [lo, hi]) in [
        (s.uses_a(), 1.0, spec.na),
        (true, m, spec.nb),
        (s.uses_c(), 1.0, spec.nc),
        (s.uses_d(), 1.0, spec.nd),
        (s.uses_f(), m, spec.nf),
    ] {
        if used && lo <= hi {
            let (lo, hi) = (lo as f64, hi as f64);
            mean += weight * (lo + hi) / 2.0;
            var += weight * weight * ((hi - lo + 1.0).powi(2) - 1.0) / 12.0;
        }
    }
    (mean, var + mean * mean)
}

/// The figures every structure's fits are costed from.
struct SearchShape<'a> {
    spec: &'a IdentifySpec,
    rows: u64,
    validation_rows: u64,
    m: u64,
    /// The highest orders `na`, `nb`, `nc`, `nd`, `nf`, `nk` of the ranges.
    na: u64,
    nb: u64,
    nc: u64,
    nd: u64,
    nf: u64,
    nk: u64,
    /// The longest lag of a regressor.
    lag: u64,
    threads: u64,
    lm_iterations: u64,
    /// Steps ahead the candidates are scored on.
    horizon: u64,
}

/// One structure's fits: the largest candidate's parameters, the operations (scoring
/// included) and the regressor bytes.
struct StructureCost {
    max_parameters: u64,
    operations: u64,
    regressor_bytes: u64,
}

impl<'a> SearchShape<'a> {
    fn of(spec: &'a IdentifySpec, rows: u64, validation_rows: u64, m: u64) -> Self {
        let hi = |r: [usize; 2]| u(r[1]);
        let (na, nb, nc, nd, nf, nk) = (
            hi(spec.na),
            hi(spec.nb),
            hi(spec.nc),
            hi(spec.nd),
            hi(spec.nf),
            hi(spec.nk),
        );
        let lag = [na, nk.saturating_add(nb), nc, nd, nf]
            .into_iter()
            .max()
            .unwrap_or(0);
        let horizon = spec
            .prediction_steps
            .map_or(1, u)
            .max(1)
            .min(sum([rows, validation_rows]).max(1));
        Self {
            spec,
            rows,
            validation_rows,
            m,
            na,
            nb,
            nc,
            nd,
            nf,
            nk,
            lag,
            threads: u(rayon::current_num_threads()).max(1),
            lm_iterations: u(LmOptions::default().max_iterations),
            horizon,
        }
    }

    /// The fits of the `cand` candidates of structure `s`.
    fn structure(&self, s: Structure, cand: u64) -> StructureCost {
        let pick = |used: bool, v: u64| if used { v } else { 0 };
        let d = sum([
            pick(s.uses_a(), self.na),
            mul(&[self.m, self.nb]),
            pick(s.uses_c(), self.nc),
            pick(s.uses_d(), self.nd),
            mul(&[self.m, pick(s.uses_f(), self.nf)]),
        ]);
        // Sums over the candidates of d and d^2 (the fits cost ~ d^2 per row).
        let (mean_d, mean_d2) = parameter_moments(s, self.spec, self.m);
        let (d_sum, d2_sum) = (
            to_count(cand as f64 * mean_d),
            to_count(cand as f64 * mean_d2),
        );
        let rows = self.rows;
        let p1 = d.saturating_add(1);
        let (ops, bytes) = match s {
            // One QR per delay, then a small QR per candidate.
            Structure::Arx => (
                sum([
                    mul(&[
                        self.nk.saturating_sub(u(self.spec.nk[0])).saturating_add(1),
                        rows,
                        p1,
                        p1,
                    ]),
                    mul(&[sum([p1, self.lag]), d2_sum]),
                ]),
                mul(&[rows, p1, 8]),
            ),
            Structure::Fir => (mul(&[rows, d2_sum]), mul(&[rows, d, 8, self.threads])),
            _ => self.prediction_error_fits(cand, d, d_sum, d2_sum),
        };
        let scoring = mul(&[
            d_sum.max(1),
            sum([rows, self.validation_rows]),
            self.horizon,
        ]);
        StructureCost {
            max_parameters: d,
            operations: sum([ops, scoring]),
            regressor_bytes: bytes,
        }
    }

    /// A high-order ARX start, then Levenberg-Marquardt on filtered regressors: operations
    /// and regressor bytes.
    fn prediction_error_fits(&self, cand: u64, d: u64, d_sum: u64, d2_sum: u64) -> (u64, u64) {
        let (rows, m) = (self.rows, self.m);
        let largest = [self.na, self.nb, self.nc, self.nd, self.nf]
            .into_iter()
            .max()
            .unwrap_or(0);
        let nh = largest
            .saturating_add(2)
            .max(20.min(rows / mul(&[10, m.saturating_add(1)])));
        let start = mul(&[nh, m.saturating_add(1)]);
        (
            mul(&[
                rows,
                sum([
                    mul(&[cand, start, start]),
                    mul(&[self.lm_iterations, sum([d2_sum, d_sum])]),
                ]),
            ]),
            mul(&[rows, start.max(mul(&[d, 2])), 8, self.threads]),
        )
    }
}

/// The search of `spec` on `rows` estimation and `validation_rows` validation samples of
/// `m` inputs.
pub(super) fn search_cost(
    spec: &IdentifySpec,
    rows: u64,
    validation_rows: u64,
    m: u64,
) -> SearchCost {
    let space = spec.space();
    let candidates = u(space.candidate_count(spec.inputs.len()));
    let shape = SearchShape::of(spec, rows, validation_rows, m);
    let (mut search_ops, mut regressor, mut max_d) = (0u64, 0u64, 0u64);
    for &s in &spec.structures {
        let cost = shape.structure(s, u(space.structure_candidates(s)));
        max_d = max_d.max(cost.max_parameters);
        search_ops = sum([search_ops, cost.operations]);
        regressor = regressor.max(cost.regressor_bytes);
    }
    let (widest, operations_field) = blamed_fields(spec, m, candidates, max_d);
    SearchCost {
        candidates,
        operations: search_ops,
        regressor_bytes: regressor,
        max_parameters: max_d,
        widest,
        operations_field,
    }
}

/// The widest order range (blamed for many candidates) and what the operations grow with:
/// the widest range for many candidates, the largest order for big models, else the record.
fn blamed_fields(
    spec: &IdentifySpec,
    m: u64,
    candidates: u64,
    max_d: u64,
) -> (&'static str, &'static str) {
    let ranges: Vec<(&'static str, [usize; 2], u64)> = [
        ("na", spec.na, spec.structures.iter().any(|s| s.uses_a())),
        ("nb", spec.nb, true),
        ("nc", spec.nc, spec.structures.iter().any(|s| s.uses_c())),
        ("nd", spec.nd, spec.structures.iter().any(|s| s.uses_d())),
        ("nf", spec.nf, spec.structures.iter().any(|s| s.uses_f())),
        ("nk", spec.nk, true),
    ]
    .into_iter()
    .filter(|(_, _, used)| *used)
    .map(|(f, r, _)| {
        let weight = if f == "nb" || f == "nf" { m } else { 1 };
        (f, r, weight)
    })
    .collect();
    let widest = ranges
        .iter()
        .max_by_key(|(_, r, _)| u(r[1].saturating_sub(r[0])))
        .map_or("structures", |(f, _, _)| f);
    let largest = ranges
        .iter()
        .filter(|(f, _, _)| *f != "nk")
        .max_by_key(|(_, r, w)| mul(&[u(r[1]), *w]))
        .map_or("structures", |(f, _, _)| f);
    let operations_field = if candidates >= 1000 {
        widest
    } else if max_d >= 50 {
        largest
    } else {
        "dataset"
    };
    (widest, operations_field)
}
