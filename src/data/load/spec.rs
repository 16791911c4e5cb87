//! The dataset spec's own checks and format choice, before any file is read.

use std::path::Path;

use crate::config::Check;
use crate::error::Result;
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
        self.validate_names(check, key)?;
        let chosen = self.chosen_columns(key);
        check_chosen_once(check, &chosen)?;
        self.validate_chosen_are_named(check, key, &chosen)?;
        self.validate_units(check, key, &chosen)?;
        self.validate_sample_time(check, key, &chosen)?;
        self.validate_rows(check, key)
    }

    /// The dataset name, the file path and the `columns` names; at least one input and one
    /// output.
    fn validate_names(&self, check: &Check, key: &str) -> Result<()> {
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
        Ok(())
    }

    /// Every chosen column (inputs, then outputs) with its key in the scenario file.
    fn chosen_columns(&self, key: &str) -> Vec<(&String, String)> {
        self.inputs
            .iter()
            .enumerate()
            .map(|(i, c)| (c, format!("{key}.inputs[{i}]")))
            .chain(
                self.outputs
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (c, format!("{key}.outputs[{i}]"))),
            )
            .collect()
    }

    /// With `columns` given, every chosen column and the sample time column are among them.
    fn validate_chosen_are_named(
        &self,
        check: &Check,
        key: &str,
        chosen: &[(&String, String)],
    ) -> Result<()> {
        if self.columns.is_empty() {
            return Ok(());
        }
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
        for (c, at) in chosen {
            named(c, at)?;
        }
        if let Some(c) = &self.sample_time_column {
            named(c, &format!("{key}.sample_time_column"))?;
        }
        Ok(())
    }

    /// Units are given only for chosen columns.
    fn validate_units(&self, check: &Check, key: &str, chosen: &[(&String, String)]) -> Result<()> {
        for name in self.units.keys() {
            if !chosen.iter().any(|(c, _)| *c == name) {
                return Err(check.error(
                    &format!("{key}.units"),
                    format!("unit for `{name}`, which is not among the inputs or outputs; remove it or fix the name"),
                ));
            }
        }
        Ok(())
    }

    /// Exactly one of `sample_time_secs` (positive) and `sample_time_column` (not chosen).
    fn validate_sample_time(
        &self,
        check: &Check,
        key: &str,
        chosen: &[(&String, String)],
    ) -> Result<()> {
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
        Ok(())
    }

    /// A `rows` range is not empty.
    fn validate_rows(&self, check: &Check, key: &str) -> Result<()> {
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

/// No column is chosen twice (as two inputs, two outputs, or an input and an output).
fn check_chosen_once(check: &Check, chosen: &[(&String, String)]) -> Result<()> {
    for (j, (c, at)) in chosen.iter().enumerate() {
        if let Some((_, first)) = chosen[..j].iter().find(|(d, _)| d == c) {
            return Err(check.error(
                at,
                format!("column `{c}` is already chosen at `{first}`; choose each column once"),
            ));
        }
    }
    Ok(())
}
