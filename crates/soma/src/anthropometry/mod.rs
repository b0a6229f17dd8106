//! Built-in models and their provenance.
//!
//! The built-in models are shipped as ordinary model files (`data/models/*.toml` in the
//! repository), compiled into the library, and load through the same parser as a user's file.

use crate::io::read::{resolve_source, ReadError, Source};
use crate::model::file::{
    parse_model, read_model, FileErrorKind, ModelFileError, ModelSource, Syntax,
};
use crate::model::Model;
use std::path::Path;

pub mod geometric;
pub mod scaling;
pub mod tables;

/// A built-in model: its name, one line on what it is, and its model file's text.
#[derive(Debug, Clone, Copy)]
pub struct Builtin {
    /// The name a user types, e.g. `huston-male-50`.
    pub name: &'static str,
    /// One line on what the model is.
    pub description: &'static str,
    /// The model file as shipped (soma model format, TOML).
    pub text: &'static str,
}

/// Every built-in model, the default first.
pub const BUILTINS: &[Builtin] = &[
    Builtin {
        name: "huston-male-50",
        description: "Huston's 17-segment model, 50th percentile male (Tables 10.4-10.7)",
        text: include_str!("../../../../data/models/huston-male-50.toml"),
    },
    Builtin {
        name: "huston-female-50",
        description: "Huston's 17-segment model, 50th percentile female (Tables 10.8-10.11)",
        text: include_str!("../../../../data/models/huston-female-50.toml"),
    },
];

/// The default model's name.
pub const DEFAULT_MODEL: &str = "huston-male-50";

/// The built-in model of this name, if there is one.
pub fn builtin(name: &str) -> Option<&'static Builtin> {
    BUILTINS
        .iter()
        .find(|b| b.name.eq_ignore_ascii_case(name.trim()))
}

/// Load a built-in model by name. `None` if there is no such built-in.
pub fn load_builtin(name: &str) -> Option<Result<Model, ModelFileError>> {
    builtin(name).map(Builtin::load)
}

impl Builtin {
    /// Parse this built-in's model file (named `builtin:NAME` in errors).
    pub fn load(&self) -> Result<Model, ModelFileError> {
        parse_model(
            self.text,
            Syntax::Toml,
            Some(&format!("builtin:{}", self.name)),
        )
    }
}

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
    let names = || {
        BUILTINS
            .iter()
            .map(|b| b.name)
            .collect::<Vec<_>>()
            .join(", ")
    };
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

#[cfg(test)]
mod tests;
