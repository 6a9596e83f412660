//! What an error tells of the bad input it reports (its key, its kind), and the file prefix that keeps it.

use crate::error::{ExperimentError, InputError, InputKind};

/// Prefix an error with the file `path`, keeping its kind and key.
pub(crate) fn at_path(path: &std::path::Path, e: impl InputDetail) -> ExperimentError {
    let mut err = InputError::new(e.kind(), format!("{}: {e}", path.display())).in_file(path);
    err.key = e.key();
    ExperimentError::Input(err)
}

/// What an error tells of the bad input: its key and its kind (by default neither is known).
pub trait InputDetail: std::fmt::Display {
    /// The dotted key, when the error names one.
    fn key(&self) -> Option<String> {
        None
    }
    /// What kind of bad input it is.
    fn kind(&self) -> InputKind {
        InputKind::Other
    }
}

impl InputDetail for ilnn_core::ConfigError {
    fn key(&self) -> Option<String> {
        Some(self.key.clone())
    }
    fn kind(&self) -> InputKind {
        InputKind::Config
    }
}

impl InputDetail for ilnn_core::CoreError {
    fn key(&self) -> Option<String> {
        match self {
            ilnn_core::CoreError::Config(c) => Some(c.key.clone()),
            ilnn_core::CoreError::Kernel { key, .. } => Some(key.clone()),
            _ => None,
        }
    }
    fn kind(&self) -> InputKind {
        match self {
            ilnn_core::CoreError::Config(_) | ilnn_core::CoreError::Kernel { .. } => InputKind::Config,
            _ => InputKind::Other,
        }
    }
}

impl InputDetail for String {}
impl InputDetail for ExperimentError {
    fn key(&self) -> Option<String> {
        ExperimentError::key(self).map(str::to_string)
    }
    fn kind(&self) -> InputKind {
        self.input().map_or(InputKind::Other, |e| e.kind)
    }
}
impl InputDetail for &str {}

impl InputDetail for crate::plant::experiment_plant::PlantQueryError {
    fn kind(&self) -> InputKind {
        InputKind::Model
    }
}
