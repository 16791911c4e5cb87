//! The library's error type. Every variant names the file, key or channel at fault and says
//! what was expected. A variant wrapping another error (an OS, CSV, JSON, URDF or Rerun
//! error, or an inner `Error`) keeps it as its `source` and leaves it out of its own message,
//! so a printer walking the chain (`{:#}` of `anyhow`, [`Error::report`]) says it once. The
//! TOML parser's error is the exception: it is the whole message, so `Toml` prints it.

use std::path::PathBuf;

/// A boxed cause of any error type.
pub type Cause = Box<dyn std::error::Error + Send + Sync + 'static>;

/// Errors of the plantbench library.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A file could not be read or written; `source` is the OS error.
    #[error("{path}: {action} failed")]
    Io {
        /// File that was being read or written.
        path: PathBuf,
        /// What was being done, e.g. `reading` or `writing`.
        action: &'static str,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },

    /// A TOML file did not parse or did not match the expected schema. The parser's error
    /// (`error`, kept whole) is the message itself, with line, column and key, so it is
    /// printed here and not again as a source.
    #[error("{path}: {error}")]
    Toml {
        /// TOML file that failed.
        path: PathBuf,
        /// The parser's error, with line, column and key.
        error: TomlError,
    },

    /// A value is syntactically fine but not acceptable; the message says what to write.
    #[error("{path}{at}: key `{key}`: {message}")]
    Invalid {
        /// File holding the value.
        path: PathBuf,
        /// `:line:column` of the key, or empty when it could not be located.
        at: String,
        /// Dotted key path, e.g. `experiments[1].signal.low`.
        key: String,
        /// What is wrong with the value and what is accepted.
        message: String,
    },

    /// A file named by a key could not be read: `message` says which file and where it was
    /// looked for, `source` is the OS error. `at` as in `Invalid`.
    #[error("{path}{at}: key `{key}`: {message}")]
    KeyFile {
        /// File holding the key.
        path: PathBuf,
        /// `:line:column` of the key, or empty when it could not be located.
        at: String,
        /// Dotted key path naming the file.
        key: String,
        /// Which file, where it was looked for, and a hint.
        message: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },

    /// A URDF file describes something we cannot simulate.
    #[error("{path}: URDF: {message}")]
    Urdf {
        /// URDF file at fault.
        path: PathBuf,
        /// What in the robot cannot be simulated.
        message: String,
    },

    /// A URDF file did not parse; `source` is the parser's error.
    #[error("{path}: URDF")]
    UrdfParse {
        /// URDF file that failed to parse.
        path: PathBuf,
        /// The URDF parser's error.
        #[source]
        source: urdf_rs::UrdfError,
    },

    /// The simulation produced non-finite or runaway states.
    #[error(
        "simulation diverged at t = {time_secs:.4} s: {what}; \
         reduce simulation.physics_dt_secs, raise simulation.solver_iterations, or lower the input amplitude"
    )]
    Diverged {
        /// Simulated time of the divergence [s].
        time_secs: f64,
        /// Which state or output went non-finite or ran away, and its value.
        what: String,
    },

    /// A plant was driven with an input vector of the wrong shape.
    #[error("plant `{plant}` expects {expected} inputs, got {got}")]
    InputCount {
        /// Name of the plant.
        plant: String,
        /// Number of inputs the plant takes.
        expected: usize,
        /// Number of inputs it was given.
        got: usize,
    },

    /// The Rerun stream could not be opened or written: `message` says what failed and what
    /// to do, `source` is Rerun's (or the OS's) error when there is one.
    #[error("recording: {message}")]
    Recording {
        /// What failed and what to do.
        message: String,
        /// Rerun's or the OS's error, if any.
        #[source]
        source: Option<Cause>,
    },

    /// An experiment failed; `source` says why.
    #[error("experiment `{name}`")]
    Experiment {
        /// Name of the experiment in the scenario.
        name: String,
        /// Why it failed.
        #[source]
        source: Box<Error>,
    },

    /// A run failed after writing some files, which were kept aside; `source` says why.
    #[error("run failed (its partial files are in {}; the last good results are untouched)", kept.display())]
    RunFailed {
        /// Why the run failed.
        #[source]
        source: Box<Error>,
        /// Folder where the partial files were kept.
        kept: PathBuf,
    },

    /// An external data file (CSV or whitespace-separated columns) could not be used.
    /// Reads `path:line:column: message`, `path:line: message` or `path: message`; `line` is
    /// 1-based and counts the header and comment lines, `column` is the 1-based field number.
    /// `message` names the column and says what to change.
    #[error("{}{}: {message}", path.display(), data_file_at(*.line, *.column))]
    DataFile {
        /// Data file at fault.
        path: PathBuf,
        /// 1-based line, counting header and comment lines, when known.
        line: Option<usize>,
        /// 1-based field number, when known.
        column: Option<usize>,
        /// The column at fault and what to change.
        message: String,
    },
    /// System identification could not fit or use a model. `candidate` names the model
    /// structure and orders (e.g. `ARX na=2 nb=[2] nk=[3]`); `message` says what is wrong with
    /// the request or data and what to change.
    #[error("identification of {candidate}: {message}")]
    Ident {
        /// Model structure and orders, e.g. `ARX na=2 nb=[2] nk=[3]`.
        candidate: String,
        /// What is wrong with the request or data and what to change.
        message: String,
    },

    /// A signal or dataset is unfit for a preprocessing or analysis step (empty, non-finite,
    /// too short, constant, a cut-off at or above Nyquist...). `step` names the operation;
    /// `message` says what is wrong and what to change.
    #[error("{step}: {message}")]
    Signal {
        /// Name of the preprocessing or analysis operation.
        step: &'static str,
        /// What is wrong with the signal and what to change.
        message: String,
    },

    /// CSV or JSON could not be written or read: `source` is the codec's error when there
    /// is one, `message` (possibly empty) what else to say.
    #[error("{}{}", path.display(), colon(message))]
    Encode {
        /// File being written or read.
        path: PathBuf,
        /// Extra explanation; may be empty.
        message: String,
        /// The CSV, JSON or UTF-8 codec's error, if any.
        #[source]
        source: Option<Cause>,
    },

    /// A step failed on one part of its work (`context` names the step and the part: a
    /// dataset, a series, a control run at a sample); `source` is the error it met, kept
    /// whole rather than flattened into the message.
    #[error("{context}")]
    Context {
        /// The step and the part of its work, e.g. ``preprocess: dataset `d`, series `y` ``.
        context: String,
        /// The error met there.
        #[source]
        source: Box<Error>,
    },

    /// A control run failed or asked for something its plant cannot do.
    #[error("control run `{run}`: {message}")]
    Control {
        /// Name of the control run.
        run: String,
        /// What failed or what the plant cannot do, and what to change.
        message: String,
    },
}

impl Error {
    /// The message followed by its causes, `message: cause: cause of the cause`, as the CLI
    /// prints it (`Display` alone gives the message without the causes).
    pub fn report(&self) -> String {
        let mut text = self.to_string();
        let mut cause = std::error::Error::source(self);
        while let Some(c) = cause {
            text.push_str(": ");
            text.push_str(&c.to_string());
            cause = c.source();
        }
        text
    }

    pub(crate) fn io(
        path: impl Into<PathBuf>,
        action: &'static str,
        source: std::io::Error,
    ) -> Self {
        Self::Io {
            path: path.into(),
            action,
            source,
        }
    }

    /// An `Encode` error caused by `source` (a CSV, JSON or UTF-8 error).
    pub(crate) fn encode(path: impl Into<PathBuf>, source: impl Into<Cause>) -> Self {
        Self::Encode {
            path: path.into(),
            message: String::new(),
            source: Some(source.into()),
        }
    }

    /// A `Recording` error caused by `source`.
    pub(crate) fn recording(message: impl Into<String>, source: impl Into<Cause>) -> Self {
        Self::Recording {
            message: message.into(),
            source: Some(source.into()),
        }
    }

    pub(crate) fn ident(candidate: impl Into<String>, message: impl Into<String>) -> Self {
        Self::Ident {
            candidate: candidate.into(),
            message: message.into(),
        }
    }

    /// `source` met while doing what `context` says.
    pub(crate) fn context(context: impl Into<String>, source: Error) -> Self {
        Self::Context {
            context: context.into(),
            source: Box::new(source),
        }
    }

    pub(crate) fn signal(step: &'static str, message: impl Into<String>) -> Self {
        Self::Signal {
            step,
            message: message.into(),
        }
    }

    pub(crate) fn invalid(
        path: impl Into<PathBuf>,
        key: impl Into<String>,
        message: impl Into<String>,
    ) -> Self {
        Self::Invalid {
            path: path.into(),
            at: String::new(),
            key: key.into(),
            message: message.into(),
        }
    }
}

/// The TOML parser's error, displayed on one line as where, what and the offending cell
/// (at most 40 characters of it): never the file's whole line, which could be anything (a
/// scenario may name a file it should not read). Its `source` is the parser error's own.
#[derive(Debug)]
pub struct TomlError {
    /// The parser's error (boxed: it is large, and every `Result` of the crate carries it).
    pub error: Box<toml::de::Error>,
    /// `TOML parse error at line L, column C: message (at `cell`)`.
    shown: String,
}

/// The most of an offending cell an error quotes [characters].
const MAX_CELL_CHARS: usize = 40;

/// A cell of a file as an error quotes it: its first line, at most 40 characters (then
/// `...`). Errors about a file's content quote the offending cell, never a whole line.
pub fn cell(text: &str) -> String {
    let first = text.lines().next().unwrap_or("").trim();
    let short: String = first.chars().take(MAX_CELL_CHARS).collect();
    if short.len() < first.len() || first.len() < text.trim().len() {
        format!("{short}...")
    } else {
        short
    }
}

impl TomlError {
    /// The parser's `error` on `text` (the text it parsed, for the offending cell).
    pub fn new(error: toml::de::Error, text: &str) -> Self {
        let full = error.to_string();
        let at = full
            .lines()
            .next()
            .filter(|l| l.starts_with("TOML parse error at"))
            .unwrap_or("TOML parse error");
        let mut bare = error.clone();
        bare.set_input(None);
        let what = bare.to_string().trim_end().replace('\n', ", ");
        let cell = error
            .span()
            .and_then(|s| text.get(s))
            .and_then(|c| c.lines().next())
            .map(str::trim)
            .filter(|c| !c.is_empty())
            .map_or(String::new(), |c| format!(" (at `{}`)", cell(c)));
        Self {
            error: Box::new(error),
            shown: format!("{at}: {what}{cell}"),
        }
    }
}

impl std::fmt::Display for TomlError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.shown)
    }
}

impl std::error::Error for TomlError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        std::error::Error::source(self.error.as_ref())
    }
}

/// `": message"`, or nothing for an empty message.
fn colon(message: &str) -> String {
    if message.is_empty() {
        String::new()
    } else {
        format!(": {message}")
    }
}

/// The `:line:column` part of a `DataFile` error.
fn data_file_at(line: Option<usize>, column: Option<usize>) -> String {
    match (line, column) {
        (Some(l), Some(c)) => format!(":{l}:{c}"),
        (Some(l), None) => format!(":{l}"),
        _ => String::new(),
    }
}

/// Result alias of the library.
pub type Result<T, E = Error> = std::result::Result<T, E>;
