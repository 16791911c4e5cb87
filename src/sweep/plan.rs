//! A sweep's cases: the `[sweep]` axes of a scenario expanded into cases with stable,
//! readable ids, checked at load so that a key path naming nothing fails before any case
//! runs.

use std::path::{Path, PathBuf};

use sha2::{Digest, Sha256};

use crate::config::parse_toml;
use crate::error::{Error, Result};
use crate::scenario::access::Access;
use crate::scenario::robot::Robot;
use crate::scenario::sweep::{KeyPath, Overrides, SweepMode, SweepSpec, Target};
use crate::scenario::ScenarioFile;

/// At most this many cases per sweep (a typo such as `count = 1e9` fails at load).
pub const MAX_CASES: usize = 100_000;

/// Case ids longer than this are replaced by `case-<hash>`.
const MAX_ID_CHARS: usize = 64;

/// One axis of a sweep: a key path and its values.
#[derive(Clone, Debug)]
pub struct Axis {
    /// Where the values go in the scenario (or robot) file.
    pub path: KeyPath,
    /// The values, one case (or zip position) each.
    pub values: Vec<serde_json::Value>,
    /// Name of the axis in case ids (the path's last key, or the whole path when two axes
    /// share a last key).
    pub label: String,
}

/// One case: the scenario with these overrides.
#[derive(Clone, Debug)]
pub struct Case {
    /// Position in the sweep (shards pick cases by it).
    pub index: usize,
    /// Stable folder name, e.g. `springs=3,seed=8` (axes of one value are left out).
    pub id: String,
    /// `(key path, value)` as written, the seed last.
    pub values: Vec<(String, serde_json::Value)>,
    /// The overrides applied to the scenario text before validation.
    pub overrides: Overrides,
}

/// A scenario's sweep, expanded.
#[derive(Clone, Debug)]
pub struct SweepPlan {
    /// The scenario file swept.
    pub scenario: PathBuf,
    /// The scenario's `name`; results go to `<out>/<name>/`.
    pub name: String,
    /// Override axes, in file order.
    pub axes: Vec<Axis>,
    /// Seeds to replicate every configuration over; `None` keeps the scenario's seed.
    pub seeds: Option<Vec<u64>>,
    /// The scenario's own seed (the one it was tuned on).
    pub tuning_seed: u64,
    /// Every case, in index order.
    pub cases: Vec<Case>,
}

impl SweepPlan {
    /// Read a scenario's `[sweep]` table and expand it. A scenario without one is a
    /// one-case sweep (`base`).
    pub fn load(path: &Path) -> Result<Self> {
        Self::load_with_access(path, &[])
    }

    /// [`SweepPlan::load`] also reading files in the `allowed` folders (`--allow-path`).
    pub fn load_with_access(path: &Path, allowed: &[PathBuf]) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
        let file: ScenarioFile = parse_toml(&text, path)?;
        let at = SweepKeys {
            path,
            text: &text,
            access: Access::around(path, allowed),
        };
        let spec = file.sweep.clone().unwrap_or_default();
        let mut axes = spec
            .overrides
            .iter()
            .map(|(key, values)| axis(&at, &file, &spec, key, values))
            .collect::<Result<Vec<Axis>>>()?;
        label_axes(&mut axes);
        let seeds = seeds(&at, &spec)?;
        check_case_count(&at, &spec, &axes, seeds.as_deref())?;
        let cases = expand(&axes, seeds.as_deref(), spec.mode);
        Ok(Self {
            scenario: path.to_path_buf(),
            name: file.name,
            axes,
            seeds,
            tuning_seed: file.seed,
            cases,
        })
    }

    /// Warnings worth printing before a sweep runs.
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        if self
            .seeds
            .as_ref()
            .is_some_and(|s| s.contains(&self.tuning_seed))
        {
            w.push(format!(
                "{}: the scenario's own seed {} (the one it was tuned on) is also an evaluation seed of the sweep",
                self.scenario.display(),
                self.tuning_seed
            ));
        }
        w
    }
}

/// Apply `value` alone and parse the result: a path into nothing, or a key the schema does
/// not know, is refused here; a value of the wrong kind or range is left to its case.
/// The scenario file a sweep is read from, for errors located at a key.
struct SweepKeys<'a> {
    path: &'a Path,
    text: &'a str,
    /// The files the scenario may read (its robot file, when an override edits it).
    access: Access,
}

impl SweepKeys<'_> {
    /// An invalid-value error at `key`, with its line and column when the text has it.
    fn err(&self, key: &str, message: String) -> Error {
        Error::Invalid {
            path: self.path.to_path_buf(),
            at: crate::config::locate(self.text, key)
                .map(|(l, c)| format!(":{l}:{c}"))
                .unwrap_or_default(),
            key: key.to_string(),
            message,
        }
    }
}

/// The axis of override `key` (unlabelled), checked: a valid key path naming something, with
/// values, not the scenario's name or sweep, and not the seed when `sweep.seeds` sets it.
fn axis(
    at: &SweepKeys<'_>,
    file: &ScenarioFile,
    spec: &SweepSpec,
    key: &str,
    values: &[serde_json::Value],
) -> Result<Axis> {
    let err = |message: String| at.err("sweep.overrides", message);
    let k = format!("sweep.overrides.\"{key}\"");
    let kp = KeyPath::parse(key).map_err(|m| err(format!("{k}: {m}")))?;
    if values.is_empty() {
        return Err(err(format!("{k}: the axis has no values")));
    }
    if matches!(kp.target, Target::Scenario)
        && matches!(kp.segments.first(), Some(crate::scenario::sweep::Segment::Key(s)) if s == "name" || s == "sweep")
    {
        return Err(err(format!(
            "{k}: a sweep cannot change the scenario's name or its sweep"
        )));
    }
    if key == "seed" && spec.seeds.is_some() {
        return Err(err(format!(
            "{k}: seeds are set by `sweep.seeds`; drop one of them"
        )));
    }
    check_names_something(at, file, &kp, &values[0]).map_err(|m| err(format!("{k}: {m}")))?;
    Ok(Axis {
        path: kp,
        values: values.to_vec(),
        label: String::new(),
    })
}

/// Label each axis by its path's last key, or by the whole path when two axes share it.
fn label_axes(axes: &mut [Axis]) {
    for i in 0..axes.len() {
        let leaf = axes[i].path.leaf().to_string();
        let shared = axes.iter().filter(|a| a.path.leaf() == leaf).count() > 1;
        axes[i].label = if shared {
            axes[i].path.text.clone()
        } else {
            leaf
        };
    }
}

/// The `sweep.seeds` list: at least one seed, none twice.
fn seeds(at: &SweepKeys<'_>, spec: &SweepSpec) -> Result<Option<Vec<u64>>> {
    let Some(s) = &spec.seeds else {
        return Ok(None);
    };
    let v = s.seeds();
    if v.is_empty() {
        return Err(at.err("sweep.seeds", "no seeds: give a count >= 1".into()));
    }
    let mut sorted = v.clone();
    sorted.sort_unstable();
    sorted.dedup();
    if sorted.len() != v.len() {
        return Err(at.err("sweep.seeds", "a seed is listed twice".into()));
    }
    Ok(Some(v))
}

/// `zip` axes of equal length, and no more than `MAX_CASES` cases in all.
fn check_case_count(
    at: &SweepKeys<'_>,
    spec: &SweepSpec,
    axes: &[Axis],
    seeds: Option<&[u64]>,
) -> Result<()> {
    if spec.mode == SweepMode::Zip {
        if let Some(a) = axes.iter().find(|a| a.values.len() != axes[0].values.len()) {
            return Err(at.err(
                "sweep.mode",
                format!(
                    "`zip` needs axes of equal length: `{}` has {} values, `{}` has {}",
                    axes[0].path.text,
                    axes[0].values.len(),
                    a.path.text,
                    a.values.len()
                ),
            ));
        }
    }
    let combos: usize = match spec.mode {
        SweepMode::Product => axes.iter().map(|a| a.values.len()).product(),
        SweepMode::Zip => axes.first().map_or(1, |a| a.values.len()),
    };
    let total = combos.saturating_mul(seeds.map_or(1, <[u64]>::len));
    if total > MAX_CASES {
        return Err(at.err(
            "sweep",
            format!("{total} cases exceed the limit of {MAX_CASES}"),
        ));
    }
    Ok(())
}

fn check_names_something(
    at: &SweepKeys,
    file: &ScenarioFile,
    path: &KeyPath,
    value: &serde_json::Value,
) -> std::result::Result<(), String> {
    let (scenario, text) = (at.path, at.text);
    let unknown = |e: Error| {
        let m = e.report();
        if m.contains("unknown field") || m.contains("unknown variant") {
            Err(m)
        } else {
            Ok(())
        }
    };
    match path.target {
        Target::Scenario => {
            let edited = crate::scenario::sweep::apply_override(text, path, value)?;
            match parse_toml::<ScenarioFile>(&edited, scenario) {
                Ok(_) => Ok(()),
                Err(e) => unknown(e),
            }
        }
        Target::Robot => {
            let Some(robot) = &file.robot else {
                return Err(
                    "`robot.` paths need `robot = \"<robot file>\"` in the scenario".into(),
                );
            };
            let robot_path = scenario.parent().unwrap_or(Path::new(".")).join(robot);
            at.access
                .confine(&robot_path)
                .map_err(|o| format!("robot `{}` {o}", robot.display()))?;
            let robot_text = std::fs::read_to_string(&robot_path)
                .map_err(|e| format!("{}: {e}", robot_path.display()))?;
            let edited = crate::scenario::sweep::apply_override(&robot_text, path, value)?;
            match Robot::from_text_within(&robot_path, edited, &at.access) {
                Ok(_) => Ok(()),
                Err(e) => unknown(e),
            }
        }
    }
}

/// Cases in order: product mode varies the last axis fastest, seeds fastest of all.
fn expand(axes: &[Axis], seeds: Option<&[u64]>, mode: SweepMode) -> Vec<Case> {
    let combos: Vec<Vec<usize>> = match mode {
        SweepMode::Product => {
            let mut out = vec![Vec::new()];
            for a in axes {
                out = out
                    .into_iter()
                    .flat_map(|prefix| {
                        (0..a.values.len()).map(move |i| {
                            let mut p = prefix.clone();
                            p.push(i);
                            p
                        })
                    })
                    .collect();
            }
            out
        }
        SweepMode::Zip => (0..axes.first().map_or(1, |a| a.values.len()))
            .map(|i| vec![i; axes.len()])
            .collect(),
    };
    let seed_list: Vec<Option<u64>> = match seeds {
        Some(s) => s.iter().copied().map(Some).collect(),
        None => vec![None],
    };
    let mut cases = Vec::with_capacity(combos.len() * seed_list.len());
    for combo in &combos {
        for seed in &seed_list {
            let mut values: Vec<(String, serde_json::Value)> = Vec::new();
            let mut overrides = Overrides::default();
            let mut parts = Vec::new();
            for (a, &i) in axes.iter().zip(combo) {
                let v = &a.values[i];
                values.push((a.path.text.clone(), v.clone()));
                overrides.entries.push((a.path.clone(), v.clone()));
                // An axis of one value applies to every case and tells none apart.
                if a.values.len() > 1 {
                    parts.push(format!("{}={}", a.label, id_value(v)));
                }
            }
            if let Some(s) = seed {
                let v = serde_json::Value::from(*s);
                values.push(("seed".into(), v.clone()));
                if let Ok(kp) = KeyPath::parse("seed") {
                    overrides.entries.push((kp, v));
                }
                parts.push(format!("seed={s}"));
            }
            let raw = if parts.is_empty() {
                "base".to_string()
            } else {
                parts.join(",")
            };
            cases.push(Case {
                index: cases.len(),
                id: raw,
                values,
                overrides,
            });
        }
    }
    // Ids that are too long, or that two cases would share once sanitised, become hashes.
    let clean: Vec<String> = cases.iter().map(|c| sanitise(&c.id)).collect();
    for (i, case) in cases.iter_mut().enumerate() {
        let collides = clean.iter().filter(|c| **c == clean[i]).count() > 1;
        case.id = if collides || clean[i].len() > MAX_ID_CHARS {
            hashed_id(&case.id)
        } else {
            clean[i].clone()
        };
    }
    cases
}

/// A value as it reads in a case id: numbers as written, arrays joined by `-`.
fn id_value(v: &serde_json::Value) -> String {
    match v {
        serde_json::Value::String(s) => s.clone(),
        serde_json::Value::Array(a) => a.iter().map(id_value).collect::<Vec<_>>().join("-"),
        other => other.to_string(),
    }
}

/// Keep characters every file system accepts in a folder name.
fn sanitise(id: &str) -> String {
    id.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "._+-=,".contains(c) {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// `case-` and the first 12 hex digits of the SHA-256 of the readable id.
pub fn hashed_id(readable: &str) -> String {
    let digest = Sha256::digest(readable.as_bytes());
    let hex: String = digest.iter().take(6).map(|b| format!("{b:02x}")).collect();
    format!("case-{hex}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(path: &str, values: &[serde_json::Value]) -> Axis {
        let p = KeyPath::parse(path).unwrap();
        Axis {
            label: p.leaf().to_string(),
            path: p,
            values: values.to_vec(),
        }
    }

    #[test]
    fn product_varies_seeds_fastest_and_ids_read_as_values() {
        let axes = [
            axis("robot.springs", &[1.into(), 3.into()]),
            axis("simulation.solver_iterations", &[2.into()]),
        ];
        let cases = expand(&axes, Some(&[8, 9]), SweepMode::Product);
        let ids: Vec<_> = cases.iter().map(|c| c.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "springs=1,seed=8",
                "springs=1,seed=9",
                "springs=3,seed=8",
                "springs=3,seed=9"
            ]
        );
        assert_eq!(cases[3].index, 3);
        assert_eq!(cases[2].overrides.entries.len(), 3);
    }

    #[test]
    fn zip_pairs_values_and_long_ids_are_hashed_stably() {
        let axes = [
            axis("a", &[1.into(), 2.into()]),
            axis("b", &[serde_json::json!([1, 10]), serde_json::json!("x y")]),
        ];
        let cases = expand(&axes, None, SweepMode::Zip);
        assert_eq!(cases[0].id, "a=1,b=1-10");
        assert_eq!(cases[1].id, "a=2,b=x_y");
        let long = "x".repeat(100);
        let axes = [axis("k", &[long.as_str().into(), "short".into()])];
        let c = expand(&axes, None, SweepMode::Product);
        assert_eq!(c[0].id, hashed_id(&format!("k={long}")));
        assert_eq!(c[1].id, "k=short");
        // One value on every axis and no seeds: the scenario as written.
        let axes = [axis("k", &["v".into()])];
        assert_eq!(expand(&axes, None, SweepMode::Product)[0].id, "base");
        // Pinned: the id of a case must not change between versions or machines.
        assert_eq!(hashed_id("springs=3,seed=8"), "case-5bb16938ddf2");
    }
}
