//! A scenario's `[[datasets]]` entry: a measured dataset in an external file. Checking and
//! reading it (the reading rules) are in `data::load`.

use std::collections::BTreeMap;
use std::path::PathBuf;

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::channel::Unit;

/// How the fields of a data file are separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum DataFormat {
    /// Comma-separated values, optionally with a (quoted) header line.
    Csv,
    /// Columns separated by spaces or tabs; `#` and `%` start comment lines.
    Whitespace,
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
