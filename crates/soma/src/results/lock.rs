//! One run writes into a results folder at a time: the folder's lock, and the removal of
//! what an unfinished run leaves.

use super::error::{io_err, OutputError};
use super::layout::{FILES, LOCK_FILE, MOT_BODY};
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The exclusive lock of a folder being written: an advisory lock on [`LOCK_FILE`], which
/// holds the process id. Dropping it removes the file (while still locked), then unlocks.
pub(crate) struct FolderLock {
    path: PathBuf,
    _file: File,
}

impl FolderLock {
    /// Lock `dir`, or name the run that holds it.
    pub(crate) fn acquire(dir: &Path) -> Result<FolderLock, OutputError> {
        let path = dir.join(LOCK_FILE);
        loop {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| io_err(&path, "create the lock file", e))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let mut text = String::new();
                    let _ = io::Read::read_to_string(&mut file, &mut text);
                    return Err(OutputError::Locked {
                        path: dir.to_path_buf(),
                        lock: path,
                        pid: text.trim().parse().ok(),
                    });
                }
                // A file system without locks: write unlocked rather than not at all.
                Err(fs::TryLockError::Error(e)) if e.kind() == io::ErrorKind::Unsupported => {}
                Err(fs::TryLockError::Error(e)) => return Err(io_err(&path, "lock", e)),
            }
            // The run that held the lock may have removed the file between our open and our
            // lock: then the lock is on a file no longer in the folder, and we start again.
            if !same_file(&file, &path) {
                continue;
            }
            file.set_len(0)
                .and_then(|()| file.write_all(format!("{}\n", std::process::id()).as_bytes()))
                .map_err(|e| io_err(&path, "write", e))?;
            return Ok(FolderLock { path, _file: file });
        }
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// Whether the open `file` is the file now at `path`.
#[cfg(unix)]
fn same_file(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

#[cfg(not(unix))]
fn same_file(_: &File, path: &Path) -> bool {
    path.exists()
}

/// Remove the `.partial` files of the names a results folder writes, and its [`LOCK_FILE`]:
/// what a run leaves when it ends without [`super::OutputFolder::finish`]. Best effort (errors are
/// ignored). For a process about to exit without unwinding (e.g. on a second Ctrl-C); an
/// [`super::OutputFolder`] dropped without `finish` does the same by itself.
pub fn remove_unfinished(dir: &Path) {
    remove_partials(dir);
    let _ = fs::remove_file(dir.join(LOCK_FILE));
}

pub(crate) fn remove_partials(dir: &Path) {
    for name in FILES.iter().map(|f| f.0).chain([MOT_BODY]) {
        let _ = fs::remove_file(dir.join(format!("{name}.partial")));
    }
}

/// Removes the folder's `.partial` files when dropped unless `done`, then releases the lock.
/// The last field of [`super::OutputFolder`], so the streams are closed first.
pub(crate) struct Cleanup {
    pub(crate) dir: PathBuf,
    pub(crate) done: bool,
    pub(crate) _lock: FolderLock,
}

impl Drop for Cleanup {
    fn drop(&mut self) {
        if !self.done {
            remove_partials(&self.dir);
        }
    }
}
