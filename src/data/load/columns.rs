//! What is kept of a data file's rows: every column ([`read_columns`]) or the columns a
//! dataset spec chooses ([`load_dataset`]).

use crate::error::cell as cell_of;
use std::path::Path;

use super::records::{data_error, parse_cell, scan, Layout, Sink};
use crate::channel::{Channel, Unit};
use crate::data::dataset::{Dataset, Role, Series};
use crate::error::Result;
use crate::scenario::dataset::{DataFormat, DatasetFileSpec};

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
                            "column {} `{}` holds `{}`, which is not a number; write plain numbers such as 1.5 or -2e-3 (a decimal point, not a comma)",
                            i + 1,
                            cell_of(&layout.names[i]),
                            cell_of(cell)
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
                    listed(&layout.names),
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

/// Column names as an error lists them: each quoted as a cell, at most 12 of them.
fn listed(names: &[String]) -> String {
    const SHOWN: usize = 12;
    let mut out: Vec<String> = names
        .iter()
        .take(SHOWN)
        .map(|n| format!("`{}`", cell_of(n)))
        .collect();
    if names.len() > SHOWN {
        out.push(format!("and {} more", names.len() - SHOWN));
    }
    out.join(", ")
}
