//! Controller evaluations in the summary and report: one row per control run, controller set
//! and loop, with the step and tracking metrics of `crate::control::metrics`.

use serde::{Deserialize, Serialize};

use super::common::CONTROL_METRICS_FILE;
use crate::csv_table::{rows_to_csv, Shortest};
use crate::error::Result;
use crate::report::figures::PlotLink;

/// Metrics of one loop of one control run. Times [s]; errors in the output's unit; effort
/// in the input's unit squared times seconds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LoopMetrics {
    /// `<control>-<set>`, also the dataset's name.
    pub run: String,
    /// `[[control]]` entry name.
    pub control: String,
    /// Controller set name.
    pub set: String,
    /// Controller kind, e.g. `mrac_mit`.
    pub controller: String,
    /// `robot` or `model`.
    pub plant: String,
    /// Actuated input channel of the loop.
    pub input: String,
    /// Controlled output channel.
    pub output: String,
    /// Unit of the output (and of the error metrics).
    pub unit: String,
    /// Step metrics (MATLAB `stepinfo`) when the reference is a single step, else None.
    pub rise_time_secs: Option<f64>,
    /// 2 % settling time [s].
    pub settling_time_secs: Option<f64>,
    /// Overshoot [% of the step].
    pub overshoot_percent: Option<f64>,
    /// Reference minus final output, in the output's unit.
    pub steady_state_error: Option<f64>,
    /// `sum |e| ts` [unit s].
    pub iae: f64,
    /// `sum e^2 ts` [unit^2 s].
    pub ise: f64,
    /// `sum t |e| ts` [unit s^2]; punishes slow convergence.
    pub itae: f64,
    /// Root mean square of the error [unit].
    pub rmse: f64,
    /// `sum u^2 Ts`.
    pub effort: f64,
    /// Largest |u| [input unit].
    pub peak_abs_u: f64,
    /// Fraction of samples with |u| at the actuator limit.
    pub saturated_fraction: f64,
    /// `sum |u(k+1) - u(k)|`: how much the actuation moves (smoothness).
    pub total_variation: f64,
    /// IAE of `y - y_model` for controllers with a reference model.
    pub model_following_iae: Option<f64>,
    /// The gains at the end of the run (adaptive and scheduled controllers), by name.
    pub final_gains: Vec<(String, f64)>,
}

/// One line of `control_metrics.csv`: the header is these field names.
#[derive(Serialize)]
struct MetricsRow<'a> {
    run: &'a str,
    control: &'a str,
    set: &'a str,
    controller: &'a str,
    plant: &'a str,
    input: &'a str,
    output: &'a str,
    unit: &'a str,
    rise_time_secs: Option<Shortest>,
    settling_time_secs: Option<Shortest>,
    overshoot_percent: Option<Shortest>,
    steady_state_error: Option<Shortest>,
    iae: Shortest,
    ise: Shortest,
    itae: Shortest,
    rmse: Shortest,
    effort: Shortest,
    peak_abs_u: Shortest,
    saturated_fraction: Shortest,
    total_variation: Shortest,
    model_following_iae: Option<Shortest>,
}

impl<'a> From<&'a LoopMetrics> for MetricsRow<'a> {
    fn from(m: &'a LoopMetrics) -> Self {
        let opt = |v: Option<f64>| v.map(Shortest);
        Self {
            run: &m.run,
            control: &m.control,
            set: &m.set,
            controller: &m.controller,
            plant: &m.plant,
            input: &m.input,
            output: &m.output,
            unit: &m.unit,
            rise_time_secs: opt(m.rise_time_secs),
            settling_time_secs: opt(m.settling_time_secs),
            overshoot_percent: opt(m.overshoot_percent),
            steady_state_error: opt(m.steady_state_error),
            iae: Shortest(m.iae),
            ise: Shortest(m.ise),
            itae: Shortest(m.itae),
            rmse: Shortest(m.rmse),
            effort: Shortest(m.effort),
            peak_abs_u: Shortest(m.peak_abs_u),
            saturated_fraction: Shortest(m.saturated_fraction),
            total_variation: Shortest(m.total_variation),
            model_following_iae: opt(m.model_following_iae),
        }
    }
}

/// All rows as CSV (numbers in shortest round-trip form, empty when not applicable; text
/// quoted where it holds commas).
pub fn metrics_csv(rows: &[LoopMetrics]) -> Result<Vec<u8>> {
    let rows: Vec<MetricsRow> = rows.iter().map(MetricsRow::from).collect();
    rows_to_csv(CONTROL_METRICS_FILE, &rows)
}

fn cell(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |x| format!("{x:.digits$}"))
}

/// One table per `[[control]]`: controller sets x loops x metrics.
pub fn control_markdown(
    rows: &[LoopMetrics],
    csv_file: &str,
    plots: &std::collections::BTreeMap<String, Vec<PlotLink>>,
) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut md = format!(
        "\n## Control\n\nMetrics per control run, controller set and loop (all rows: `{csv_file}`). Step metrics follow MATLAB `stepinfo` (rise 10-90 %, 2 % settling band, overshoot relative to the final value) on the window from the reference step to the end of the run, the payload change or the first disturbance; IAE/ISE/ITAE/RMSE on `r - y` over the whole run; effort `sum u^2 Ts` on the controller's command u (before disturbances); TV = `sum |u(k+1) - u(k)|`; e_m IAE = IAE of `y - y_model`.\n"
    );
    let mut controls: Vec<&str> = Vec::new();
    for r in rows {
        if !controls.contains(&r.control.as_str()) {
            controls.push(&r.control);
        }
    }
    for c in controls {
        let first = rows.iter().find(|r| r.control == c);
        md.push_str(&format!(
            "\n### `{c}` (plant: {})\n\n| set | controller | loop | rise s | settling s | overshoot % | ss error | IAE | ISE | ITAE | RMSE | effort | peak abs u | sat % | TV | e_m IAE | final gains |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
            first.map_or("", |r| r.plant.as_str())
        ));
        for r in rows.iter().filter(|r| r.control == c) {
            let gains: Vec<String> = r
                .final_gains
                .iter()
                .map(|(n, v)| format!("{n} {v:.4}"))
                .collect();
            md.push_str(&format!(
                "| {} | {} | {} -> {} [{}] | {} | {} | {} | {} | {:.4} | {:.4} | {:.4} | {:.4} | {:.3} | {:.3} | {:.1} | {:.3} | {} | {} |\n",
                r.set,
                r.controller,
                r.input,
                r.output,
                r.unit,
                cell(r.rise_time_secs, 3),
                cell(r.settling_time_secs, 3),
                cell(r.overshoot_percent, 2),
                cell(r.steady_state_error, 5),
                r.iae,
                r.ise,
                r.itae,
                r.rmse,
                r.effort,
                r.peak_abs_u,
                100.0 * r.saturated_fraction,
                r.total_variation,
                cell(r.model_following_iae, 4),
                gains.join(", ")
            ));
        }
        for l in plots.get(c).into_iter().flatten() {
            md.push_str(&l.markdown());
        }
    }
    md
}
