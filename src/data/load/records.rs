//! Reading a data file's records: the tokenizers, header detection and row checks, feeding
//! a [`Sink`].

use crate::error::cell as cell_of;
use std::path::Path;

use crate::error::{Error, Result};
use crate::scenario::dataset::DataFormat;

/// The column layout of a data file, known after its first record.
pub(super) struct Layout {
    /// Column names: the header's (or `columns`, which replace them) or generated.
    pub(super) names: Vec<String>,
    /// Line of the header, if the file has one.
    pub(super) header_line: Option<usize>,
}

impl Layout {
    pub(super) fn width(&self) -> usize {
        self.names.len()
    }

    /// Where the names came from, for messages.
    pub(super) fn origin(&self) -> String {
        match self.header_line {
            Some(l) => format!("the header on line {l}"),
            None => "`columns`".to_string(),
        }
    }
}

/// Receives a file's layout and then its data rows.
pub(super) trait Sink {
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

pub(super) fn data_error(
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
pub(super) fn for_each_record(
    path: &Path,
    text: &str,
    format: DataFormat,
    f: impl FnMut(usize, &[&str]) -> Result<()>,
) -> Result<()> {
    match format {
        DataFormat::Whitespace => whitespace_records(text, f),
        DataFormat::Csv => csv_records(path, text, f),
    }
}

/// The records of a whitespace-separated file; `#` and `%` start comment lines.
fn whitespace_records(text: &str, mut f: impl FnMut(usize, &[&str]) -> Result<()>) -> Result<()> {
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
    Ok(())
}

/// The records of a CSV file, each with the line it starts on.
fn csv_records(
    path: &Path,
    text: &str,
    mut f: impl FnMut(usize, &[&str]) -> Result<()>,
) -> Result<()> {
    // The csv crate does the quoting (`"a, b"`, `""`, fields spanning lines) and CRLF;
    // `position().line()` is the line the record starts on, as an editor counts.
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .trim(csv::Trim::All)
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let mut lines = CsvLines::new(text.as_bytes());
    let mut record = csv::StringRecord::new();
    loop {
        let byte = reader.position().byte();
        match reader.read_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => return Err(csv_error(path, lines.line_of(byte), e)),
        }
        let line = lines.line_of(record.position().map_or(byte, |p| p.byte()));
        // A line of spaces is blank, and an indented `#` still starts a comment.
        if record.iter().all(str::is_empty) || record.get(0).is_some_and(|f| f.starts_with('#')) {
            continue;
        }
        let fields: Vec<&str> = record.iter().collect();
        f(line, &fields)?;
    }
    Ok(())
}

/// The line a CSV record starts on. The reader's line count and record positions do not
/// count the empty and comment lines it skips (and may point at the previous record's line
/// end), so the line is found here: from the byte where reading began, past line ends and
/// comments.
struct CsvLines<'a> {
    bytes: &'a [u8],
    /// Records come in order, so newlines are counted from the previous record on: the
    /// bytes counted so far, and the newlines among them.
    counted_to: usize,
    lines_before: usize,
}

impl<'a> CsvLines<'a> {
    fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            counted_to: 0,
            lines_before: 0,
        }
    }

    /// The 1-based line of the record whose reading began at byte `start`.
    fn line_of(&mut self, start: u64) -> usize {
        let bytes = self.bytes;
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
        if at > self.counted_to {
            self.lines_before += bytes[self.counted_to..at]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
            self.counted_to = at;
        }
        1 + self.lines_before
    }
}

/// A csv reader error as a data-file error at `line` (only invalid UTF-8 can reach here, and
/// `read_text` has already ruled that out, but a message beats a panic).
fn csv_error(path: &Path, line: usize, e: csv::Error) -> Error {
    data_error(path, Some(line), None, format!("unreadable CSV: {e}"))
}

/// `fields` without the one trailing empty field a trailing comma leaves.
pub(super) fn strip_trailing_empty<'a, 'b>(fields: &'a [&'b str]) -> &'a [&'b str] {
    match fields.split_last() {
        Some((last, rest)) if last.is_empty() && !rest.is_empty() => rest,
        _ => fields,
    }
}

pub(super) fn is_number(s: &str) -> bool {
    s.parse::<f64>().is_ok()
}

/// The layout a file's first record gives, and whether that record is a header.
/// `given` are the spec's `columns` (possibly empty); `generate` names the columns of a
/// header-less file `c1`, `c2`, ... when `given` is empty instead of failing.
pub(super) fn first_layout(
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
pub(super) fn scan(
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
pub(super) fn parse_cell(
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
            "column {} `{}` ({use_}) holds `{}`, not a finite number; remove or interpolate the sample, or choose other rows with `rows`",
            index + 1,
            cell_of(name),
            cell_of(cell)
        ))),
        Err(_) => Err(at(format!(
            "column {} `{}` ({use_}) holds `{}`, which is not a number; write plain numbers such as 1.5 or -2e-3 (a decimal point, not a comma), or choose another column",
            index + 1,
            cell_of(name),
            cell_of(cell)
        ))),
    }
}
