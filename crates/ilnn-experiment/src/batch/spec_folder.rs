//! A folder that one spec file names (a sweep's `sweep.json`, a suite's `suite.json`): created once and
//! complete, continued when the same spec runs again, shared safely by the shards of one spec.

use std::path::Path;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::error::{Result, input};

/// Open or start the folder `out` of `spec`, recorded as `out/<file>`: a new folder gets the file; a folder
/// of the same spec is continued (what has ended is kept); a folder of another spec, or any other non-empty
/// folder, needs `force`, which empties it. `what` names the spec in messages (`sweep`).
pub fn prepare_folder<S: Serialize + DeserializeOwned + PartialEq>(
    out: &Path,
    file: &str,
    spec: &S,
    force: bool,
    what: &str,
) -> Result<()> {
    let spec_path = out.join(file);
    let other = |why: &str| input!(Folder; "output folder `{}` {why}; pass --force to replace it or choose another --out", out.display());
    let another = format!("holds another {what}");
    match read_spec::<S>(&spec_path) {
        Some(existing) if existing == *spec => return Ok(()),
        Some(_) if !force => return Err(other(&another)),
        None if !force && has_visible_entries(out) => return Err(other("exists and is not empty")),
        _ => {}
    }
    if force && out.exists() {
        std::fs::remove_dir_all(out).map_err(|e| input!(Folder; "cannot remove `{}`: {e}", out.display()))?;
    }
    std::fs::create_dir_all(out).map_err(|e| input!(Folder; "cannot create `{}`: {e}", out.display()))?;
    // Created once, complete: written under a temporary name, then linked (which fails if another shard of
    // the same spec linked its own first; then that one must be the same spec).
    let tmp = out.join(format!(".{file}.tmp-{}", std::process::id()));
    std::fs::write(&tmp, serde_json::to_vec_pretty(spec)?)?;
    let linked = std::fs::hard_link(&tmp, &spec_path);
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            if read_spec::<S>(&spec_path).as_ref() != Some(spec) {
                return Err(other(&another));
            }
            Ok(())
        }
        Err(e) => Err(e.into()),
    }
}

/// The spec file at `path`, if it exists and parses.
pub fn read_spec<S: DeserializeOwned>(path: &Path) -> Option<S> {
    serde_json::from_slice(&std::fs::read(path).ok()?).ok()
}

/// Whether `dir` holds anything but hidden (temporary) entries.
fn has_visible_entries(dir: &Path) -> bool {
    std::fs::read_dir(dir).is_ok_and(|d| d.flatten().any(|e| !e.file_name().to_string_lossy().starts_with('.')))
}
