//! The series each stage produced, defined once: the Rerun recording logs them and the report
//! writer plots them. Built beside the stage summaries (no global state); every vector of
//! samples is on the record's own sample grid, `t = k * sample_time_secs` from 0.

use serde::Serialize;

use crate::ident::resid::Residuals;
use crate::record::frequency_summary::FrfSummary;

/// Everything the identification and control stages of one run produced, in scenario order.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct StudyTraces {
    /// One per `[[identify]]` entry.
    pub identify: Vec<IdentifyTraces>,
    /// One per control run (`<control>-<set>`).
    pub control: Vec<ControlTraces>,
}

/// The series of one `[[identify]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IdentifyTraces {
    /// The entry's name.
    pub name: String,
    /// The output channel modelled.
    pub output: String,
    /// The output's unit symbol.
    pub unit: String,
    /// The inputs, in model order.
    pub inputs: Vec<String>,
    /// Sample time of the records [s].
    pub sample_time_secs: f64,
    /// The selected model's label (absent when every candidate failed).
    pub selected: Option<String>,
    /// The Hammerstein-Wiener model's label, when the entry estimated one.
    pub hw_label: Option<String>,
    /// The selected model on each validation record (empty without a selected model).
    pub validations: Vec<ValidationTrace>,
    /// Every candidate that fitted: the search landscape.
    pub landscape: Vec<LandscapePoint>,
    /// Poles and zeros of the selected model (`model = "linear"`) and of the
    /// Hammerstein-Wiener model (`model = "hw"`), per input.
    pub pole_zero: Vec<PoleZero>,
    /// The Hammerstein-Wiener nonlinearities on their grids (inputs first, then `g`).
    pub hw_curves: Vec<Curve>,
    /// The input-output cross-correlations the delays were read from (absent without
    /// `correlation_window_secs`).
    pub correlation: Vec<CorrelationTrace>,
    /// Residual analyses: the selected model and each structure's best on every validation
    /// record (the selected model first).
    pub residuals: Vec<ResidualTrace>,
    /// Frequency responses for the Bode plot: the data estimates, the truth (simulated
    /// robots) and each structure's best model.
    pub bode: Option<BodeTrace>,
}

/// One model's residual analysis on one validation record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ResidualTrace {
    /// Validation record name.
    pub record: String,
    /// Structure, e.g. `ARX`, `OE`, `HW`.
    pub structure: String,
    /// Model label.
    pub model: String,
    /// Whether this is the entry's selected model.
    pub selected: bool,
    /// The analysis.
    pub residuals: Residuals,
}

/// What a Bode curve is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BodeKind {
    /// `spa` from the estimation record.
    Spa,
    /// `etfe` from the estimation record.
    Etfe,
    /// The true plant's best linear approximation.
    Truth,
    /// A parametric model.
    Model,
}

/// One frequency response of the Bode plot.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodeCurve {
    /// Legend label, e.g. `spa`, `truth`, `ARX na=2 nb=[2] nk=[1]`.
    pub label: String,
    /// What the curve is.
    pub kind: BodeKind,
    /// Gain and phase per input.
    pub frf: FrfSummary,
}

/// The Bode plot of one identification: one gain and one phase panel per input.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BodeTrace {
    /// Input channel names, one panel pair each.
    pub inputs: Vec<String>,
    /// Excited band of the truth measurement [Hz], shaded when present.
    pub band_hz: Option<[f64; 2]>,
    /// Data estimates first, then the truth, then the models.
    pub curves: Vec<BodeCurve>,
}

/// One validation record: what was measured and what the models made of it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ValidationTrace {
    /// The record's name (`<dataset>_val` for the held-out tail of the estimation record).
    pub record: String,
    /// The output as scored (preprocessed and centred as the entry says).
    pub measured: Vec<f64>,
    /// The selected model's free-run simulation from zero initial conditions.
    pub simulated: Vec<f64>,
    /// Fit % of `simulated`.
    pub simulation_fit_percent: f64,
    /// The k-step prediction, when the entry scores on a prediction horizon.
    pub predicted: Option<Prediction>,
    /// The fit % the entry reports (on its scoring horizon).
    pub fit_percent: f64,
    /// The Hammerstein-Wiener model's free-run simulation and its fit %, when estimated.
    pub hw_simulated: Option<Vec<f64>>,
    /// Fit % of `hw_simulated`.
    pub hw_fit_percent: Option<f64>,
}

impl ValidationTrace {
    /// `measured - simulated`, sample by sample.
    pub fn residual(&self) -> Vec<f64> {
        self.measured
            .iter()
            .zip(&self.simulated)
            .map(|(y, s)| y - s)
            .collect()
    }
}

/// A k-step-ahead prediction of a validation record.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Prediction {
    /// k.
    pub steps: usize,
    /// `yhat(t | t - k)`.
    pub values: Vec<f64>,
    /// Fit % of `values`.
    pub fit_percent: f64,
}

/// One candidate of the order search.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LandscapePoint {
    /// e.g. `ARX`.
    pub structure: String,
    /// e.g. `ARX na=2 nb=[2] nk=[1]`.
    pub label: String,
    /// Number of estimated parameters (na + sum nb + nc + nd + sum nf): the x axis.
    pub total_order: usize,
    /// Mean validation fit %, or the estimation fit % for an entry without validation
    /// records (the search's horizon).
    pub fit_percent: f64,
    /// Whether this is the selected model.
    pub selected: bool,
}

/// Poles and zeros of one input's transfer function, as (re, im) in the z plane.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PoleZero {
    /// `linear` (the selected polynomial model) or `hw` (the Hammerstein-Wiener model).
    pub model: String,
    /// The input's name.
    pub input: String,
    /// Poles `[re, im]`.
    pub poles: Vec<[f64; 2]>,
    /// Zeros `[re, im]`.
    pub zeros: Vec<[f64; 2]>,
}

/// A static nonlinearity on a grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Curve {
    /// `f1`, `f2`, ... for the input nonlinearities, `g` for the output one.
    pub block: String,
    /// The signal the block reads: the input's name, or `x` for `g`.
    pub signal: String,
    /// Grid points.
    pub x: Vec<f64>,
    /// The nonlinearity at each grid point.
    pub value: Vec<f64>,
}

/// The cross-correlation `r(k) = corr(u(t), y(t + k))` of one input with the output, over
/// lags `0..=window`, and the delay read from it (the lag of largest `|r|`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CorrelationTrace {
    /// The input's name.
    pub input: String,
    /// Lags [samples].
    pub lags: Vec<i64>,
    /// `r(k)` at each lag.
    pub coefficients: Vec<f64>,
    /// The detected delay [samples].
    pub delay_samples: usize,
    /// The detected delay [s].
    pub delay_secs: f64,
    /// `r` at the delay.
    pub coefficient: f64,
}

/// One control run (a controller set on one `[[control]]` entry's references).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ControlTraces {
    /// `<control>-<set>`.
    pub run: String,
    /// The `[[control]]` entry: runs of one entry share references and overlay.
    pub control: String,
    /// The controller set.
    pub set: String,
    /// `robot` or `model (...)`.
    pub plant: String,
    /// Sample time [s]; sample k is at run time `k * sample_time_secs`.
    pub sample_time_secs: f64,
    /// One per loop.
    pub loops: Vec<LoopTraces>,
}

/// One loop of a control run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LoopTraces {
    /// The controller's label, e.g. `pid`.
    pub controller: String,
    /// The plant input the loop drives.
    pub input: String,
    /// Its unit symbol.
    pub input_unit: String,
    /// The plant output the loop controls.
    pub output: String,
    /// Its unit symbol.
    pub unit: String,
    /// The reference.
    pub reference: Vec<f64>,
    /// The measured output.
    pub output_values: Vec<f64>,
    /// The controller's output (before disturbances).
    pub actuation: Vec<f64>,
    /// The gains the controller reports over time (fixed, scheduled or adapted); empty for
    /// a controller without any.
    pub gains: Vec<NamedSeries>,
    /// The reference model's output, when the controller has one.
    pub model_output: Option<Vec<f64>>,
}

/// A named series of samples.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NamedSeries {
    /// The signal's name.
    pub name: String,
    /// Its samples.
    pub values: Vec<f64>,
}
