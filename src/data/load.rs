//! Loading measured data from external files: CSV (with or without a header line) and
//! whitespace-separated columns (the DaISy `.dat` style), into a [`Dataset`].
//!
//! A scenario describes each file with a [`DatasetFileSpec`]:
//!
//! ```toml
//! [[datasets]]
//! name = "dryer"
//! file = "../../shared/data/daisy/dryer.dat"   # relative to the scenario file
//! format = "whitespace"                          # or "csv"; default: by extension
//! columns = ["u", "y"]                           # names for header-less files
//! inputs = ["u"]
//! outputs = ["y"]
//! sample_time_secs = 0.08                        # or sample_time_column = "Ts"
//! units = { u = "v", y = "one" }                 # optional, default "one"
//! rows = [0, 300]                                # optional, 0-based, half-open, after the header
//! ```
//!
//! Reading rules. Lines count from 1 and include header, comment and blank lines, so the
//! line numbers in errors are the ones an editor shows.
//! - CSV: fields separated by `,`, optionally quoted, surrounding spaces trimmed; blank lines
//!   and lines starting with `#` are skipped. A row may end with one extra empty field (a
//!   trailing comma, as in the nonlinear-benchmark CSVs).
//! - Whitespace: fields separated by spaces and/or tabs; blank lines and lines starting with
//!   `#` or `%` are skipped.
//! - The first line is a header when any of its fields is not a number; otherwise the file has
//!   no header and `columns` must name its columns.
//! - Every row must have as many fields as the header (or `columns`). Only the chosen input
//!   and output columns must hold a finite number on every row of the `rows` range; other
//!   columns may be empty or hold text. `sample_time_column` is read from the first data row
//!   only (the rest of that column may be empty).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::dataset::{Dataset, Role, Series};
use crate::channel::{Channel, Unit};
use crate::config::Check;
use crate::error::{Error, Result};

/// How the fields of a data file are separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DataFormat {
    /// Comma-separated values, optionally with a (quoted) header line.
    Csv,
    /// Columns separated by spaces or tabs; `#` and `%` start comment lines.
    Whitespace,
}

impl DataFormat {
    /// The format a file name suggests: `.csv` (any case) is CSV, anything else whitespace.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("csv") => Self::Csv,
            _ => Self::Whitespace,
        }
    }
}

/// A measured dataset in an external file, as written in a scenario's `[[datasets]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DatasetFileSpec {
    /// Name of the dataset (letters, digits, `-` and `_`); names its result files.
    pub name: String,
    /// The data file, relative to the scenario file.
    pub file: PathBuf,
    /// `csv` or `whitespace`; by default `.csv` files are CSV and all others whitespace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub format: Option<DataFormat>,
    /// Column names, in file order. Needed for files without a header line; for a file with
    /// a header they replace the header's names (and must be as many).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub columns: Vec<String>,
    /// Columns used as plant inputs, in this order.
    pub inputs: Vec<String>,
    /// Columns used as measured outputs, in this order.
    pub outputs: Vec<String>,
    /// Sample time [s]. Give this or `sample_time_column`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_time_secs: Option<f64>,
    /// Column whose first data row holds the sample time [s] (such as `Ts`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sample_time_column: Option<String>,
    /// Unit per input or output column; unlisted columns are `one`.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub units: BTreeMap<String, Unit>,
    /// Data rows `[start, end)` to keep, 0-based, counted after the header (blank and comment
    /// lines do not count). Default: all rows.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<[usize; 2]>,
}

fn valid_name(s: &str) -> bool {
    !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

impl DatasetFileSpec {
    /// The format used for the file: `format`, or the one its extension suggests.
    pub fn resolved_format(&self) -> DataFormat {
        self.format.unwrap_or_else(|| DataFormat::from_path(&self.file))
    }

    /// Check the spec without reading the file. `key` is the spec's place in the scenario
    /// file, such as `datasets[0]`.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if !valid_name(&self.name) {
            return Err(check.error(
                &format!("{key}.name"),
                format!("`{}`: use letters, digits, `-` and `_` only (it names result files)", self.name),
            ));
        }
        if self.file.as_os_str().is_empty() {
            return Err(check.error(&format!("{key}.file"), "give the data file's path (relative to this scenario file)"));
        }
        for (i, c) in self.columns.iter().enumerate() {
            if c.trim().is_empty() {
                return Err(check.error(&format!("{key}.columns[{i}]"), "column names must not be empty"));
            }
            if self.columns[..i].contains(c) {
                return Err(check.error(&format!("{key}.columns[{i}]"), format!("column `{c}` is named twice")));
            }
        }
        for (list, what) in [(&self.inputs, "inputs"), (&self.outputs, "outputs")] {
            if list.is_empty() {
                return Err(check.error(&format!("{key}.{what}"), format!("name at least one column as {what}")));
            }
        }
        let chosen: Vec<(&String, String)> = self
            .inputs
            .iter()
            .enumerate()
            .map(|(i, c)| (c, format!("{key}.inputs[{i}]")))
            .chain(self.outputs.iter().enumerate().map(|(i, c)| (c, format!("{key}.outputs[{i}]"))))
            .collect();
        for (j, (c, at)) in chosen.iter().enumerate() {
            if let Some((_, first)) = chosen[..j].iter().find(|(d, _)| d == c) {
                return Err(check.error(at, format!("column `{c}` is already chosen at `{first}`; choose each column once")));
            }
        }
        if !self.columns.is_empty() {
            let named = |c: &str, at: &str| -> Result<()> {
                if self.columns.iter().any(|n| n == c) {
                    Ok(())
                } else {
                    Err(check.error(
                        at,
                        format!("no column `{c}` in `columns` ({}); names are case-sensitive", self.columns.join(", ")),
                    ))
                }
            };
            for (c, at) in &chosen {
                named(c, at)?;
            }
            if let Some(c) = &self.sample_time_column {
                named(c, &format!("{key}.sample_time_column"))?;
            }
        }
        for name in self.units.keys() {
            if !chosen.iter().any(|(c, _)| *c == name) {
                return Err(check.error(
                    &format!("{key}.units"),
                    format!("unit for `{name}`, which is not among the inputs or outputs; remove it or fix the name"),
                ));
            }
        }
        match (self.sample_time_secs, &self.sample_time_column) {
            (Some(ts), None) => check.positive(&format!("{key}.sample_time_secs"), ts)?,
            (None, Some(c)) => {
                if chosen.iter().any(|(d, _)| *d == c) {
                    return Err(check.error(
                        &format!("{key}.sample_time_column"),
                        format!("`{c}` is also an input or output; the sample time column must be a separate column"),
                    ));
                }
            }
            (Some(_), Some(_)) => {
                return Err(check.error(
                    &format!("{key}.sample_time_secs"),
                    "give either `sample_time_secs` or `sample_time_column`, not both",
                ))
            }
            (None, None) => {
                return Err(check.error(
                    key,
                    "no sample time: add `sample_time_secs = ...` or `sample_time_column = \"...\"`",
                ))
            }
        }
        if let Some([start, end]) = self.rows {
            if start >= end {
                return Err(check.error(
                    &format!("{key}.rows"),
                    format!("[{start}, {end}] is empty; rows are [start, end) with start < end"),
                ));
            }
        }
        Ok(())
    }
}

/// The column layout of a data file, known after its first record.
struct Layout {
    /// Column names: the header's (or `columns`, which replace them) or generated.
    names: Vec<String>,
    /// Line of the header, if the file has one.
    header_line: Option<usize>,
}

impl Layout {
    fn width(&self) -> usize {
        self.names.len()
    }

    /// Where the names came from, for messages.
    fn origin(&self) -> String {
        match self.header_line {
            Some(l) => format!("the header on line {l}"),
            None => "`columns`".to_string(),
        }
    }
}

/// Receives a file's layout and then its data rows.
trait Sink {
    fn layout(&mut self, path: &Path, layout: &Layout) -> Result<()>;
    /// Data row `row` (0-based, after the header) on `line`, exactly `layout.width()` fields.
    fn row(&mut self, path: &Path, layout: &Layout, row: usize, line: usize, fields: &[&str]) -> Result<()>;
}

fn data_error(path: &Path, line: Option<usize>, column: Option<usize>, message: impl Into<String>) -> Error {
    Error::DataFile {
        path: path.to_path_buf(),
        line,
        column,
        message: message.into(),
    }
}

fn read_text(path: &Path) -> Result<String> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, "reading data file", e))?;
    let mut text = String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        data_error(
            path,
            Some(line),
            None,
            "not UTF-8 text; save the file as UTF-8 (or plain ASCII) text",
        )
    })?;
    if text.starts_with('\u{feff}') {
        text.drain(..'\u{feff}'.len_utf8());
    }
    Ok(text)
}

/// Calls `f(line, fields)` for every non-blank, non-comment record of `text`.
fn for_each_record(
    path: &Path,
    text: &str,
    format: DataFormat,
    mut f: impl FnMut(usize, &[&str]) -> Result<()>,
) -> Result<()> {
    match format {
        DataFormat::Whitespace => {
            let mut fields = Vec::new();
            for (i, raw) in text.lines().enumerate() {
                let line = raw.trim();
                if line.is_empty() || line.starts_with('#') || line.starts_with('%') {
                    continue;
                }
                fields.clear();
                fields.extend(line.split_ascii_whitespace());
                f(i + 1, &fields)?;
            }
        }
        DataFormat::Csv => {
            let mut reader = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .trim(csv::Trim::All)
                .comment(Some(b'#'))
                .from_reader(text.as_bytes());
            let mut record = csv::StringRecord::new();
            loop {
                match reader.read_record(&mut record) {
                    Ok(true) => {}
                    Ok(false) => break,
                    Err(e) => {
                        let line = e.position().map(|p| p.line() as usize);
                        return Err(data_error(path, line, None, format!("not readable as CSV: {e}")));
                    }
                }
                if record.iter().all(str::is_empty) {
                    continue;
                }
                let line = record.position().map_or(0, |p| p.line() as usize);
                let fields: Vec<&str> = record.iter().collect();
                f(line, &fields)?;
            }
        }
    }
    Ok(())
}

/// `fields` without the one trailing empty field a trailing comma leaves.
fn strip_trailing_empty<'a, 'b>(fields: &'a [&'b str]) -> &'a [&'b str] {
    match fields.split_last() {
        Some((last, rest)) if last.is_empty() && !rest.is_empty() => rest,
        _ => fields,
    }
}

fn is_number(s: &str) -> bool {
    s.parse::<f64>().is_ok()
}

/// The layout a file's first record gives, and whether that record is a header.
/// `given` are the spec's `columns` (possibly empty); `generate` names the columns of a
/// header-less file `c1`, `c2`, ... when `given` is empty instead of failing.
fn first_layout(path: &Path, line: usize, fields: &[&str], given: &[String], generate: bool) -> Result<(Layout, bool)> {
    let first = strip_trailing_empty(fields);
    let is_header = first.iter().any(|f| !f.is_empty() && !is_number(f));
    if is_header {
        if !given.is_empty() && given.len() != first.len() {
            return Err(data_error(
                path,
                Some(line),
                None,
                format!(
                    "the header names {} columns ({}) but `columns` names {}; list all {} in `columns`, or remove `columns` to use the header's names",
                    first.len(),
                    first.join(", "),
                    given.len(),
                    first.len()
                ),
            ));
        }
        let names = if given.is_empty() {
            first.iter().map(|s| s.to_string()).collect()
        } else {
            given.to_vec()
        };
        return Ok((Layout { names, header_line: Some(line) }, true));
    }
    let names = if !given.is_empty() {
        given.to_vec()
    } else if generate {
        (1..=first.len()).map(|i| format!("c{i}")).collect()
    } else {
        return Err(data_error(
            path,
            Some(line),
            None,
            format!(
                "the first line holds numbers, not column names, so the file has no header; name its {} columns with `columns = [...]` in the dataset spec",
                first.len()
            ),
        ));
    };
    Ok((Layout { names, header_line: None }, false))
}

/// Read `path`, hand its layout and rows to `sink`, and return the number of data rows.
fn scan(path: &Path, format: DataFormat, given: &[String], generate: bool, sink: &mut impl Sink) -> Result<usize> {
    let text = read_text(path)?;
    let mut layout: Option<Layout> = None;
    let mut rows = 0;
    for_each_record(path, &text, format, |line, fields| {
        if layout.is_none() {
            let (new, is_header) = first_layout(path, line, fields, given, generate)?;
            sink.layout(path, &new)?;
            layout = Some(new);
            if is_header {
                return Ok(());
            }
        }
        match &layout {
            Some(l) => data_row(path, l, sink, &mut rows, line, fields),
            None => Ok(()),
        }
    })?;
    match &layout {
        None => Err(data_error(
            path,
            None,
            None,
            "the file is empty (blank and comment lines are skipped); check the path, or export the data again",
        )),
        Some(l) if rows == 0 => Err(data_error(
            path,
            l.header_line,
            None,
            "a header but no data rows; check the path, or export the data again",
        )),
        Some(_) => Ok(rows),
    }
}

fn data_row(
    path: &Path,
    layout: &Layout,
    sink: &mut impl Sink,
    rows: &mut usize,
    line: usize,
    fields: &[&str],
) -> Result<()> {
    let width = layout.width();
    let fields = if fields.len() == width { fields } else { strip_trailing_empty(fields) };
    if fields.len() != width {
        return Err(data_error(
            path,
            Some(line),
            None,
            format!(
                "this row has {} fields but {} names {width} columns ({}); give every row {width} values (an extra trailing comma is fine), or fix `columns`",
                fields.len(),
                layout.origin(),
                layout.names.join(", ")
            ),
        ));
    }
    sink.row(path, layout, *rows, line, fields)?;
    *rows += 1;
    Ok(())
}

/// Parse one cell of a chosen column; `use_` says what the column is for.
fn parse_cell(path: &Path, line: usize, index: usize, name: &str, cell: &str, use_: &str) -> Result<f64> {
    let at = |message: String| data_error(path, Some(line), Some(index + 1), message);
    if cell.is_empty() {
        return Err(at(format!(
            "column {} `{name}` ({use_}) is empty here; it needs a number on every row: fill the cell, or choose other rows with `rows`",
            index + 1
        )));
    }
    match cell.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(at(format!(
            "column {} `{name}` ({use_}) holds `{cell}`, not a finite number; remove or interpolate the sample, or choose other rows with `rows`",
            index + 1
        ))),
        Err(_) => Err(at(format!(
            "column {} `{name}` ({use_}) holds `{cell}`, which is not a number; write plain numbers such as 1.5 or -2e-3 (a decimal point, not a comma), or choose another column",
            index + 1
        ))),
    }
}

/// Collects every column, empty cells as NaN.
#[derive(Default)]
struct AllColumns {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
}

impl Sink for AllColumns {
    fn layout(&mut self, _: &Path, layout: &Layout) -> Result<()> {
        self.names = layout.names.clone();
        self.columns = vec![Vec::new(); layout.width()];
        Ok(())
    }

    fn row(&mut self, path: &Path, layout: &Layout, _: usize, line: usize, fields: &[&str]) -> Result<()> {
        for (i, (column, cell)) in self.columns.iter_mut().zip(fields).enumerate() {
            let v = if cell.is_empty() {
                f64::NAN
            } else {
                cell.parse::<f64>().map_err(|_| {
                    data_error(
                        path,
                        Some(line),
                        Some(i + 1),
                        format!(
                            "column {} `{}` holds `{cell}`, which is not a number; write plain numbers such as 1.5 or -2e-3 (a decimal point, not a comma)",
                            i + 1,
                            layout.names[i]
                        ),
                    )
                })?
            };
            column.push(v);
        }
        Ok(())
    }
}

/// Read every column of a data file: the column names (the header's, or `c1`, `c2`, ... for
/// a file without a header) and the values column by column. Empty CSV cells read as NaN;
/// `nan` and `inf` are passed through; any other non-numeric cell, a ragged row or an empty
/// file is an error.
pub fn read_columns(path: &Path, format: DataFormat) -> Result<(Vec<String>, Vec<Vec<f64>>)> {
    let mut sink = AllColumns::default();
    scan(path, format, &[], true, &mut sink)?;
    Ok((sink.names, sink.columns))
}

/// A chosen column: its index and what it is for.
struct Chosen {
    index: usize,
    role: Role,
    name: String,
    values: Vec<f64>,
}

/// Collects the chosen columns of the chosen rows, and the sample time.
struct Selected<'a> {
    spec: &'a DatasetFileSpec,
    chosen: Vec<Chosen>,
    ts_index: Option<usize>,
    sample_time_secs: Option<f64>,
    range: (usize, usize),
}

impl Selected<'_> {
    fn find(path: &Path, layout: &Layout, name: &str, key: &str) -> Result<usize> {
        let mut hits = layout.names.iter().enumerate().filter(|(_, n)| *n == name);
        match (hits.next(), hits.next()) {
            (Some((i, _)), None) => Ok(i),
            (Some((i, _)), Some((j, _))) => Err(data_error(
                path,
                layout.header_line,
                None,
                format!(
                    "`{name}` (in `{key}`) names columns {} and {}; rename the columns with `columns = [...]`",
                    i + 1,
                    j + 1
                ),
            )),
            (None, _) => Err(data_error(
                path,
                layout.header_line,
                None,
                format!(
                    "no column `{name}` (in `{key}`); the columns from {} are: {}. Fix the name (names are case-sensitive){}",
                    layout.origin(),
                    layout.names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", "),
                    if layout.header_line.is_some() { ", or rename the columns with `columns = [...]`" } else { "" }
                ),
            )),
        }
    }
}

impl Sink for Selected<'_> {
    fn layout(&mut self, path: &Path, layout: &Layout) -> Result<()> {
        let spec = self.spec;
        for (list, role, key) in [(&spec.inputs, Role::Input, "inputs"), (&spec.outputs, Role::Output, "outputs")] {
            for name in list {
                let index = Self::find(path, layout, name, key)?;
                self.chosen.push(Chosen {
                    index,
                    role,
                    name: name.clone(),
                    values: Vec::new(),
                });
            }
        }
        if let Some(name) = &spec.sample_time_column {
            self.ts_index = Some(Self::find(path, layout, name, "sample_time_column")?);
        }
        Ok(())
    }

    fn row(&mut self, path: &Path, layout: &Layout, row: usize, line: usize, fields: &[&str]) -> Result<()> {
        if row == 0 {
            if let Some(i) = self.ts_index {
                let ts = parse_cell(path, line, i, &layout.names[i], fields[i], "the sample time column")?;
                if ts <= 0.0 {
                    return Err(data_error(
                        path,
                        Some(line),
                        Some(i + 1),
                        format!(
                            "the sample time in column {} `{}` is {ts}, but it must be > 0 s; fix the file, or give `sample_time_secs` instead",
                            i + 1,
                            layout.names[i]
                        ),
                    ));
                }
                self.sample_time_secs = Some(ts);
            }
        }
        if row < self.range.0 || row >= self.range.1 {
            return Ok(());
        }
        for c in &mut self.chosen {
            let use_ = match c.role {
                Role::Input => "an input",
                _ => "an output",
            };
            c.values.push(parse_cell(path, line, c.index, &c.name, fields[c.index], use_)?);
        }
        Ok(())
    }
}

/// Load the dataset `spec` describes; `spec.file` is relative to `base_dir` (the scenario
/// file's folder). Call [`DatasetFileSpec::validate`] first for errors located in the
/// scenario file; this checks again what it needs and reports data problems with the data
/// file's line and column.
pub fn load_dataset(spec: &DatasetFileSpec, base_dir: &Path) -> Result<Dataset> {
    let path = base_dir.join(&spec.file);
    let spec_error = |message: String| data_error(&path, None, None, message);
    if spec.inputs.is_empty() || spec.outputs.is_empty() {
        return Err(spec_error(format!(
            "dataset `{}` needs at least one input and one output column",
            spec.name
        )));
    }
    let range = match spec.rows {
        Some([start, end]) if start >= end => {
            return Err(spec_error(format!(
                "dataset `{}`: rows = [{start}, {end}] is empty; rows are [start, end) with start < end",
                spec.name
            )))
        }
        Some([start, end]) => (start, end),
        None => (0, usize::MAX),
    };
    let mut sink = Selected {
        spec,
        chosen: Vec::new(),
        ts_index: None,
        sample_time_secs: None,
        range,
    };
    let rows = scan(&path, spec.resolved_format(), &spec.columns, false, &mut sink)?;
    if let Some([start, end]) = spec.rows {
        if end > rows {
            return Err(spec_error(format!(
                "dataset `{}`: rows = [{start}, {end}] but the file has only {rows} data rows (0..{rows}); lower the end to at most {rows}",
                spec.name
            )));
        }
    }
    let sample_time_secs = match (spec.sample_time_secs, sink.sample_time_secs) {
        (Some(ts), _) if ts.is_finite() && ts > 0.0 => ts,
        (Some(ts), _) => {
            return Err(spec_error(format!(
                "dataset `{}`: sample_time_secs = {ts} must be a finite number > 0",
                spec.name
            )))
        }
        (None, Some(ts)) => ts,
        (None, None) => {
            return Err(spec_error(format!(
                "dataset `{}` has no sample time: add `sample_time_secs = ...` or `sample_time_column = \"...\"`",
                spec.name
            )))
        }
    };
    let series = sink
        .chosen
        .into_iter()
        .map(|c| Series {
            channel: Channel::new(&c.name, spec.units.get(&c.name).copied().unwrap_or(Unit::One)),
            role: c.role,
            values: c.values,
        })
        .collect();
    Ok(Dataset {
        name: spec.name.clone(),
        sample_time_secs,
        series,
    })
}
