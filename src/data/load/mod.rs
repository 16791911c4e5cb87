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

mod columns;
mod records;
mod spec;
#[cfg(test)]
mod tests;

pub use columns::{load_dataset, read_columns};
