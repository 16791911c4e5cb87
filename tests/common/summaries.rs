//! Hand-made summaries and result folders, for tests that read results without running.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly
#![allow(dead_code)]

use std::collections::BTreeMap;
use std::path::Path;

use plantbench::freq::FrfError;
use plantbench::ident::resid::Residuals;
use plantbench::record::control_summary::LoopMetrics;
use plantbench::record::hw_summary::{HwSummary, HwValidationScore};
use plantbench::record::summary::{IdentifySummary, SelectedModel, ValidationScore};
use plantbench::record::Summary;

/// An identification of `output` whose selection `label` fits validation records `v0, v1,
/// ...` by `fits` %, error % `100 - fit`; no residuals, no frequency-response errors.
pub fn identify(name: &str, output: &str, label: &str, fits: &[f64]) -> IdentifySummary {
    IdentifySummary {
        name: name.into(),
        dataset: "estimation".into(),
        validation: (0..fits.len()).map(|i| format!("v{i}")).collect(),
        output: output.into(),
        inputs: vec!["u".into()],
        candidates: 1,
        failed: 0,
        selection: "validation_fit".into(),
        scoring: "free-run simulation".into(),
        search_table: String::new(),
        correlation_delays: Vec::new(),
        selected: Some(SelectedModel {
            label: label.into(),
            model_file: String::new(),
            estimation_fit_percent: 80.0,
            validation: fits
                .iter()
                .enumerate()
                .map(|(i, f)| ValidationScore {
                    record: format!("v{i}"),
                    fit_percent: *f,
                    error_percent: 100.0 - f,
                    residuals: None,
                })
                .collect(),
            loss_v: 1.0,
            fpe: 1.0,
            aic: 1.0,
            bic: 1.0,
            method: String::new(),
            polynomials: String::new(),
            poles: Vec::new(),
            zeros: Vec::new(),
            truth_frf_error: Vec::new(),
            spa_frf_error: Vec::new(),
        }),
        hammerstein_wiener: None,
        structure_bests: Vec::new(),
        equal_orders: None,
        spa: None,
        etfe: None,
        truth: None,
    }
}

/// A Hammerstein-Wiener stage `label` with these validation fits and residual analyses
/// (one per record) and truth errors.
pub fn hammerstein_wiener(
    label: &str,
    fits: &[f64],
    residuals: Vec<Residuals>,
    truth_frf_error: Vec<FrfError>,
) -> HwSummary {
    HwSummary {
        label: label.into(),
        start: "ARX".into(),
        model_file: String::new(),
        nonlinearity_file: String::new(),
        normalisation: Vec::new(),
        selected_on: None,
        iterations: 1,
        converged: true,
        reason: String::new(),
        cost_history: Vec::new(),
        estimation_fit_before: 0.0,
        estimation_fit_after: 0.0,
        validation: fits
            .iter()
            .zip(
                residuals
                    .into_iter()
                    .map(Some)
                    .chain(std::iter::repeat(None)),
            )
            .enumerate()
            .map(|(i, (f, r))| HwValidationScore {
                record: format!("v{i}"),
                linear_fit_percent: f - 5.0,
                hw_fit_percent: *f,
                residuals: r,
            })
            .collect(),
        starts: Vec::new(),
        chosen_start: 0,
        poles: Vec::new(),
        zeros: Vec::new(),
        truth_frf_error,
        spa_frf_error: Vec::new(),
    }
}

/// A residual analysis with these verdicts and Ljung-Box p.
pub fn residuals(white: bool, expected: bool, independent: bool, p: f64) -> Residuals {
    Residuals {
        method: "hand-made".into(),
        samples: 100,
        dropped_samples: 2,
        lags: 25,
        autocorrelation: Vec::new(),
        cross_correlation: BTreeMap::new(),
        band_99: 0.2576,
        cross_band_99: BTreeMap::new(),
        autocorrelation_outside_band: usize::from(!white),
        cross_correlation_outside_band: BTreeMap::new(),
        ljung_box_q: 10.0,
        ljung_box_dof: 25,
        ljung_box_p: p,
        whiteness_expected: expected,
        whiteness_passed: white,
        independence_passed: independent,
        closed_loop: false,
    }
}

/// A frequency-response error of one input.
pub fn frf(input: &str, mean_relative_error: f64, worst_gain_error_db: f64) -> FrfError {
    FrfError {
        input: input.into(),
        mean_relative_error,
        worst_gain_error_db,
        frequencies: 10,
    }
}

/// A run of `scenario` on `robot` with these identifications and control loops.
pub fn summary(
    scenario: &str,
    robot: &str,
    seed: u64,
    identify: Vec<IdentifySummary>,
    control: Vec<LoopMetrics>,
) -> Summary {
    Summary {
        scenario: scenario.into(),
        description: String::new(),
        scenario_file: format!("{scenario}.toml"),
        seed,
        robot: robot.into(),
        plantbench_version: "0".into(),
        rapier_version: "0".into(),
        rerun_version: "0".into(),
        physics_dt_secs: 1e-3,
        solver_iterations: 1,
        sample_time_secs: 1e-2,
        experiments: Vec::new(),
        identify,
        control,
    }
}

/// A completed sweep case `id` in `cases_dir/<id>`: `case.json` and `summary.json`.
pub fn write_case(cases_dir: &Path, id: &str, seed: u64, s: &Summary) {
    let dir = cases_dir.join(id);
    std::fs::create_dir_all(&dir).unwrap();
    let case = serde_json::json!({
        "scenario": s.scenario, "case": id, "overrides": [["seed", seed]],
        "status": "ok", "error": null,
    });
    std::fs::write(dir.join("case.json"), case.to_string()).unwrap();
    std::fs::write(dir.join("summary.json"), serde_json::to_string(s).unwrap()).unwrap();
}
