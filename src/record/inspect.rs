//! What a recording holds, without a viewer: entities with their sample counts and
//! timelines, the timelines' ranges, the scenario's name and seed (`plantbench inspect`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use rerun::external::arrow::array::{Array, AsArray};
use rerun::external::arrow::datatypes::UInt64Type;
use rerun::external::re_log_types::{LogMsg, StoreKind};
use serde::Serialize;

use super::rerun_log::{INFO_NAME, INFO_SEED, SCENARIO_INFO};
use crate::error::{Error, Result};

/// One entity of the recording store.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct EntityInfo {
    /// The entity path, e.g. `/outputs/step/q1`.
    pub path: String,
    /// Rows on timelines: samples of a time series, poses of a link.
    pub samples: usize,
    /// Static rows (names, shapes, meshes, documents).
    pub static_rows: usize,
    /// The timelines its samples are on.
    pub timelines: Vec<String>,
    /// The components it holds (e.g. `Scalars:scalars`), sorted.
    pub components: Vec<String>,
}

/// One timeline and the range its samples span.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TimelineInfo {
    /// e.g. `sim_time`.
    pub name: String,
    /// Earliest sample [s] (duration timelines) or index (sequences).
    pub min: f64,
    /// Latest sample.
    pub max: f64,
}

/// What [`inspect`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordingInfo {
    /// The file read.
    pub file: String,
    /// The recording id (`<scenario>-seed<seed>`).
    pub recording_id: Option<String>,
    /// The application id.
    pub application_id: Option<String>,
    /// The scenario's name, from `/scenario/info`.
    pub scenario: Option<String>,
    /// The scenario's seed, from `/scenario/info`.
    pub seed: Option<u64>,
    /// Timelines of the recording store.
    pub timelines: Vec<TimelineInfo>,
    /// Entities of the recording store, sorted by path.
    pub entities: Vec<EntityInfo>,
    /// Blueprint (layout) stores in the file.
    pub layouts: usize,
}

impl RecordingInfo {
    /// The entity at `path`, if the recording holds it.
    pub fn entity(&self, path: &str) -> Option<&EntityInfo> {
        self.entities.iter().find(|e| e.path == path)
    }

    /// A plain-text listing, one entity a line.
    pub fn to_text(&self) -> String {
        let mut out = format!("recording {}\n", self.file);
        let opt = |s: &Option<String>| s.clone().unwrap_or_else(|| "-".into());
        out.push_str(&format!(
            "  scenario {}  seed {}  recording id {}\n",
            opt(&self.scenario),
            self.seed.map_or("-".to_string(), |s| s.to_string()),
            opt(&self.recording_id)
        ));
        out.push_str(&format!("  layouts {}\n", self.layouts));
        for t in &self.timelines {
            out.push_str(&format!(
                "  timeline {:<10} {} .. {}\n",
                t.name, t.min, t.max
            ));
        }
        out.push_str(&format!("  {} entities:\n", self.entities.len()));
        for e in &self.entities {
            out.push_str(&format!(
                "    {:<60} {:>8} samples {:>3} static  [{}]\n",
                e.path,
                e.samples,
                e.static_rows,
                e.timelines.join(", ")
            ));
        }
        out
    }
}

fn bad(path: &Path, message: String) -> Error {
    Error::Recording {
        message: format!("{}: {message}", path.display()),
        source: None,
    }
}

/// Decode the recording at `path` and summarise it.
pub fn inspect(path: &Path) -> Result<RecordingInfo> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, "opening recording", e))?;
    let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(file))
        .map_err(|e| {
            bad(
                path,
                format!("not a Rerun recording this version can read ({e}); record it again"),
            )
        })?;
    let mut tally = Tally::default();
    let mut info = RecordingInfo {
        file: path.display().to_string(),
        recording_id: None,
        application_id: None,
        scenario: None,
        seed: None,
        timelines: Vec::new(),
        entities: Vec::new(),
        layouts: 0,
    };
    for msg in decoder {
        let msg = msg.map_err(|e| bad(path, format!("a message does not decode ({e})")))?;
        match msg {
            LogMsg::SetStoreInfo(s) => {
                let id = &s.info.store_id;
                if id.kind() == StoreKind::Recording {
                    info.recording_id = Some(id.recording_id().to_string());
                    info.application_id = Some(id.application_id().to_string());
                }
            }
            LogMsg::ArrowMsg(store, arrow) => {
                if store.kind() == StoreKind::Blueprint {
                    tally.blueprints.insert(store.recording_id().to_string());
                    continue;
                }
                let chunk = re_chunk::Chunk::from_arrow_msg(&arrow)
                    .map_err(|e| bad(path, format!("a chunk does not decode ({e})")))?;
                tally.add_chunk(&mut info, &chunk);
            }
            _ => {}
        }
    }
    info.layouts = tally.blueprints.len();
    info.timelines = tally
        .timelines
        .into_iter()
        .map(|(name, (min, max))| TimelineInfo { name, min, max })
        .collect();
    info.entities = tally.entities.into_values().collect();
    Ok(info)
}

/// What the recording's messages add up to, as they are read.
#[derive(Default)]
struct Tally {
    entities: BTreeMap<String, EntityInfo>,
    /// Per timeline, the smallest and largest time seen [s or sequence steps].
    timelines: BTreeMap<String, (f64, f64)>,
    /// Blueprint (layout) stores seen.
    blueprints: BTreeSet<String>,
}

impl Tally {
    /// Count a recording chunk's rows, timelines and components against its entity, and read
    /// the scenario's name and seed from the info entity.
    fn add_chunk(&mut self, info: &mut RecordingInfo, chunk: &re_chunk::Chunk) {
        let entity_path = chunk.entity_path().to_string();
        let e = self.entities.entry(entity_path.clone()).or_default();
        e.path = entity_path.clone();
        if chunk.is_static() {
            e.static_rows += chunk.num_rows();
        } else {
            e.samples += chunk.num_rows();
        }
        for (name, col) in chunk.timelines() {
            let name = name.to_string();
            if !e.timelines.contains(&name) {
                e.timelines.push(name.clone());
                e.timelines.sort();
            }
            let r = col.time_range();
            let scale = match col.timeline().typ() {
                rerun::external::re_log_types::TimeType::Sequence => 1.0,
                _ => 1e-9,
            };
            let (lo, hi) = (
                r.min().as_i64() as f64 * scale,
                r.max().as_i64() as f64 * scale,
            );
            let t = self.timelines.entry(name).or_insert((lo, hi));
            t.0 = t.0.min(lo);
            t.1 = t.1.max(hi);
        }
        for (id, column) in chunk.components().iter() {
            let c = id.to_string();
            if !e.components.contains(&c) {
                e.components.push(c.clone());
                e.components.sort();
            }
            if entity_path == SCENARIO_INFO {
                let values = column.list_array.values();
                if c == INFO_NAME {
                    if let Some(s) = values.as_string_opt::<i32>() {
                        info.scenario = (!s.is_empty()).then(|| s.value(0).to_string());
                    }
                } else if c == INFO_SEED {
                    if let Some(s) = values.as_primitive_opt::<UInt64Type>() {
                        info.seed = (!s.is_empty()).then(|| s.value(0));
                    }
                }
            }
        }
    }
}
