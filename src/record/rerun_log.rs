//! Streaming a run to Rerun: the robot's links under `/world/<robot>/<link>` over `sim_time`
//! (mesh visuals as static assets beneath them), datasets as time series (`/outputs`,
//! `/inputs`, `/references`, `/controller`, one subtree per experiment or control run), the
//! identification stage under `/identify` (see the `stages` module), and the scenario text as
//! a document. Records follow each other on `sim_time`; `run_time` restarts at 0 for each
//! record, so runs on the same references overlay. No wall-clock timeline is logged. The
//! layout (one tab per stage) is built from what was logged and sent when the stream closes
//! (and after each stage for a live viewer).

use std::cell::RefCell;
use std::path::PathBuf;

use rerun::{RecordingStream, RecordingStreamBuilder};

use crate::channel::Unit;
use crate::data::{Dataset, Role};
use crate::error::{Cause, Error, Result};
use crate::plant::{Scene, Shape, VisualShape};

use super::layout::{layout, Inventory, SeriesGroup};

/// Entity holding the scenario's name and seed.
pub const SCENARIO_INFO: &str = "/scenario/info";
/// Component of [`SCENARIO_INFO`] holding the scenario name.
pub const INFO_NAME: &str = "scenario_name";
/// Component of [`SCENARIO_INFO`] holding the seed.
pub const INFO_SEED: &str = "seed";

/// Where the stream goes.
#[derive(Clone, Debug, PartialEq)]
pub enum Sink {
    /// An `.rrd` file.
    File(PathBuf),
    /// A viewer spawned from `rerun` on PATH.
    Spawn,
    /// A running viewer at a gRPC URL (e.g. `rerun+http://127.0.0.1:9876/proxy`).
    Connect(String),
    /// Nothing is recorded.
    None,
}

/// The timeline everything is logged on, records one after another.
pub const TIMELINE: &str = "sim_time";

/// The timeline that restarts at 0 for every record (experiment, identification overlay,
/// control run): runs of one `[[control]]` entry overlay on it.
pub const RUN_TIMELINE: &str = "run_time";

/// A Rerun recording of one scenario run. Dropping it flushes the stream and, for files,
/// writes the footer and the layout, so an error exit still leaves a complete file holding
/// what ran.
pub struct Recorder {
    pub(super) rec: Option<RecordingStream>,
    /// Start of the current experiment on the timeline [s].
    pub(super) offset_secs: f64,
    /// What has been logged, for the layout.
    pub(super) inventory: RefCell<Inventory>,
    recording_id: String,
    /// Layouts sent so far (each goes to its own blueprint store).
    layouts_sent: std::cell::Cell<usize>,
    /// Whether a viewer watches live (then the layout is also sent after each stage).
    live: bool,
}

pub(super) fn rec_err(e: impl Into<Cause>) -> Error {
    Error::recording("writing the stream failed", e)
}

/// Application id of every recording.
pub const APP_ID: &str = "plantbench";

fn open_err(what: String) -> impl FnOnce(rerun::RecordingStreamError) -> Error {
    move |e| Error::recording(format!("opening {what} failed"), e)
}

impl Recorder {
    /// Open a stream. `recording_id` should be derived from the scenario (name and seed) so
    /// that re-runs land in the same recording in the viewer.
    /// `z_up` says how to orient the 3D view: false shows +z pointing down (a hanging robot).
    /// The scenario's name and seed are logged as `/scenario/info` for `plantbench inspect`.
    pub fn new(
        app: &'static str,
        recording_id: &str,
        sink: &Sink,
        scenario: (&str, u64, &str),
        z_up: bool,
    ) -> Result<Self> {
        let (scenario_name, seed, scenario_text) = scenario;
        let builder = RecordingStreamBuilder::new(app).recording_id(recording_id);
        let mut me = Self {
            rec: None,
            offset_secs: 0.0,
            inventory: RefCell::new(Inventory::new(z_up)),
            recording_id: recording_id.to_string(),
            layouts_sent: std::cell::Cell::new(0),
            live: matches!(sink, Sink::Spawn | Sink::Connect(_)),
        };
        let rec = match sink {
            Sink::None => return Ok(me),
            Sink::File(path) => builder
                .save(path)
                .map_err(open_err(path.display().to_string()))?,
            Sink::Spawn => builder
                .spawn()
                .map_err(open_err("a spawned viewer".into()))?,
            Sink::Connect(url) => {
                // Rerun's gRPC sink blocks for ever once its buffer fills with no viewer to
                // drain it, so make sure one answers before streaming to it.
                check_viewer(url)?;
                builder
                    .connect_grpc_opts(url.clone())
                    .map_err(open_err(url.clone()))?
            }
        };
        rec.set_log_time_enabled(false);
        rec.set_log_tick_enabled(false);
        // A name but no start time: the wall clock would make files differ between runs.
        rec.send_recording_name(recording_id).map_err(rec_err)?;
        rec.log_static(
            "scenario",
            &rerun::TextDocument::new(format!("```toml\n{scenario_text}\n```"))
                .with_media_type(rerun::MediaType::markdown()),
        )
        .map_err(rec_err)?;
        rec.log_static(
            SCENARIO_INFO,
            &rerun::AnyValues::default()
                .with_component_from_data(
                    INFO_NAME,
                    std::sync::Arc::new(rerun::external::arrow::array::StringArray::from(vec![
                        scenario_name,
                    ])),
                )
                .with_component_from_data(
                    INFO_SEED,
                    std::sync::Arc::new(rerun::external::arrow::array::UInt64Array::from(vec![
                        seed,
                    ])),
                ),
        )
        .map_err(rec_err)?;
        let view = if z_up {
            rerun::ViewCoordinates::RIGHT_HAND_Z_UP()
        } else {
            rerun::ViewCoordinates::RIGHT_HAND_Z_DOWN()
        };
        rec.log_static("world", &view).map_err(rec_err)?;
        me.rec = Some(rec);
        Ok(me)
    }

    /// Whether anything is recorded.
    pub fn is_enabled(&self) -> bool {
        self.rec.is_some()
    }

    /// Log the fixed shapes of a plant's links (once per run); mesh visuals are logged as
    /// static assets at `/world/<robot>/<link>/visual<i>`, placed by a static transform.
    /// Returns warnings about meshes that could not be read (the link is drawn without them).
    pub fn log_scene(&self, robot: &str, scene: &dyn Scene) -> Result<Vec<String>> {
        let Some(rec) = &self.rec else {
            return Ok(Vec::new());
        };
        self.inventory.borrow_mut().robot = Some(robot.to_string());
        let shapes = scene.shapes();
        let warnings = log_meshes(rec, robot, &shapes)?;
        let mut links: Vec<&str> = shapes.iter().map(|s| s.link.as_str()).collect();
        links.dedup();
        for link in links {
            log_primitives(rec, robot, link, &shapes)?;
        }
        Ok(warnings)
    }

    /// Log the scene at time `t_secs` of the current experiment: link poses and overlays.
    pub fn log_scene_state(&self, robot: &str, t_secs: f64, scene: &dyn Scene) -> Result<()> {
        let Some(rec) = &self.rec else { return Ok(()) };
        rec.set_duration_secs(TIMELINE, self.offset_secs + t_secs);
        let poses = scene.link_poses();
        self.inventory
            .borrow_mut()
            .extend_bounds(poses.iter().map(|p| p.translation));
        for p in poses {
            let tf = rerun::Transform3D::from_translation_rotation(
                p.translation,
                rerun::Quaternion::from_xyzw(p.rotation_xyzw),
            );
            rec.log(format!("world/{robot}/{}", p.link), &tf)
                .map_err(rec_err)?;
        }
        for o in scene.overlays() {
            let [r, g, b] = o.color_rgb;
            let strip = rerun::LineStrips3D::new([o.points])
                .with_colors([rerun::Color::from_rgb(r, g, b)])
                .with_radii([o.radius_m]);
            rec.log(format!("world/{robot}/{}", o.name), &strip)
                .map_err(rec_err)?;
        }
        Ok(())
    }

    /// Log a dataset's series as time series of the current experiment (one call per series),
    /// on `sim_time` and `run_time`. `is_control` says it is a control run (the layout plots
    /// those in the Control tab, experiments by quantity in the Experiments tab).
    pub fn log_dataset(&self, dataset: &Dataset, is_control: bool) -> Result<()> {
        if self.rec.is_none() {
            return Ok(());
        }
        for s in &dataset.series {
            let group = match s.role {
                Role::Input => "inputs",
                Role::Output => "outputs",
                Role::Reference => "references",
                // A controller signal in a physical unit is a reference-model trajectory: plot
                // it with the references; gains (unit 1) get their own view.
                Role::Controller if s.channel.unit != Unit::One => "references",
                Role::Controller => "controller",
            };
            let path = format!("/{group}/{}/{}", dataset.name, s.channel.name);
            let name = format!(
                "{} {} [{}]",
                dataset.name,
                s.channel.name,
                s.channel.unit.symbol()
            );
            self.log_series(&path, &name, &s.values, dataset.sample_time_secs)?;
            if !is_control {
                self.inventory
                    .borrow_mut()
                    .experiment_series
                    .push(SeriesGroup {
                        input: s.role == Role::Input,
                        unit: s.channel.unit,
                        entity: path,
                    });
            }
        }
        Ok(())
    }

    /// One time series of the current record: a static name, then one scalar per sample on
    /// `sim_time` (from the record's offset) and `run_time` (from 0).
    pub(super) fn log_series(
        &self,
        path: &str,
        name: &str,
        values: &[f64],
        sample_time_secs: f64,
    ) -> Result<()> {
        let Some(rec) = &self.rec else { return Ok(()) };
        rec.log_static(path, &rerun::SeriesLines::new().with_names([name]))
            .map_err(rec_err)?;
        let run: Vec<f64> = (0..values.len())
            .map(|k| k as f64 * sample_time_secs)
            .collect();
        let sim = rerun::TimeColumn::new_duration_secs(
            TIMELINE,
            run.iter().map(|t| self.offset_secs + t),
        );
        let run = rerun::TimeColumn::new_duration_secs(RUN_TIMELINE, run.iter().copied());
        let columns = rerun::Scalars::new(values.iter().copied())
            .columns_of_unit_batches()
            .map_err(rec_err)?;
        rec.send_columns(path, [sim, run], columns).map_err(rec_err)
    }

    /// Send a layout planned before anything ran (see `plan`), so that the recording opens
    /// on its tabs while it loads; the layout of what was logged replaces it at the end.
    pub fn send_planned_layout(&self, planned: &Inventory) -> Result<()> {
        let Some(rec) = &self.rec else { return Ok(()) };
        let Some(root) = layout(planned) else {
            return Ok(());
        };
        let n = self.layouts_sent.get();
        self.layouts_sent.set(n + 1);
        super::blueprint::send(rec, APP_ID, &self.recording_id, n, &root, TIMELINE)
    }

    /// Send the layout of what has been logged so far to a live viewer (a file gets it once,
    /// when the stream closes).
    pub fn stage_done(&self) -> Result<()> {
        if self.live {
            self.send_layout()?;
        }
        Ok(())
    }

    fn send_layout(&self) -> Result<()> {
        let Some(rec) = &self.rec else { return Ok(()) };
        let Some(root) = layout(&self.inventory.borrow()) else {
            return Ok(());
        };
        let n = self.layouts_sent.get();
        self.layouts_sent.set(n + 1);
        super::blueprint::send(rec, APP_ID, &self.recording_id, n, &root, TIMELINE)
    }

    /// Move the timeline past an experiment of `duration_secs`.
    pub fn end_experiment(&mut self, duration_secs: f64) {
        self.offset_secs += duration_secs;
    }

    /// Flush and close the stream, reporting errors (dropping does the same silently).
    pub fn finish(mut self) -> Result<()> {
        self.send_layout()?;
        match self.rec.take() {
            Some(rec) => close(rec),
            None => Ok(()),
        }
    }
}

/// Fail fast, with a hint, when nothing listens at a viewer URL such as
/// `rerun+http://127.0.0.1:9876/proxy`.
fn check_viewer(url: &str) -> Result<()> {
    use std::net::{TcpStream, ToSocketAddrs};
    let host_port = url
        .split("://")
        .nth(1)
        .unwrap_or(url)
        .split('/')
        .next()
        .unwrap_or_default();
    let unreachable = |why: &str, source: Option<Cause>| {
        Error::Recording {
        message: format!(
            "no Rerun viewer at {url} ({why}); start one with `rerun`, or use --spawn, --rrd FILE or --no-rrd"
        ),
        source,
    }
    };
    let addrs: Vec<_> = host_port
        .to_socket_addrs()
        .map_err(|e| unreachable("its address does not resolve", Some(e.into())))?
        .collect();
    let timeout = std::time::Duration::from_secs(2);
    if addrs
        .iter()
        .any(|a| TcpStream::connect_timeout(a, timeout).is_ok())
    {
        Ok(())
    } else {
        Err(unreachable("nothing accepts connections there", None))
    }
}

/// How long a viewer may take to accept the data before the run gives up on it.
const FLUSH_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(20);

/// Flush within `FLUSH_TIMEOUT`; a viewer that never answers must not hang the run, so on a
/// timeout the stream is disconnected (dropping it then returns at once).
fn close(rec: RecordingStream) -> Result<()> {
    let flushed = rec.flush_with_timeout(FLUSH_TIMEOUT);
    if flushed.is_err() {
        rec.disconnect();
    }
    flushed.map_err(|e| {
        Error::recording(
            format!(
                "flushing failed (no viewer took the data within {} s: is it running?)",
                FLUSH_TIMEOUT.as_secs()
            ),
            e,
        )
    })
}

impl Drop for Recorder {
    fn drop(&mut self) {
        if self.rec.is_some() {
            // A failed run still opens on the layout of what it logged.
            let _ = self.send_layout();
        }
        if let Some(rec) = self.rec.take() {
            // Best effort on error paths; `finish` reports failures on the normal path.
            let _ = close(rec);
        }
    }
}

/// The mesh visuals, as static assets placed by a static transform; returns a warning per
/// mesh that could not be read.
fn log_meshes(rec: &RecordingStream, robot: &str, shapes: &[VisualShape]) -> Result<Vec<String>> {
    let mut warnings = Vec::new();
    for (i, s) in shapes.iter().enumerate() {
        let Shape::Mesh {
            path,
            scale,
            color_rgba,
        } = &s.shape
        else {
            continue;
        };
        let asset = match rerun::Asset3D::from_file_path(path) {
            Ok(a) => a,
            Err(e) => {
                warnings.push(format!(
                    "link `{}`: mesh `{}` could not be read ({e}); the link is drawn without it",
                    s.link,
                    path.display()
                ));
                continue;
            }
        };
        let asset = match color_rgba {
            Some([r, g, b, a]) => {
                asset.with_albedo_factor(rerun::Rgba32::from_unmultiplied_rgba(*r, *g, *b, *a))
            }
            None => asset,
        };
        let entity = format!("world/{robot}/{}/visual{i}", s.link);
        let origin = rerun::Transform3D::from_translation_rotation(
            s.translation,
            rerun::Quaternion::from_xyzw(s.rotation_xyzw),
        )
        .with_scale(*scale);
        rec.log_static(entity.as_str(), &origin).map_err(rec_err)?;
        rec.log_static(entity.as_str(), &asset).map_err(rec_err)?;
    }
    Ok(warnings)
}

/// One link's boxes, cylinders and spheres, each kind as one archetype at the link.
fn log_primitives(
    rec: &RecordingStream,
    robot: &str,
    link: &str,
    shapes: &[VisualShape],
) -> Result<()> {
    let path = format!("world/{robot}/{link}");
    let mine = || shapes.iter().filter(|s| s.link == link);
    let quat = |r: [f32; 4]| rerun::Quaternion::from_xyzw(r);
    let boxes: Vec<_> = mine()
        .filter_map(|s| match s.shape {
            Shape::Box { half_extents } => Some((s, half_extents)),
            _ => None,
        })
        .collect();
    if !boxes.is_empty() {
        let arch = rerun::Boxes3D::from_centers_and_half_sizes(
            boxes.iter().map(|(s, _)| s.translation),
            boxes.iter().map(|(_, h)| *h),
        )
        .with_quaternions(boxes.iter().map(|(s, _)| quat(s.rotation_xyzw)))
        .with_colors([rerun::Color::from_rgb(90, 140, 200)])
        .with_fill_mode(rerun::FillMode::Solid);
        rec.log_static(path.as_str(), &arch).map_err(rec_err)?;
    }
    let cyl: Vec<_> = mine()
        .filter_map(|s| match s.shape {
            Shape::Cylinder { radius, length } => Some((s, radius, length)),
            _ => None,
        })
        .collect();
    if !cyl.is_empty() {
        let arch = rerun::Cylinders3D::from_lengths_and_radii(
            cyl.iter().map(|c| c.2),
            cyl.iter().map(|c| c.1),
        )
        .with_centers(cyl.iter().map(|c| c.0.translation))
        .with_quaternions(cyl.iter().map(|c| quat(c.0.rotation_xyzw)))
        .with_colors([rerun::Color::from_rgb(200, 160, 90)])
        .with_fill_mode(rerun::FillMode::Solid);
        rec.log_static(path.as_str(), &arch).map_err(rec_err)?;
    }
    let sph: Vec<_> = mine()
        .filter_map(|s| match s.shape {
            Shape::Sphere { radius } => Some((s, radius)),
            _ => None,
        })
        .collect();
    if !sph.is_empty() {
        let arch = rerun::Ellipsoids3D::from_centers_and_radii(
            sph.iter().map(|c| c.0.translation),
            sph.iter().map(|c| c.1),
        )
        .with_colors([rerun::Color::from_rgb(160, 200, 120)])
        .with_fill_mode(rerun::FillMode::Solid);
        rec.log_static(path.as_str(), &arch).map_err(rec_err)?;
    }
    Ok(())
}
