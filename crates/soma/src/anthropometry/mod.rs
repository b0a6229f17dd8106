//! Built-in models and their provenance.
//!
//! The built-in models are shipped as ordinary model files (`data/models/*.toml` in the
//! repository), compiled into the library, and load through the same parser as a user's file.

use crate::model::file::{parse_model, ModelFileError, Syntax};
use crate::model::Model;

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

#[cfg(test)]
mod tests;
