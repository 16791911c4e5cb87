//! Figures of merit of a model on data, each recording how it was computed: the horizon
//! (free-run simulation or k-step prediction) and the initial-condition handling.
//!
//! Conventions (d = estimated parameters, N = rows used, V = mean squared one-step
//! prediction error over those rows):
//! - fit% = 100 (1 - ||y - yhat|| / ||y - mean(y)||) (MATLAB `compare`);
//! - error% = 100 sqrt(sum (o - p)^2 / sum o^2) (the SCARA study's relative error);
//! - FPE = V (1 + d/N) / (1 - d/N);
//! - AIC = N ln V + 2d. MATLAB's `aic(sys)` ("raw") is `N ln V + 2d + N (ln 2 pi + 1)`; the
//!   difference is a constant for fixed N, so rankings agree. [`Criteria::aic_matlab`] gives
//!   MATLAB's number;
//! - AICc = AIC + 2d(d+1)/(N-d-1) (infinite when N <= d + 1);
//! - BIC (MDL) = N ln V + d ln N.

use serde::{Deserialize, Serialize};

use super::data::IdData;
use super::model::{Initial, PolyModel};
use crate::error::{Error, Result};

/// What `yhat` is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Horizon {
    /// Free run from the inputs only (noise-free part of the model).
    Simulation,
    /// k-step-ahead prediction from measured outputs up to t-k and inputs.
    Prediction(usize),
}

/// How the samples before the first one are treated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialHandling {
    /// All signals zero before the record; every sample is scored.
    Zero,
    /// The first samples (the model's lag) serve as initial state ("past data") and are
    /// not scored.
    PastData,
}

/// Information criteria from a loss V over N rows with d parameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// N: rows the loss was computed over.
    pub n: usize,
    /// d: estimated parameters.
    pub d: usize,
    /// Loss V: mean squared one-step prediction error over the N rows [output unit^2].
    pub v: f64,
    /// Akaike's final prediction error `V (1 + d/N) / (1 - d/N)`; infinite when N <= d.
    pub fpe: f64,
    /// `N ln V + 2d` (see the module notes for MATLAB's constant).
    pub aic: f64,
    /// Corrected AIC `AIC + 2d(d+1)/(N-d-1)`; infinite when N <= d + 1.
    pub aicc: f64,
    /// BIC = MDL = `N ln V + d ln N`.
    pub bic: f64,
}

/// Akaike's final prediction error `V (1 + d/N) / (1 - d/N)` of loss `v` over `n` rows with
/// `d` parameters; infinite when `n <= d`.
pub fn fpe(v: f64, n: usize, d: usize) -> f64 {
    if n > d {
        let ratio = d as f64 / n as f64;
        v * (1.0 + ratio) / (1.0 - ratio)
    } else {
        f64::INFINITY
    }
}

impl Criteria {
    /// All criteria from loss `v` over `n` rows with `d` parameters (formulas in the module
    /// notes).
    pub fn from_loss(v: f64, n: usize, d: usize) -> Self {
        let (nf, df) = (n as f64, d as f64);
        let fpe = fpe(v, n, d);
        let aic = nf * v.ln() + 2.0 * df;
        let aicc = if n > d + 1 {
            aic + 2.0 * df * (df + 1.0) / (nf - df - 1.0)
        } else {
            f64::INFINITY
        };
        let bic = nf * v.ln() + df * nf.ln();
        Self {
            n,
            d,
            v,
            fpe,
            aic,
            aicc,
            bic,
        }
    }

    /// MATLAB's `aic(sys)`: `N ln V + 2d + N (ln 2 pi + 1)`.
    pub fn aic_matlab(&self) -> f64 {
        self.aic + self.n as f64 * ((2.0 * std::f64::consts::PI).ln() + 1.0)
    }
}

/// Which criterion ranks candidates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Criterion {
    /// Loss V (favours the largest model; use only with validation data).
    Loss,
    /// Akaike's final prediction error.
    Fpe,
    /// Akaike's information criterion `N ln V + 2d`.
    Aic,
    /// AIC corrected for small N.
    Aicc,
    /// Bayesian information criterion (MDL) `N ln V + d ln N`.
    Bic,
}

impl Criteria {
    /// Value of criterion `c`; lower is better for all of them.
    pub fn get(&self, c: Criterion) -> f64 {
        match c {
            Criterion::Loss => self.v,
            Criterion::Fpe => self.fpe,
            Criterion::Aic => self.aic,
            Criterion::Aicc => self.aicc,
            Criterion::Bic => self.bic,
        }
    }
}

/// Scores of a model on one dataset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    /// Whether `yhat` was a free-run simulation or a k-step prediction.
    pub horizon: Horizon,
    /// How samples before the record were treated.
    pub initial: InitialHandling,
    /// First scored sample (0-based) for fit%, error% and RMSE, and how many were scored.
    pub first_row: usize,
    /// Number of scored samples.
    pub n_rows: usize,
    /// MATLAB `compare` fit `100 (1 - ||y - yhat|| / ||y - mean(y)||)` [%]; 100 is perfect.
    pub fit_percent: f64,
    /// Relative error `100 sqrt(sum (y - yhat)^2 / sum y^2)` [%]; 0 is perfect.
    pub error_percent: f64,
    /// Root-mean-square error of `yhat` [output unit].
    pub rmse: f64,
    /// V, FPE, AIC, AICc, BIC from one-step prediction errors (whatever the horizon), over
    /// the rows the initial handling leaves.
    pub criteria: Criteria,
}

/// `100 (1 - ||y - yhat|| / ||y - mean(y)||)`.
pub fn fit_percent(y: &[f64], yhat: &[f64]) -> f64 {
    let mean = crate::linsys::mean(y);
    let num: f64 = y
        .iter()
        .zip(yhat)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt();
    let den: f64 = y.iter().map(|a| (a - mean).powi(2)).sum::<f64>().sqrt();
    100.0 * (1.0 - num / den)
}

/// `100 sqrt(sum (o - p)^2 / sum o^2)`.
pub fn error_percent(o: &[f64], p: &[f64]) -> f64 {
    let num: f64 = o.iter().zip(p).map(|(a, b)| (a - b).powi(2)).sum();
    let den: f64 = o.iter().map(|a| a * a).sum();
    100.0 * (num / den).sqrt()
}

/// `sqrt(mean (o - p)^2)`.
pub fn rmse(o: &[f64], p: &[f64]) -> f64 {
    let num: f64 = o.iter().zip(p).map(|(a, b)| (a - b).powi(2)).sum();
    (num / o.len().max(1) as f64).sqrt()
}

/// Scores with zero initial conditions.
pub fn score(model: &PolyModel, data: &IdData, horizon: Horizon) -> Result<Scores> {
    score_with(model, data, horizon, InitialHandling::Zero)
}

/// Scores with the chosen initial-condition handling. With `PastData` and one-step
/// prediction of an ARX model on its estimation data, `criteria.v` is the estimation loss.
pub fn score_with(
    model: &PolyModel,
    data: &IdData,
    horizon: Horizon,
    initial: InitialHandling,
) -> Result<Scores> {
    let y = &data.output;
    let yhat = match horizon {
        Horizon::Simulation => model.simulate(
            &data.inputs,
            match initial {
                InitialHandling::Zero => Initial::Zero,
                InitialHandling::PastData => Initial::PastData(y),
            },
        )?,
        Horizon::Prediction(k) => model.predict(y, &data.inputs, k)?,
    };
    let first = match (initial, horizon) {
        (InitialHandling::Zero, _) => 0,
        (InitialHandling::PastData, Horizon::Simulation) => model.simulation_lag(),
        (InitialHandling::PastData, Horizon::Prediction(k)) => model.prediction_lag(k),
    };
    let first1 = match initial {
        InitialHandling::Zero => 0,
        InitialHandling::PastData => model.prediction_lag(1),
    };
    let n = y.len();
    if first >= n || first1 >= n {
        return Err(Error::ident(
            model.label(),
            format!("{n} samples leave nothing to score after the first {} used as initial state; give more data", first.max(first1)),
        ));
    }
    let one_step = match horizon {
        Horizon::Prediction(1) => yhat.clone(),
        _ => model.predict(y, &data.inputs, 1)?,
    };
    let n1 = n - first1;
    let v = y[first1..]
        .iter()
        .zip(&one_step[first1..])
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / n1 as f64;
    let (o, p) = (&y[first..], &yhat[first..]);
    Ok(Scores {
        horizon,
        initial,
        first_row: first,
        n_rows: n - first,
        fit_percent: fit_percent(o, p),
        error_percent: error_percent(o, p),
        rmse: rmse(o, p),
        criteria: Criteria::from_loss(v, n1, model.n_params()),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ident::arx::{tests::dryer, Arx};
    use crate::ident::estimate::Estimator;
    use crate::ident::structure::Orders;

    #[test]
    fn fit_of_perfect_prediction_is_100_and_of_the_mean_is_0() {
        let y = [1.0, 3.0, 2.0, 6.0];
        assert!((fit_percent(&y, &y) - 100.0).abs() < 1e-12);
        assert!(fit_percent(&y, &[3.0; 4]).abs() < 1e-12);
        assert_eq!(rmse(&y, &y), 0.0);
    }

    #[test]
    fn error_percent_and_rmse_formulas() {
        let o = [3.0, 4.0];
        let p = [3.0, 3.0];
        // sqrt(1 / 25) = 0.2.
        assert!((error_percent(&o, &p) - 20.0).abs() < 1e-12);
        assert!((rmse(&o, &p) - 0.5f64.sqrt()).abs() < 1e-12);
    }

    #[test]
    fn criteria_on_a_hand_example() {
        let c = Criteria::from_loss(0.5, 100, 4);
        assert!((c.fpe - 0.5 * 1.04 / 0.96).abs() < 1e-15);
        assert!((c.aic - (100.0 * 0.5f64.ln() + 8.0)).abs() < 1e-12);
        assert!((c.aicc - (c.aic + 2.0 * 4.0 * 5.0 / 95.0)).abs() < 1e-12);
        assert!((c.bic - (100.0 * 0.5f64.ln() + 4.0 * 100f64.ln())).abs() < 1e-12);
        let raw = 100.0 * 0.5f64.ln() + 8.0 + 100.0 * ((2.0 * std::f64::consts::PI).ln() + 1.0);
        assert!((c.aic_matlab() - raw).abs() < 1e-10);
        assert!(Criteria::from_loss(0.5, 5, 4).aicc.is_infinite());
    }

    #[test]
    fn one_step_past_data_score_reproduces_the_estimation_loss() {
        let data = dryer();
        let ze = data.range(0..300).remove_means();
        let e = Arx::default()
            .estimate(&ze, &Orders::arx(2, &[2], &[3]))
            .unwrap();
        let s = score_with(
            &e.model,
            &ze,
            Horizon::Prediction(1),
            InitialHandling::PastData,
        )
        .unwrap();
        assert_eq!(s.first_row, 4);
        assert!((s.criteria.v - e.loss_v).abs() < 1e-15 && (s.criteria.fpe - e.fpe).abs() < 1e-15);
        let sim = score(&e.model, &ze, Horizon::Simulation).unwrap();
        assert_eq!(
            (sim.horizon, sim.initial, sim.first_row),
            (Horizon::Simulation, InitialHandling::Zero, 0)
        );
        // The dryer is well modelled by ARX 2 2 3: high simulation fit, higher prediction fit.
        assert!(
            sim.fit_percent > 80.0 && s.fit_percent > sim.fit_percent,
            "{} {}",
            sim.fit_percent,
            s.fit_percent
        );
        let k5 = score(&e.model, &ze, Horizon::Prediction(5)).unwrap();
        assert!(k5.fit_percent < s.fit_percent && k5.fit_percent > sim.fit_percent - 1.0);
    }
}
