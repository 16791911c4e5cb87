//! `HwModel`: `w_i = f_i(u_i)`, `x = sum_i B_i/F_i w_i`, `y = g(x)`. The linear block is in
//! output-error form with MATLAB `idpoly` conventions (B_i holds its nk_i leading delay
//! zeros, F_i monic), so an OE estimate plugs in unchanged; ARX models enter with F_i = A.

use nalgebra::Complex;
use serde::{Deserialize, Serialize};

use super::nonlinearity::Nonlinearity;
use crate::csv_table::{rows_to_csv, Shortest};
use crate::error::{Error, Result};
use crate::ident::model::PolyModel;
use crate::linsys::{analysis, BfFilter};

/// A Hammerstein-Wiener model. Fields are public (it is also the JSON form);
/// [`HwModel::check`] validates, and every constructor and `from_json` call it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HwModel {
    /// One static nonlinearity per input.
    pub input_nl: Vec<Nonlinearity>,
    /// Numerators `B_i` with `nk_i` leading zeros.
    pub b: Vec<Vec<f64>>,
    /// Monic denominators `F_i`.
    pub f: Vec<Vec<f64>>,
    /// Input delay nk_i in samples per input.
    pub nk: Vec<usize>,
    /// The output nonlinearity g.
    pub output_nl: Nonlinearity,
    /// Sample time [s].
    pub sample_time_secs: f64,
    /// Channel name per input.
    pub input_names: Vec<String>,
    /// Name of the output channel.
    pub output_name: String,
}

/// The intermediate signals of one free run, kept for the estimator's sensitivities.
pub(crate) struct Trace {
    /// `w_i = f_i(u_i)`.
    pub w: Vec<Vec<f64>>,
    /// `v_i = B_i/F_i w_i`.
    pub v: Vec<Vec<f64>>,
    /// `x = sum_i v_i`.
    pub x: Vec<f64>,
    pub y: Vec<f64>,
}

impl HwModel {
    /// The linear model `lin` (OE: B/F; ARX/FIR: B/A) with identity nonlinearities, i.e. the
    /// same simulation as `lin`. Refuses structures with both A != 1 and F != 1.
    pub fn from_linear(lin: &PolyModel) -> Result<Self> {
        let a = lin.a();
        let uses_f = lin.f().iter().any(|f| f.len() > 1);
        if a.len() > 1 && uses_f {
            return Err(Error::ident(
                lin.label(),
                "a Hammerstein-Wiener linear block is B/F or B/A; this model has both A and F; estimate an OE or ARX model first",
            ));
        }
        let f = if a.len() > 1 {
            vec![a.to_vec(); lin.n_inputs()]
        } else {
            lin.f().to_vec()
        };
        let m = Self {
            input_nl: vec![Nonlinearity::Identity; lin.n_inputs()],
            b: lin.b().to_vec(),
            f,
            nk: lin.nk().to_vec(),
            output_nl: Nonlinearity::Identity,
            sample_time_secs: lin.sample_time_secs(),
            input_names: lin.input_names().to_vec(),
            output_name: lin.output_name().to_string(),
        };
        m.check()?;
        Ok(m)
    }

    /// Same model with other nonlinearities (checked).
    pub fn with_nonlinearities(
        mut self,
        input_nl: Vec<Nonlinearity>,
        output_nl: Nonlinearity,
    ) -> Result<Self> {
        self.input_nl = input_nl;
        self.output_nl = output_nl;
        self.check()?;
        Ok(self)
    }

    /// Number of inputs.
    pub fn n_inputs(&self) -> usize {
        self.b.len()
    }

    /// E.g. `HW nb=[2] nf=[2] nk=[1] in=[saturation] out=dead_zone`.
    pub fn label(&self) -> String {
        let nb: Vec<usize> = self
            .b
            .iter()
            .zip(&self.nk)
            .map(|(b, k)| b.len().saturating_sub(*k))
            .collect();
        let nf: Vec<usize> = self.f.iter().map(|f| f.len().saturating_sub(1)).collect();
        let name = |n: &Nonlinearity| match n {
            Nonlinearity::Identity => "identity",
            Nonlinearity::Saturation { .. } => "saturation",
            Nonlinearity::DeadZone { .. } => "dead_zone",
            Nonlinearity::PiecewiseLinear { .. } => "piecewise_linear",
            Nonlinearity::Polynomial { .. } => "polynomial",
            Nonlinearity::Network(_) => "network",
        };
        let ins: Vec<&str> = self.input_nl.iter().map(name).collect();
        format!(
            "HW nb={nb:?} nf={nf:?} nk={:?} in=[{}] out={}",
            self.nk,
            ins.join(", "),
            name(&self.output_nl)
        )
    }

    /// Shapes, monic F_i, delay zeros, finite values, valid nonlinearities.
    pub fn check(&self) -> Result<()> {
        let fail = |m: String| Err(Error::ident(self.label(), m));
        let m = self.b.len();
        if self.f.len() != m
            || self.nk.len() != m
            || self.input_nl.len() != m
            || self.input_names.len() != m
        {
            return fail(format!(
                "B has {m} inputs but F, nk, input nonlinearities and names have {}, {}, {} and {}; give one per input",
                self.f.len(),
                self.nk.len(),
                self.input_nl.len(),
                self.input_names.len()
            ));
        }
        if !(self.sample_time_secs.is_finite() && self.sample_time_secs > 0.0) {
            return fail(format!(
                "sample time must be positive, got {}",
                self.sample_time_secs
            ));
        }
        for i in 0..m {
            let (b, f, nk) = (&self.b[i], &self.f[i], self.nk[i]);
            if f.first() != Some(&1.0) {
                return fail(format!("F{} must be monic, got {f:?}", i + 1));
            }
            if b.len() <= nk || b[..nk].iter().any(|x| *x != 0.0) {
                return fail(format!(
                    "B{} must hold nk = {nk} leading zeros and at least one coefficient, got {b:?}",
                    i + 1
                ));
            }
            if b.iter().chain(f).any(|x| !x.is_finite()) {
                return fail(format!("B{0} and F{0} must be finite", i + 1));
            }
            if let Err(e) = self.input_nl[i].check() {
                return fail(format!("input nonlinearity {}: {e}", i + 1));
            }
        }
        if let Err(e) = self.output_nl.check() {
            return fail(format!("output nonlinearity: {e}"));
        }
        Ok(())
    }

    /// Free-run simulation from zero initial conditions.
    pub fn simulate(&self, u: &[Vec<f64>]) -> Result<Vec<f64>> {
        Ok(self.trace(u)?.y)
    }

    pub(crate) fn trace(&self, u: &[Vec<f64>]) -> Result<Trace> {
        if u.len() != self.n_inputs() {
            return Err(Error::ident(
                self.label(),
                format!(
                    "the model has {} inputs, got {} signals",
                    self.n_inputs(),
                    u.len()
                ),
            ));
        }
        let n = u.first().map_or(0, Vec::len);
        if u.iter().any(|s| s.len() != n) {
            return Err(Error::ident(
                self.label(),
                "input signals differ in length; give equally long inputs",
            ));
        }
        let w: Vec<Vec<f64>> = u
            .iter()
            .zip(&self.input_nl)
            .map(|(s, nl)| s.iter().map(|x| nl.eval(*x)).collect())
            .collect();
        let v: Vec<Vec<f64>> = w
            .iter()
            .enumerate()
            .map(|(i, wi)| BfFilter::filter(&self.b[i], &self.f[i], wi))
            .collect();
        let mut x = vec![0.0; n];
        for vi in &v {
            x.iter_mut().zip(vi).for_each(|(a, b)| *a += b);
        }
        let y = x.iter().map(|x| self.output_nl.eval(*x)).collect();
        Ok(Trace { w, v, x, y })
    }

    /// Poles per input: roots (in z) of each `F_i`. The nonlinearities do not move them, so
    /// they say whether the linear block is stable (all inside the unit circle).
    pub fn poles(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        analysis::poles(&self.f).map_err(|e| Error::ident(self.label(), e.message()))
    }

    /// Zeros per input: roots of `B_i` without its `nk_i` delay zeros (as
    /// [`PolyModel::zeros`]); none for an all-zero numerator.
    pub fn zeros(&self) -> Result<Vec<Vec<Complex<f64>>>> {
        analysis::zeros(&self.b, &self.nk).map_err(|e| Error::ident(self.label(), e.message()))
    }

    /// Static gain `B_i(1) / F_i(1)` of the linear block from `w_i` to `x` (the
    /// nonlinearities excluded: their local slopes depend on the operating point); infinite
    /// for an integrator, `None` for an input index out of range.
    pub fn dc_gain(&self, input: usize) -> Option<f64> {
        let b = self.b.get(input)?;
        let f = self.f.get(input)?;
        Some(analysis::dc_gain(b, &[f]))
    }

    /// The ranges the nonlinearities see when `u` drives the model: per input `[min, max]`
    /// of `u_i`, and `[min, max]` of the linear block's output `x` (the input of `g`).
    pub fn excited_ranges(&self, u: &[Vec<f64>]) -> Result<ExcitedRanges> {
        let tr = self.trace(u)?;
        let range = |v: &[f64]| -> Result<(f64, f64)> {
            let r = v
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(*x), b.max(*x))
                });
            if v.iter().all(|x| x.is_finite()) && r.0 <= r.1 {
                Ok(r)
            } else {
                Err(Error::ident(
                    self.label(),
                    "excited ranges need non-empty, finite inputs and a finite simulation",
                ))
            }
        };
        Ok(ExcitedRanges {
            inputs: u.iter().map(|s| range(s)).collect::<Result<_>>()?,
            x: range(&tr.x)?,
        })
    }

    /// Each nonlinearity on `points` evenly spaced values (ends included): `f_i` over
    /// `input_ranges[i]`, `g` over `x_range`. For plots of what was identified; outside the
    /// excited ranges a fitted network extrapolates freely, so give those ranges (see
    /// [`HwModel::excited_ranges`] and [`HwModel::nonlinearity_grid_for`]).
    pub fn nonlinearity_grid(
        &self,
        points: usize,
        input_ranges: &[(f64, f64)],
        x_range: (f64, f64),
    ) -> Result<NonlinearityGrid> {
        let fail = |m: String| Err(Error::ident(self.label(), m));
        if points < 2 {
            return fail(format!(
                "a nonlinearity grid needs at least 2 points, got {points}"
            ));
        }
        if input_ranges.len() != self.n_inputs() {
            return fail(format!(
                "give one range per input ({}), got {}",
                self.n_inputs(),
                input_ranges.len()
            ));
        }
        let ok = |(lo, hi): (f64, f64)| lo.is_finite() && hi.is_finite() && lo <= hi;
        if let Some((i, r)) = input_ranges.iter().enumerate().find(|(_, r)| !ok(**r)) {
            return fail(format!(
                "range of input {} must be finite with lower <= upper, got {r:?}",
                i + 1
            ));
        }
        if !ok(x_range) {
            return fail(format!(
                "range of x must be finite with lower <= upper, got {x_range:?}"
            ));
        }
        let table = |block: String, signal: String, nl: &Nonlinearity, (lo, hi): (f64, f64)| {
            let x: Vec<f64> = (0..points)
                .map(|k| lo + (hi - lo) * k as f64 / (points - 1) as f64)
                .collect();
            let value = x.iter().map(|x| nl.eval(*x)).collect();
            GridTable {
                block,
                signal,
                x,
                value,
            }
        };
        let mut tables: Vec<GridTable> = (0..self.n_inputs())
            .map(|i| {
                table(
                    format!("f{}", i + 1),
                    self.input_names[i].clone(),
                    &self.input_nl[i],
                    input_ranges[i],
                )
            })
            .collect();
        tables.push(table("g".into(), "x".into(), &self.output_nl, x_range));
        Ok(NonlinearityGrid {
            model: self.label(),
            output_name: self.output_name.clone(),
            tables,
        })
    }

    /// [`HwModel::nonlinearity_grid`] over the ranges `u` excites.
    pub fn nonlinearity_grid_for(&self, points: usize, u: &[Vec<f64>]) -> Result<NonlinearityGrid> {
        let r = self.excited_ranges(u)?;
        self.nonlinearity_grid(points, &r.inputs, r.x)
    }

    /// JSON text of the model.
    pub fn to_json(&self) -> Result<String> {
        serde_json::to_string_pretty(self).map_err(|e| Error::Encode {
            path: format!("{}.json", self.output_name).into(),
            message: format!("encoding {}", self.label()),
            source: Some(e.into()),
        })
    }

    /// A model from JSON text (checked).
    pub fn from_json(text: &str) -> Result<Self> {
        let m: Self = serde_json::from_str(text).map_err(|e| Error::Encode {
            path: "Hammerstein-Wiener model".into(),
            message: "not a valid model JSON".into(),
            source: Some(e.into()),
        })?;
        m.check()?;
        Ok(m)
    }
}

/// What [`HwModel::excited_ranges`] measured.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExcitedRanges {
    /// `(min, max)` of each input.
    pub inputs: Vec<(f64, f64)>,
    /// `(min, max)` of the linear block's output.
    pub x: (f64, f64),
}

/// One nonlinearity sampled on a grid: `value[k] = nl(x[k])`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridTable {
    /// `f1`, `f2`, ... for the input nonlinearities, `g` for the output one.
    pub block: String,
    /// The signal the block reads: the input's name, or `x` for `g`.
    pub signal: String,
    /// Grid points (the block's input).
    pub x: Vec<f64>,
    /// The nonlinearity at each grid point.
    pub value: Vec<f64>,
}

/// The nonlinearities of one model on grids, one table per block (inputs first, then `g`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NonlinearityGrid {
    /// The model's label.
    pub model: String,
    /// Name of the output channel.
    pub output_name: String,
    /// One table per block: f1, f2, .., then g.
    pub tables: Vec<GridTable>,
}

impl NonlinearityGrid {
    /// Long-format CSV `block,signal,x,value`, one row per grid point, tables in order;
    /// long format because the tables have their own x values (and may differ in length
    /// once edited). Numbers in shortest round-trip form.
    pub fn to_csv(&self) -> Result<String> {
        /// One grid point; the header is these field names.
        #[derive(Serialize)]
        struct Point<'a> {
            block: &'a str,
            signal: &'a str,
            x: Shortest,
            value: Shortest,
        }
        let path = format!("{}_nonlinearities.csv", self.output_name);
        let rows: Vec<Point> = self
            .tables
            .iter()
            .flat_map(|t| {
                t.x.iter().zip(&t.value).map(|(&x, &v)| Point {
                    block: &t.block,
                    signal: &t.signal,
                    x: Shortest(x),
                    value: Shortest(v),
                })
            })
            .collect();
        let bytes = rows_to_csv(&path, &rows)?;
        String::from_utf8(bytes).map_err(|e| Error::encode(&path, e))
    }
}
