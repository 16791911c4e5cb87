//! Sweeps end to end: shards cover every case once and merge to the unsharded table, resume
//! after a killed job, failed cases are kept with their reasons, overrides reach what they
//! name, and bad input fails cleanly.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)] // test code may fail loudly

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::summaries::{frf, identify, residuals, summary, write_case};
use plantbench::sweep::{merge, run_sweep, Shard, SweepOptions, SweepPlan};

/// The servomotor study scenario (fast: exact ZOH) with a `[sweep]` appended, in `dir`.
fn servo_scenario(dir: &Path, sweep: &str) -> PathBuf {
    let text = std::fs::read_to_string(common::root().join("scenarios/servomotor_excitation.toml"))
        .expect("shipped scenario");
    // The test's own sweep replaces the shipped one.
    let text = text.split("\n[sweep]").next().unwrap_or_default();
    let robots = common::root().join("robots");
    let text = text.replace("\"../robots/", &format!("\"{}/", robots.display()));
    common::write(dir, "servo.toml", &format!("{text}\n{sweep}\n"))
}

fn options(out: &Path) -> SweepOptions {
    SweepOptions {
        out_dir: out.to_path_buf(),
        jobs: 2,
        shard: Shard::default(),
        resume: false,
        record: false,
        progress: false,
        limit: None,
        allow_paths: Vec::new(),
    }
}

fn table(out: &Path, name: &str) -> Vec<u8> {
    std::fs::read(out.join(name).join("sweep.csv")).expect("sweep.csv written")
}

const SEEDS_AND_NOISE: &str =
    "[sweep]\nseeds = { count = 3, first = 20 }\n[sweep.overrides]\n\"robot.noise_std_rad\" = [0.0, 0.002]\n";

#[test]
fn shards_cover_every_case_once_and_merge_to_the_unsharded_table() {
    let dir = common::tempdir();
    let scenario = servo_scenario(dir.path(), SEEDS_AND_NOISE);
    let plan = SweepPlan::load(&scenario).unwrap();
    assert_eq!(plan.cases.len(), 6);
    let whole = dir.path().join("whole");
    run_sweep(&plan, &options(&whole)).unwrap();
    let reference = table(&whole, &plan.name);
    for n in [1, 2, 4, 6, 9] {
        let out = dir.path().join(format!("shards{n}"));
        let mut ran = vec![0usize; plan.cases.len()];
        for k in 0..n {
            let o = run_sweep(
                &plan,
                &SweepOptions {
                    shard: Shard { index: k, count: n },
                    ..options(&out)
                },
            )
            .unwrap();
            for c in plan.cases.iter().filter(|c| k == c.index % n) {
                ran[c.index] += 1;
            }
            assert_eq!(o.ran, o.selected);
        }
        assert!(ran.iter().all(|&r| r == 1), "N = {n}: {ran:?}");
        assert_eq!(table(&out, &plan.name), reference, "N = {n}");
    }
    let text = String::from_utf8(reference).unwrap();
    assert_eq!(text.lines().count(), 7, "{text}");
    assert!(
        !text.contains("pending") && !text.contains("failed"),
        "{text}"
    );
}

#[test]
fn resume_after_a_killed_sweep_runs_only_the_missing_cases() {
    let dir = common::tempdir();
    let scenario = servo_scenario(dir.path(), SEEDS_AND_NOISE);
    let plan = SweepPlan::load(&scenario).unwrap();
    let whole = dir.path().join("whole");
    run_sweep(&plan, &options(&whole)).unwrap();
    let out = dir.path().join("killed");
    let first = run_sweep(
        &plan,
        &SweepOptions {
            limit: Some(2),
            allow_paths: Vec::new(),
            ..options(&out)
        },
    )
    .unwrap();
    assert_eq!(first.ran, 2);
    let partial = String::from_utf8(table(&out, &plan.name)).unwrap();
    assert_eq!(partial.matches(",pending,").count(), 4, "{partial}");
    // A case cut off mid-write leaves only its staging folder, which resume redoes.
    let stale = out
        .join(&plan.name)
        .join("cases")
        .join(format!(".{}.staging", plan.cases[5].id));
    std::fs::create_dir_all(&stale).unwrap();
    let second = run_sweep(
        &plan,
        &SweepOptions {
            resume: true,
            ..options(&out)
        },
    )
    .unwrap();
    assert_eq!((second.skipped, second.ran), (2, 4));
    assert!(!stale.exists());
    assert_eq!(table(&out, &plan.name), table(&whole, &plan.name));
}

#[test]
fn an_invalid_and_a_diverging_case_fail_with_their_reasons_and_the_rest_is_kept() {
    let dir = common::tempdir();
    let text = std::fs::read_to_string(common::root().join("scenarios/scara_quickstart.toml"))
        .unwrap()
        .replace(
            "\"../robots/",
            &format!("\"{}/", common::root().join("robots").display()),
        );
    // Viscous friction of 1e4 N m s/rad is far past the explicit step's stability limit.
    let scenario = common::write(
        dir.path(),
        "q.toml",
        &format!("{text}\n[sweep]\n[sweep.overrides]\n\"robot.joints[joint1].friction.viscous\" = [0.05, -1.0, 1e4, 0.1]\n"),
    );
    let plan = SweepPlan::load(&scenario).unwrap();
    let out = dir.path().join("out");
    let o = run_sweep(&plan, &options(&out)).unwrap();
    assert_eq!((o.ran, o.failed), (4, 2));
    let csv = String::from_utf8(table(&out, &plan.name)).unwrap();
    println!("{csv}");
    let mut rows = csv::Reader::from_reader(csv.as_bytes());
    let header = rows.headers().unwrap().clone();
    let col = |n: &str| header.iter().position(|h| h == n).unwrap();
    let rows: Vec<csv::StringRecord> = rows.records().map(|r| r.unwrap()).collect();
    let status: Vec<&str> = rows.iter().map(|r| &r[col("status")]).collect();
    assert_eq!(status, ["ok", "failed", "failed", "ok"]);
    assert!(rows[1][col("error")].contains("friction.viscous"), "{csv}");
    assert!(rows[2][col("error")].contains("diverged"), "{csv}");
    for ok in [0, 3] {
        let case = out.join(&plan.name).join("cases").join(&plan.cases[ok].id);
        assert!(case.join("summary.json").is_file());
        assert!(case.join("step_50deg.csv").is_file());
        assert!(
            !case.join("scara_quickstart.rrd").exists(),
            "recording off by default"
        );
    }
}

#[test]
fn residual_and_frequency_response_columns_appear_where_a_folder_has_them() {
    let dir = common::tempdir();
    let plan =
        SweepPlan::load(&servo_scenario(dir.path(), "[sweep]\nseeds = [1, 2, 3]\n")).unwrap();
    let ids: Vec<&str> = plan.cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(ids, ["seed=1", "seed=2", "seed=3"]);
    // seed=1 as an older version wrote it, seed=2 with every new figure, seed=3 pending.
    let old = identify("arx", "theta", "ARX na=1 nb=[1 1] nk=[1 1]", &[70.0, 71.0]);
    let mut new = identify("arx", "theta", "ARX na=1 nb=[1 1] nk=[1 1]", &[72.0, 73.0]);
    let m = new.selected.as_mut().unwrap();
    m.validation[0].residuals = Some(residuals(true, true, true, 0.5));
    m.validation[1].residuals = Some(residuals(false, true, true, 0.004));
    m.truth_frf_error = vec![frf("u1", 0.1, 1.5), frf("u2", 0.3, 2.5)];
    m.spa_frf_error = vec![frf("u1", 0.2, 0.5), frf("u2", 0.4, 4.0)];
    let root = dir.path().join("sweep");
    let cases = root.join("cases");
    write_case(
        &cases,
        "seed=1",
        1,
        &summary("servo", "servomotor", 1, vec![old], Vec::new()),
    );
    let base = [
        "case",
        "seed",
        "status",
        "error",
        "arx:selected",
        "arx:fit_percent:v0",
        "arx:fit_percent:v1",
    ];
    assert_eq!(
        merge(&plan, &root).unwrap().header,
        base,
        "old folders: no new columns"
    );
    write_case(
        &cases,
        "seed=2",
        2,
        &summary("servo", "servomotor", 2, vec![new], Vec::new()),
    );
    let table = merge(&plan, &root).unwrap();
    let added = [
        ("arx:whiteness_expected", "1"),
        ("arx:whiteness_passed:v0", "1"),
        ("arx:whiteness_passed:v1", "0"),
        ("arx:independence_passed:v0", "1"),
        ("arx:independence_passed:v1", "1"),
        ("arx:ljung_box_p:v0", "0.5"),
        ("arx:ljung_box_p:v1", "0.004"),
        ("arx:truth_frf_mean_relative_error:u1", "0.1"),
        ("arx:truth_frf_mean_relative_error:u2", "0.3"),
        ("arx:truth_frf_worst_gain_error_db:u1", "1.5"),
        ("arx:truth_frf_worst_gain_error_db:u2", "2.5"),
        ("arx:spa_frf_mean_relative_error:u1", "0.2"),
        ("arx:spa_frf_mean_relative_error:u2", "0.4"),
        ("arx:spa_frf_worst_gain_error_db:u1", "0.5"),
        ("arx:spa_frf_worst_gain_error_db:u2", "4"),
    ];
    let mut header: Vec<&str> = base.to_vec();
    header.extend(added.iter().map(|(c, _)| *c));
    assert_eq!(table.header, header);
    let mut row = vec![
        "seed=2",
        "2",
        "ok",
        "",
        "ARX na=1 nb=[1 1] nk=[1 1]",
        "72",
        "73",
    ];
    row.extend(added.iter().map(|(_, v)| *v));
    assert_eq!(table.rows[1], row);
    // The older case leaves the new cells empty; the pending one has none.
    assert!(
        table.rows[0][7..].iter().all(String::is_empty),
        "{:?}",
        table.rows[0]
    );
    assert_eq!(table.rows[2][2], "pending");
    // A pure function of the folders: copied in the other order, the same bytes.
    let copy = dir.path().join("copy");
    for id in ["seed=2", "seed=1"] {
        let to = copy.join("cases").join(id);
        std::fs::create_dir_all(&to).unwrap();
        for f in ["case.json", "summary.json"] {
            std::fs::copy(cases.join(id).join(f), to.join(f)).unwrap();
        }
    }
    let again = merge(&plan, &copy).unwrap();
    assert_eq!(again.to_csv().unwrap(), table.to_csv().unwrap());
}

/// Column `channel` (header `<channel> [<unit>]`) of a dataset CSV a case wrote.
fn column(case: &Path, record: &str, channel: &str) -> Vec<f64> {
    let mut r = csv::Reader::from_path(case.join(format!("{record}.csv"))).expect("dataset CSV");
    let prefix = format!("{channel} [");
    let i = r
        .headers()
        .unwrap()
        .iter()
        .position(|h| h.starts_with(&prefix))
        .unwrap_or_else(|| panic!("{channel} not recorded"));
    r.records()
        .map(|row| row.unwrap()[i].parse::<f64>().unwrap())
        .collect()
}

#[test]
fn overrides_reach_what_they_name() {
    let dir = common::tempdir();
    let robot = std::fs::read_to_string(common::root().join("robots/tendon/tendon1.toml"))
        .unwrap()
        .replace(
            "outputs = [\"theta\", \"phi\", \"theta_true\", \"phi_true\", \"tension1\", \"tension2\", \"tension3\"]",
            "outputs = [\"theta\", \"arc_length\"]",
        );
    assert!(robot.contains("\"arc_length\""));
    common::write(dir.path(), "chain.toml", &robot);
    let scenario = common::write(
        dir.path(),
        "chain_sweep.toml",
        "name = \"chain_sweep\"\nseed = 1\nrobot = \"chain.toml\"\n[simulation]\nsample_time_secs = 0.04\ngravity_m_s2 = [0.0, 0.0, 0.0]\n[[experiments]]\nname = \"rest\"\nduration_secs = 0.4\n[[experiments.channels]]\ninput = \"l1\"\nsignal = { kind = \"constant\", value = 1.0 }\n[[experiments.channels]]\ninput = \"l2\"\nsignal = { kind = \"constant\", value = 1.0 }\n[[experiments.channels]]\ninput = \"l3\"\nsignal = { kind = \"constant\", value = 1.0 }\n[sweep]\nseeds = [1, 2]\n[sweep.overrides]\n\"robot.springs\" = [1, 3]\n",
    );
    let plan = SweepPlan::load(&scenario).unwrap();
    let ids: Vec<&str> = plan.cases.iter().map(|c| c.id.as_str()).collect();
    assert_eq!(
        ids,
        [
            "springs=1,seed=1",
            "springs=1,seed=2",
            "springs=3,seed=1",
            "springs=3,seed=2"
        ]
    );
    let out = dir.path().join("out");
    let o = run_sweep(&plan, &options(&out)).unwrap();
    assert_eq!(o.failed, 0, "{:?}", o.table.rows);
    let cases = out.join("chain_sweep").join("cases");
    let arc = |id: &str| {
        let v = column(&cases.join(id), "rest", "arc_length");
        v.iter().sum::<f64>() / v.len() as f64
    };
    // Slack cables (1 m commanded) and no gravity: the section rests straight at its free
    // length, springs x 60 mm (measured 60.08 and 180.32 mm, camera noise included).
    let (one, three) = (arc("springs=1,seed=1"), arc("springs=3,seed=1"));
    println!("arc length: 1 spring {one} m, 3 springs {three} m");
    assert!((one - 0.060).abs() < 0.6e-3, "{one}");
    assert!((three / one - 3.0).abs() < 0.01, "{one} {three}");
    // Another seed, other camera noise on the same chain.
    let ta = column(&cases.join("springs=1,seed=1"), "rest", "theta");
    let tb = column(&cases.join("springs=1,seed=2"), "rest", "theta");
    assert!(
        ta.iter().zip(&tb).any(|(x, y)| x != y),
        "seeds gave equal noise"
    );
}

fn plantbench(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_plantbench"))
        .args(args)
        .output()
        .expect("binary runs")
}

fn fails_with(args: &[&str], needle: &str) {
    let o = plantbench(args);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in {err}");
}

#[test]
fn bad_sweeps_fail_cleanly_naming_what_is_wrong() {
    let dir = common::tempdir();
    let cases = [
        ("\"robot.no_such_key\" = [1]", "no_such_key"),
        (
            "\"experiments[nope].duration_secs\" = [1.0]",
            "no element with name `nope`",
        ),
        ("\"simulation.solver_iteration\" = [2]", "unknown field"),
        ("\"robot.noise_std_rad\" = []", "the axis has no values"),
        ("\"a..b\" = [1]", "is not a key"),
    ];
    for (i, (axis, needle)) in cases.iter().enumerate() {
        let s = servo_scenario(dir.path(), &format!("[sweep]\n[sweep.overrides]\n{axis}\n"));
        let renamed = dir.path().join(format!("bad{i}.toml"));
        std::fs::rename(&s, &renamed).unwrap();
        let p = renamed.to_str().unwrap();
        fails_with(&["sweep", p, "--out", dir.path().to_str().unwrap()], needle);
    }
    let zip = servo_scenario(
        dir.path(),
        "[sweep]\nmode = \"zip\"\n[sweep.overrides]\n\"robot.noise_std_rad\" = [0.0, 0.1]\n\"experiments[prbs].duration_secs\" = [1.0]\n",
    );
    fails_with(&["sweep", zip.to_str().unwrap()], "equal length");
    let ok = servo_scenario(dir.path(), SEEDS_AND_NOISE);
    fails_with(
        &["sweep", ok.to_str().unwrap(), "--shard", "3/2"],
        "K must lie in 0..2",
    );
    fails_with(
        &["sweep", ok.to_str().unwrap(), "--shard", "1/0"],
        "N must be at least 1",
    );
    fails_with(&["sweep", ok.to_str().unwrap(), "--jobs", "0"], "--jobs");
    fails_with(
        &["sweep", "/no/such/scenario.toml"],
        "/no/such/scenario.toml",
    );
    let empty = dir.path().join("empty");
    std::fs::create_dir_all(empty.join("sub")).unwrap();
    fails_with(&["compare", empty.to_str().unwrap()], "no results here");
    fails_with(&["compare", "/no/such/folder"], "/no/such/folder");
}

/// What a cluster script runs for array index `index` of `count`, with the variables a
/// scheduler sets, rendered by the shell with `plantbench` replaced by `echo plantbench`.
fn rendered(script: &Path, env: &[(&str, &str)]) -> String {
    let text = std::fs::read_to_string(script).expect("script committed");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("plantbench sweep"))
        .unwrap_or_else(|| panic!("{}: no `plantbench sweep` line", script.display()))
        .trim()
        .trim_end_matches('\\')
        .to_string();
    let o = Command::new("sh")
        .arg("-c")
        .arg(format!("echo {line}"))
        .envs(env.iter().copied())
        .output()
        .expect("sh runs");
    String::from_utf8_lossy(&o.stdout).trim().to_string()
}

#[test]
fn cluster_scripts_run_the_shard_of_their_array_index() {
    let dir = common::root().join("scenarios/cluster");
    let slurm = rendered(
        &dir.join("sweep.slurm"),
        &[
            ("SLURM_ARRAY_TASK_ID", "3"),
            ("SLURM_ARRAY_TASK_COUNT", "8"),
            ("SCENARIO", "scenarios/tendon3_aprbs.toml"),
            ("OUT", "/shared/sweeps"),
        ],
    );
    assert_eq!(
        slurm,
        "plantbench sweep scenarios/tendon3_aprbs.toml --out /shared/sweeps --shard 3/8 --jobs 1 --resume"
    );
    // The Kubernetes manifest runs the same command from JOB_COMPLETION_INDEX.
    let manifest = std::fs::read_to_string(dir.join("sweep-indexed-job.yaml")).unwrap();
    assert!(manifest.contains("completionMode: Indexed"), "{manifest}");
    let completions: usize = manifest
        .lines()
        .find_map(|l| l.trim().strip_prefix("completions:"))
        .and_then(|v| v.trim().parse().ok())
        .expect("completions: N");
    let k8s = rendered(
        &dir.join("sweep-indexed-job.yaml"),
        &[
            ("JOB_COMPLETION_INDEX", "5"),
            ("SHARDS", &completions.to_string()),
            ("SCENARIO", "scenarios/tendon3_aprbs.toml"),
            ("OUT", "/shared/sweeps"),
        ],
    );
    assert_eq!(
        k8s,
        format!("plantbench sweep scenarios/tendon3_aprbs.toml --out /shared/sweeps --shard 5/{completions} --jobs 1 --resume")
    );
    // Every shard index the scheduler hands out is a valid shard.
    for k in 0..completions {
        assert!(format!("{k}/{completions}").parse::<Shard>().is_ok());
    }
}

#[test]
fn the_json_schema_describes_the_sweep_table() {
    let o = plantbench(&["schema"]);
    assert!(o.status.success());
    let schema: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let defs = &schema["$defs"];
    let sweep = &defs["SweepSpec"];
    assert_eq!(sweep["additionalProperties"], false, "{sweep}");
    for key in ["seeds", "mode", "overrides"] {
        assert!(
            sweep["properties"][key].is_object(),
            "{key} missing: {sweep}"
        );
    }
    assert!(schema["properties"]["sweep"].is_object());
}
