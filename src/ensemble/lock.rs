//! One writer per run directory: an exclusive advisory lock on `<dir>/.lock` (flock on Unix,
//! LockFileEx on Windows, through the standard library's [`std::fs::File::try_lock`]), held for
//! as long as a sweep or a merge writes there.
//!
//! The operating system releases the lock when the process ends, however it ends, so a run that
//! was killed leaves no lock behind that would stand in the way of its resume: the file `.lock`
//! may stay, but it is not locked. The file is never removed (removing it could let a third
//! writer lock a new file while the second still holds the old one); it is ignored by git.

use crate::ensemble::EnsembleError;
use std::fs::{File, OpenOptions, TryLockError};
use std::path::Path;

/// Name of the lock file inside a run directory.
pub const LOCK_FILE: &str = ".lock";

/// The held lock of a run directory; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
}

impl RunLock {
    /// Takes the lock of `dir` (which must exist), or refuses at once if another writer holds
    /// it.
    pub fn acquire(dir: &Path) -> Result<RunLock, EnsembleError> {
        let path = dir.join(LOCK_FILE);
        let file = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(crate::ensemble::io("cannot create the lock file", &path))?;
        match file.try_lock() {
            Ok(()) => Ok(RunLock { _file: file }),
            Err(TryLockError::WouldBlock) => Err(EnsembleError::Locked {
                dir: dir.display().to_string(),
            }),
            Err(TryLockError::Error(source)) => Err(EnsembleError::Io {
                action: "cannot lock",
                path: path.display().to_string(),
                source,
            }),
        }
    }
}
