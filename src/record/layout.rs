//! Which views each stage's tab holds, from an inventory of what the recorder logged: a view
//! is created only for entities that exist.

use crate::channel::Unit;

use super::blueprint::{Arrange, Eye, Node, ViewKind};

/// One experiment series and the quantity it plots with.
#[derive(Clone, Debug, PartialEq)]
pub struct SeriesGroup {
    /// An input (actuation) rather than an output or reference.
    pub input: bool,
    /// Its unit: series of one unit and side share a plot.
    pub unit: Unit,
    /// The entity path.
    pub entity: String,
}

/// A hand-drawn 2D plot's view: title, entity and the area to show.
pub type PlotView = (String, String, Option<[f64; 4]>);

/// The views of one `[[identify]]` entry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct IdentifyViews {
    /// The entry's name.
    pub name: String,
    /// Per validation record: its title, the overlay entities, the residual entity.
    pub records: Vec<(String, Vec<String>, String)>,
    /// Hand-drawn 2D plots: title, entity and the area to show.
    pub plots: Vec<(String, String, Option<[f64; 4]>)>,
    /// The entry's text summary.
    pub summary: String,
    /// The selected model's residual analysis per validation record.
    pub residuals: Vec<ResidualViews>,
    /// Bode plots per input.
    pub bode: Vec<BodeViews>,
}

/// The Bode plots of one input.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BodeViews {
    /// The input's name.
    pub input: String,
    /// Gain against log frequency.
    pub gain: PlotView,
    /// Phase against log frequency.
    pub phase: PlotView,
}

/// The bar charts of one record's residual analysis.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ResidualViews {
    /// The validation record.
    pub record: String,
    /// Title and entity (its bar charts beneath) of the autocorrelation.
    pub autocorrelation: (String, String),
    /// Title and entity of the cross-correlation with each input.
    pub cross_correlation: Vec<(String, String)>,
}

/// The views of one `[[control]]` entry (its runs overlay).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ControlViews {
    /// The `[[control]]` name.
    pub control: String,
    /// Per loop output: title and the entities (outputs, one reference, model outputs).
    pub outputs: Vec<(String, Vec<String>)>,
    /// Actuation entities of every run.
    pub actuation: Vec<String>,
    /// Gain entities (empty when no controller has gains).
    pub gains: Vec<String>,
}

impl ControlViews {
    /// Add one loop of run `run`: its output over the entry's reference, its actuation.
    pub fn add_loop(&mut self, control: &str, run: &str, output: &str, unit: &str, input: &str) {
        let title = format!("{control}: {output} [{unit}] against its reference");
        let slot = match self.outputs.iter().position(|(n, _)| *n == title) {
            Some(i) => i,
            None => {
                // The reference is the same for every run of the entry: the first's.
                self.outputs
                    .push((title, vec![format!("/references/{run}/{output}")]));
                self.outputs.len() - 1
            }
        };
        let entity = format!("/outputs/{run}/{output}");
        if !self.outputs[slot].1.contains(&entity) {
            self.outputs[slot].1.push(entity);
        }
        let input = format!("/inputs/{run}/{input}");
        if !self.actuation.contains(&input) {
            self.actuation.push(input);
        }
    }
}

/// What the recorder has logged, for the layout.
#[derive(Clone, Debug, PartialEq)]
pub struct Inventory {
    /// The robot's name, once its scene is logged.
    pub robot: Option<String>,
    /// Whether +z is up.
    pub z_up: bool,
    /// Smallest and largest link position seen [m].
    pub bounds: Option<([f32; 3], [f32; 3])>,
    /// Experiment and measured-data series, in order.
    pub experiment_series: Vec<SeriesGroup>,
    /// Identification entries, in order.
    pub identify: Vec<IdentifyViews>,
    /// `[[control]]` entries, in order.
    pub control: Vec<ControlViews>,
}

impl Inventory {
    /// Nothing logged yet.
    pub fn new(z_up: bool) -> Self {
        Self {
            robot: None,
            z_up,
            bounds: None,
            experiment_series: Vec::new(),
            identify: Vec::new(),
            control: Vec::new(),
        }
    }

    /// Grow the bounds to hold `points`.
    pub fn extend_bounds(&mut self, points: impl IntoIterator<Item = [f32; 3]>) {
        for p in points {
            if !p.iter().all(|x| x.is_finite()) {
                continue;
            }
            let (lo, hi) = self.bounds.get_or_insert((p, p));
            for i in 0..3 {
                lo[i] = lo[i].min(p[i]);
                hi[i] = hi[i].max(p[i]);
            }
        }
    }

    /// An eye that frames the links' positions from above and to the side, or `None` before
    /// any pose was logged.
    pub fn eye(&self) -> Option<Eye> {
        let (lo, hi) = self.bounds?;
        let centre = [0, 1, 2].map(|i| (lo[i] + hi[i]) / 2.0);
        // Links are positions of frames, not extents: a margin makes room for their shapes.
        let size = (0..3)
            .map(|i| hi[i] - lo[i])
            .fold(0.0_f32, f32::max)
            .max(0.2)
            * 1.3;
        let up = if self.z_up { 1.0 } else { -1.0 };
        Some(Eye {
            position: [
                centre[0] + 0.6 * size,
                centre[1] - 0.6 * size,
                centre[2] + up * 0.4 * size,
            ],
            look_target: centre,
            up: [0.0, 0.0, up],
        })
    }
}

/// The quantity a unit measures, for plot titles.
fn quantity(unit: Unit, input: bool) -> &'static str {
    match (unit, input) {
        (Unit::Rad, false) => "Angles",
        (Unit::Rad, true) => "Set-points",
        (Unit::V, _) => "Voltages",
        (Unit::N, false) => "Tensions and forces",
        (Unit::N, true) => "Forces",
        (Unit::Nm, _) => "Torques",
        (Unit::M, false) => "Lengths",
        (Unit::M, true) => "Cable commands",
        (Unit::RadPerS, _) => "Angular rates",
        (Unit::MPerS, _) => "Speeds",
        (Unit::PerM, _) => "Curvatures",
        (Unit::One, _) => "Dimensionless signals",
    }
}

fn experiments_tab(inv: &Inventory) -> Option<Node> {
    // Outputs and references of one unit share a plot, inputs of one unit another.
    let mut groups: Vec<(bool, Unit, Vec<String>)> = Vec::new();
    for s in &inv.experiment_series {
        match groups
            .iter_mut()
            .find(|(i, u, _)| *i == s.input && *u == s.unit)
        {
            Some(g) => g.2.push(s.entity.clone()),
            None => groups.push((s.input, s.unit, vec![s.entity.clone()])),
        }
    }
    // Outputs first: they are what the experiment is about.
    groups.sort_by_key(|(input, _, _)| *input);
    let plots: Vec<Node> = groups
        .iter()
        .map(|(input, unit, entities)| {
            let side = if *input { "inputs" } else { "outputs" };
            series_view(
                format!("{} [{}] ({side})", quantity(*unit, *input), unit.symbol()),
                entities,
            )
        })
        .collect();
    let robot = inv.robot.as_ref().map(|r| Node::View {
        class: ViewKind::Spatial3D,
        name: format!("Robot ({r})"),
        origin: "/world".into(),
        contents: vec!["+ $origin/**".into()],
        eye: inv.eye(),
        bounds2d: None,
    });
    let scenario = Node::View {
        class: ViewKind::TextDocument,
        name: "Scenario".into(),
        origin: "/scenario".into(),
        contents: vec!["+ $origin".into()],
        eye: None,
        bounds2d: None,
    };
    if plots.is_empty() && robot.is_none() {
        return None;
    }
    let mut right = plots;
    right.push(scenario);
    let right = Node::container(Arrange::Vertical, "Series", right)?;
    match robot {
        Some(robot) => Node::container(Arrange::Horizontal, "Experiments", vec![robot, right]),
        None => Some(match right {
            Node::Container { kind, children, .. } => Node::Container {
                kind,
                name: "Experiments".into(),
                children,
            },
            v => v,
        }),
    }
}

/// Exact entities: `/outputs/e/q1/**` would also match `/outputs/e/q1_x`.
fn exact(entities: &[String]) -> Vec<String> {
    entities.iter().map(|e| format!("+ {e}")).collect()
}

fn series_view(name: String, entities: &[String]) -> Node {
    Node::View {
        class: ViewKind::TimeSeries,
        name,
        origin: "/".into(),
        contents: exact(entities),
        eye: None,
        bounds2d: None,
    }
}

fn identify_entry(v: &IdentifyViews) -> Node {
    let mut children = vec![Node::View {
        class: ViewKind::TextDocument,
        name: format!("{}: summary", v.name),
        origin: v.summary.clone(),
        contents: vec!["+ $origin".into()],
        eye: None,
        bounds2d: None,
    }];
    for (record, overlays, residual) in &v.records {
        children.push(series_view(
            format!("{record}: measured vs model"),
            overlays,
        ));
        children.push(series_view(
            format!("{record}: residual"),
            std::slice::from_ref(residual),
        ));
    }
    for (title, entity, bounds) in &v.plots {
        children.push(Node::View {
            class: ViewKind::Spatial2D,
            name: title.clone(),
            origin: entity.clone(),
            contents: vec!["+ $origin/**".into()],
            eye: None,
            bounds2d: *bounds,
        });
    }
    let fits = Node::Container {
        kind: Arrange::Grid,
        name: v.name.clone(),
        children,
    };
    if v.residuals.is_empty() && v.bode.is_empty() {
        return fits;
    }
    // Diagnostics get tabs of their own beside the fits, where they have room.
    let fits = match fits {
        Node::Container { kind, children, .. } => Node::Container {
            kind,
            name: "Fits".into(),
            children,
        },
        view => view,
    };
    let mut tabs = vec![fits];
    tabs.extend(residuals_tab(&v.residuals));
    tabs.extend(bode_tab(&v.bode));
    Node::Container {
        kind: Arrange::Tabs,
        name: v.name.clone(),
        children: tabs,
    }
}

/// Per record, the autocorrelation above the cross-correlation with each input (as MATLAB's
/// `resid` stacks them); records in a grid.
fn residuals_tab(records: &[ResidualViews]) -> Option<Node> {
    let columns = records
        .iter()
        .filter_map(|r| {
            let mut views = vec![r.autocorrelation.clone()];
            views.extend(r.cross_correlation.clone());
            let views = views
                .into_iter()
                .map(|(title, entity)| Node::view(ViewKind::BarChart, title, &[entity]))
                .collect();
            Node::container(Arrange::Vertical, r.record.clone(), views)
        })
        .collect();
    Node::container(Arrange::Grid, "Residuals", columns)
}

/// Per input, the gain plot above the phase plot; inputs side by side.
fn bode_tab(inputs: &[BodeViews]) -> Option<Node> {
    let columns = inputs
        .iter()
        .filter_map(|b| {
            let views = [&b.gain, &b.phase]
                .into_iter()
                .map(|(title, entity, bounds)| Node::View {
                    class: ViewKind::Spatial2D,
                    name: title.clone(),
                    origin: entity.clone(),
                    contents: vec!["+ $origin/**".into()],
                    eye: None,
                    bounds2d: *bounds,
                })
                .collect();
            Node::container(Arrange::Vertical, b.input.clone(), views)
        })
        .collect();
    Node::container(Arrange::Horizontal, "Bode", columns)
}

fn control_entry(v: &ControlViews) -> Option<Node> {
    let mut children: Vec<Node> = v
        .outputs
        .iter()
        .map(|(title, entities)| series_view(title.clone(), entities))
        .collect();
    if !v.actuation.is_empty() {
        children.push(series_view("Actuation".into(), &v.actuation));
    }
    if !v.gains.is_empty() {
        children.push(series_view("Gains".into(), &v.gains));
    }
    Node::container(Arrange::Vertical, v.control.clone(), children)
}

/// One tab per stage that logged anything; `None` before anything was logged.
pub fn layout(inv: &Inventory) -> Option<Node> {
    let mut tabs = Vec::new();
    tabs.extend(experiments_tab(inv));
    let entries: Vec<Node> = inv.identify.iter().map(identify_entry).collect();
    tabs.extend(stage_tab("Identification", entries));
    let entries: Vec<Node> = inv.control.iter().filter_map(control_entry).collect();
    tabs.extend(stage_tab("Control", entries));
    Node::container(Arrange::Tabs, "Stages", tabs)
}

/// A stage's tab: its one entry, or tabs of its entries.
fn stage_tab(name: &str, mut entries: Vec<Node>) -> Option<Node> {
    if entries.len() == 1 {
        if let Some(Node::Container { kind, children, .. }) = entries.pop() {
            return Some(Node::Container {
                kind,
                name: name.to_string(),
                children,
            });
        }
        return None;
    }
    Node::container(Arrange::Tabs, name, entries)
}
