//! Why a results folder could not be written.

use crate::io::atomic::AtomicError;
use std::io;
use std::path::PathBuf;
use thiserror::Error;

/// Why an output folder could not be written: the file and the problem.
#[derive(Debug, Error)]
pub enum OutputError {
    /// An I/O operation on a file or folder failed.
    #[error("cannot {action} {}: {source}", .path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What was being done, e.g. "write", "rename".
        action: &'static str,
        /// The I/O error.
        source: io::Error,
    },
    /// A sample that does not fit the model or the earlier samples; nothing of it was written.
    #[error("{}: {problem}", .path.display())]
    Sample {
        /// The file the sample was for.
        path: PathBuf,
        /// What does not fit.
        problem: String,
    },
    /// A plot could not be drawn.
    #[error("cannot draw {}: {message}", .path.display())]
    Plot {
        /// The plot's file.
        path: PathBuf,
        /// The drawing library's message.
        message: String,
    },
    /// The summary could not be encoded.
    #[error("cannot encode {}: {message}", .path.display())]
    Json {
        /// The summary's file.
        path: PathBuf,
        /// The encoder's message.
        message: String,
    },
    /// An earlier write failed, so the streamed files may miss rows: they are not renamed,
    /// and their `.partial` files are removed.
    #[error("{}: an earlier write failed ({message}); the partial files are removed", .path.display())]
    Incomplete {
        /// The file whose write failed.
        path: PathBuf,
        /// The earlier error.
        message: String,
    },
    /// Another run holds the folder's lock ([`super::LOCK_FILE`]): one run writes into a folder at a
    /// time.
    #[error("{}: another soma run ({}) is writing into this results folder (lock file {}); one run writes into a folder at a time: wait for it to end or choose another folder", .path.display(), .pid.map_or_else(|| "process id unknown".to_string(), |p| format!("process {p}")), .lock.display())]
    Locked {
        /// The folder.
        path: PathBuf,
        /// The lock file.
        lock: PathBuf,
        /// The other run's process id, when its lock file names it.
        pid: Option<u32>,
    },
    /// A folder name that cannot be a results folder, e.g. an empty one.
    #[error("results folder \"{}\": {problem}", .path.display())]
    Folder {
        /// The folder as given.
        path: PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A file could not be written (other than an I/O error, which is [`OutputError::Io`]).
    #[error(transparent)]
    File(AtomicError),
}

impl From<AtomicError> for OutputError {
    fn from(e: AtomicError) -> OutputError {
        match e {
            AtomicError::Io {
                path,
                action,
                source,
            } => OutputError::Io {
                path,
                action,
                source,
            },
            other => OutputError::File(other),
        }
    }
}

/// An I/O error on `path` while doing `action`.
pub(crate) fn io_err(
    path: &std::path::Path,
    action: &'static str,
    source: io::Error,
) -> OutputError {
    OutputError::Io {
        path: path.to_path_buf(),
        action,
        source,
    }
}
