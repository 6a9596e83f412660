//! Path helpers shared by the run-folder modules.

use std::path::Path;

/// The folder `path` is in: its parent, or the working directory `.` for a bare name (whose parent is `""`).
pub(crate) fn parent_dir(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}
