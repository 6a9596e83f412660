//! One writer per run folder: an advisory lock (`flock`, through `std::fs::File::try_lock`) on a hidden
//! file beside the folder, held for as long as a run, a resume or a sweep point writes into it. The kernel
//! drops the lock when its process ends, however it ends, so a lock left by a killed process never blocks;
//! a holder that ends normally removes the file as well.

use std::fs::{self, File, OpenOptions};
use std::io::{Read, Seek, Write};
use std::path::{Path, PathBuf};

use crate::error::{ExperimentError, Result, input, write_error};

/// How many times to try to lock a lock file that its previous holder removed in between (each try is one
/// `open` and one non-blocking `try_lock`).
const TRIES: usize = 8;

/// The lock on a run folder; released (and its file removed) when dropped.
#[derive(Debug)]
pub struct FolderLock {
    file: File,
    path: PathBuf,
}

impl FolderLock {
    /// The lock file of `folder`: `.<name>.lock` in its parent (the folder itself may not exist yet).
    pub fn path_of(folder: &Path) -> PathBuf {
        let parent = crate::paths::parent_dir(folder);
        let name = folder.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        parent.join(format!(".{name}.lock"))
    }

    /// Lock `folder`, or fail at once with [`ExperimentError::InUse`] naming the process that holds it.
    pub fn acquire(folder: &Path) -> Result<Self> {
        let path = Self::path_of(folder);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(|e| input!(Folder; "cannot create `{}`: {e}", parent.display()))?;
        }
        for _ in 0..TRIES {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| input!(Folder; "cannot open the lock file `{}`: {e}", path.display()))?;
            match file.try_lock() {
                Ok(()) => {
                    // The previous holder may have removed the file between our open and our lock: then
                    // this lock is on a file nobody else can see; try again.
                    if !is_same_file(&file, &path) {
                        continue;
                    }
                    let pid = std::process::id().to_string();
                    file.set_len(0)
                        .and_then(|()| file.rewind())
                        .and_then(|()| file.write_all(pid.as_bytes()))
                        .map_err(|e| write_error(&path, &e))?;
                    return Ok(Self { file, path });
                }
                Err(std::fs::TryLockError::WouldBlock) => {
                    let mut pid = String::new();
                    let _ = file.read_to_string(&mut pid);
                    let pid = pid.trim();
                    let pid = if pid.is_empty() { "unknown".to_string() } else { pid.to_string() };
                    return Err(ExperimentError::InUse(format!(
                        "output folder `{}` is in use by another ilnn process (pid {pid}); wait for it to end or choose another --out",
                        folder.display()
                    )));
                }
                Err(std::fs::TryLockError::Error(e)) => {
                    return Err(input!(Folder; "cannot lock `{}`: {e}", path.display()));
                }
            }
        }
        Err(ExperimentError::InUse(format!(
            "output folder `{}` is being taken over by other ilnn processes ({TRIES} tries to lock `{}`); choose another --out",
            folder.display(),
            path.display()
        )))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        // Removed while still held, so nobody locks a file that is about to vanish unless they check (above).
        let _ = fs::remove_file(&self.path);
        let _ = self.file.unlock();
    }
}

#[cfg(unix)]
fn is_same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn is_same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_the_same_folder_is_refused_and_the_first_release_frees_it() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("run");
        let a = FolderLock::acquire(&folder).unwrap();
        let e = FolderLock::acquire(&folder).unwrap_err();
        assert!(matches!(e, ExperimentError::InUse(_)), "{e}");
        let pid = std::process::id().to_string();
        assert!(e.to_string().contains(&format!("in use by another ilnn process (pid {pid})")), "{e}");
        // Another folder in the same parent is independent.
        let _b = FolderLock::acquire(&dir.path().join("other")).unwrap();
        drop(a);
        assert!(!FolderLock::path_of(&folder).exists(), "the lock file goes with its lock");
        let _c = FolderLock::acquire(&folder).unwrap();
    }

    #[test]
    fn a_stale_lock_file_without_a_holder_does_not_block() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().join("run");
        // What a SIGKILLed holder leaves: the file with its pid, but no lock (the kernel dropped it).
        fs::write(FolderLock::path_of(&folder), "999999").unwrap();
        let _l = FolderLock::acquire(&folder).unwrap();
        assert_eq!(fs::read_to_string(FolderLock::path_of(&folder)).unwrap(), std::process::id().to_string());
    }
}
