//! Controller evaluations in the summary and report: one row per control run, controller set
//! and loop, with the step and tracking metrics of `crate::control::metrics`.

use serde::{Deserialize, Serialize};

use super::summary::CONTROL_METRICS_FILE;
use crate::error::{Error, Result};
use crate::report::figures::PlotLink;

/// Metrics of one loop of one control run. Times [s]; errors in the output's unit; effort
/// in the input's unit squared times seconds.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct LoopMetrics {
    /// `<control>-<set>`, also the dataset's name.
    pub run: String,
    pub control: String,
    pub set: String,
    /// Controller kind, e.g. `mrac_mit`.
    pub controller: String,
    /// `robot` or `model`.
    pub plant: String,
    pub input: String,
    pub output: String,
    pub unit: String,
    /// Step metrics (MATLAB `stepinfo`) when the reference is a single step, else None.
    pub rise_time_secs: Option<f64>,
    pub settling_time_secs: Option<f64>,
    pub overshoot_percent: Option<f64>,
    pub steady_state_error: Option<f64>,
    pub iae: f64,
    pub ise: f64,
    pub itae: f64,
    pub rmse: f64,
    /// `sum u^2 Ts`.
    pub effort: f64,
    pub peak_abs_u: f64,
    pub saturated_fraction: f64,
    /// `sum |u(k+1) - u(k)|`: how much the actuation moves (smoothness).
    pub total_variation: f64,
    /// IAE of `y - y_model` for controllers with a reference model.
    pub model_following_iae: Option<f64>,
    /// The gains at the end of the run (adaptive and scheduled controllers), by name.
    pub final_gains: Vec<(String, f64)>,
}

const HEADER: [&str; 21] = [
    "run",
    "control",
    "set",
    "controller",
    "plant",
    "input",
    "output",
    "unit",
    "rise_time_secs",
    "settling_time_secs",
    "overshoot_percent",
    "steady_state_error",
    "iae",
    "ise",
    "itae",
    "rmse",
    "effort",
    "peak_abs_u",
    "saturated_fraction",
    "total_variation",
    "model_following_iae",
];

fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), |x| x.to_string())
}

/// All rows as CSV (numbers in shortest round-trip form, empty when not applicable; text
/// quoted where it holds commas).
pub fn metrics_csv(rows: &[LoopMetrics]) -> Result<Vec<u8>> {
    let encode = |e: csv::Error| Error::encode(CONTROL_METRICS_FILE, e);
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(HEADER).map_err(encode)?;
    for m in rows {
        let numbers = [
            m.iae,
            m.ise,
            m.itae,
            m.rmse,
            m.effort,
            m.peak_abs_u,
            m.saturated_fraction,
            m.total_variation,
        ];
        let mut record: Vec<String> = vec![
            m.run.clone(),
            m.control.clone(),
            m.set.clone(),
            m.controller.clone(),
            m.plant.clone(),
            m.input.clone(),
            m.output.clone(),
            m.unit.clone(),
            opt(m.rise_time_secs),
            opt(m.settling_time_secs),
            opt(m.overshoot_percent),
            opt(m.steady_state_error),
        ];
        record.extend(numbers.iter().map(f64::to_string));
        record.push(opt(m.model_following_iae));
        w.write_record(&record).map_err(encode)?;
    }
    w.into_inner()
        .map_err(|e| Error::encode(CONTROL_METRICS_FILE, e.into_error()))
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
