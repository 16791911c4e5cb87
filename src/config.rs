//! Reading TOML files with errors that name the file, the line, the column and the key, and
//! checks for values serde accepts but physics does not (TOML allows `nan` and `inf`).

use std::path::Path;

use serde::de::DeserializeOwned;
use toml::de::{DeTable, DeValue};

use crate::error::{Error, Result, TomlError};

/// Default physics step [s] of a scenario's `[simulation]` and of the simulated plants.
pub const DEFAULT_PHYSICS_DT_SECS: f64 = 1e-3;

/// Default sample time [s] of a scenario's `[simulation]` and of the arm plant.
pub const DEFAULT_SAMPLE_TIME_SECS: f64 = 1e-2;
/// Largest lag of a residual analysis (MATLAB `resid`'s default).
pub const DEFAULT_RESID_LAGS: usize = 25;

/// Default gravity [m/s^2]: standing on the earth, +z up.
pub const DEFAULT_GRAVITY_M_S2: [f64; 3] = [0.0, 0.0, -9.81];

/// Whether `s` can name a record, channel or file: letters, digits, `-` and `_`, not empty.
pub fn valid_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

/// Read and deserialize a TOML file; returns the value and the text (for locating keys).
pub fn read_toml<T: DeserializeOwned>(path: &Path) -> Result<(T, String)> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, "reading", e))?;
    let value = parse_toml(&text, path)?;
    Ok((value, text))
}

/// Deserialize TOML text; `path` is only used in messages.
pub fn parse_toml<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T> {
    toml::from_str(text).map_err(|e| Error::Toml {
        path: path.to_path_buf(),
        // Line, column, the parser's message and the offending cell, on one line.
        error: TomlError::new(e, text),
    })
}

/// Line and column (1-based) of a dotted key path such as `experiments[1].signal.low`.
pub fn locate(text: &str, key: &str) -> Option<(usize, usize)> {
    let root = DeValue::Table(DeTable::parse(text).ok()?.into_inner());
    let mut node = &root;
    let mut span = None;
    for part in key.split('.') {
        let (name, indices) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        let child = node.get(name)?;
        span = Some(child.span());
        node = child.get_ref();
        for idx in indices.split(['[', ']']).filter(|s| !s.is_empty()) {
            let child = node.get(idx.parse::<usize>().ok()?)?;
            span = Some(child.span());
            node = child.get_ref();
        }
    }
    let start = span?.start;
    let before = text.get(..start)?;
    let line = before.matches('\n').count() + 1;
    let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
    Some((line, column))
}

/// Checks on numeric fields, each naming the file, the key and (when `text` is given) the
/// line and column in its error.
pub struct Check<'a> {
    /// File the checked values come from, named in errors.
    pub path: &'a Path,
    /// The file's text, to locate keys; `None` leaves the line and column out.
    pub text: Option<&'a str>,
}

impl Check<'_> {
    /// An `Invalid` error at `key`, located in the file when possible.
    pub fn error(&self, key: &str, message: impl Into<String>) -> Error {
        Error::Invalid {
            path: self.path.to_path_buf(),
            at: self.at(key),
            key: key.to_string(),
            message: message.into(),
        }
    }

    /// A `KeyFile` error at `key`: `{what} {file} does not exist{hint}` (or `cannot be
    /// read`), caused by the OS error `source`.
    pub fn unreadable(
        &self,
        key: &str,
        what: &str,
        file: &Path,
        hint: &str,
        source: std::io::Error,
    ) -> Error {
        let state = if source.kind() == std::io::ErrorKind::NotFound {
            "does not exist"
        } else {
            "cannot be read"
        };
        Error::KeyFile {
            path: self.path.to_path_buf(),
            at: self.at(key),
            key: key.to_string(),
            message: format!("{what} {} {state}{hint}", file.display()),
            source,
        }
    }

    /// `:line:column` of `key` in the text, when it can be located.
    fn at(&self, key: &str) -> String {
        self.text
            .and_then(|t| locate(t, key))
            .map(|(l, c)| format!(":{l}:{c}"))
            .unwrap_or_default()
    }

    /// Ok if `v` is finite (not NaN or infinite).
    pub fn finite(&self, key: &str, v: f64) -> Result<()> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.error(key, format!("{v} is not a finite number")))
        }
    }

    /// Ok if `v` is finite and > 0.
    pub fn positive(&self, key: &str, v: f64) -> Result<()> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("{v} must be > 0")))
        }
    }

    /// Ok if `v` is finite and >= 0.
    pub fn non_negative(&self, key: &str, v: f64) -> Result<()> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.error(key, format!("{v} must be >= 0")))
        }
    }

    /// Ok if `v` is finite and in the closed range `[lo, hi]`.
    pub fn in_range(&self, key: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
        self.finite(key, v)?;
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(self.error(key, format!("{v} must lie in [{lo}, {hi}]")))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::locate;

    #[test]
    fn locates_nested_keys_and_array_items() {
        let text = "a = 1\n[sim]\ndt = 2\n\n[[exp]]\nname = \"x\"\n[[exp]]\nname = \"y\"\nsig = { kind = \"k\", low = 3 }\n";
        assert_eq!(locate(text, "sim.dt"), Some((3, 6)));
        assert_eq!(locate(text, "exp[1].name"), Some((8, 8)));
        assert_eq!(locate(text, "exp[1].sig.low"), Some((9, 27)));
        assert_eq!(locate(text, "exp[2].name"), None);
    }
}
