//! Helpers shared by the integration tests.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly
#![allow(dead_code)]

pub mod diagnostics;
pub mod summaries;
pub mod two_link;

use std::path::{Path, PathBuf};

use plantbench::scenario::robot::RobotDescription;
use plantbench::sim::{ArmOptions, ArmPlant, Drive};

pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

pub fn scara() -> RobotDescription {
    RobotDescription::load(&root().join("robots/scara/scara.toml"))
        .expect("SCARA description loads")
}

/// The SCARA in torque drive with joints 3-6 locked: a planar two-link arm.
pub fn planar_scara(solver_iterations: usize) -> ArmPlant {
    planar_scara_with(solver_iterations, [0.0, 0.0, -9.81])
}

/// As `planar_scara`, with the given gravity [m/s^2].
pub fn planar_scara_with(solver_iterations: usize, gravity_m_s2: [f64; 3]) -> ArmPlant {
    let options = ArmOptions {
        gravity_m_s2,
        physics_dt_secs: 1e-3,
        sample_time_secs: 1e-3,
        solver_iterations,
        drive: Drive::Torque,
        locked_joints: ["joint3", "joint4", "joint5", "joint6"]
            .map(String::from)
            .to_vec(),
        ..ArmOptions::default()
    };
    ArmPlant::new(scara(), options).expect("plant builds")
}

/// A fresh temporary folder.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

pub fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write fixture");
    p
}

/// Rows per entity path of the recording store (the blueprint store is separate), and the
/// timelines used.
pub fn recording_rows(
    bytes: &[u8],
) -> (
    std::collections::BTreeMap<String, usize>,
    std::collections::BTreeSet<String>,
) {
    let mut rows = std::collections::BTreeMap::<String, usize>::new();
    let mut timelines = std::collections::BTreeSet::new();
    let decoder =
        re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(bytes)).expect("decodes");
    for msg in decoder {
        let msg = msg.expect("message decodes");
        if let re_log_types::LogMsg::ArrowMsg(store, arrow) = msg {
            if store.kind() != re_log_types::StoreKind::Recording {
                continue;
            }
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            timelines.extend(chunk.timelines().keys().map(|t| t.to_string()));
            *rows.entry(chunk.entity_path().to_string()).or_default() += chunk.num_rows();
        }
    }
    (rows, timelines)
}
