//! Models from anthropometric data: the printed segment tables of the 50th percentile male and
//! female scaled to other statures and masses ([`tables`], [`scaling`]), and Yeadon's geometric
//! model from a subject's measurements ([`geometric`]).
//!
//! The built-in models are ordinary model files, read by [`crate::io::model_file`]; their
//! names are re-exported here.

pub use crate::io::model_file::{
    builtin, builtin_names, load_builtin, Builtin, BuiltinError, BUILTINS, DEFAULT_MODEL,
};

pub mod geometric;
pub mod scaling;
pub mod static_scaling;
pub mod tables;

#[cfg(test)]
mod tests;
