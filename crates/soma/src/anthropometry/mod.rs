//! Built-in models and their provenance.
//!
//! The built-in models are shipped as ordinary model files (`data/models/*.toml` in the
//! repository), compiled into the library, and load through the same parser as a user's file.

use crate::io::model_file::{parse_model, ModelFileError, Syntax};
use crate::model::Model;
use thiserror::Error;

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

/// Why a built-in model cannot be loaded.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BuiltinError {
    /// No built-in of that name.
    #[error("no built-in model '{name}' (built-ins: {})", known.join(", "))]
    NotFound {
        /// The name asked for.
        name: String,
        /// The built-in names.
        known: Vec<&'static str>,
    },
    /// The built-in's model file does not load (a bug in soma).
    #[error(transparent)]
    Model(#[from] ModelFileError),
}

/// The names of the built-in models, the default first.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|b| b.name).collect()
}

/// Load a built-in model by name (any case).
pub fn load_builtin(name: &str) -> Result<Model, BuiltinError> {
    let b = builtin(name).ok_or_else(|| BuiltinError::NotFound {
        name: name.to_string(),
        known: builtin_names(),
    })?;
    Ok(b.load()?)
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

#[cfg(test)]
mod tests;
