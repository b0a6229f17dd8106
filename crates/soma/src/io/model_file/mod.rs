//! The soma model file format (TOML, JSON accepted): documented in `docs/model-format.md`, with
//! a JSON Schema in `docs/model.schema.json`.
//!
//! Units are declared in the file (`[units]`): SI by default; lengths in m, cm, mm, ft or in;
//! masses in kg, g, lb or slug; inertias in any `<mass> <length>^2`. Values are converted to SI
//! once, here; everything after this module is SI.

//!
//! - [`parse_model`] (`parse.rs`): a model file's text, TOML or JSON, to a checked [`Model`];
//! - [`to_toml`] (`write.rs`): a model to the format, so that it loads back as it is;
//! - [`ModelSource`] and [`load_named`] (`source.rs`): where a model came from, and the one rule
//!   that resolves a model argument (a file, or a built-in: `builtin:NAME`).

use crate::io::located::Located;
use crate::io::read::{read_text, ReadError, TEXT_CAP};
use crate::model::{Model, ModelRule};
use crate::units::UnitError;
use std::path::Path;
use thiserror::Error;

mod parse;
mod source;
mod write;

pub use parse::parse_model;
pub use source::{content_hash, load_named, load_named_with_source, ModelSource, BUILTIN_PREFIX};
pub use write::to_toml;

/// The format tag a model file may carry as `format = "soma-model/1"`.
pub const FORMAT_TAG: &str = "soma-model/1";

/// What went wrong in a model file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FileErrorKind {
    /// The file cannot be read (missing, a symbolic link loop, not a regular file, too large).
    #[error("cannot read the file: {0}")]
    Io(#[from] ReadError),
    /// A name that is neither a model file nor a built-in model (`file_checked`: a bare name,
    /// for which no file was found either; false for `builtin:NAME`).
    #[error("{}not a built-in model (built-ins: {builtins})", if *.file_checked { "no such file, and " } else { "" })]
    NotBuiltin {
        /// Whether a file of that name was looked for.
        file_checked: bool,
        /// The built-in names, comma-separated.
        builtins: String,
    },
    /// TOML or JSON syntax, a missing or unknown field, a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// An unknown unit.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A rule of the model (mass, inertia, numbering, names).
    #[error(transparent)]
    Rule(#[from] ModelRule),
    /// An unsupported format tag.
    #[error("unsupported format '{0}' (this soma reads '{FORMAT_TAG}')")]
    Format(String),
}

/// A model file that cannot be loaded: the file, the line (where the parser knows it), the body,
/// the field (`key`) and the rule (`kind`). The details are boxed; read them through `Deref`:
/// `err.line`, `err.body`, `err.key`, `err.kind`.
pub type ModelFileError = Located<FileErrorKind>;

pub use crate::io::located::Syntax;

/// The largest accepted `inertia_rounding`, kg m^2 (after unit conversion): the rounding of a
/// printed table is a few units of its last digit, far below this. A larger value would turn the
/// inertia rules off (an infinite or NaN one disables them all).
pub const MAX_INERTIA_ROUNDING: f64 = 1e-3;

/// Read and parse a model file; TOML unless the name ends in `.json`.
pub fn load_model(path: &Path) -> Result<Model, ModelFileError> {
    read_model(path).map(|(m, _)| m)
}

/// Read and parse a model file (as [`load_model`]); also returns the text read, the very
/// bytes the model was built from (for [`content_hash`]).
pub fn read_model(path: &Path) -> Result<(Model, String), ModelFileError> {
    let name = path.display().to_string();
    let text = read_text(path, TEXT_CAP)
        .map_err(|e| ModelFileError::new(FileErrorKind::Io(e)).in_file(Some(&name)))?;
    let model = parse_model(&text, Syntax::from_path(path), Some(&name))?;
    Ok((model, text))
}

#[cfg(test)]
mod tests;
