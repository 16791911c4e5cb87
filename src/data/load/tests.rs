use super::*;
use crate::channel::Unit;
use crate::config::Check;
use crate::data::dataset::{Dataset, Role};
use crate::error::{Error, Result};
use crate::scenario::dataset::{DataFormat, DatasetFileSpec};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::path::PathBuf;
use std::time::Instant;

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> PathBuf {
    let path = dir.path().join(name);
    std::fs::write(&path, text).expect("write test file");
    path
}

fn spec(file: &str, inputs: &[&str], outputs: &[&str]) -> DatasetFileSpec {
    DatasetFileSpec {
        name: "test".into(),
        file: file.into(),
        format: None,
        columns: Vec::new(),
        inputs: inputs.iter().map(|s| s.to_string()).collect(),
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        sample_time_secs: Some(0.1),
        sample_time_column: None,
        units: BTreeMap::new(),
        rows: None,
    }
}

fn names(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

/// Load `text` written as `file` with `spec`; the error message on failure.
fn load_text(file: &str, text: &str, spec: &DatasetFileSpec) -> Result<Dataset, String> {
    let dir = tempfile::tempdir().expect("temp dir");
    write(&dir, file, text);
    load_dataset(spec, dir.path()).map_err(|e| e.to_string())
}

fn values<'a>(d: &'a Dataset, name: &str, role: Role) -> &'a [f64] {
    &d.get(name, role).expect("series present").values
}

#[test]
fn csv_missing_column_lists_available_columns() {
    let msg = load_text("data.csv", "a,b\n1,2\n", &spec("data.csv", &["a"], &["z"])).unwrap_err();
    assert!(
        msg.contains("data.csv:1: no column `z` (in `outputs`)"),
        "{msg}"
    );
    assert!(msg.contains("the header on line 1 are: `a`, `b`"), "{msg}");
}

#[test]
fn csv_non_numeric_cell_names_line_and_column() {
    let text = "u,y\n1,2\n# a comment line still counts\n3,abc\n";
    let msg = load_text("data.csv", text, &spec("data.csv", &["u"], &["y"])).unwrap_err();
    assert!(
        msg.contains("data.csv:4:2: column 2 `y` (an output) holds `abc`, which is not a number"),
        "{msg}"
    );
}

#[test]
fn csv_ragged_row_names_line_and_field_count() {
    let text = "u,y\n1,2\n\n3,4,5\n";
    let msg = load_text("data.csv", text, &spec("data.csv", &["u"], &["y"])).unwrap_err();
    assert!(
        msg.contains(
            "data.csv:4: this row has 3 fields but the header on line 1 names 2 columns (u, y)"
        ),
        "{msg}"
    );
    let msg = load_text(
        "data.csv",
        "u,y\n1,2\n3\n",
        &spec("data.csv", &["u"], &["y"]),
    )
    .unwrap_err();
    assert!(msg.contains("data.csv:3: this row has 1 fields"), "{msg}");
}

#[test]
fn whitespace_skips_comments_and_blank_lines() {
    let text = "# hair dryer\n\n   1.0\t2.0\t\n% a MATLAB comment\n  3   4  \n\n\t-5e-1 6\n";
    let mut s = spec("d.dat", &["u"], &["y"]);
    s.columns = names(&["u", "y"]);
    let d = load_text("d.dat", text, &s).unwrap();
    assert_eq!(values(&d, "u", Role::Input), &[1.0, 3.0, -0.5]);
    assert_eq!(values(&d, "y", Role::Output), &[2.0, 4.0, 6.0]);
    let msg = load_text("d.dat", "# c\n1 2\n\n3 x\n", &s).unwrap_err();
    assert!(msg.contains("d.dat:4:2: column 2 `y`"), "{msg}");
    let msg = load_text("d.dat", "1 2\n3 4 5\n", &s).unwrap_err();
    assert!(
        msg.contains("d.dat:2: this row has 3 fields but `columns` names 2 columns"),
        "{msg}"
    );
}

#[test]
fn csv_with_trailing_commas_and_sample_time_column() {
    let text = "\"u\",\"y\",\"Ts\",\n1,2,0.5,\n3,4,,\n5,6,,\n\n";
    let mut s = spec("t.csv", &["u"], &["y"]);
    s.sample_time_secs = None;
    s.sample_time_column = Some("Ts".into());
    let d = load_text("t.csv", text, &s).unwrap();
    assert_eq!(d.sample_time_secs, 0.5);
    assert_eq!(values(&d, "u", Role::Input), &[1.0, 3.0, 5.0]);
    assert_eq!(values(&d, "y", Role::Output), &[2.0, 4.0, 6.0]);
    // Rows without the trailing comma are accepted too.
    let d = load_text(
        "t.csv",
        "\"u\",\"y\",\n1,2\n3,4,\n",
        &spec("t.csv", &["u"], &["y"]),
    )
    .unwrap();
    assert_eq!(d.len(), 2);
    // An empty cell in a chosen column is not.
    let msg = load_text("t.csv", "u,y,\n1,2,\n3,,\n", &spec("t.csv", &["u"], &["y"])).unwrap_err();
    assert!(
        msg.contains("t.csv:3:2: column 2 `y` (an output) is empty here"),
        "{msg}"
    );
}

#[test]
fn sample_time_column_must_hold_a_positive_number_on_the_first_row() {
    let mut s = spec("t.csv", &["u"], &["y"]);
    s.sample_time_secs = None;
    s.sample_time_column = Some("Ts".into());
    let msg = load_text("t.csv", "u,y,Ts\n1,2,\n3,4,4\n", &s).unwrap_err();
    assert!(
        msg.contains("t.csv:2:3: column 3 `Ts` (the sample time column) is empty here"),
        "{msg}"
    );
    let msg = load_text("t.csv", "u,y,Ts\n1,2,0\n", &s).unwrap_err();
    assert!(
        msg.contains("t.csv:2:3: the sample time in column 3 `Ts` is 0"),
        "{msg}"
    );
}

#[test]
fn units_and_roles_applied_in_spec_order() {
    let mut s = spec("r.csv", &["tau", "v"], &["q"]);
    s.units = [("tau".to_string(), Unit::Nm), ("q".to_string(), Unit::Rad)]
        .into_iter()
        .collect();
    let d = load_text("r.csv", "q,v,tau\n1,2,3\n4,5,6\n", &s).unwrap();
    assert_eq!(d.name, "test");
    assert_eq!(d.sample_time_secs, 0.1);
    let got: Vec<(&str, Unit, Role, &[f64])> = d
        .series
        .iter()
        .map(|x| {
            (
                x.channel.name.as_str(),
                x.channel.unit,
                x.role,
                x.values.as_slice(),
            )
        })
        .collect();
    assert_eq!(
        got,
        vec![
            ("tau", Unit::Nm, Role::Input, &[3.0, 6.0][..]),
            ("v", Unit::One, Role::Input, &[2.0, 5.0][..]),
            ("q", Unit::Rad, Role::Output, &[1.0, 4.0][..]),
        ]
    );
}

#[test]
fn row_range_applied() {
    let text = "u,y\n0,10\n1,11\n2,12\n3,13\nbad,14\n";
    let mut s = spec("r.csv", &["u"], &["y"]);
    s.rows = Some([1, 3]);
    let d = load_text("r.csv", text, &s).unwrap();
    assert_eq!(values(&d, "u", Role::Input), &[1.0, 2.0]);
    assert_eq!(values(&d, "y", Role::Output), &[11.0, 12.0]);
    // Cells outside the range are not parsed.
    s.rows = Some([0, 4]);
    assert_eq!(load_text("r.csv", text, &s).unwrap().len(), 4);
    s.rows = Some([0, 5]);
    let msg = load_text("r.csv", text, &s).unwrap_err();
    assert!(
        msg.contains("r.csv:6:1: column 1 `u` (an input) holds `bad`"),
        "{msg}"
    );
    s.rows = Some([2, 9]);
    let msg = load_text("r.csv", &text.replace("bad", "4"), &s).unwrap_err();
    assert!(
        msg.contains("rows = [2, 9] but the file has only 5 data rows"),
        "{msg}"
    );
    s.rows = Some([3, 3]);
    let msg = load_text("r.csv", text, &s).unwrap_err();
    assert!(msg.contains("rows = [3, 3] is empty"), "{msg}");
}

#[test]
fn empty_files_and_header_only_files_are_errors() {
    let s = spec("e.csv", &["u"], &["y"]);
    for text in ["", "\n\n", "# only a comment\n"] {
        let msg = load_text("e.csv", text, &s).unwrap_err();
        assert!(msg.contains("e.csv: the file is empty"), "{text:?}: {msg}");
    }
    let msg = load_text("e.csv", "\"u\",\"y\",\n\n", &s).unwrap_err();
    assert!(msg.contains("e.csv:1: a header but no data rows"), "{msg}");
}

#[test]
fn non_finite_values_in_chosen_columns_are_errors() {
    let s = spec("n.csv", &["u"], &["y"]);
    for (text, cell) in [("u,y\n1,2\n3,NaN\n", "NaN"), ("u,y\n1,2\n-inf,4\n", "-inf")] {
        let msg = load_text("n.csv", text, &s).unwrap_err();
        let col = if cell == "NaN" {
            "3:2: column 2 `y`"
        } else {
            "3:1: column 1 `u`"
        };
        assert!(msg.contains(&format!("n.csv:{col}")), "{msg}");
        assert!(
            msg.contains(&format!("holds `{cell}`, not a finite number")),
            "{msg}"
        );
    }
    // Unused columns may hold anything.
    let d = load_text("n.csv", "u,y,note\n1,2,nan\n3,4,text\n", &s).unwrap();
    assert_eq!(d.len(), 2);
}

#[test]
fn headerless_csv_needs_columns_and_columns_rename_a_header() {
    let s = spec("h.csv", &["u"], &["y"]);
    let msg = load_text("h.csv", "1,2,\n3,4,\n", &s).unwrap_err();
    assert!(
        msg.contains("h.csv:1: the first line holds numbers, not column names"),
        "{msg}"
    );
    let mut named = s.clone();
    named.columns = names(&["u", "y"]);
    let d = load_text("h.csv", "1,2,\n3,4,\n", &named).unwrap();
    assert_eq!(values(&d, "y", Role::Output), &[2.0, 4.0]);
    let d = load_text("h.csv", "\"V1\",\"V2\",\n1,2,\n", &named).unwrap();
    assert_eq!(values(&d, "u", Role::Input), &[1.0]);
    named.columns = names(&["u", "y", "z"]);
    let msg = load_text("h.csv", "\"V1\",\"V2\",\n1,2,\n", &named).unwrap_err();
    assert!(
        msg.contains("h.csv:1: the header names 2 columns (V1, V2) but `columns` names 3"),
        "{msg}"
    );
}

#[test]
fn read_columns_names_header_less_columns_and_reads_empty_cells_as_nan() {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = write(&dir, "a.dat", "1 2\n3 4\n");
    let (n, c) = read_columns(&p, DataFormat::Whitespace).unwrap();
    assert_eq!(n, names(&["c1", "c2"]));
    assert_eq!(c, vec![vec![1.0, 3.0], vec![2.0, 4.0]]);
    let p = write(&dir, "b.csv", "\"x\",\"Ts\",\n1,4,\n2,,\n");
    let (n, c) = read_columns(&p, DataFormat::Csv).unwrap();
    assert_eq!(n, names(&["x", "Ts"]));
    assert_eq!(c[0], vec![1.0, 2.0]);
    assert_eq!(c[1][0], 4.0);
    assert!(c[1][1].is_nan());
    let p = write(&dir, "c.csv", "x\n1\ny\n");
    let msg = read_columns(&p, DataFormat::Csv).unwrap_err().to_string();
    assert!(msg.contains("c.csv:3:1: column 1 `x` holds `y`"), "{msg}");
    let msg = read_columns(&dir.path().join("missing.csv"), DataFormat::Csv)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("missing.csv: reading data file failed"),
        "{msg}"
    );
}

#[test]
fn csv_quoted_fields_crlf_and_a_header_with_units() {
    // Quoted names with commas, a quote inside quotes, a header cell spanning two lines,
    // CRLF line ends, an indented comment and a trailing comma.
    let text = "\"u, [V]\",\"say \"\"y\"\" (rad)\",\"note\nsecond line\"\r\n\
                # comment\r\n   # indented comment\r\n\r\n1.5 , -2e-3,7,\r\n\
                2,3,8\r\n";
    let dir = tempfile::tempdir().unwrap();
    let path = write(&dir, "q.csv", text);
    let (names, cols) = read_columns(&path, DataFormat::Csv).unwrap();
    assert_eq!(names, ["u, [V]", "say \"y\" (rad)", "note\nsecond line"]);
    assert_eq!(cols[0], [1.5, 2.0]);
    assert_eq!(cols[1], [-2e-3, 3.0]);
    let d = load_text(
        "q.csv",
        text,
        &spec("q.csv", &["u, [V]"], &["say \"y\" (rad)"]),
    )
    .unwrap();
    assert_eq!(values(&d, "say \"y\" (rad)", Role::Output), [-2e-3, 3.0]);
    // A quoted comma in a column that is not used is just text.
    let texty = text.replace("2,3,8", "2,3,\"a, b\"");
    let d = load_text(
        "q.csv",
        &texty,
        &spec("q.csv", &["u, [V]"], &["say \"y\" (rad)"]),
    )
    .unwrap();
    assert_eq!(values(&d, "u, [V]", Role::Input), [1.5, 2.0]);
    // Line numbers count the header's two lines, comments and blank lines.
    let bad = text.replace("2,3,8", "2,three,\"a, b\"");
    let msg = load_text(
        "q.csv",
        &bad,
        &spec("q.csv", &["u, [V]"], &["say \"y\" (rad)"]),
    )
    .unwrap_err();
    assert!(msg.contains("q.csv:7:2"), "{msg}");
    // An unclosed quote swallows the rest of the file into one field: a ragged row on the
    // line where the quote opens.
    let msg = load_text("q.csv", "u,y\n1,2\n\"3,4\n", &spec("q.csv", &["u"], &["y"])).unwrap_err();
    assert!(msg.contains("q.csv:3: this row has 1 fields"), "{msg}");
}

#[test]
fn a_typo_in_the_first_row_is_not_taken_for_a_header() {
    let mut s = spec("d.dat", &["u"], &["y"]);
    s.columns = names(&["u", "y"]);
    let msg = load_text("d.dat", "1.2.3 4\n5 6\n", &s).unwrap_err();
    assert!(
        msg.contains("d.dat:1:1: column 1 `u` (an input) holds `1.2.3`"),
        "{msg}"
    );
    let msg = load_text("d.csv", "t,1\n5,6\n", &spec("d.csv", &["t"], &["1"])).unwrap_err();
    assert!(
        msg.contains("d.csv:1: the first line mixes names and numbers (t, 1)"),
        "{msg}"
    );
}

#[test]
fn format_defaults_by_extension() {
    assert_eq!(DataFormat::from_path(Path::new("a/b.CSV")), DataFormat::Csv);
    assert_eq!(
        DataFormat::from_path(Path::new("a/b.dat")),
        DataFormat::Whitespace
    );
    assert_eq!(
        DataFormat::from_path(Path::new("noext")),
        DataFormat::Whitespace
    );
    let mut s = spec("x.csv", &["u"], &["y"]);
    assert_eq!(s.resolved_format(), DataFormat::Csv);
    s.format = Some(DataFormat::Whitespace);
    assert_eq!(s.resolved_format(), DataFormat::Whitespace);
}

#[test]
fn error_location_formats() {
    let e = |line, column| {
        Error::DataFile {
            path: "d.csv".into(),
            line,
            column,
            message: "m".into(),
        }
        .to_string()
    };
    assert_eq!(e(Some(3), Some(2)), "d.csv:3:2: m");
    assert_eq!(e(Some(3), None), "d.csv:3: m");
    assert_eq!(e(None, None), "d.csv: m");
}

const EXAMPLE: &str = r#"
[[datasets]]
name = "dryer"
file = "data/dryer/dryer.dat"
format = "whitespace"
columns = ["u", "y"]
inputs = ["u"]
outputs = ["y"]
sample_time_secs = 0.08
units = { u = "v", y = "one" }
rows = [0, 300]
"#;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    datasets: Vec<DatasetFileSpec>,
}

#[test]
fn spec_parses_from_toml_and_validates() {
    let file: File = toml::from_str(EXAMPLE).unwrap();
    let s = &file.datasets[0];
    assert_eq!(s.format, Some(DataFormat::Whitespace));
    assert_eq!(s.units.get("u"), Some(&Unit::V));
    assert_eq!(s.rows, Some([0, 300]));
    let check = Check {
        path: Path::new("scenario.toml"),
        text: Some(EXAMPLE),
    };
    s.validate(&check, "datasets[0]").unwrap();
    let unknown = EXAMPLE.replace("rows =", "row =");
    assert!(toml::from_str::<File>(&unknown).is_err());

    // A located error: line 7 of EXAMPLE is `inputs = ["u"]`.
    let mut bad = file.datasets[0].clone();
    bad.inputs.clear();
    let msg = bad.validate(&check, "datasets[0]").unwrap_err().to_string();
    assert!(msg.starts_with("scenario.toml:7:"), "{msg}");
    assert!(msg.contains("name at least one column as inputs"), "{msg}");
}

#[test]
fn validate_rejects_mistakes() {
    let check = Check {
        path: Path::new("s.toml"),
        text: None,
    };
    let base = {
        let mut s = spec("d.dat", &["u"], &["y"]);
        s.columns = names(&["u", "y", "Ts"]);
        s
    };
    base.validate(&check, "datasets[0]").unwrap();
    type Mutation = Box<dyn Fn(&mut DatasetFileSpec)>;
    let cases: Vec<(Mutation, &str)> = vec![
        (Box::new(|s| s.name = "a b".into()), "datasets[0].name"),
        (
            Box::new(|s| s.outputs.clear()),
            "name at least one column as outputs",
        ),
        (
            Box::new(|s| s.outputs.push("u".into())),
            "`u` is already chosen at `datasets[0].inputs[0]`",
        ),
        (
            Box::new(|s| s.columns.push("u".into())),
            "column `u` is named twice",
        ),
        (
            Box::new(|s| s.inputs = names(&["U"])),
            "no column `U` in `columns`",
        ),
        (Box::new(|s| s.sample_time_secs = Some(0.0)), "must be > 0"),
        (
            Box::new(|s| s.sample_time_secs = Some(f64::NAN)),
            "not a finite number",
        ),
        (Box::new(|s| s.sample_time_secs = None), "no sample time"),
        (
            Box::new(|s| s.sample_time_column = Some("Ts".into())),
            "not both",
        ),
        (
            Box::new(|s| {
                s.sample_time_secs = None;
                s.sample_time_column = Some("u".into());
            }),
            "also an input or output",
        ),
        (
            Box::new(|s| {
                s.units.insert("Ts".into(), Unit::V);
            }),
            "unit for `Ts`",
        ),
        (Box::new(|s| s.rows = Some([5, 2])), "start < end"),
    ];
    for (change, expected) in cases {
        let mut s = base.clone();
        change(&mut s);
        let msg = s.validate(&check, "datasets[0]").unwrap_err().to_string();
        assert!(msg.contains(expected), "expected `{expected}` in: {msg}");
    }
}

/// A file of the measured data shipped in `scenarios/data/`; a missing file fails the test.
fn shipped(rel: &str) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenarios/data")
        .join(rel);
    assert!(
        path.is_file(),
        "measured data file {} is missing",
        path.display()
    );
    path
}

/// A spec for a shipped file given by absolute path (base dir `/`-independent).
fn shipped_spec(path: &Path, inputs: &[&str], outputs: &[&str]) -> DatasetFileSpec {
    let mut s = spec("", inputs, outputs);
    s.file = path.to_path_buf();
    s
}

#[test]
fn real_dryer_dat() {
    let path = shipped("dryer/dryer.dat");
    let mut s = shipped_spec(&path, &["u"], &["y"]);
    s.columns = names(&["u", "y"]);
    s.sample_time_secs = Some(0.08);
    s.units.insert("u".into(), Unit::V);
    let d = load_dataset(&s, Path::new(".")).unwrap();
    assert_eq!(d.len(), 1000);
    assert_eq!(d.sample_time_secs, 0.08);
    let u = values(&d, "u", Role::Input);
    let y = values(&d, "y", Role::Output);
    assert_eq!((u[0], y[0]), (6.41, 4.7660989));
    assert_eq!(d.series[0].channel.unit, Unit::V);
    s.rows = Some([0, 300]);
    assert_eq!(load_dataset(&s, Path::new(".")).unwrap().len(), 300);
}

#[test]
fn real_cascaded_tanks_csv() {
    let path = shipped("cascaded_tanks/dataBenchmark.csv");
    let mut s = shipped_spec(&path, &["uEst"], &["yEst"]);
    s.sample_time_secs = None;
    s.sample_time_column = Some("Ts".into());
    let d = load_dataset(&s, Path::new(".")).unwrap();
    assert_eq!(d.sample_time_secs, 4.0);
    assert_eq!(d.len(), 1024);
    assert_eq!(values(&d, "uEst", Role::Input)[0], 3.2567);
    assert_eq!(values(&d, "yEst", Role::Output)[0], 5.205);
    let (n, c) = read_columns(&path, DataFormat::Csv).unwrap();
    assert_eq!(n, names(&["uEst", "uVal", "yEst", "yVal", "Ts"]));
    assert_eq!(c[4][0], 4.0);
    assert!(c[4][1..].iter().all(|v| v.is_nan()));
    s.outputs = names(&["yest"]);
    let msg = load_dataset(&s, Path::new(".")).unwrap_err().to_string();
    assert!(
        msg.contains("dataBenchmark.csv:1: no column `yest`"),
        "{msg}"
    );
    assert!(
        msg.contains("`uEst`, `uVal`, `yEst`, `yVal`, `Ts`"),
        "{msg}"
    );
}

#[test]
fn real_silverbox_csv() {
    let path = shipped("silverbox/SNLS80mV.csv");
    let mut s = shipped_spec(&path, &["V1"], &["V2"]);
    s.sample_time_secs = Some(1.0 / 610.35);
    s.units = [("V1".to_string(), Unit::V), ("V2".to_string(), Unit::V)]
        .into_iter()
        .collect();
    let start = Instant::now();
    let d = load_dataset(&s, Path::new(".")).unwrap();
    eprintln!(
        "silverbox: {} rows in {:.3} s",
        d.len(),
        start.elapsed().as_secs_f64()
    );
    assert_eq!(d.len(), 131072);
    assert_eq!(values(&d, "V1", Role::Input)[0], 0.0057756);
    assert_eq!(values(&d, "V2", Role::Output)[0], 0.0093978);
    assert_eq!(values(&d, "V2", Role::Output)[131071], -0.0072247);
}
