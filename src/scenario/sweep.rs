//! The `[sweep]` table of a scenario: replicate seeds and override values by key path, and
//! the edit that applies one case's overrides to the raw TOML text before validation (so a
//! bad value fails with the usual `file:line:col key` error, and untouched lines keep their
//! numbers).

use indexmap::IndexMap;
use std::path::Path;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};
use toml_edit::{DocumentMut, Item, Table};

use crate::error::Error;

/// Cases of a scenario: seeds x overrides (`plantbench sweep`). `plantbench run` ignores it
/// and runs the scenario as written.
#[derive(Clone, Debug, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Replicates: `{ count = 10 }` (seeds `first..first+count`, `first` defaults to 1) or a
    /// list `[7, 8, 9]`. Without it every case uses the scenario's `seed`.
    #[serde(default)]
    pub seeds: Option<SeedsSpec>,
    /// `product` (every combination, the default) or `zip` (the i-th value of every axis).
    #[serde(default)]
    pub mode: SweepMode,
    /// Values by key path, e.g. `"robot.springs" = [1, 3, 5]`,
    /// `"robot.joints[joint1].friction.coulomb_negative" = [1.0, 1.2]`,
    /// `"experiments[estimation].duration_secs" = [30.0, 60.0]`,
    /// `"identify[theta_arx].na" = [[1, 5], [1, 10]]`. `robot.` paths edit the robot file;
    /// `[i]` picks an array element by index, `[word]` the element whose `name` (or `joint`)
    /// is `word`. Axes combine in the order written.
    #[serde(default)]
    pub overrides: IndexMap<String, Vec<serde_json::Value>>,
}

/// The replicate seeds of a sweep.
#[derive(Clone, Debug, Serialize, Deserialize, JsonSchema)]
#[serde(untagged)]
pub enum SeedsSpec {
    /// These seeds, in this order.
    List(Vec<u64>),
    /// `count` consecutive seeds from `first`.
    Count {
        /// Number of seeds.
        count: usize,
        /// First seed (default 1).
        #[serde(default = "first_seed")]
        first: u64,
    },
}

fn first_seed() -> u64 {
    1
}

impl SeedsSpec {
    /// The seeds, in order.
    pub fn seeds(&self) -> Vec<u64> {
        match self {
            Self::List(v) => v.clone(),
            Self::Count { count, first } => (0..*count as u64).map(|i| first + i).collect(),
        }
    }
}

/// How axes combine into cases.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SweepMode {
    /// Every combination of values (seeds vary fastest).
    #[default]
    Product,
    /// The i-th value of every axis together; all axes have the same length (seeds still
    /// multiply every zipped case).
    Zip,
}

/// Which file a key path edits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Target {
    /// The scenario file itself.
    Scenario,
    /// The robot file the scenario names (`robot.` prefix).
    Robot,
}

/// One step of a key path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Segment {
    /// A table key, e.g. `joints`.
    Key(String),
    /// An array element by position (`[0]`).
    Index(usize),
    /// The array element whose `name` or `joint` equals this.
    Named(String),
}

/// A parsed key path such as `robot.joints[joint1].friction.viscous`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct KeyPath {
    /// As written in `[sweep.overrides]`.
    pub text: String,
    /// Which file the path edits; the `robot.` prefix is removed from `segments`.
    pub target: Target,
    /// Steps of the path, first to last.
    pub segments: Vec<Segment>,
}

impl KeyPath {
    /// Parse a key path; the message says what is wrong.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut segments = Vec::new();
        for part in text.split('.') {
            let (name, rest) = match part.find('[') {
                Some(i) => (&part[..i], &part[i..]),
                None => (part, ""),
            };
            if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                return Err(format!(
                    "`{part}` is not a key: write keys as `a.b[0].c` or `a.b[name].c`"
                ));
            }
            segments.push(Segment::Key(name.to_string()));
            let mut rest = rest;
            while !rest.is_empty() {
                let Some(end) = rest.find(']').filter(|_| rest.starts_with('[')) else {
                    return Err(format!("`{part}`: unbalanced `[`...`]`"));
                };
                let inner = &rest[1..end];
                if inner.is_empty() {
                    return Err(format!("`{part}`: empty `[]`"));
                }
                segments.push(match inner.parse::<usize>() {
                    Ok(i) => Segment::Index(i),
                    Err(_) => Segment::Named(inner.to_string()),
                });
                rest = &rest[end + 1..];
            }
        }
        let target = match segments.first() {
            Some(Segment::Key(k)) if k == "robot" && segments.len() > 1 => {
                segments.remove(0);
                Target::Robot
            }
            _ => Target::Scenario,
        };
        Ok(Self {
            text: text.to_string(),
            target,
            segments,
        })
    }

    /// The last key of the path (`springs` for `robot.springs`), for case ids.
    pub fn leaf(&self) -> &str {
        self.segments
            .iter()
            .rev()
            .find_map(|s| match s {
                Segment::Key(k) => Some(k.as_str()),
                _ => None,
            })
            .unwrap_or(&self.text)
    }
}

/// One case's overrides, in the order they are applied.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Key path and value of each override, applied in order.
    pub entries: Vec<(KeyPath, serde_json::Value)>,
}

impl Overrides {
    /// `text` (the scenario's or the robot's file) with this case's overrides for `target`
    /// applied. `scenario` is the scenario file, which errors name with the sweep key.
    pub fn apply(
        &self,
        target: Target,
        text: &str,
        scenario: &Path,
    ) -> crate::error::Result<String> {
        let mut out = text.to_string();
        for (path, value) in self.entries.iter().filter(|(p, _)| p.target == target) {
            out = apply_override(&out, path, value).map_err(|message| Error::Invalid {
                path: scenario.to_path_buf(),
                at: String::new(),
                key: format!("sweep.overrides.\"{}\"", path.text),
                message,
            })?;
        }
        Ok(out)
    }
}

/// A TOML value from the JSON form `[sweep.overrides]` values are held in.
pub fn toml_value(v: &serde_json::Value) -> Result<toml_edit::Value, String> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => return Err("TOML has no null".into()),
        J::Bool(b) => (*b).into(),
        J::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into(),
            (None, Some(f)) => f.into(),
            _ => return Err(format!("{n} does not fit a TOML number")),
        },
        J::String(s) => s.as_str().into(),
        J::Array(a) => {
            let mut arr = toml_edit::Array::new();
            for x in a {
                arr.push(toml_value(x)?);
            }
            toml_edit::Value::Array(arr)
        }
        J::Object(o) => {
            let mut t = toml_edit::InlineTable::new();
            for (k, x) in o {
                t.insert(k, toml_value(x)?);
            }
            toml_edit::Value::InlineTable(t)
        }
    })
}

/// Set `path` to `value` in TOML `text`, keeping the rest of the text as written. Missing
/// tables on the way are created; array elements must exist. Errors say what the path
/// does not name.
pub fn apply_override(
    text: &str,
    path: &KeyPath,
    value: &serde_json::Value,
) -> Result<String, String> {
    let mut doc: DocumentMut = text.parse().map_err(|e| format!("{e}"))?;
    let value = toml_value(value)?;
    let Some((last, parents)) = path.segments.split_last() else {
        return Err("the key path is empty".into());
    };
    let mut node: &mut Item = doc.as_item_mut();
    let mut walked = String::new();
    for seg in parents {
        node = descend(node, seg, &mut walked)?;
    }
    let here = describe(&walked);
    match last {
        Segment::Key(k) => {
            if !node.is_table_like() {
                return Err(format!("{here} is a {}, not a table", node.type_name()));
            }
            set_key(node, k, value)?;
        }
        Segment::Index(idx) => {
            let len = array_len(node).ok_or_else(|| format!("{here} is not an array"))?;
            if *idx >= len {
                return Err(format!("{here} has {len} elements, no [{idx}]"));
            }
            let at = format!("{walked}[{idx}]");
            *node
                .get_mut(*idx)
                .ok_or_else(|| format!("`{at}` cannot be reached"))? = Item::Value(value);
        }
        Segment::Named(name) => {
            element_named(node, name, &here)?;
            return Err(format!(
                "`{walked}[{name}]` is a whole table: name one of its keys"
            ));
        }
    }
    Ok(doc.to_string())
}

/// How a message names the node reached so far: "the file" or `` `a.b[0]` ``.
fn describe(walked: &str) -> String {
    if walked.is_empty() {
        "the file".to_string()
    } else {
        format!("`{walked}`")
    }
}

/// One step down the key path from `node` (not the last step); `walked` grows by the step.
/// A table omitted in the file (all defaults) is created on the way.
fn descend<'a>(
    node: &'a mut Item,
    seg: &Segment,
    walked: &mut String,
) -> Result<&'a mut Item, String> {
    let here = describe(walked);
    let index = match seg {
        Segment::Key(k) => {
            if !node.is_table_like() {
                return Err(format!("{here} is a {}, not a table", node.type_name()));
            }
            if node.get(k.as_str()).is_none() {
                match node {
                    Item::Table(t) => {
                        let mut sub = Table::new();
                        sub.set_implicit(true);
                        t.insert(k, Item::Table(sub));
                    }
                    _ => set_key(node, k, toml_edit::Value::InlineTable(Default::default()))?,
                }
            }
            *walked = join(walked, k);
            return node
                .get_mut(k.as_str())
                .ok_or_else(|| format!("`{walked}` cannot be reached"));
        }
        Segment::Index(idx) => {
            let len = array_len(node).ok_or_else(|| format!("{here} is not an array"))?;
            if *idx >= len {
                return Err(format!("{here} has {len} elements, no [{idx}]"));
            }
            *walked = format!("{walked}[{idx}]");
            *idx
        }
        Segment::Named(name) => {
            let j = element_named(node, name, &here)?;
            *walked = format!("{walked}[{name}]");
            j
        }
    };
    node.get_mut(index)
        .ok_or_else(|| format!("`{walked}` cannot be reached"))
}

/// The index of the array element whose `name` (or `joint`) is `name`.
fn element_named(node: &Item, name: &str, here: &str) -> Result<usize, String> {
    let len = array_len(node).ok_or_else(|| format!("{here} is not an array"))?;
    (0..len)
        .find(|j| {
            node.get(*j).is_some_and(|e| {
                ["name", "joint"]
                    .iter()
                    .any(|f| e.get(*f).and_then(Item::as_str) == Some(name))
            })
        })
        .ok_or_else(|| format!("{here} has no element with name `{name}`"))
}

fn join(walked: &str, k: &str) -> String {
    if walked.is_empty() {
        k.to_string()
    } else {
        format!("{walked}.{k}")
    }
}

fn array_len(node: &Item) -> Option<usize> {
    match node {
        Item::ArrayOfTables(a) => Some(a.len()),
        Item::Value(v) => v.as_array().map(|a| a.len()),
        _ => None,
    }
}

fn set_key(node: &mut Item, key: &str, value: toml_edit::Value) -> Result<(), String> {
    match node {
        Item::Table(t) => {
            match t.get_mut(key) {
                // Keep the key's place (and its line) in the file.
                Some(item @ Item::Value(_)) => *item = Item::Value(value),
                _ => {
                    t.insert(key, Item::Value(value));
                }
            }
            Ok(())
        }
        Item::Value(toml_edit::Value::InlineTable(t)) => {
            t.insert(key, value);
            Ok(())
        }
        other => Err(format!("a {} has no keys", other.type_name())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    fn set(text: &str, path: &str, v: serde_json::Value) -> Result<String, String> {
        apply_override(text, &KeyPath::parse(path)?, &v)
    }

    #[test]
    fn key_paths_parse_with_indices_names_and_the_robot_prefix() {
        let p = KeyPath::parse("robot.joints[joint1].friction.viscous").unwrap();
        assert_eq!(p.target, Target::Robot);
        assert_eq!(
            p.segments,
            vec![
                Segment::Key("joints".into()),
                Segment::Named("joint1".into()),
                Segment::Key("friction".into()),
                Segment::Key("viscous".into()),
            ]
        );
        assert_eq!(p.leaf(), "viscous");
        let q = KeyPath::parse("experiments[2].duration_secs").unwrap();
        assert_eq!(q.target, Target::Scenario);
        assert_eq!(q.segments[1], Segment::Index(2));
        // A scenario key named `robot` (the robot file path) is the scenario's own.
        assert_eq!(KeyPath::parse("robot").unwrap().target, Target::Scenario);
        for bad in ["", "a..b", "a[", "a[]", "a]b", "a b", "x[1]y"] {
            assert!(KeyPath::parse(bad).is_err(), "{bad:?} parsed");
        }
    }

    #[test]
    fn overrides_keep_lines_and_reach_nested_and_inline_values() {
        let text = "name = \"s\"\nseed = 3\n\n[simulation]\ndt = 0.001\n\n[[experiments]]\nname = \"a\"\nduration_secs = 1.0\n\n[[experiments]]\nname = \"b\"\nduration_secs = 2.0\nsig = { kind = \"rbs\", low = -1.0 }\n";
        let out = set(text, "seed", json!(9)).unwrap();
        assert_eq!(out.lines().nth(1), Some("seed = 9"));
        assert_eq!(out.lines().count(), text.lines().count());
        let out = set(text, "experiments[b].duration_secs", json!(5.5)).unwrap();
        assert_eq!(out.lines().nth(12), Some("duration_secs = 5.5"));
        let out = set(text, "experiments[1].sig.low", json!(-3.0)).unwrap();
        let v: toml::Table = toml::from_str(&out).unwrap();
        assert_eq!(v["experiments"][1]["sig"]["low"].as_float(), Some(-3.0));
        assert_eq!(v["experiments"][1]["sig"]["kind"].as_str(), Some("rbs"));
        // A table the file omits is created.
        let out = set(text, "identify_extra.na", json!([1, 4])).unwrap();
        let v: toml::Table = toml::from_str(&out).unwrap();
        assert_eq!(
            v["identify_extra"]["na"].as_array().map(|a| a.len()),
            Some(2)
        );
    }

    #[test]
    fn paths_that_name_nothing_are_refused_with_the_reason() {
        let text = "seed = 3\n[[experiments]]\nname = \"a\"\n";
        let e = set(text, "experiments[4].name", json!("x")).unwrap_err();
        assert!(e.contains("1 elements, no [4]"), "{e}");
        let e = set(text, "experiments[zz].name", json!("x")).unwrap_err();
        assert!(e.contains("no element with name `zz`"), "{e}");
        let e = set(text, "seed.x", json!(1)).unwrap_err();
        assert!(e.contains("not a table"), "{e}");
        let e = set(text, "experiments[a]", json!(1)).unwrap_err();
        assert!(e.contains("whole table"), "{e}");
        assert!(set(text, "seed", serde_json::Value::Null).is_err());
    }

    #[test]
    fn seeds_count_from_first() {
        let s: SweepSpec = toml::from_str("seeds = { count = 3 }").unwrap();
        assert_eq!(s.seeds.unwrap().seeds(), vec![1, 2, 3]);
        let s: SweepSpec = toml::from_str("seeds = { count = 2, first = 100 }").unwrap();
        assert_eq!(s.seeds.unwrap().seeds(), vec![100, 101]);
        let s: SweepSpec = toml::from_str("seeds = [7, 9]\nmode = \"zip\"").unwrap();
        assert_eq!(s.seeds.unwrap().seeds(), vec![7, 9]);
        assert_eq!(s.mode, SweepMode::Zip);
        assert!(toml::from_str::<SweepSpec>("seed = [1]").is_err());
    }
}
