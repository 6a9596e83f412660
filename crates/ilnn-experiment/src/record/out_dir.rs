//! Output folders written atomically: everything goes to a temporary sibling folder that replaces the
//! target only when complete; one writer per folder ([`FolderLock`]).

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

use serde::Serialize;

use crate::error::{ExperimentError, InputKind, Result, bad_input, input, write_error};
use crate::record::folder_lock::FolderLock;

/// An output folder being written: everything goes to a temporary sibling folder first, which
/// [`OutDir::commit`] renames into place, so an existing folder is untouched until the new one is complete
/// (bad input never damages it). After the commit the folder is *live*: every file is still written
/// atomically (a temporary name in the folder, then a rename), so a kill at any moment leaves each file
/// either old or new, never half-written. The folder's lock is held from creation to drop, so a second
/// process writing into the same folder is refused at once.
pub struct OutDir {
    target: PathBuf,
    tmp: PathBuf,
    force: bool,
    committed: AtomicBool,
    _lock: FolderLock,
}

impl OutDir {
    /// Check the target (an existing non-empty folder needs `force`) and create the temporary folder.
    pub fn create(target: &Path, force: bool) -> Result<Self> {
        let lock = FolderLock::acquire(target)?;
        if target.exists() {
            if !target.is_dir() {
                let message =
                    format!("output path `{}` exists and is not a folder; choose another --out", target.display());
                return Err(bad_input(InputKind::Folder, target, None, message));
            }
            let non_empty = fs::read_dir(target)
                .map_err(|e| input!(Folder; "cannot read `{}`: {e}", target.display()))?
                .next()
                .is_some();
            if non_empty && !force {
                let message = format!(
                    "output folder `{}` exists and is not empty; pass --force to replace it or choose another --out",
                    target.display()
                );
                return Err(bad_input(InputKind::Folder, target, None, message));
            }
        }
        let parent = crate::paths::parent_dir(target);
        fs::create_dir_all(parent).map_err(|e| input!(Folder; "cannot create `{}`: {e}", parent.display()))?;
        let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let tmp = parent.join(format!(".{name}.tmp-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp).map_err(|e| input!(Folder; "cannot remove `{}`: {e}", tmp.display()))?;
        }
        fs::create_dir_all(&tmp).map_err(|e| input!(Folder; "cannot create `{}`: {e}", tmp.display()))?;
        Ok(Self { target: target.to_path_buf(), tmp, force, committed: AtomicBool::new(false), _lock: lock })
    }

    /// An existing folder, live (committed): what `resume` continues in. Temporary files a killed process
    /// left in it (`.<name>.tmp-<pid>`) are removed.
    pub fn open_live(target: &Path) -> Result<Self> {
        if !target.is_dir() {
            return Err(input!(Folder; "`{}` is not a folder", target.display()));
        }
        let lock = FolderLock::acquire(target)?;
        for e in fs::read_dir(target).map_err(|e| input!(Folder; "cannot read `{}`: {e}", target.display()))?.flatten()
        {
            let name = e.file_name().to_string_lossy().into_owned();
            if name.starts_with('.') && name.contains(".tmp-") && e.path().is_file() {
                let _ = fs::remove_file(e.path());
            }
        }
        Ok(Self {
            target: target.to_path_buf(),
            tmp: target.to_path_buf(),
            force: false,
            committed: AtomicBool::new(true),
            _lock: lock,
        })
    }

    /// The folder files go into now: the temporary one before the commit, the target after.
    fn dir(&self) -> &Path {
        if self.committed.load(Ordering::SeqCst) { &self.target } else { &self.tmp }
    }

    /// The folder's final place.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Path of a file inside the folder (the temporary one before the commit).
    pub fn file(&self, name: &str) -> PathBuf {
        self.dir().join(name)
    }

    /// Write a file into the folder atomically: a temporary name beside it, then a rename.
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<()> {
        write_atomic(&self.file(name), bytes)
    }

    /// Write JSON, pretty-printed.
    pub fn write_json<T: Serialize>(&self, name: &str, value: &T) -> Result<()> {
        self.write(name, &serde_json::to_vec_pretty(value)?)
    }

    /// Move the folder into place (replacing an existing one when forced); from then on it is live. A
    /// second commit does nothing.
    pub fn commit(&self) -> Result<PathBuf> {
        if self.committed.load(Ordering::SeqCst) {
            return Ok(self.target.clone());
        }
        if self.target.exists() {
            if !self.force && fs::read_dir(&self.target)?.next().is_some() {
                return Err(ExperimentError::Output(format!(
                    "output folder `{}` appeared while running; not replacing it",
                    self.target.display()
                )));
            }
            let old = self.tmp.with_extension("old");
            moved(&self.target, &old)?;
            moved(&self.tmp, &self.target)?;
            fs::remove_dir_all(&old).map_err(|e| write_error(&old, &e))?;
        } else {
            moved(&self.tmp, &self.target)?;
        }
        self.committed.store(true, Ordering::SeqCst);
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        if !self.committed.load(Ordering::SeqCst) {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// Rename `from` to `to`, an error naming both.
fn moved(from: &Path, to: &Path) -> Result<()> {
    fs::rename(from, to)
        .map_err(|e| ExperimentError::Output(format!("cannot move `{}` to `{}`: {e}", from.display(), to.display())))
}

/// Write `path` atomically: the bytes go to a hidden temporary name beside it (removed again if anything
/// fails), are synced, then renamed over `path`; a kill or a full disk leaves the old file or the new one.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = crate::paths::parent_dir(path);
    fs::create_dir_all(dir).map_err(|e| write_error(dir, &e))?;
    let file = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{file}.tmp-{}", std::process::id()));
    let written = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_data()?;
        drop(f);
        fs::rename(&tmp, path)
    })();
    written.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        write_error(path, &e)
    })
}
