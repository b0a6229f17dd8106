//! Files written completely or not at all: the one atomic-file layer of soma.
//!
//! A file is written to a temporary file in the same folder, flushed, synced (`fsync`) and
//! then renamed over its final name, so a reader sees the old file or the whole new one,
//! never a part. [`write_atomic`] does this for a whole file in one call (the commands that
//! write a model, a page, a picture or an export); [`Stream`] for a file whose rows arrive
//! over time (the results folder, [`crate::results`]), whose temporary file is named by the
//! caller.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a file could not be written: the file and the problem, with the system's error as the
/// source.
#[derive(Debug, Error)]
pub enum AtomicError {
    /// An I/O operation on a file failed.
    #[error("cannot {action} {}: {source}", .path.display())]
    Io {
        /// The file (for [`write_atomic`], the final file; for a [`Stream`], the file the
        /// operation was on).
        path: PathBuf,
        /// What was being done, e.g. "write", "sync", "rename into".
        action: &'static str,
        /// The I/O error.
        #[source]
        source: io::Error,
    },
    /// The path names no file (e.g. `.` or `dir/..`).
    #[error("cannot write {}: not a file name", .path.display())]
    NotAFileName {
        /// The path as given.
        path: PathBuf,
    },
    /// The path is a folder.
    #[error("cannot write {}: it is a folder", .path.display())]
    IsAFolder {
        /// The path as given.
        path: PathBuf,
    },
    /// The path's folder does not exist ([`write_atomic_in_existing_folder`]).
    #[error("cannot write {}: the folder {} does not exist", .path.display(), .folder.display())]
    NoFolder {
        /// The path as given.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
    /// The path's folder is not a folder ([`write_atomic_in_existing_folder`]).
    #[error("cannot write {}: {} is not a folder", .path.display(), .folder.display())]
    NotAFolder {
        /// The path as given.
        path: PathBuf,
        /// Its folder.
        folder: PathBuf,
    },
}

fn io_err(path: &Path, action: &'static str, source: io::Error) -> AtomicError {
    AtomicError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}

/// One file written through a temporary file: bytes go (buffered) to the temporary file
/// until [`Stream::commit`] flushes, syncs and renames it to the final name. A stream dropped
/// without `commit` leaves its temporary file: the caller removes it (the results folder
/// removes every `.partial` file it may have written).
pub struct Stream {
    /// The final file.
    pub(crate) path: PathBuf,
    /// The temporary file, in the same folder.
    pub(crate) partial: PathBuf,
    /// The buffered writer of the temporary file.
    pub(crate) w: BufWriter<File>,
}

impl std::fmt::Debug for Stream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Stream")
            .field("path", &self.path)
            .field("partial", &self.partial)
            .finish_non_exhaustive()
    }
}

impl Stream {
    /// Create (or truncate) the temporary file `partial` for the final file `path`; both
    /// should be in the same folder, so that the rename is atomic.
    pub fn create(path: PathBuf, partial: PathBuf) -> Result<Stream, AtomicError> {
        let f = File::create(&partial).map_err(|e| io_err(&partial, "create", e))?;
        Ok(Stream {
            path,
            partial,
            w: BufWriter::new(f),
        })
    }

    /// The temporary file.
    pub fn partial(&self) -> &Path {
        &self.partial
    }

    /// Append `bytes` to the temporary file.
    pub fn write(&mut self, bytes: &[u8]) -> Result<(), AtomicError> {
        self.w
            .write_all(bytes)
            .map_err(|e| io_err(&self.partial, "write", e))
    }

    /// Append everything `src` reads to the temporary file.
    pub fn copy_from(&mut self, src: &mut impl io::Read) -> Result<(), AtomicError> {
        io::copy(src, &mut self.w)
            .map(|_| ())
            .map_err(|e| io_err(&self.partial, "write", e))
    }

    /// Flush and sync the temporary file, and return the path of the temporary file, without
    /// renaming it.
    pub fn close(self) -> Result<PathBuf, AtomicError> {
        let Stream { partial, w, .. } = self;
        let f = w
            .into_inner()
            .map_err(|e| io_err(&partial, "write", e.into_error()))?;
        f.sync_all().map_err(|e| io_err(&partial, "sync", e))?;
        Ok(partial)
    }

    /// Flush, sync and rename the temporary file to the final name.
    pub fn commit(self) -> Result<(), AtomicError> {
        let path = self.path.clone();
        let partial = self.close()?;
        fs::rename(&partial, &path).map_err(|e| io_err(&path, "rename into", e))
    }
}

/// Write `bytes` to `path` atomically: to a hidden temporary file in the same folder
/// (`.NAME.soma-tmp-PID`), synced, then renamed over `path`. A failure leaves any existing
/// file as it was and removes the temporary file. Refused: a path that names no file
/// ([`AtomicError::NotAFileName`]) or is a folder ([`AtomicError::IsAFolder`]); an I/O error
/// is [`AtomicError::Io`] with the action `write` and `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), AtomicError> {
    let dir = target(path, false)?;
    write_through_temporary(path, &dir, bytes)
}

/// [`write_atomic`], after checking that the folder of `path` exists
/// ([`AtomicError::NoFolder`]) and is a folder ([`AtomicError::NotAFolder`]).
pub fn write_atomic_in_existing_folder(path: &Path, bytes: &[u8]) -> Result<(), AtomicError> {
    let dir = target(path, true)?;
    write_through_temporary(path, &dir, bytes)
}

/// The folder of `path` (`.` for a bare name), after the checks of [`write_atomic`] (and,
/// with `check_folder`, of [`write_atomic_in_existing_folder`]), in the order: a file name,
/// the folder, not a folder itself.
fn target(path: &Path, check_folder: bool) -> Result<PathBuf, AtomicError> {
    if path.file_name().is_none() {
        return Err(AtomicError::NotAFileName {
            path: path.to_path_buf(),
        });
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    if check_folder && !dir.is_dir() {
        let (path, folder) = (path.to_path_buf(), dir);
        return Err(if folder.exists() {
            AtomicError::NotAFolder { path, folder }
        } else {
            AtomicError::NoFolder { path, folder }
        });
    }
    if path.is_dir() {
        return Err(AtomicError::IsAFolder {
            path: path.to_path_buf(),
        });
    }
    Ok(dir)
}

fn write_through_temporary(path: &Path, dir: &Path, bytes: &[u8]) -> Result<(), AtomicError> {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = dir.join(format!(".{name}.soma-tmp-{}", std::process::id()));
    let written = Stream::create(path.to_path_buf(), tmp.clone()).and_then(|mut s| {
        s.write(bytes)?;
        s.commit()
    });
    written.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        match e {
            AtomicError::Io { source, .. } => io_err(path, "write", source),
            other => other,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("soma-atomic-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_whole_file_replaces_the_old_one_and_leaves_no_temporary() {
        let d = temp("whole");
        let p = d.join("a.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(fs::read(&p).unwrap(), b"two");
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn refusals_name_the_path() {
        let d = temp("refused");
        let e = write_atomic(Path::new("."), b"x").unwrap_err();
        assert_eq!(e.to_string(), "cannot write .: not a file name");
        let e = write_atomic(&d, b"x").unwrap_err();
        assert!(matches!(e, AtomicError::IsAFolder { .. }), "{e}");
        let missing = d.join("no/such/f.txt");
        let e = write_atomic(&missing, b"x").unwrap_err();
        assert!(matches!(&e, AtomicError::Io { path, action: "write", .. } if *path == missing));
        assert!(
            std::error::Error::source(&e).is_some(),
            "the io::Error is kept"
        );
        let e = write_atomic_in_existing_folder(&missing, b"x").unwrap_err();
        assert!(matches!(e, AtomicError::NoFolder { .. }), "{e}");
        write_atomic(&d.join("file"), b"x").unwrap();
        let e = write_atomic_in_existing_folder(&d.join("file/f"), b"x").unwrap_err();
        assert!(matches!(e, AtomicError::NotAFolder { .. }), "{e}");
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_stream_appears_only_on_commit() {
        let d = temp("stream");
        let mut s = Stream::create(d.join("r.csv"), d.join("r.csv.partial")).unwrap();
        s.write(b"a,b\n").unwrap();
        assert!(!d.join("r.csv").exists());
        s.commit().unwrap();
        assert_eq!(fs::read(d.join("r.csv")).unwrap(), b"a,b\n");
        assert!(!d.join("r.csv.partial").exists());
        let _ = fs::remove_dir_all(&d);
    }
}
