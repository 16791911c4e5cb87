//! Order search: every structure and order combination in the given ranges is fitted, scored
//! on the estimation data and on validation records, and one is selected by a stated rule.
//! All candidates are kept (the search table), including those that failed, with why.
//! ARX grids come from one QR per delay (`ArxGrid`); the iterative structures run in parallel.

use std::ops::RangeInclusive;

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::arx::{Arx, Fir};
use super::data::IdData;
use super::estimate::{Estimate, Estimator};
use super::grid::ArxGrid;
use super::pem::Pem;
use super::scores::{score, Criterion, Horizon};
use super::structure::{Orders, Structure};
use crate::error::Result;

/// How the best candidate is chosen.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Selection {
    /// Highest mean fit% over the validation records (the studies' rule).
    #[default]
    ValidationFit,
    /// Lowest AIC (`N ln V + 2d`) on the estimation data.
    Aic,
    /// Lowest small-sample corrected AIC on the estimation data.
    Aicc,
    /// Lowest BIC (MDL, `N ln V + d ln N`) on the estimation data.
    Bic,
    /// Lowest final prediction error on the estimation data.
    Fpe,
}

/// Candidate orders; polynomials a structure does not use are ignored. nb and nk are common
/// to every input.
#[derive(Clone, Debug, PartialEq)]
pub struct SearchSpace {
    /// Model structures to search (ARX, ARMAX, OE, BJ, ...).
    pub structures: Vec<Structure>,
    /// Searched A orders (number of A coefficients after the leading 1).
    pub na: RangeInclusive<usize>,
    /// Searched B orders (number of B coefficients per input).
    pub nb: RangeInclusive<usize>,
    /// Searched C (noise numerator) orders.
    pub nc: RangeInclusive<usize>,
    /// Searched D (noise denominator) orders.
    pub nd: RangeInclusive<usize>,
    /// Searched F (input denominator) orders.
    pub nf: RangeInclusive<usize>,
    /// Searched input delays [samples].
    pub nk: RangeInclusive<usize>,
}

impl SearchSpace {
    /// Number of candidates for `m` inputs (nb and nk are common to all inputs, so the
    /// count does not depend on `m`). Counted, not enumerated: a scenario asking for absurd
    /// ranges gets its count (saturating at `usize::MAX`) without allocating them.
    pub fn candidate_count(&self, _m: usize) -> usize {
        self.structures
            .iter()
            .map(|&s| self.structure_candidates(s))
            .fold(0, usize::saturating_add)
    }

    /// Number of candidates of one structure.
    pub fn structure_candidates(&self, structure: Structure) -> usize {
        let len = |used: bool, r: &RangeInclusive<usize>| {
            if !used {
                1
            } else if r.start() > r.end() {
                0
            } else {
                (r.end() - r.start()).saturating_add(1)
            }
        };
        [
            len(structure.uses_a(), &self.na),
            len(true, &self.nb),
            len(structure.uses_c(), &self.nc),
            len(structure.uses_d(), &self.nd),
            len(structure.uses_f(), &self.nf),
            len(true, &self.nk),
        ]
        .into_iter()
        .fold(1, usize::saturating_mul)
    }
}

/// One row of the search table.
#[derive(Clone, Debug, Serialize)]
pub struct Candidate {
    /// Model structure of this candidate.
    pub structure: Structure,
    /// Orders and delays of this candidate.
    pub orders: Orders,
    /// The fit, or why it failed.
    #[serde(skip)]
    pub estimate: std::result::Result<Estimate, String>,
    /// Fit% on the estimation data (the search's horizon, zero initial conditions).
    pub estimation_fit: f64,
    /// Fit% on each validation record (the search's horizon, zero initial conditions).
    pub validation_fits: Vec<f64>,
}

impl Candidate {
    fn failed(structure: Structure, orders: Orders, why: String, n_val: usize) -> Self {
        Self {
            structure,
            orders,
            estimate: Err(why),
            estimation_fit: f64::NAN,
            validation_fits: vec![f64::NAN; n_val],
        }
    }

    /// Mean validation fit% (NaN without validation records or on failure).
    pub fn mean_validation_fit(&self) -> f64 {
        if self.validation_fits.is_empty() {
            return f64::NAN;
        }
        crate::linsys::mean(&self.validation_fits)
    }

    fn key(&self, selection: Selection) -> f64 {
        let Ok(e) = &self.estimate else {
            return f64::INFINITY;
        };
        let c = e.criteria();
        let k = match selection {
            Selection::ValidationFit => -self.mean_validation_fit(),
            Selection::Aic => c.get(Criterion::Aic),
            Selection::Aicc => c.get(Criterion::Aicc),
            Selection::Bic => c.get(Criterion::Bic),
            Selection::Fpe => c.get(Criterion::Fpe),
        };
        if k.is_nan() {
            f64::INFINITY
        } else {
            k
        }
    }
}

/// Every candidate and the selected one.
#[derive(Clone, Debug)]
pub struct SearchResult {
    /// Every candidate, in search order, failures included.
    pub candidates: Vec<Candidate>,
    /// The rule `best` was chosen by.
    pub selection: Selection,
    /// Index of the selected candidate, if any succeeded.
    pub best: Option<usize>,
}

impl SearchResult {
    /// How many candidates failed to estimate.
    pub fn failed_count(&self) -> usize {
        self.candidates
            .iter()
            .filter(|c| c.estimate.is_err())
            .count()
    }

    /// The selected candidate, if any succeeded.
    pub fn best(&self) -> Option<&Candidate> {
        self.best.map(|i| &self.candidates[i])
    }

    /// The search table as CSV: one row per candidate, failures included.
    pub fn to_csv(&self, validation_names: &[String]) -> crate::error::Result<String> {
        let mut header: Vec<String> = "structure,na,nb,nc,nd,nf,nk,status,estimation_fit_percent"
            .split(',')
            .map(String::from)
            .collect();
        header.extend(
            validation_names
                .iter()
                .map(|v| format!("validation_fit_percent_{v}")),
        );
        header.extend(
            "loss_v,fpe,aic,aicc,bic,n_params,iterations,converged,selected"
                .split(',')
                .map(String::from),
        );
        let encode = |e: csv::Error| crate::error::Error::encode("search table", e);
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&header).map_err(encode)?;
        for (i, c) in self.candidates.iter().enumerate() {
            let o = &c.orders;
            let first = |v: &[usize]| v.first().copied().unwrap_or(0).to_string();
            let mut row = vec![
                c.structure.label().to_string(),
                o.na.to_string(),
                first(&o.nb),
                o.nc.to_string(),
                o.nd.to_string(),
                first(&o.nf),
                first(&o.nk),
            ];
            match &c.estimate {
                Ok(e) => {
                    let k = e.criteria();
                    row.push("ok".into());
                    row.push(c.estimation_fit.to_string());
                    row.extend(c.validation_fits.iter().map(f64::to_string));
                    row.extend([k.v, k.fpe, k.aic, k.aicc, k.bic].map(|x| x.to_string()));
                    row.push(e.n_params.to_string());
                    row.push(e.method.iterations.to_string());
                    row.push(e.method.converged.to_string());
                }
                Err(why) => {
                    // The error text is quoted by the writer, commas and newlines included.
                    row.push(format!("failed: {why}"));
                    row.resize(header.len() - 1, String::new());
                }
            }
            row.push(if self.best == Some(i) { "yes" } else { "no" }.into());
            w.write_record(&row).map_err(encode)?;
        }
        let bytes = w
            .into_inner()
            .map_err(|e| crate::error::Error::encode("search table", e.into_error()))?;
        String::from_utf8(bytes).map_err(|e| crate::error::Error::encode("search table", e))
    }
}

fn orders_of(structure: Structure, space: &SearchSpace, m: usize) -> Vec<Orders> {
    let pick = |used: bool, r: &RangeInclusive<usize>| {
        if used {
            r.clone().collect::<Vec<_>>()
        } else {
            vec![0]
        }
    };
    let mut out = Vec::new();
    for &na in &pick(structure.uses_a(), &space.na) {
        for nb in space.nb.clone() {
            for &nc in &pick(structure.uses_c(), &space.nc) {
                for &nd in &pick(structure.uses_d(), &space.nd) {
                    for &nf in &pick(structure.uses_f(), &space.nf) {
                        for nk in space.nk.clone() {
                            out.push(Orders {
                                na,
                                nb: vec![nb; m],
                                nc,
                                nd,
                                nf: vec![nf; m],
                                nk: vec![nk; m],
                            });
                        }
                    }
                }
            }
        }
    }
    out
}

/// The estimator of a structure: least squares for ARX/FIR, the prediction-error method else.
pub fn estimator_for(structure: Structure) -> Box<dyn Estimator + Sync> {
    match structure {
        Structure::Arx => Box::new(Arx::default()),
        Structure::Fir => Box::new(Fir::default()),
        other => Box::new(Pem::new(other)),
    }
}

type Fitted = (Structure, Orders, std::result::Result<Estimate, String>);

/// Fit candidates one by one, in parallel; a failure is kept with its reason.
fn fit_each(
    structure: Structure,
    orders: Vec<Orders>,
    data: &IdData,
    progress: &(dyn Fn() + Sync),
) -> Vec<Fitted> {
    let est = estimator_for(structure);
    orders
        .into_par_iter()
        .map(|o| {
            let r = est.estimate(data, &o).map_err(|e| e.report());
            progress();
            (structure, o, r)
        })
        .collect()
}

/// Every candidate of `space` fitted on `estimation`, in search order.
fn fit_all(space: &SearchSpace, estimation: &IdData, progress: &(dyn Fn() + Sync)) -> Vec<Fitted> {
    let m = estimation.n_inputs();
    let mut fitted: Vec<Fitted> = Vec::new();
    for &structure in &space.structures {
        if structure == Structure::Arx {
            // One QR per delay serves every (na, nb); a grid the data cannot carry whole (its
            // largest candidate has too few rows) falls back to one fit per candidate, so
            // only the candidates that really fail are lost.
            for nk in space.nk.clone() {
                let grid = ArxGrid::new(space.na.clone(), space.nb.clone(), &vec![nk; m]);
                match grid.run(estimation) {
                    Ok(result) => {
                        for e in result.candidates {
                            progress();
                            fitted.push((structure, e.orders.clone(), Ok(e)));
                        }
                        for (o, why) in result.failed {
                            progress();
                            fitted.push((structure, o, Err(why)));
                        }
                    }
                    Err(_) => {
                        fitted.extend(fit_each(structure, grid.candidates(), estimation, progress))
                    }
                }
            }
        } else {
            fitted.extend(fit_each(
                structure,
                orders_of(structure, space, m),
                estimation,
                progress,
            ));
        }
    }
    fitted
}

/// The fitted candidates scored on the estimation data and every validation set.
fn score_all(
    fitted: Vec<Fitted>,
    estimation: &IdData,
    validation: &[IdData],
    horizon: Horizon,
) -> Vec<Candidate> {
    let n_val = validation.len();
    fitted
        .into_par_iter()
        .map(|(structure, orders, estimate)| match estimate {
            Err(why) => Candidate::failed(structure, orders, why, n_val),
            Ok(e) => {
                let fit = |d: &IdData| score(&e.model, d, horizon).map(|s| s.fit_percent);
                match (
                    fit(estimation),
                    validation.iter().map(fit).collect::<Result<Vec<f64>>>(),
                ) {
                    (Ok(estimation_fit), Ok(validation_fits)) => Candidate {
                        structure,
                        orders,
                        estimate: Ok(e),
                        estimation_fit,
                        validation_fits,
                    },
                    (Err(err), _) | (_, Err(err)) => Candidate::failed(
                        structure,
                        orders,
                        format!("scoring failed: {err}"),
                        n_val,
                    ),
                }
            }
        })
        .collect()
}

/// Run the search. `progress` is called once per candidate (from worker threads).
pub fn search(
    space: &SearchSpace,
    estimation: &IdData,
    validation: &[IdData],
    selection: Selection,
    horizon: Horizon,
    progress: &(dyn Fn() + Sync),
) -> Result<SearchResult> {
    let fitted = fit_all(space, estimation, progress);
    let candidates = score_all(fitted, estimation, validation, horizon);
    let best = (0..candidates.len())
        .filter(|&i| candidates[i].key(selection).is_finite())
        .min_by(|&a, &b| {
            candidates[a]
                .key(selection)
                .total_cmp(&candidates[b].key(selection))
        });
    Ok(SearchResult {
        candidates,
        selection,
        best,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counted_candidates_equal_the_enumerated_ones_and_absurd_ranges_saturate() {
        let space = SearchSpace {
            structures: vec![
                Structure::Arx,
                Structure::Armax,
                Structure::Bj,
                Structure::Fir,
            ],
            na: 1..=3,
            nb: 2..=4,
            nc: 0..=1,
            nd: 1..=2,
            nf: 1..=3,
            nk: 0..=2,
        };
        for m in [1, 2] {
            let enumerated: usize = space
                .structures
                .iter()
                .map(|&s| orders_of(s, &space, m).len())
                .sum();
            assert_eq!(space.candidate_count(m), enumerated);
        }
        let absurd = SearchSpace {
            structures: vec![Structure::Bj],
            na: 1..=1,
            nb: 0..=usize::MAX - 1,
            nc: 0..=usize::MAX - 1,
            nd: 1..=1,
            nf: 1..=1,
            nk: 1..=1,
        };
        assert_eq!(absurd.candidate_count(3), usize::MAX);
    }

    #[test]
    fn a_failed_row_keeps_an_error_text_with_commas_quotes_and_newlines() {
        let why = "orders too large: 40 parameters, 12 samples,\nuse \"na\" <= 2".to_string();
        let result = SearchResult {
            candidates: vec![Candidate::failed(
                Structure::Arx,
                Orders::arx(9, &[9], &[1]),
                why.clone(),
                2,
            )],
            selection: Selection::ValidationFit,
            best: None,
        };
        let names = ["v1".to_string(), "v2 [rad]".to_string()];
        let text = result.to_csv(&names).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        let header = r.headers().unwrap().clone();
        assert_eq!(header.len(), 20);
        assert_eq!(&header[10], "validation_fit_percent_v2 [rad]");
        let rows: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].len(), header.len());
        assert_eq!(&rows[0][7], format!("failed: {why}"));
        assert_eq!((&rows[0][1], &rows[0][19]), ("9", "no"));
    }
}
