//! The errors of loading, checking, running and saving an experiment.

use thiserror::Error;

/// What went wrong with an experiment. Divergence is not an error: it is part of the
/// [`Outcome`](crate::Outcome) (`diverged`, with the trial and sample).
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// Bad input: a file that cannot be read, a bad key or value, a model or reference that does not fit,
    /// an output folder that exists. The message names the file, the key and the fix (the CLI's exit 2).
    #[error("{0}")]
    Input(String),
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

/// The result of the experiment API.
pub type Result<T, E = ExperimentError> = std::result::Result<T, E>;

/// `ExperimentError::Input(format!(...))`.
macro_rules! input {
    ($($arg:tt)*) => {
        $crate::error::ExperimentError::Input(format!($($arg)*))
    };
}
pub(crate) use input;
