//! The errors of loading, checking, running and saving an experiment.

use std::path::{Path, PathBuf};

use thiserror::Error;

/// What kind of bad input an [`InputError`] is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum InputKind {
    /// A key of the experiment (a bad value, a missing or unknown key, a setting that does not fit).
    Config,
    /// The plant's model (cannot be loaded, a joint or site it lacks, a singular mass matrix).
    Model,
    /// An output folder that exists, or a run folder that cannot be resumed as it is.
    Folder,
    /// A checkpoint that is damaged or does not match its experiment.
    Checkpoint,
    /// Anything else (a file that cannot be read, a bad argument).
    Other,
}

/// Bad input, with what is known of where it is: the file, the key (dotted, as `controller.deadzone`) and
/// the line. Its message (its `Display`) is the one line the CLI prints: it names the file, the key and the
/// fix.
#[derive(Debug, Clone, PartialEq)]
pub struct InputError {
    /// What kind of problem.
    pub kind: InputKind,
    /// The file it is in, when known.
    pub file: Option<PathBuf>,
    /// The key, when known.
    pub key: Option<String>,
    /// The line of the file, when known (1-based).
    pub line: Option<usize>,
    message: String,
}

impl InputError {
    /// An error of `kind` with its whole message and nothing known of where it is.
    pub fn new(kind: InputKind, message: impl Into<String>) -> Self {
        Self { kind, file: None, key: None, line: None, message: message.into() }
    }

    /// The same error, in `file`.
    pub fn in_file(mut self, file: &Path) -> Self {
        self.file = Some(file.to_path_buf());
        self
    }

    /// The same error, of `key`.
    pub fn at_key(mut self, key: impl Into<String>) -> Self {
        self.key = Some(key.into());
        self
    }

    /// The same error, on `line`.
    pub fn on_line(mut self, line: usize) -> Self {
        self.line = Some(line);
        self
    }
}

impl std::fmt::Display for InputError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

/// What went wrong with an experiment. Divergence is not an error: it is part of the
/// [`Outcome`](crate::Outcome) (`diverged`, with the trial and sample).
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// Bad input: a file that cannot be read, a bad key or value, a model or reference that does not fit,
    /// an output folder that exists. The message names the file, the key and the fix (the CLI's exit 2).
    #[error("{0}")]
    Input(InputError),
    /// The outputs or a checkpoint could not be written (a full disk, a read-only folder); the message names
    /// the file and the cause (`ENOSPC` for a full disk). The CLI's exit 2: the user fixes it and resumes.
    #[error("{0}")]
    Output(String),
    /// Another process holds the output folder's lock (one writer per run folder); the message names its
    /// pid. The CLI's exit 2.
    #[error("{0}")]
    InUse(String),
}

impl ExperimentError {
    /// Whether this is bad input (as opposed to a failure to write).
    pub fn is_input(&self) -> bool {
        matches!(self, ExperimentError::Input(_))
    }

    /// The bad input, with its kind, file, key and line where known.
    pub fn input(&self) -> Option<&InputError> {
        match self {
            ExperimentError::Input(e) => Some(e),
            _ => None,
        }
    }

    /// The key of bad input, when known (as `controller.deadzone`).
    pub fn key(&self) -> Option<&str> {
        self.input().and_then(|e| e.key.as_deref())
    }
}

impl From<InputError> for ExperimentError {
    fn from(e: InputError) -> Self {
        ExperimentError::Input(e)
    }
}

impl From<std::io::Error> for ExperimentError {
    fn from(e: std::io::Error) -> Self {
        ExperimentError::Output(e.to_string())
    }
}

impl From<csv::Error> for ExperimentError {
    fn from(e: csv::Error) -> Self {
        ExperimentError::Output(e.to_string())
    }
}

impl<W> From<csv::IntoInnerError<W>> for ExperimentError {
    fn from(e: csv::IntoInnerError<W>) -> Self {
        ExperimentError::Output(e.error().to_string())
    }
}

impl From<serde_json::Error> for ExperimentError {
    fn from(e: serde_json::Error) -> Self {
        ExperimentError::Output(e.to_string())
    }
}

impl From<toml::ser::Error> for ExperimentError {
    fn from(e: toml::ser::Error) -> Self {
        ExperimentError::Output(e.to_string())
    }
}

/// The error of writing `path`: names the file and the cause, and for a full disk says `ENOSPC` and what to
/// do (the last checkpoint is intact: free space, then resume).
pub(crate) fn write_error(path: &std::path::Path, e: &std::io::Error) -> ExperimentError {
    const ENOSPC: i32 = 28;
    const EDQUOT: i32 = 122;
    let cause = match e.raw_os_error() {
        Some(ENOSPC) => format!("{e} (ENOSPC): the disk is full; free space, then continue with `ilnn resume`"),
        Some(EDQUOT) => {
            format!("{e} (EDQUOT): the disk quota is used up; free space, then continue with `ilnn resume`")
        }
        _ => e.to_string(),
    };
    ExperimentError::Output(format!("cannot write `{}`: {cause}", path.display()))
}

/// Bad input of `kind` in `file` (of `key` when given), with its whole message.
pub(crate) fn bad_input(kind: InputKind, file: &Path, key: Option<&str>, message: String) -> ExperimentError {
    let mut e = InputError::new(kind, message).in_file(file);
    e.key = key.map(str::to_string);
    ExperimentError::Input(e)
}

/// The result of the experiment API.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;

/// `ExperimentError::Input` of kind `Other` with the message `format!(...)`.
macro_rules! input {
    // `input!(Kind @ "key"; "message", ...)`: bad input of a kind, at a key.
    ($kind:ident @ $key:expr; $($arg:tt)*) => {
        $crate::error::ExperimentError::Input(
            $crate::error::InputError::new($crate::error::InputKind::$kind, format!($($arg)*)).at_key($key),
        )
    };
    // `input!(Kind; "message", ...)`: bad input of a kind, no key.
    ($kind:ident; $($arg:tt)*) => {
        $crate::error::ExperimentError::Input($crate::error::InputError::new(
            $crate::error::InputKind::$kind,
            format!($($arg)*),
        ))
    };
    ($($arg:tt)*) => {
        $crate::error::ExperimentError::Input($crate::error::InputError::new(
            $crate::error::InputKind::Other,
            format!($($arg)*),
        ))
    };
}
pub(crate) use input;
