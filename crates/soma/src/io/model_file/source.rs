//! Where a model came from ([`ModelSource`], [`content_hash`]) and the one rule that resolves a
//! model argument: a model file, or a built-in (`builtin:NAME`).

use super::{read_model, FileErrorKind, ModelFileError};
use crate::anthropometry::{builtin, builtin_names};
use crate::io::read::{resolve_source, ReadError, Source};
use crate::model::Model;
use std::path::Path;

/// The content hash of a model file's bytes: 64-bit FNV-1a, written `fnv1a64:` and 16 hex
/// digits. It tells whether a file is the one a run used (not a cryptographic hash).
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// Where a model came from: a built-in or a model file, and the content hash of the text it
/// was built from. Written into a results folder's `summary.json` (`run.model_source`,
/// `run.model_hash`) so that the run's model can be found again.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelSource {
    /// `builtin:NAME`, or the model file's absolute path.
    pub source: String,
    /// [`content_hash`] of the built-in's or the file's text.
    pub hash: String,
}

impl ModelSource {
    /// The source of the built-in model `b`.
    pub fn builtin(b: &crate::anthropometry::Builtin) -> ModelSource {
        ModelSource {
            source: format!("{BUILTIN_PREFIX}{}", b.name),
            hash: content_hash(b.text.as_bytes()),
        }
    }

    /// The source of a model read from `path` with the text `text`: the path made absolute
    /// (from the current folder; not resolving links).
    pub fn file(path: &Path, text: &str) -> ModelSource {
        let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        ModelSource {
            source: abs.display().to_string(),
            hash: content_hash(text.as_bytes()),
        }
    }
}

/// The prefix of a built-in model's [`ModelSource::source`] (the one `builtin:` of
/// [`crate::io::read`]).
pub use crate::io::read::BUILTIN_PREFIX;

/// Load the model that an argument names (on the command line, or a scenario's `model`), by the
/// one rule of [`resolve_source`]: `builtin:NAME` is a built-in only; a bare name is a regular
/// file of that name if there is one (relative to `dir` when given), else the built-in of that
/// name; a directory does not shadow a built-in.
pub fn load_named(arg: &str, dir: Option<&Path>) -> Result<Model, ModelFileError> {
    load_named_with_source(arg, dir).map(|(m, _)| m)
}

/// [`load_named`], with where the model came from ([`ModelSource`]: `builtin:NAME` or the
/// file's absolute path, and the content hash of the text the model was built from).
pub fn load_named_with_source(
    arg: &str,
    dir: Option<&Path>,
) -> Result<(Model, ModelSource), ModelFileError> {
    let names = || builtin_names().join(", ");
    let not_builtin = |file_checked: bool| {
        ModelFileError::new(FileErrorKind::NotBuiltin {
            file_checked,
            builtins: names(),
        })
        .in_file(Some(arg))
    };
    match resolve_source(arg, dir, |n| builtin(n).is_some()) {
        Source::Builtin(name) => match builtin(name) {
            Some(b) => Ok((b.load()?, ModelSource::builtin(b))),
            None => Err(not_builtin(false)),
        },
        Source::File(path) => read_model(&path)
            .map(|(m, text)| (m, ModelSource::file(&path, &text)))
            .map_err(|e| {
                if e.kind == FileErrorKind::Io(ReadError::NotFound) {
                    not_builtin(true)
                } else {
                    e
                }
            }),
    }
}
