//! Order-recursive ARX search: every candidate `(na, nb_1.., nb_m)` of a grid with fixed
//! `nk` from ONE QR factorisation.
//!
//! How: build the largest regressor once, with columns ordered by lag,
//! `[-y(t-1), u_1(t-nk_1), .., u_m(t-nk_m), -y(t-2), u_1(t-nk_1-1), ..]`, and append `y(t)`:
//! `M = [Phi_max y] = Q R` over the rows where the largest candidate's regressors exist.
//! A candidate uses a column subset S of `Phi_max`, so `[Phi_S y] = Q [R_S r_y]`, and since Q
//! has orthonormal columns, `||y - Phi_S theta|| = ||r_y - R_S theta||`: its least-squares
//! problem shrinks to the (p+1)-row matrix `[R_S r_y]`, solved by a small QR. With the lag
//! ordering, candidates with `na = nb_i` use a leading column set (R_S is then already
//! triangular); the others select columns, in the candidate's own `a.., b_1.., b_2..` order.
//!
//! A fresh fit of a smaller candidate can start earlier (its regressors exist sooner). With
//! `RowPolicy::PerCandidate` those few early rows (fewer than the largest lag) are stacked
//! under `[R_S r_y]` before the small QR, which gives exactly the fresh fit. With
//! `RowPolicy::Common` every candidate uses the largest candidate's rows, so losses are
//! compared on the same data (MATLAB `arxstruc` style).
//!
//! Cost: one `N x (p+1)` QR plus, per candidate, a `(p+1+lag) x d` QR, instead of an
//! `N x d` QR per candidate.

use std::ops::RangeInclusive;

use nalgebra::{DMatrix, DVector, QR};

use super::arx::{self, check_data};
use super::data::IdData;
use super::estimate::Estimate;
use super::lsq;
use super::scores::Criterion;
use super::structure::{Orders, Structure};
use crate::error::{Error, Result};
use crate::linsys::regressor::{self, Column};

/// The searched `nb` values.
#[derive(Clone, Debug, PartialEq)]
pub enum NbSearch {
    /// The same `nb` for every input.
    Common(RangeInclusive<usize>),
    /// An independent range per input (all combinations).
    PerInput(Vec<RangeInclusive<usize>>),
}

/// Which rows each candidate is fitted on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RowPolicy {
    /// Every row where the candidate's own regressors exist: equals a fresh `Arx` fit.
    #[default]
    PerCandidate,
    /// The rows of the largest candidate for all: comparable losses on identical data.
    Common,
}

/// An ARX order search with fixed delays.
#[derive(Clone, Debug, PartialEq)]
pub struct ArxGrid {
    /// Searched `na` values (free A coefficients after the leading 1).
    pub na: RangeInclusive<usize>,
    /// Searched `nb` values per input.
    pub nb: NbSearch,
    /// Fixed input delays `nk` in samples, one per input.
    pub nk: Vec<usize>,
    /// Which rows each candidate is fitted on.
    pub rows: RowPolicy,
}

/// Every candidate's estimate (in enumeration order: na outermost, then nb of input 1, ..),
/// and candidates whose regressors were rank deficient.
#[derive(Clone, Debug)]
pub struct GridResult {
    /// Estimates of the candidates that could be fitted, in enumeration order.
    pub candidates: Vec<Estimate>,
    /// Rank-deficient candidates with the error message explaining why.
    pub failed: Vec<(Orders, String)>,
    /// Orders of the largest candidate, whose regressor was factorised.
    pub largest: Orders,
    /// Rows factorised and row policy used, for reports.
    pub notes: Vec<String>,
}

impl GridResult {
    /// The candidate minimising a criterion (`Loss`, `Fpe`, `Aic`, `Aicc`, `Bic`).
    pub fn best_by(&self, c: Criterion) -> Option<&Estimate> {
        self.candidates
            .iter()
            .min_by(|a, b| a.criteria().get(c).total_cmp(&b.criteria().get(c)))
    }

    /// The estimate of given orders, if searched.
    pub fn get(&self, orders: &Orders) -> Option<&Estimate> {
        self.candidates.iter().find(|e| &e.orders == orders)
    }
}

impl ArxGrid {
    /// Grid with the same `nb` for all inputs, each candidate on its own rows.
    pub fn new(na: RangeInclusive<usize>, nb: RangeInclusive<usize>, nk: &[usize]) -> Self {
        Self {
            na,
            nb: NbSearch::Common(nb),
            nk: nk.to_vec(),
            rows: RowPolicy::PerCandidate,
        }
    }

    fn nb_ranges(&self) -> Vec<RangeInclusive<usize>> {
        match &self.nb {
            NbSearch::Common(r) => vec![r.clone(); self.nk.len()],
            NbSearch::PerInput(v) => v.clone(),
        }
    }

    /// All candidate orders, na outermost.
    pub fn candidates(&self) -> Vec<Orders> {
        let mut nbs: Vec<Vec<usize>> = match &self.nb {
            NbSearch::Common(r) => r.clone().map(|nb| vec![nb; self.nk.len()]).collect(),
            NbSearch::PerInput(ranges) => {
                let mut acc: Vec<Vec<usize>> = vec![Vec::new()];
                for r in ranges {
                    acc = acc
                        .into_iter()
                        .flat_map(|p| {
                            r.clone().map(move |x| {
                                let mut q = p.clone();
                                q.push(x);
                                q
                            })
                        })
                        .collect();
                }
                acc
            }
        };
        nbs.retain(|nb| nb.len() == self.nk.len());
        self.na
            .clone()
            .flat_map(|na| nbs.iter().map(move |nb| Orders::arx(na, nb, &self.nk)))
            .filter(|o| o.n_params() > 0)
            .collect()
    }

    /// Fits every candidate from one QR of the largest regressor (see the module notes).
    pub fn run(&self, data: &IdData) -> Result<GridResult> {
        let ranges = self.nb_ranges();
        let big_nb: Vec<usize> = ranges.iter().map(|r| *r.end()).collect();
        let largest = Orders::arx(*self.na.end(), &big_nb, &self.nk);
        self.check_ranges(&ranges, &largest)?;
        check_data(Structure::Arx, data, &largest)?;
        let t_full = arx::rows_for(Structure::Arx, data, &largest, None)?;
        let big = LargestR::new(data, &largest, t_full);
        let mut candidates = Vec::new();
        let mut failed = Vec::new();
        let mut row = Vec::new();
        for c in self.candidates() {
            let t0 = match self.rows {
                RowPolicy::PerCandidate => c.max_arx_lag(),
                RowPolicy::Common => t_full,
            };
            let n_rows = data.len() - t0;
            match big.solve(data, &c, t0, &mut row) {
                Ok(sol) => {
                    let note = format!(
                        "from one QR of the {} x {} regressor of {}",
                        data.len() - t_full,
                        big.p + 1,
                        largest.label(Structure::Arx)
                    );
                    candidates.push(arx::finish(
                        Structure::Arx,
                        data,
                        &c,
                        &sol,
                        t0,
                        n_rows,
                        "least squares, QR (order-recursive grid)",
                        vec![note],
                    )?);
                }
                Err(f) => {
                    let msg = arx::rank_error(Structure::Arx, data, &c, f).to_string();
                    failed.push((c, msg));
                }
            }
        }
        Ok(GridResult {
            candidates,
            failed,
            largest,
            notes: vec![
                format!(
                    "one QR of the lag-ordered [Phi y] over rows {t_full}..{}",
                    data.len()
                ),
                match self.rows {
                    RowPolicy::PerCandidate => {
                        "each candidate on its own rows (early rows stacked under R)".into()
                    }
                    RowPolicy::Common => "all candidates on the largest candidate's rows".into(),
                },
            ],
        })
    }

    /// Non-empty na and nb ranges, one nb range per nk entry.
    fn check_ranges(&self, ranges: &[RangeInclusive<usize>], largest: &Orders) -> Result<()> {
        if ranges.len() != self.nk.len()
            || self.na.is_empty()
            || ranges.iter().any(|r| r.is_empty())
        {
            return Err(Error::ident(
                format!("ARX grid up to {}", largest.label(Structure::Arx)),
                format!(
                    "give non-empty na and nb ranges and one nb range per nk entry ({} nk entries)",
                    self.nk.len()
                ),
            ));
        }
        Ok(())
    }
}

/// The R factor of the largest candidate's lag-ordered `[Phi y]` over rows `t_full..`, and
/// where each lag's column sits in it.
struct LargestR {
    /// Upper-triangular R; column `p` is the output's.
    r: DMatrix<f64>,
    /// Regressor columns (the output's column index).
    p: usize,
    /// `col_y[j-1]` is the column of -y(t-j).
    col_y: Vec<usize>,
    /// `col_u[i][j]` is the column of u_i(t-nk_i-j).
    col_u: Vec<Vec<usize>>,
    /// First row of the largest regressor.
    t_full: usize,
}

impl LargestR {
    fn new(data: &IdData, largest: &Orders, t_full: usize) -> Self {
        let (big_na, big_nb) = (largest.na, &largest.nb);
        let lags = big_na.max(big_nb.iter().copied().max().unwrap_or(0));
        let mut col_y = Vec::new();
        let mut col_u: Vec<Vec<usize>> = vec![Vec::new(); big_nb.len()];
        let mut columns = Vec::new();
        for j in 0..lags {
            if j < big_na {
                col_y.push(columns.len());
                columns.push(Column {
                    signal: &data.output,
                    sign: -1.0,
                    lag: j + 1,
                });
            }
            for (i, nb) in big_nb.iter().enumerate() {
                if j < *nb {
                    col_u[i].push(columns.len());
                    columns.push(Column {
                        signal: &data.inputs[i],
                        sign: 1.0,
                        lag: largest.nk[i] + j,
                    });
                }
            }
        }
        let p = columns.len();
        // The output itself is the last column of [Phi y].
        columns.push(Column {
            signal: &data.output,
            sign: 1.0,
            lag: 0,
        });
        let m = regressor::matrix(&columns, t_full, data.len());
        // Only R is needed: [R_S r_y] replaces [Phi_S y] for every candidate.
        Self {
            r: QR::new(m).r(),
            p,
            col_y,
            col_u,
            t_full,
        }
    }

    /// Least squares for candidate `c` over rows `t0..`: its columns of R, with the rows
    /// before `t_full` stacked under them. `row` is scratch space.
    fn solve(
        &self,
        data: &IdData,
        c: &Orders,
        t0: usize,
        row: &mut Vec<f64>,
    ) -> std::result::Result<lsq::LsSolution, lsq::LsFailure> {
        let own = arx::columns(data, c);
        let cols: Vec<usize> = self.col_y[..c.na]
            .iter()
            .chain(
                c.nb.iter()
                    .enumerate()
                    .flat_map(|(i, nb)| self.col_u[i][..*nb].iter()),
            )
            .copied()
            .collect();
        let rr = self.r.nrows();
        let extra = self.t_full - t0;
        let d = cols.len();
        let mut k = DMatrix::zeros(rr + extra, d);
        let mut ky = DVector::zeros(rr + extra);
        for r in 0..rr {
            for (jj, col) in cols.iter().enumerate() {
                k[(r, jj)] = self.r[(r, *col)];
            }
            ky[r] = self.r[(r, self.p)];
        }
        for e in 0..extra {
            let t = t0 + e;
            regressor::row(&own, t, row);
            for (jj, v) in row.iter().enumerate() {
                k[(rr + e, jj)] = *v;
            }
            ky[rr + e] = data.output[t];
        }
        lsq::solve(k, ky, data.len() - t0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ident::arx::{tests::white, Arx};
    use crate::ident::estimate::Estimator;

    fn random_data(n: usize) -> IdData {
        let u: Vec<(String, Vec<f64>)> = (0..3)
            .map(|i| (format!("u{}", i + 1), white(n, 10 + i as u64)))
            .collect();
        // A coloured output so the regression is not trivial.
        let e = white(n, 99);
        let mut y = vec![0.0; n];
        for t in 2..n {
            y[t] = 1.2 * y[t - 1] - 0.4 * y[t - 2] + 0.5 * u[0].1[t - 1] - 0.3 * u[1].1[t - 2]
                + 0.2 * u[2].1[t - 1]
                + 0.1 * e[t];
        }
        IdData::new("y", y, u, 0.01)
    }

    fn assert_equal_to_fresh(grid: &ArxGrid, data: &IdData, expected: usize) {
        let res = grid.run(data).unwrap();
        assert!(res.failed.is_empty());
        assert_eq!(res.candidates.len(), expected);
        let t_full = res.largest.max_arx_lag();
        for g in &res.candidates {
            let first_row = match grid.rows {
                RowPolicy::PerCandidate => None,
                RowPolicy::Common => Some(t_full),
            };
            let f = Arx { first_row }.estimate(data, &g.orders).unwrap();
            assert_eq!((g.n_rows, g.first_row), (f.n_rows, f.first_row));
            for (a, b) in g.parameters().iter().zip(f.parameters()) {
                assert!((a - b).abs() < 1e-9, "{}: {a} vs {b}", g.label());
            }
            assert!((g.loss_v - f.loss_v).abs() < 1e-9, "{}", g.label());
            let (gs, fs) = (
                g.std_devs.clone().unwrap_or_default(),
                f.std_devs.clone().unwrap_or_default(),
            );
            assert!(gs.iter().zip(&fs).all(|(a, b)| (a - b).abs() < 1e-9));
        }
    }

    #[test]
    fn grid_from_one_qr_equals_fresh_fits() {
        let data = random_data(400);
        let mut grid = ArxGrid::new(1..=5, 1..=5, &[1, 2, 1]);
        assert_equal_to_fresh(&grid, &data, 25);
        grid.rows = RowPolicy::Common;
        assert_equal_to_fresh(&grid, &data, 25);
        let grid = ArxGrid {
            na: 1..=5,
            nb: NbSearch::PerInput(vec![1..=5, 1..=5, 1..=5]),
            nk: vec![1, 2, 1],
            rows: RowPolicy::PerCandidate,
        };
        assert_equal_to_fresh(&grid, &data, 625);
        // The true orders (2, [1 2 1]) are found by BIC.
        let best = grid.run(&data).unwrap();
        let best = best.best_by(Criterion::Bic).map(|e| e.orders.clone());
        assert_eq!(best, Some(Orders::arx(2, &[1, 1, 1], &[1, 2, 1])));
    }

    #[test]
    fn grid_is_much_faster_than_fresh_fits() {
        let data = random_data(3000);
        let grid = ArxGrid {
            na: 1..=5,
            nb: NbSearch::PerInput(vec![1..=5, 1..=5, 1..=5]),
            nk: vec![1, 1, 1],
            rows: RowPolicy::PerCandidate,
        };
        let t = std::time::Instant::now();
        let res = grid.run(&data).unwrap();
        let t_grid = t.elapsed();
        let t = std::time::Instant::now();
        for c in grid.candidates() {
            Arx::default().estimate(&data, &c).unwrap();
        }
        let t_fresh = t.elapsed();
        println!(
            "grid {t_grid:?} vs fresh {t_fresh:?} for {} candidates",
            res.candidates.len()
        );
        assert!(t_grid * 5 < t_fresh, "grid {t_grid:?} vs fresh {t_fresh:?}");
    }

    #[test]
    fn grid_refuses_bad_requests_naming_the_grid() {
        let data = random_data(30);
        let e = ArxGrid::new(1..=5, 1..=5, &[1, 1])
            .run(&data)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            e.contains("ARX") && e.contains("one entry per input"),
            "{e}"
        );
        let e = ArxGrid::new(1..=8, 1..=8, &[1, 1, 1])
            .run(&data.range(0..20))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains("na=8") && e.contains("more than 32"), "{e}");
    }
}
