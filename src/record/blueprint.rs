//! The viewer layout of a recording, one tab per stage (Experiments, Identification,
//! Control), built from what was actually logged so that no view is empty.
//!
//! The blueprint is written as Rerun's blueprint archetypes directly rather than through the
//! SDK's builder: the builder gives every view a random id and has no setter for a 3D view's
//! eye (`EyeControls3D`), which frames the robot on opening. Ids here are hashes of each
//! node's place in the tree, so the same run gives the same layout.

use rerun::blueprint::components::{
    ActiveTab, AutoLayout, AutoViews, ContainerKind, IncludedContent, QueryExpression,
    RootContainer, TimelineName, ViewClass,
};
use rerun::external::re_log_types::{BlueprintActivationCommand, LogMsg};
use rerun::external::re_sdk_types::blueprint::archetypes::{
    ContainerBlueprint, EyeControls3D, PlotLegend, TimePanelBlueprint, ViewBlueprint, ViewContents,
    ViewportBlueprint, VisualBounds2D,
};
use rerun::external::uuid::Uuid;
use rerun::{RecordingStream, RecordingStreamBuilder};
use sha2::{Digest, Sha256};

/// A 3D eye: where it sits, what it looks at, which way is up (world coordinates).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Eye {
    /// Eye position [m].
    pub position: [f32; 3],
    /// The point looked at and orbited around [m].
    pub look_target: [f32; 3],
    /// The eye's up direction.
    pub up: [f32; 3],
}

/// A view or a container of them.
#[derive(Clone, Debug, PartialEq)]
pub enum Node {
    /// Children side by side (`Horizontal`), stacked (`Vertical`), in a grid or in tabs.
    Container {
        /// How the children are arranged.
        kind: Arrange,
        /// Shown as the tab or container title.
        name: String,
        /// The children, in order.
        children: Vec<Node>,
    },
    /// One view.
    View {
        /// Which kind of view.
        class: ViewKind,
        /// Its title.
        name: String,
        /// Its space origin (entity path).
        origin: String,
        /// Entity query expressions (`+ /path/**`).
        contents: Vec<String>,
        /// The initial eye of a 3D view.
        eye: Option<Eye>,
        /// The visible area of a 2D view: `[x_min, x_max, y_min, y_max]`.
        bounds2d: Option<[f64; 4]>,
    },
}

/// How a container arranges its children.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arrange {
    /// One tab per child.
    Tabs,
    /// Left to right.
    Horizontal,
    /// Top to bottom.
    Vertical,
    /// A grid.
    Grid,
}

/// The view classes the recording uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ViewKind {
    /// A 3D scene.
    Spatial3D,
    /// A 2D scene (the hand-drawn plots of the identification stage).
    Spatial2D,
    /// Scalars over the active timeline.
    TimeSeries,
    /// A Markdown document.
    TextDocument,
    /// Bar charts over their own x axis (the residual correlations against lag).
    BarChart,
}

impl ViewKind {
    fn class(self) -> &'static str {
        match self {
            Self::Spatial3D => "3D",
            Self::Spatial2D => "2D",
            Self::TimeSeries => "TimeSeries",
            Self::TextDocument => "TextDocument",
            Self::BarChart => "BarChart",
        }
    }
}

impl Node {
    /// A container (`None` when it would hold nothing).
    pub fn container(kind: Arrange, name: impl Into<String>, children: Vec<Node>) -> Option<Node> {
        (!children.is_empty()).then(|| Node::Container {
            kind,
            name: name.into(),
            children,
        })
    }

    /// A view of `entities` (each with everything below it), rooted at `/`.
    pub fn view(class: ViewKind, name: impl Into<String>, entities: &[String]) -> Node {
        Node::View {
            class,
            name: name.into(),
            origin: "/".into(),
            contents: entities.iter().map(|e| format!("+ {e}/**")).collect(),
            eye: None,
            bounds2d: None,
        }
    }

    /// How many views the tree holds.
    pub fn view_count(&self) -> usize {
        match self {
            Node::View { .. } => 1,
            Node::Container { children, .. } => children.iter().map(Node::view_count).sum(),
        }
    }
}

/// A stable id for the node at `place` (its names from the root and its index).
fn id_of(place: &str) -> Uuid {
    let digest = Sha256::digest(place.as_bytes());
    let mut bytes = [0u8; 16];
    bytes.copy_from_slice(&digest[..16]);
    Uuid::from_bytes(bytes)
}

fn path_of(node: &Node, id: Uuid) -> String {
    match node {
        Node::View { .. } => format!("view/{id}"),
        Node::Container { .. } => format!("container/{id}"),
    }
}

/// A view's settings beyond its class and contents: a 2D view's area, a bar chart's hidden
/// legend, a 3D view's eye.
fn log_view_settings(
    stream: &RecordingStream,
    path: &str,
    class: ViewKind,
    eye: Option<&Eye>,
    bounds2d: Option<&[f64; 4]>,
) -> rerun::RecordingStreamResult<()> {
    if let Some([x0, x1, y0, y1]) = bounds2d {
        stream.log(
            format!("{path}/VisualBounds2D"),
            &VisualBounds2D::new(rerun::blueprint::components::VisualBounds2D(
                rerun::datatypes::Range2D {
                    x_range: rerun::datatypes::Range1D([*x0, *x1]),
                    y_range: rerun::datatypes::Range1D([*y0, *y1]),
                },
            )),
        )?;
    }
    // Each bar chart holds one correlation and its band, which its title names; a
    // legend of entity paths would only cover the bars.
    if class == ViewKind::BarChart {
        stream.log(
            format!("{path}/PlotLegend"),
            &PlotLegend::new().with_visible(false),
        )?;
    }
    if let Some(eye) = eye {
        stream.log(
            format!("{path}/EyeControls3D"),
            &EyeControls3D::new()
                .with_position(eye.position)
                .with_look_target(eye.look_target)
                .with_eye_up(eye.up),
        )?;
    }
    Ok(())
}

fn log_node(
    stream: &RecordingStream,
    node: &Node,
    place: &str,
) -> rerun::RecordingStreamResult<String> {
    let id = id_of(place);
    let path = path_of(node, id);
    match node {
        Node::View {
            class,
            name,
            origin,
            contents,
            eye,
            bounds2d,
        } => {
            stream.log(
                format!("{path}/ViewContents"),
                &ViewContents::new(contents.iter().map(|q| QueryExpression(q.clone().into()))),
            )?;
            stream.log(
                path.as_str(),
                &ViewBlueprint::new(ViewClass(class.class().into()))
                    .with_display_name(name.as_str())
                    .with_space_origin(origin.as_str()),
            )?;
            log_view_settings(stream, &path, *class, eye.as_ref(), bounds2d.as_ref())?;
        }
        Node::Container {
            kind,
            name,
            children,
        } => {
            let mut child_paths = Vec::with_capacity(children.len());
            for (i, child) in children.iter().enumerate() {
                child_paths.push(log_node(stream, child, &format!("{place}/{i}"))?);
            }
            let kind = match kind {
                Arrange::Tabs => ContainerKind::Tabs,
                Arrange::Horizontal => ContainerKind::Horizontal,
                Arrange::Vertical => ContainerKind::Vertical,
                Arrange::Grid => ContainerKind::Grid,
            };
            let arch = ContainerBlueprint::new(kind)
                .with_display_name(name.as_str())
                .with_contents(
                    child_paths
                        .iter()
                        .map(|p| IncludedContent(p.as_str().into())),
                );
            // The stages' tabs open on the last stage that ran: the study's outcome.
            let arch = match child_paths.last() {
                Some(last) if place == "root" && matches!(kind, ContainerKind::Tabs) => arch
                    .with_active_tab(ActiveTab(rerun::datatypes::EntityPath::from(last.as_str()))),
                _ => arch,
            };
            stream.log(path.as_str(), &arch)?;
        }
    }
    Ok(path)
}

/// Send `root` as the active layout of `rec` (as blueprint store `<recording_id>-layout-<n>`:
/// a later layout of the same run supersedes an earlier one), opening on `timeline`.
pub fn send(
    rec: &RecordingStream,
    app: &'static str,
    recording_id: &str,
    n: usize,
    root: &Node,
    timeline: &str,
) -> crate::error::Result<()> {
    let err = |e: rerun::RecordingStreamError| {
        crate::error::Error::recording("writing the layout failed", e)
    };
    let (stream, storage) = RecordingStreamBuilder::new(app)
        .recording_id(format!("{recording_id}-layout-{n}"))
        .blueprint()
        .memory()
        .map_err(err)?;
    stream.set_log_time_enabled(false);
    stream.set_log_tick_enabled(false);
    // The viewer reads blueprint data on this timeline.
    stream.set_time_sequence("blueprint", 0);
    let root_path = log_node(&stream, root, "root").map_err(err)?;
    let root_id = root_path
        .rsplit('/')
        .next()
        .and_then(|s| Uuid::parse_str(s).ok())
        .unwrap_or_else(|| id_of("root"));
    stream
        .log(
            "viewport",
            &ViewportBlueprint::new()
                .with_root_container(RootContainer(root_id.into()))
                .with_auto_layout(AutoLayout(false.into()))
                .with_auto_views(AutoViews(false.into())),
        )
        .map_err(err)?;
    stream
        .log(
            "time_panel",
            &TimePanelBlueprint::new().with_timeline(TimelineName(timeline.into())),
        )
        .map_err(err)?;
    stream
        .flush_blocking()
        .map_err(|e| crate::error::Error::recording("writing the layout failed", e))?;
    let msgs: Vec<LogMsg> = storage.take();
    let Some(first) = msgs.first() else {
        return Ok(());
    };
    let blueprint_id = first.store_id().clone();
    rec.send_blueprint(
        msgs,
        BlueprintActivationCommand {
            blueprint_id,
            make_active: true,
            make_default: true,
        },
    );
    Ok(())
}
