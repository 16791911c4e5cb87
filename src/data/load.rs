//! Loading measured data from external files: CSV (with or without a header line) and
//! whitespace-separated columns (the DaISy `.dat` style), into a [`Dataset`].
//!
//! A scenario describes each file with a
//! [`DatasetFileSpec`](crate::scenario::dataset::DatasetFileSpec):
//!
//! ```toml
//! [[datasets]]
//! name = "dryer"
//! file = "data/dryer/dryer.dat"                  # relative to the scenario file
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
//! - CSV (read by the `csv` crate): fields separated by `,`, optionally quoted (`"a, b"`,
//!   `""` inside quotes, a quoted field may span lines), CRLF or LF line ends, surrounding
//!   spaces trimmed; blank lines and lines starting with
//!   `#` are skipped. A row may end with one extra empty field (a
//!   trailing comma, as in the nonlinear-benchmark CSVs).
//! - Whitespace: fields separated by spaces and/or tabs; blank lines and lines starting with
//!   `#` or `%` are skipped.
//! - The first line is a header when its fields are all names (not numbers); otherwise the
//!   file has no header and `columns` must name its columns.
//! - Every row must have as many fields as the header (or `columns`). Only the chosen input
//!   and output columns must hold a finite number on every row of the `rows` range; other
//!   columns may be empty or hold text. `sample_time_column` is read from the first data row
//!   only (the rest of that column may be empty).
//!
//! The `csv` crate reads CSV; the whitespace-separated tokenizer and the header detection
//! are written here because no crate reads DaISy-style columns or guesses headers this way.

use std::path::Path;

use super::dataset::{Dataset, Role, Series};
use crate::channel::{Channel, Unit};
use crate::config::Check;
use crate::error::{Error, Result};
use crate::scenario::dataset::{DataFormat, DatasetFileSpec};

impl DataFormat {
    /// The format a file name suggests: `.csv` (any case) is CSV, anything else whitespace.
    pub fn from_path(path: &Path) -> Self {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("csv") => Self::Csv,
            _ => Self::Whitespace,
        }
    }
}

impl DatasetFileSpec {
    /// The format used for the file: `format`, or the one its extension suggests.
    pub fn resolved_format(&self) -> DataFormat {
        self.format
            .unwrap_or_else(|| DataFormat::from_path(&self.file))
    }

    /// Check the spec without reading the file. `key` is the spec's place in the scenario
    /// file, such as `datasets[0]`.
    pub fn validate(&self, check: &Check, key: &str) -> Result<()> {
        if !crate::config::valid_name(&self.name) {
            return Err(check.error(
                &format!("{key}.name"),
                format!(
                    "`{}`: use letters, digits, `-` and `_` only (it names result files)",
                    self.name
                ),
            ));
        }
        if self.file.as_os_str().is_empty() {
            return Err(check.error(
                &format!("{key}.file"),
                "give the data file's path (relative to this scenario file)",
            ));
        }
        for (i, c) in self.columns.iter().enumerate() {
            if c.trim().is_empty() {
                return Err(check.error(
                    &format!("{key}.columns[{i}]"),
                    "column names must not be empty",
                ));
            }
            if self.columns[..i].contains(c) {
                return Err(check.error(
                    &format!("{key}.columns[{i}]"),
                    format!("column `{c}` is named twice"),
                ));
            }
        }
        for (list, what) in [(&self.inputs, "inputs"), (&self.outputs, "outputs")] {
            if list.is_empty() {
                return Err(check.error(
                    &format!("{key}.{what}"),
                    format!("name at least one column as {what}"),
                ));
            }
        }
        let chosen: Vec<(&String, String)> = self
            .inputs
            .iter()
            .enumerate()
            .map(|(i, c)| (c, format!("{key}.inputs[{i}]")))
            .chain(
                self.outputs
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c, format!("{key}.outputs[{i}]"))),
            )
            .collect();
        for (j, (c, at)) in chosen.iter().enumerate() {
            if let Some((_, first)) = chosen[..j].iter().find(|(d, _)| d == c) {
                return Err(check.error(
                    at,
                    format!("column `{c}` is already chosen at `{first}`; choose each column once"),
                ));
            }
        }
        if !self.columns.is_empty() {
            let named = |c: &str, at: &str| -> Result<()> {
                if self.columns.iter().any(|n| n == c) {
                    Ok(())
                } else {
                    Err(check.error(
                        at,
                        format!(
                            "no column `{c}` in `columns` ({}); names are case-sensitive",
                            self.columns.join(", ")
                        ),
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
            (None, None) => return Err(check.error(
                key,
                "no sample time: add `sample_time_secs = ...` or `sample_time_column = \"...\"`",
            )),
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
    fn row(
        &mut self,
        path: &Path,
        layout: &Layout,
        row: usize,
        line: usize,
        fields: &[&str],
    ) -> Result<()>;
}

fn data_error(
    path: &Path,
    line: Option<usize>,
    column: Option<usize>,
    message: impl Into<String>,
) -> Error {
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
            // The csv crate does the quoting (`"a, b"`, `""`, fields spanning lines) and CRLF;
            // `position().line()` is the line the record starts on, as an editor counts.
            let mut reader = csv::ReaderBuilder::new()
                .has_headers(false)
                .flexible(true)
                .trim(csv::Trim::All)
                .comment(Some(b'#'))
                .from_reader(text.as_bytes());
            // The reader's line count and record positions do not count the empty and comment
            // lines it skips (and may point at the previous record's line end), so the line is
            // found here: from the byte where reading began, past line ends and comments.
            let bytes = text.as_bytes();
            // Records come in order, so newlines are counted from the previous record on.
            let (mut counted_to, mut lines_before) = (0usize, 0usize);
            let mut line_of = |start: u64| {
                let mut at = usize::try_from(start)
                    .unwrap_or(bytes.len())
                    .min(bytes.len());
                loop {
                    while at < bytes.len() && matches!(bytes[at], b'\r' | b'\n') {
                        at += 1;
                    }
                    if bytes.get(at) != Some(&b'#') {
                        break;
                    }
                    at += bytes[at..]
                        .iter()
                        .position(|&b| b == b'\n')
                        .unwrap_or(bytes.len() - at);
                }
                if at > counted_to {
                    lines_before += bytes[counted_to..at]
                        .iter()
                        .filter(|&&b| b == b'\n')
                        .count();
                    counted_to = at;
                }
                1 + lines_before
            };
            let mut record = csv::StringRecord::new();
            loop {
                let byte = reader.position().byte();
                match reader.read_record(&mut record) {
                    Ok(false) => break,
                    Ok(true) => {}
                    Err(e) => return Err(csv_error(path, line_of(byte), e)),
                }
                let line = line_of(record.position().map_or(byte, |p| p.byte()));
                // A line of spaces is blank, and an indented `#` still starts a comment.
                if record.iter().all(str::is_empty)
                    || record.get(0).is_some_and(|f| f.starts_with('#'))
                {
                    continue;
                }
                let fields: Vec<&str> = record.iter().collect();
                f(line, &fields)?;
            }
        }
    }
    Ok(())
}

/// A csv reader error as a data-file error at `line` (only invalid UTF-8 can reach here, and
/// `read_text` has already ruled that out, but a message beats a panic).
fn csv_error(path: &Path, line: usize, e: csv::Error) -> Error {
    data_error(path, Some(line), None, format!("unreadable CSV: {e}"))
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
fn first_layout(
    path: &Path,
    line: usize,
    fields: &[&str],
    given: &[String],
    generate: bool,
) -> Result<(Layout, bool)> {
    let first = strip_trailing_empty(fields);
    let names = first
        .iter()
        .filter(|f| !f.is_empty() && !is_number(f))
        .count();
    let numbers = first.iter().filter(|f| is_number(f)).count();
    // A header holds only names. A first line mixing names and numbers is data when the
    // columns are named otherwise (its chosen cells are then checked like any row), so a typo
    // in the first data row is reported rather than taken for a header.
    let is_header = names > 0 && (numbers == 0 || (given.is_empty() && !generate));
    if is_header && numbers > 0 {
        return Err(data_error(
            path,
            Some(line),
            None,
            format!(
                "the first line mixes names and numbers ({}); a header line holds only column names and a data row only numbers: fix the line, or name the columns with `columns = [...]` if it is data",
                first.join(", ")
            ),
        ));
    }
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
        return Ok((
            Layout {
                names,
                header_line: Some(line),
            },
            true,
        ));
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
    Ok((
        Layout {
            names,
            header_line: None,
        },
        false,
    ))
}

/// Read `path`, hand its layout and rows to `sink`, and return the number of data rows.
fn scan(
    path: &Path,
    format: DataFormat,
    given: &[String],
    generate: bool,
    sink: &mut impl Sink,
) -> Result<usize> {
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
    let fields = if fields.len() == width {
        fields
    } else {
        strip_trailing_empty(fields)
    };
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
fn parse_cell(
    path: &Path,
    line: usize,
    index: usize,
    name: &str,
    cell: &str,
    use_: &str,
) -> Result<f64> {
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

    fn row(
        &mut self,
        path: &Path,
        layout: &Layout,
        _: usize,
        line: usize,
        fields: &[&str],
    ) -> Result<()> {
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
        for (list, role, key) in [
            (&spec.inputs, Role::Input, "inputs"),
            (&spec.outputs, Role::Output, "outputs"),
        ] {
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

    fn row(
        &mut self,
        path: &Path,
        layout: &Layout,
        row: usize,
        line: usize,
        fields: &[&str],
    ) -> Result<()> {
        if row == 0 {
            if let Some(i) = self.ts_index {
                let ts = parse_cell(
                    path,
                    line,
                    i,
                    &layout.names[i],
                    fields[i],
                    "the sample time column",
                )?;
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
            c.values.push(parse_cell(
                path,
                line,
                c.index,
                &c.name,
                fields[c.index],
                use_,
            )?);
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
    let rows = scan(
        &path,
        spec.resolved_format(),
        &spec.columns,
        false,
        &mut sink,
    )?;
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
            channel: Channel::new(
                &c.name,
                spec.units.get(&c.name).copied().unwrap_or(Unit::One),
            ),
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

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;
    use std::collections::BTreeMap;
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
        let msg =
            load_text("data.csv", "a,b\n1,2\n", &spec("data.csv", &["a"], &["z"])).unwrap_err();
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
            msg.contains(
                "data.csv:4:2: column 2 `y` (an output) holds `abc`, which is not a number"
            ),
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
        let msg =
            load_text("t.csv", "u,y,\n1,2,\n3,,\n", &spec("t.csv", &["u"], &["y"])).unwrap_err();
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
        let msg =
            load_text("q.csv", "u,y\n1,2\n\"3,4\n", &spec("q.csv", &["u"], &["y"])).unwrap_err();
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
}
