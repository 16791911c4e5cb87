//! Recordings decoded back: every stage of every shipped scenario holds its documented
//! entities with the right sample counts, `inspect` agrees with a decoder walk, URDF meshes are
//! logged once beneath their links, a failed run leaves a valid file, same seed same content.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use plantbench::record::inspect::{inspect, RecordingInfo};
use plantbench::record::stages::entity_name;
use plantbench::run::Scenario;
use plantbench::run::{run_scenario, RunOptions, RunOutcome};

fn run_recorded(path: &Path, out: &Path) -> (Scenario, RunOutcome) {
    let s = Scenario::load(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let outcome = run_scenario(
        &s,
        &RunOptions {
            out_dir: out.to_path_buf(),
            sink: None,
            progress: false,
        },
    )
    .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (s, outcome)
}

fn samples(info: &RecordingInfo, path: &str) -> usize {
    info.entity(path).map_or(0, |e| e.samples)
}

fn shipped() -> Vec<PathBuf> {
    let mut v: Vec<_> = std::fs::read_dir(common::root().join("scenarios"))
        .expect("scenarios/")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    v
}

/// Every stage the scenario ran is in its recording with the documented entities.
fn check_recording(s: &Scenario, outcome: &RunOutcome) {
    let rrd = outcome.recording.as_ref().expect("a recording");
    let info = inspect(rrd).expect("decodes");
    let name = &s.file.name;
    assert_eq!(info.scenario.as_deref(), Some(name.as_str()));
    assert_eq!(info.seed, Some(s.file.seed));
    assert_eq!(
        info.layouts, 2,
        "{name}: the planned layout and the final one"
    );
    let timelines: BTreeSet<&str> = info.timelines.iter().map(|t| t.name.as_str()).collect();
    assert!(
        timelines.contains("sim_time") && timelines.contains("run_time"),
        "{name}: {timelines:?}"
    );
    assert!(!timelines.contains("log_time"));
    // Experiments: every channel, one sample per sample of the record (+ its static name).
    for e in &outcome.summary.experiments {
        for c in &e.channels {
            let found = ["outputs", "inputs"]
                .iter()
                .map(|g| samples(&info, &format!("/{g}/{}/{}", e.name, c.name)))
                .max()
                .unwrap_or(0);
            assert_eq!(found, e.samples, "{name}: {}/{}", e.name, c.name);
        }
    }
    // A servomotor has no scene to draw; arms and tendon chains have.
    let drawn = s
        .robot
        .as_ref()
        .filter(|r| !matches!(r, plantbench::scenario::robot::Robot::Servomotor(_)));
    if let Some(robot) = drawn {
        let total: usize = s.experiments.iter().map(|e| e.samples).sum::<usize>()
            + s.controls
                .iter()
                .filter(|c| {
                    matches!(
                        c.plant,
                        plantbench::scenario::control::ControlPlantSpec::Robot
                    )
                })
                .map(|c| c.samples)
                .sum::<usize>();
        let links: Vec<_> = info
            .entities
            .iter()
            .filter(|e| e.path.starts_with(&format!("/world/{}/", robot.name())) && e.samples > 0)
            .collect();
        assert!(!links.is_empty(), "{name}: the robot is drawn");
        // Link poses every sample; overlays (tendons, arc) may skip samples they cannot draw.
        assert!(
            links.iter().any(|l| l.samples == total),
            "{name}: {total} poses"
        );
    }
    // Identification: overlays of the validation record's length, plots where they apply.
    for (t, spec) in outcome.traces.identify.iter().zip(&s.file.identify) {
        let root = format!("/identify/{}", entity_name(&t.name));
        assert!(
            info.entity(&format!("{root}/summary")).is_some(),
            "{name}: {root}"
        );
        for v in &t.validations {
            let base = format!("{root}/{}", entity_name(&v.record));
            let n = v.measured.len();
            assert!(n > 0);
            for leaf in ["measured", "simulated", "residual"] {
                assert_eq!(
                    samples(&info, &format!("{base}/{leaf}")),
                    n,
                    "{name}: {base}/{leaf}"
                );
            }
            assert_eq!(
                samples(&info, &format!("{base}/predicted")),
                v.predicted.as_ref().map_or(0, |_| n)
            );
            assert_eq!(
                samples(&info, &format!("{base}/hw_simulated")),
                v.hw_simulated.as_ref().map_or(0, |_| n)
            );
            // A named record, not preprocessed, is scored whole.
            if spec.preprocess.is_none() {
                if let Some(e) = outcome
                    .summary
                    .experiments
                    .iter()
                    .find(|e| e.name == v.record)
                {
                    assert_eq!(n, e.samples, "{name}: {base} has the record's length");
                }
            }
        }
        let has = |p: &str| {
            info.entities
                .iter()
                .any(|e| e.path.starts_with(&format!("{root}/{p}/")))
        };
        assert_eq!(
            has("landscape"),
            !t.landscape.is_empty(),
            "{name}: {root} landscape"
        );
        assert_eq!(has("pole_zero"), !t.pole_zero.is_empty());
        assert_eq!(has("nonlinearities"), !t.hw_curves.is_empty());
        assert_eq!(has("correlation"), !t.correlation.is_empty());
        if let Some(sel) = t.landscape.iter().find(|p| p.selected) {
            assert_eq!(Some(&sel.label), t.selected.as_ref());
        }
        // The selected model's residual analysis per record; the Bode plot per input.
        for r in t.residuals.iter().filter(|r| r.selected) {
            let base = format!("{root}/residuals/{}", entity_name(&r.record));
            assert!(
                info.entity(&format!("{base}/autocorrelation/r_e"))
                    .is_some(),
                "{name}: {base}"
            );
            for u in r.residuals.cross_correlation.keys() {
                let e = format!("{base}/cross_correlation/{}/r_eu", entity_name(u));
                assert!(info.entity(&e).is_some(), "{name}: {e}");
            }
        }
        for u in t.bode.iter().flat_map(|b| &b.inputs) {
            for q in ["gain", "phase"] {
                let plot = format!("{root}/bode/{}/{q}/", entity_name(u));
                assert!(
                    info.entities.iter().any(|e| e.path.starts_with(&plot)),
                    "{name}: {plot}"
                );
            }
        }
    }
    // Control: every run on run_time from 0, reference, output, gains where present.
    for (c, run) in outcome.traces.control.iter().zip(&s.controls) {
        assert_eq!(c.run, run.name);
        for l in &c.loops {
            for p in [
                format!("/outputs/{}/{}", c.run, l.output),
                format!("/references/{}/{}", c.run, l.output),
                format!("/inputs/{}/{}", c.run, l.input),
            ] {
                let e = info.entity(&p).unwrap_or_else(|| panic!("{name}: {p}"));
                assert_eq!(e.samples, run.samples, "{name}: {p}");
                assert!(e.timelines.contains(&"run_time".to_string()));
            }
            for g in &l.gains {
                assert_eq!(
                    samples(
                        &info,
                        &format!("/controller/{}/{}_{}", c.run, l.output, g.name)
                    ),
                    run.samples
                );
            }
        }
    }
    // run_time restarts for every record: it never exceeds the longest record.
    let longest = outcome
        .summary
        .experiments
        .iter()
        .map(|e| e.duration_secs)
        .chain(
            s.controls
                .iter()
                .map(|c| c.samples as f64 * s.file.simulation.sample_time_secs),
        )
        .fold(0.0, f64::max);
    let run_time = info
        .timelines
        .iter()
        .find(|t| t.name == "run_time")
        .expect("run_time");
    assert_eq!(run_time.min, 0.0);
    assert!(
        run_time.max < longest + 1e-9,
        "{name}: run_time up to {} > {longest}",
        run_time.max
    );
}

#[test]
fn every_shipped_recording_holds_each_stage_it_ran() {
    let out = common::tempdir();
    let mut stages = BTreeSet::new();
    for path in shipped() {
        let (s, outcome) = run_recorded(&path, out.path());
        if !s.experiments.is_empty() || !s.datasets.is_empty() {
            stages.insert("experiments");
        }
        if !outcome.traces.identify.is_empty() {
            stages.insert("identification");
        }
        if !outcome.traces.control.is_empty() {
            stages.insert("control");
        }
        check_recording(&s, &outcome);
        // Keep the temp folder small: the tendon recordings are tens of MB.
        let _ = std::fs::remove_file(outcome.recording.as_ref().expect("rrd"));
    }
    assert_eq!(
        stages.len(),
        3,
        "the shipped scenarios cover every stage: {stages:?}"
    );
}

#[test]
fn inspect_command_prints_the_listing_as_text_and_json() {
    let out = common::tempdir();
    let (s, outcome) = run_recorded(
        &common::root().join("scenarios/scara_quickstart.toml"),
        out.path(),
    );
    let rrd = outcome.recording.expect("rrd");
    let info = inspect(&rrd).expect("inspects");
    // The command line prints the same listing as JSON.
    let cli = std::process::Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(["inspect", "--json", &rrd.to_string_lossy()])
        .output()
        .expect("runs");
    assert!(
        cli.status.success(),
        "{}",
        String::from_utf8_lossy(&cli.stderr)
    );
    let json: serde_json::Value = serde_json::from_slice(&cli.stdout).expect("JSON");
    assert_eq!(json, serde_json::to_value(&info).expect("serialises"));
    assert_eq!(json["scenario"], "scara_quickstart");
    assert_eq!(json["seed"], s.file.seed);
    let text = std::process::Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(["inspect", &rrd.to_string_lossy()])
        .output()
        .expect("runs");
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(text.contains("scenario scara_quickstart"), "{text}");
    assert!(text
        .lines()
        .any(|l| l.contains("/outputs/") && l.contains("samples")));
}

#[test]
fn inspect_agrees_with_a_decoder_walk() {
    let out = common::tempdir();
    let (s, outcome) = run_recorded(
        &common::root().join("scenarios/scara_control.toml"),
        out.path(),
    );
    let rrd = outcome.recording.expect("rrd");
    let bytes = std::fs::read(&rrd).expect("rrd");
    let (rows, timelines) = common::recording_rows(&bytes);
    let info = inspect(&rrd).expect("inspects");
    let listed: BTreeMap<String, usize> = info
        .entities
        .iter()
        .map(|e| (e.path.clone(), e.samples + e.static_rows))
        .collect();
    assert_eq!(listed, rows);
    let names: BTreeSet<String> = info.timelines.iter().map(|t| t.name.clone()).collect();
    assert_eq!(names, timelines);
    assert_eq!(
        info.recording_id.as_deref(),
        Some(format!("{}-seed{}", s.file.name, s.file.seed).as_str())
    );
    // A file that is no recording is refused with its name.
    let bad = common::write(out.path(), "bad.rrd", "not a recording");
    let e = inspect(&bad).expect_err("refused").to_string();
    assert!(e.contains("bad.rrd"), "{e}");
}

/// Binary STL of one triangle.
fn stl_triangle() -> Vec<u8> {
    let mut b = vec![0u8; 80];
    b.extend(1u32.to_le_bytes());
    for v in [
        0.0f32, 0.0, 1.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.0, 0.0, 0.1, 0.0,
    ] {
        b.extend(v.to_le_bytes());
    }
    b.extend(0u16.to_le_bytes());
    b
}

const OBJ: &str = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nf 1 2 3\n";

fn mesh_robot(dir: &Path) -> PathBuf {
    let pkg = dir.join("fixture_description");
    std::fs::create_dir_all(pkg.join("urdf")).expect("dirs");
    std::fs::create_dir_all(pkg.join("meshes")).expect("dirs");
    std::fs::write(pkg.join("meshes/base.stl"), stl_triangle()).expect("stl");
    std::fs::write(pkg.join("meshes/arm.obj"), OBJ).expect("obj");
    let inertial = r#"<inertial><mass value="0.5"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>"#;
    let urdf = format!(
        r#"<robot name="meshy">
  <material name="red"><color rgba="1 0 0 1"/></material>
  <link name="base">{inertial}
    <visual><origin xyz="0 0 0.05"/><geometry><mesh filename="../meshes/base.stl" scale="2 2 2"/></geometry><material name="red"/></visual>
    <collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision>
  </link>
  <link name="arm">{inertial}
    <visual><geometry><mesh filename="package://fixture_description/meshes/arm.obj"/></geometry></visual>
    <visual><geometry><mesh filename="package://fixture_description/meshes/missing_tool.stl"/></geometry></visual>
  </link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/></joint>
</robot>"#
    );
    std::fs::write(pkg.join("urdf/meshy.urdf"), urdf).expect("urdf");
    let sidecar = r#"name = "meshy"
urdf = "meshy.urdf"
[[joints]]
joint = "j1"
input = "v1"
output = "q1"
actuator = { kind = "dc_motor", supply_voltage_v = 12.0, resistance_ohm = 2.0, torque_constant_nm_per_a = 0.025, back_emf_v_s_per_rad = 0.025, rotor_inertia_kg_m2 = 3.0e-6, gear_ratio = 100.0, efficiency_positive = 0.9, efficiency_negative = 0.9 }
"#;
    common::write(&pkg.join("urdf"), "meshy.toml", sidecar)
}

#[test]
fn urdf_meshes_are_recorded_once_beneath_moving_links() {
    let dir = common::tempdir();
    let robot = mesh_robot(dir.path());
    let text = format!(
        "name = \"meshy_run\"\nseed = 3\nrobot = \"{}\"\n[simulation]\ngravity_m_s2 = [0.0, 0.0, 0.0]\n\n[[experiments]]\nname = \"spin\"\nduration_secs = 0.3\n[[experiments.channels]]\ninput = \"v1\"\nsignal = {{ kind = \"constant\", value = 6.0 }}\n",
        robot.display()
    );
    let path = common::write(dir.path(), "meshy_run.toml", &text);
    let (s, outcome) = run_recorded(&path, &dir.path().join("results"));
    let n = s.experiments[0].samples;
    // The missing mesh is named, with where it was looked for.
    let warning = outcome
        .warnings
        .iter()
        .find(|w| w.contains("missing_tool.stl"))
        .unwrap_or_else(|| panic!("no warning in {:?}", outcome.warnings));
    assert!(
        warning.contains("meshy.urdf") && warning.contains("arm"),
        "{warning}"
    );
    let info = inspect(outcome.recording.as_ref().expect("rrd")).expect("inspects");
    let visuals: Vec<_> = info
        .entities
        .iter()
        .filter(|e| e.path.contains("/visual"))
        .collect();
    assert_eq!(
        visuals.len(),
        2,
        "one entity per drawable mesh: {visuals:#?}"
    );
    for v in &visuals {
        // Logged once: static asset and static placement, no samples.
        assert_eq!(v.samples, 0, "{v:?}");
        assert_eq!(v.static_rows, 2, "{v:?}");
        assert!(v.components.iter().any(|c| c == "Asset3D:blob"), "{v:?}");
        assert!(
            v.components.iter().any(|c| c == "Transform3D:translation"),
            "{v:?}"
        );
    }
    assert!(info.entity("/world/meshy/base/visual0").is_some());
    assert!(info.entity("/world/meshy/arm/visual1").is_some());
    // The links carry the motion: one pose per sample; the STL link draws its visual, not
    // its collision box.
    for link in ["/world/meshy/base", "/world/meshy/arm"] {
        let e = info.entity(link).expect(link);
        assert_eq!(e.samples, n, "{link}");
        assert!(
            !e.components.iter().any(|c| c.starts_with("Boxes3D")),
            "{e:?}"
        );
    }
    // The asset is the file's bytes.
    let blob = asset_blob(
        outcome.recording.as_ref().expect("rrd"),
        "/world/meshy/base/visual0",
    );
    assert_eq!(blob, stl_triangle());
    // Loaded on its own, the sidecar's roots are the current folder and its own: allow the
    // fixture's folder, which holds the meshes beside urdf/.
    let text = std::fs::read_to_string(&robot).expect("sidecar");
    let access = plantbench::scenario::access::Access::around(&robot, &[dir.path().to_path_buf()]);
    let model =
        plantbench::scenario::robot::RobotDescription::from_text_within(&robot, text, &access)
            .expect("loads")
            .model;
    let base = &model.links[0].shapes[0];
    match &base.shape {
        plantbench::plant::Shape::Mesh {
            scale,
            color_rgba,
            path,
        } => {
            assert_eq!(*scale, [2.0, 2.0, 2.0]);
            assert_eq!(*color_rgba, Some([255, 0, 0, 255]));
            assert!(path.ends_with("meshes/base.stl"), "{}", path.display());
        }
        other => panic!("the visual, not the collision box: {other:?}"),
    }
    assert!((base.origin.translation.vector.z - 0.05).abs() < 1e-12);
}

/// The bytes of the `Asset3D` logged at `entity`.
fn asset_blob(rrd: &Path, entity: &str) -> Vec<u8> {
    use re_chunk::external::arrow::array::{Array, AsArray};
    use re_chunk::external::arrow::datatypes::UInt8Type;
    let bytes = std::fs::read(rrd).expect("rrd");
    let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(&bytes[..]))
        .expect("decodes");
    for msg in decoder {
        if let re_log_types::LogMsg::ArrowMsg(_, arrow) = msg.expect("message") {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            if chunk.entity_path().to_string() != entity {
                continue;
            }
            for (id, c) in chunk.components().iter() {
                if *id == "Asset3D:blob" {
                    let blob = c.list_array.values().as_list::<i32>();
                    assert_eq!(blob.len(), 1);
                    return blob.values().as_primitive::<UInt8Type>().values().to_vec();
                }
            }
        }
    }
    panic!("no Asset3D at {entity}")
}

#[test]
fn a_failed_run_leaves_a_valid_recording_of_what_ran() {
    let dir = common::tempdir();
    let robot = common::root().join("robots/scara/scara.toml");
    let text = format!(
        "name = \"div\"\nseed = 1\nrobot = \"{}\"\n[simulation]\nphysics_dt_secs = 0.001\nsample_time_secs = 0.01\ndrive = \"torque\"\n\n[[experiments]]\nname = \"fine\"\nduration_secs = 0.2\n\n[[experiments]]\nname = \"blows_up\"\nduration_secs = 0.2\n[[experiments.channels]]\ninput = \"v1\"\nsignal = {{ kind = \"constant\", value = 1e12 }}\n",
        robot.display()
    );
    let path = common::write(dir.path(), "div.toml", &text);
    let s = Scenario::load(&path).expect("loads");
    let e = run_scenario(
        &s,
        &RunOptions {
            out_dir: dir.path().join("results"),
            sink: None,
            progress: false,
        },
    )
    .expect_err("diverges");
    assert!(format!("{e:?}").contains("blows_up"), "{e:?}");
    let rrd = dir.path().join("results/div.failed/div.rrd");
    let info = inspect(&rrd).expect("the partial recording decodes");
    assert_eq!(info.scenario.as_deref(), Some("div"));
    assert_eq!(info.layouts, 2, "planned, then the layout of what ran");
    assert_eq!(samples(&info, "/outputs/fine/q1"), 20);
    assert!(info.entity("/outputs/blows_up/q1").is_none());
    // The robot moved through the first experiment and the start of the second.
    assert!(samples(&info, "/world/scara/link1") >= 20);
}

/// What a recording holds, row by row, without row and chunk ids (which carry the wall
/// clock) and without chunk boundaries (the batcher cuts chunks by wall time).
fn content(path: &Path) -> Vec<String> {
    let bytes = std::fs::read(path).expect("rrd");
    let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(&bytes[..]))
        .expect("decodes");
    let mut out = Vec::new();
    for msg in decoder {
        if let re_log_types::LogMsg::ArrowMsg(store, arrow) = msg.expect("message") {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            let mut timelines: Vec<_> = chunk.timelines().iter().collect();
            timelines.sort_by_key(|(n, _)| n.to_string());
            let mut comps: Vec<_> = chunk.components().iter().collect();
            comps.sort_by_key(|(id, _)| id.to_string());
            for row in 0..chunk.num_rows() {
                let times: Vec<String> = timelines
                    .iter()
                    .map(|(n, c)| format!("{n}={}", c.times_raw()[row]))
                    .collect();
                let values: Vec<String> = comps
                    .iter()
                    .map(|(id, c)| format!("{id}={:?}", c.list_array.value(row)))
                    .collect();
                out.push(format!(
                    "{:?} {} {} {times:?} {values:?}",
                    store.kind(),
                    store.recording_id(),
                    chunk.entity_path()
                ));
            }
        }
    }
    out.sort();
    out
}

#[test]
fn same_seed_gives_the_same_recorded_content() {
    let path = common::root().join("scenarios/scara_quickstart.toml");
    let (a, b) = (common::tempdir(), common::tempdir());
    let (_, ra) = run_recorded(&path, a.path());
    let (_, rb) = run_recorded(&path, b.path());
    let (fa, fb) = (ra.recording.expect("rrd"), rb.recording.expect("rrd"));
    let (ca, cb) = (content(&fa), content(&fb));
    assert!(ca.len() > 50);
    assert!(
        ca.iter().any(|c| c.starts_with("Blueprint")),
        "the layout is compared too"
    );
    assert_eq!(ca.len(), cb.len(), "as many rows");
    if let Some((x, y)) = ca.iter().zip(&cb).find(|(x, y)| x != y) {
        let cut = |s: &str| s.chars().take(400).collect::<String>();
        panic!(
            "rows differ between two runs of one seed:\n{}\n{}",
            cut(x),
            cut(y)
        );
    }
    let same_bytes = std::fs::read(&fa).expect("a") == std::fs::read(&fb).expect("b");
    println!("byte-identical files: {same_bytes}");
}

/// The first static value of `C` at `entity` (component `component`), decoded.
fn static_batch<C: rerun::Component>(
    rrd: &Path,
    entity: &str,
    component: rerun::ComponentDescriptor,
) -> Vec<C> {
    let bytes = std::fs::read(rrd).expect("rrd");
    let decoder = re_log_encoding::DecoderApp::decode_eager(std::io::BufReader::new(&bytes[..]))
        .expect("decodes");
    for msg in decoder {
        if let re_log_types::LogMsg::ArrowMsg(_, arrow) = msg.expect("message") {
            let chunk = re_chunk::Chunk::from_arrow_msg(&arrow).expect("chunk");
            if chunk.entity_path().to_string() != entity {
                continue;
            }
            if let Some(batch) = chunk.component_batch::<C>(component.component, 0) {
                return batch.expect("deserialises");
            }
        }
    }
    panic!("no {} at {entity}", component.component)
}

/// Length of each 1-D tensor of a bar chart: its values and its abscissa.
fn bar_lengths(rrd: &Path, entity: &str) -> (usize, usize) {
    let len = |d: rerun::ComponentDescriptor| {
        let t = static_batch::<rerun::components::TensorData>(rrd, entity, d);
        assert_eq!(t.len(), 1, "{entity}");
        assert_eq!(t[0].0.shape.len(), 1, "{entity}: one-dimensional");
        t[0].0.shape[0] as usize
    };
    (
        len(rerun::BarChart::descriptor_values()),
        len(rerun::BarChart::descriptor_abscissa()),
    )
}

/// Points of each strip of a 2D plot series.
fn strip_lengths(rrd: &Path, entity: &str) -> Vec<usize> {
    static_batch::<rerun::components::LineStrip2D>(
        rrd,
        entity,
        rerun::LineStrips2D::descriptor_strips(),
    )
    .iter()
    .map(|s| s.0.len())
    .collect()
}

#[test]
fn residual_and_bode_diagnostics_are_recorded_with_every_value() {
    use common::diagnostics;
    use plantbench::record::{Recorder, Sink};
    let dir = common::tempdir();
    let rrd = dir.path().join("diag.rrd");
    let inputs = ["r", "u2"];
    let mut t = diagnostics::traces("servo", &inputs);
    let selected = "ARMAX na=2 nb=[2] nc=1 nk=[1]";
    diagnostics::fill(&mut t, &["smooth", "prbs"], selected, false);
    for r in t.residuals.iter_mut().filter(|r| r.record == "prbs") {
        r.residuals.closed_loop = true;
    }
    {
        let mut rec = Recorder::new(
            plantbench::record::rerun_log::APP_ID,
            "diag-seed1",
            &Sink::File(rrd.clone()),
            ("diag", 1, "name = \"diag\""),
            true,
        )
        .expect("opens");
        rec.log_identify(&t).expect("logs");
        rec.finish().expect("closes");
    }
    // To look at it: PLANTBENCH_KEEP_RRD=/tmp/diag.rrd, then render it with the viewer.
    if let Ok(keep) = std::env::var("PLANTBENCH_KEEP_RRD") {
        std::fs::copy(&rrd, keep).expect("kept");
    }
    let info = inspect(&rrd).expect("decodes");
    let lags = 25;
    // The selected model's correlations only: autocorrelation 0..=M, each input's
    // cross-correlation -M..=M, and each band as two bars (up and down).
    let resid: Vec<&str> = info
        .entities
        .iter()
        .map(|e| e.path.as_str())
        .filter(|p| p.starts_with("/identify/servo/residuals/"))
        .collect();
    assert_eq!(resid.len(), 2 * (2 + 2 * inputs.len()), "{resid:?}");
    for record in ["smooth", "prbs"] {
        let base = format!("/identify/servo/residuals/{record}");
        let auto = format!("{base}/autocorrelation");
        assert_eq!(
            bar_lengths(&rrd, &format!("{auto}/r_e")),
            (lags + 1, lags + 1)
        );
        assert_eq!(bar_lengths(&rrd, &format!("{auto}/band_99")), (2, 2));
        for u in inputs {
            let cross = format!("{base}/cross_correlation/{u}");
            assert_eq!(
                bar_lengths(&rrd, &format!("{cross}/r_eu")),
                (2 * lags + 1, 2 * lags + 1)
            );
            assert_eq!(bar_lengths(&rrd, &format!("{cross}/band_99")), (2, 2));
        }
    }
    // Bode: per input a gain and a phase plot holding every curve's points; etfe's point at
    // -200 dB is left off the gain plot.
    let bode = t.bode.as_ref().expect("bode");
    for u in inputs {
        for q in ["gain", "phase"] {
            let plot = format!("/identify/servo/bode/{u}/{q}/series");
            for c in &bode.curves {
                // Models are named by their structure, short beside the plot.
                let name = match c.kind {
                    plantbench::report::traces::BodeKind::Model => {
                        c.label.split(' ').next().expect("a word")
                    }
                    _ => c.label.as_str(),
                };
                let entity = format!("{plot}/{}", entity_name(name));
                let n = c.frf.frequencies_hz.len();
                if c.kind == plantbench::report::traces::BodeKind::Etfe {
                    let label = if q == "gain" {
                        "etfe (1 off scale)"
                    } else {
                        "etfe"
                    };
                    let dots = static_batch::<rerun::components::Position2D>(
                        &rrd,
                        &format!("{plot}/{}", entity_name(label)),
                        rerun::Points2D::descriptor_positions(),
                    );
                    assert_eq!(dots.len(), n - usize::from(q == "gain"), "{entity}");
                } else {
                    assert_eq!(strip_lengths(&rrd, &entity), vec![n], "{entity}");
                }
            }
            let band = format!("{plot}/{}", entity_name("excited band 0.100 - 10.000 Hz"));
            assert_eq!(
                strip_lengths(&rrd, &band),
                vec![2, 2],
                "the band's two edges"
            );
        }
    }
    // The layout has bar chart views for them, in tabs beside the fits.
    let rows = content(&rrd);
    for want in ["BarChart", "Residuals", "Bode", "Fits"] {
        assert!(
            rows.iter()
                .any(|r| r.starts_with("Blueprint") && r.contains(want)),
            "no {want} in the layout"
        );
    }
}
