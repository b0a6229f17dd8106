//! The built-in marker sets: marker-set files shipped with soma (`data/marker-sets/*.toml`),
//! compiled into the library and read by the same parser as a user's file.

use super::{parse_marker_set, MarkerSetError};
use crate::ik::MarkerSet;
use crate::io::located::Syntax;
use crate::model::Model;

/// A built-in marker set: its name, one line on what it is, and its file's text.
#[derive(Debug, Clone, Copy)]
pub struct BuiltinMarkerSet {
    /// The name a user types (`--marker-set gait2392`).
    pub name: &'static str,
    /// One line on what the set is.
    pub description: &'static str,
    /// The marker-set file as shipped (TOML).
    pub text: &'static str,
}

/// Every built-in marker set.
pub const BUILTIN_MARKER_SETS: &[BuiltinMarkerSet] = &[
    BuiltinMarkerSet {
        name: "gait2392",
        description: "OpenSim's Gait2392/Gait2354 example pipelines (subject01's 49 markers)",
        text: include_str!("../../../../../data/marker-sets/gait2392.toml"),
    },
    BuiltinMarkerSet {
        name: "plug-in-gait-lower",
        description: "Vicon Plug-in Gait, lower body",
        text: include_str!("../../../../../data/marker-sets/plug-in-gait-lower.toml"),
    },
    BuiltinMarkerSet {
        name: "plug-in-gait-full",
        description: "Vicon Plug-in Gait, full body",
        text: include_str!("../../../../../data/marker-sets/plug-in-gait-full.toml"),
    },
];

/// The built-in marker set of this name (any case).
pub fn builtin_marker_set(name: &str) -> Option<&'static BuiltinMarkerSet> {
    BUILTIN_MARKER_SETS
        .iter()
        .find(|b| b.name.eq_ignore_ascii_case(name.trim()))
}

impl BuiltinMarkerSet {
    /// Parse this set for `model` (named `builtin:NAME` in errors, the set named `NAME`).
    pub fn load(&self, model: &Model) -> Result<MarkerSet, MarkerSetError> {
        let mut s = parse_marker_set(
            model,
            self.text,
            Syntax::Toml,
            &format!("builtin:{}", self.name),
        )?;
        s.name = self.name.to_string();
        Ok(s)
    }
}
