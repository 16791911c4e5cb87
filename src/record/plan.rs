//! The layout a scenario will need, planned from the scenario before anything runs, so that a
//! recording opens on its stages' tabs while it is still loading; the layout of what was
//! actually logged replaces it when the stream closes.

use crate::ident::{Horizon, IdentifyPlan};
use crate::run::prepare::Scenario;
use crate::scenario::identify::IdentifySpec;

use super::layout::{ControlViews, IdentifyViews, Inventory, SeriesGroup};
use super::stages::{
    correlation_title, entity_name, landscape_title, nonlinearity_title, plot_bounds,
    pole_zero_title,
};

/// What the scenario will log, as far as it says (controller gains are only known once run).
pub fn planned(scenario: &Scenario, robot: Option<&str>, z_up: bool) -> Inventory {
    let mut inv = Inventory::new(z_up);
    inv.robot = robot.map(String::from);
    inv.experiment_series = experiment_series(scenario);
    for spec in &scenario.file.identify {
        inv.identify.push(identify_views(spec));
    }
    for run in &scenario.controls {
        let idx = match inv.control.iter().position(|c| c.control == run.control) {
            Some(i) => i,
            None => {
                inv.control.push(ControlViews {
                    control: run.control.clone(),
                    ..ControlViews::default()
                });
                inv.control.len() - 1
            }
        };
        let views = &mut inv.control[idx];
        for l in &run.loops {
            let unit = scenario
                .outputs
                .iter()
                .find(|c| c.name == l.output_name)
                .map_or("1", |c| c.unit.symbol());
            views.add_loop(&run.control, &run.name, &l.output_name, unit, &l.input_name);
        }
    }
    inv
}

/// The series every experiment and dataset will log, in logging order.
fn experiment_series(scenario: &Scenario) -> Vec<SeriesGroup> {
    let mut groups = Vec::new();
    for e in &scenario.experiments {
        for c in &scenario.outputs {
            groups.push(SeriesGroup {
                input: false,
                unit: c.unit,
                entity: format!("/outputs/{}/{}", e.name, c.name),
            });
        }
        for d in &e.drives {
            if let Some(c) = d.track.as_ref().and_then(|(o, _)| scenario.outputs.get(*o)) {
                groups.push(SeriesGroup {
                    input: false,
                    unit: c.unit,
                    entity: format!("/references/{}/{}", e.name, c.name),
                });
            }
        }
        for c in &scenario.inputs {
            groups.push(SeriesGroup {
                input: true,
                unit: c.unit,
                entity: format!("/inputs/{}/{}", e.name, c.name),
            });
        }
    }
    for d in &scenario.datasets {
        for s in &d.series {
            let group = match s.role {
                crate::data::Role::Input => "inputs",
                _ => "outputs",
            };
            groups.push(SeriesGroup {
                input: group == "inputs",
                unit: s.channel.unit,
                entity: format!("/{group}/{}/{}", d.name, s.channel.name),
            });
        }
    }
    groups
}

/// The views one `[[identify]]` entry will fill: its records' overlays and its plots.
fn identify_views(spec: &IdentifySpec) -> IdentifyViews {
    let root = format!("/identify/{}", entity_name(&spec.name));
    let mut records = spec.validation.clone();
    if spec.estimation_fraction.is_some() {
        records.push(format!("{}_val", spec.dataset));
    }
    let hw = spec.hammerstein_wiener.is_some();
    let mut views = IdentifyViews {
        name: spec.name.clone(),
        summary: format!("{root}/summary"),
        ..IdentifyViews::default()
    };
    for r in records {
        let base = format!("{root}/{}", entity_name(&r));
        let mut overlays = vec![format!("{base}/measured"), format!("{base}/simulated")];
        if matches!(spec.horizon(), Horizon::Prediction(_)) {
            overlays.push(format!("{base}/predicted"));
        }
        if hw {
            overlays.push(format!("{base}/hw_simulated"));
        }
        views
            .records
            .push((r, overlays, format!("{base}/residual")));
    }
    let generic = Some(plot_bounds(400.0, 260.0));
    views.plots.push((
        landscape_title(&spec.name),
        format!("{root}/landscape"),
        generic,
    ));
    views.plots.push((
        pole_zero_title(&spec.name),
        format!("{root}/pole_zero"),
        None,
    ));
    if hw {
        let blocks = spec
            .inputs
            .iter()
            .enumerate()
            .map(|(i, u)| (format!("f{}", i + 1), u.clone()))
            .chain([("g".to_string(), "x".to_string())]);
        for (block, signal) in blocks {
            views.plots.push((
                nonlinearity_title(&spec.name, &block, &signal),
                format!("{root}/nonlinearities/{}", entity_name(&block)),
                generic,
            ));
        }
    }
    if spec.correlation_window_secs.is_some() {
        views.plots.push((
            correlation_title(&spec.name),
            format!("{root}/correlation"),
            generic,
        ));
    }
    views
}
