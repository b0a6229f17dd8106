//! Marker-set files (docs/marker-sets.md, schema docs/marker-set.schema.json): named markers
//! placed on a model's bodies, read into a [`MarkerSet`] for one model, and the built-in sets
//! (`gait2392`, `plug-in-gait-lower`, `plug-in-gait-full`, `data/marker-sets/` in the
//! repository), resolved by name like the built-in models; and weight files
//! (`[weights] "R.ASIS" = 10`) that change a set's weights.
//!
//! ```toml
//! description = "my lab's markers"
//! placed_on = "huston-male-50"     # optional: the model the positions were measured on
//! lab_up = "z"                     # optional: the laboratory axes the set's files use
//! lab_forward = "x"
//! [[marker]]
//! name = "R.ASIS"
//! body = "pelvis"                  # a joint name, body name or number of the model
//! position = [0.09, -0.12, 0.08]   # p_OkM_K: from the body's origin Ok, in its frame, m
//! weight = 10                      # optional, default 1
//! aliases = ["RASI"]               # optional
//! ```
//!
//! With `placed_on` naming a built-in model other than the model the set is read for (a
//! scaled subject), each marker's position is multiplied by the ratio of its body's
//! characteristic length ([`crate::ik::characteristic_length`]) in the two models, so that
//! markers follow a scaled segment.

mod build;
mod builtin;
mod weights;
mod write;

pub use builtin::{builtin_marker_set, BuiltinMarkerSet, BUILTIN_MARKER_SETS};
pub use weights::{apply_weights, load_weights, parse_weights};
pub use write::marker_set_toml;

use crate::ik::MarkerSet;
use crate::io::located::{Located, SourceMap, Syntax};
use crate::io::read::{read_text, resolve_source, ReadError, Source, TEXT_CAP};
use crate::model::Model;
use serde::Deserialize;
use std::path::Path;
use thiserror::Error;

/// The format tag a marker-set file may carry as `format = "soma-marker-set/1"`.
pub const FORMAT_TAG: &str = "soma-marker-set/1";

/// What went wrong in a marker-set or weights file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MarkerSetErrorKind {
    /// The file cannot be read.
    #[error("cannot read the file: {0}")]
    Io(#[from] ReadError),
    /// TOML or JSON syntax, an unknown key, a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// An unsupported format tag.
    #[error("unsupported format '{0}' (this soma reads '{FORMAT_TAG}')")]
    Format(String),
    /// No marker at all.
    #[error("the marker set has no [[marker]]")]
    Empty,
    /// A body that is not the model's.
    #[error("marker '{marker}': {message}")]
    UnknownBody {
        /// The marker.
        marker: String,
        /// Why, with the model's names.
        message: String,
    },
    /// A position that is not three finite numbers (m).
    #[error("marker '{marker}': position must be three finite numbers (x, y, z in the body's frame, m), not {found}")]
    Position {
        /// The marker.
        marker: String,
        /// What was given.
        found: String,
    },
    /// A position farther from its body's origin than any body point could be.
    #[error("marker '{marker}': position is {distance} m from the body's origin; a marker is within {MAX_MARKER_DISTANCE} m (is the unit m?)")]
    TooFar {
        /// The marker.
        marker: String,
        /// The distance, m.
        distance: f64,
    },
    /// A weight that is not a finite number ≥ 0.
    #[error("marker '{marker}': weight {weight} is not a finite number ≥ 0")]
    Weight {
        /// The marker.
        marker: String,
        /// The weight.
        weight: f64,
    },
    /// Two markers (or aliases) of one name.
    #[error(
        "marker name '{name}' is used twice (names and aliases are unique, ASCII case ignored)"
    )]
    Duplicate {
        /// The name.
        name: String,
    },
    /// An empty name or alias, or one with control characters.
    #[error("marker name {0:?} is empty or holds control characters")]
    BadName(String),
    /// Laboratory axes that do not parse.
    #[error("lab_up {up:?} and lab_forward {forward:?} must be two different axes of x, y, z, -x, -y, -z")]
    LabAxes {
        /// lab_up.
        up: String,
        /// lab_forward.
        forward: String,
    },
    /// `placed_on` that is not a built-in model, or one with another number of bodies.
    #[error("placed_on '{name}': {message}")]
    PlacedOn {
        /// The name.
        name: String,
        /// Why.
        message: String,
    },
    /// No built-in marker set of that name.
    #[error("no built-in marker set '{name}' (built-ins: {known})")]
    NotBuiltin {
        /// The name.
        name: String,
        /// The built-in names.
        known: String,
    },
    /// A weights file naming a marker the set does not have.
    #[error("weights: '{name}' is not a marker of set '{set}'")]
    UnknownMarker {
        /// The name.
        name: String,
        /// The set.
        set: String,
    },
}

/// The largest distance of a marker from its body's origin, m: 2.5 m, above any segment.
pub const MAX_MARKER_DISTANCE: f64 = 2.5;

/// A marker-set or weights file that cannot be loaded: the file, the line, the key and the
/// rule; read the details through `Deref`: `err.line`, `err.key`, `err.kind`.
pub type MarkerSetError = Located<MarkerSetErrorKind>;

/// The keys of a marker-set file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSet {
    format: Option<String>,
    description: Option<String>,
    placed_on: Option<String>,
    lab_up: Option<String>,
    lab_forward: Option<String>,
    #[serde(default)]
    marker: Vec<RawMarker>,
}

/// One `[[marker]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMarker {
    name: String,
    body: BodyKey,
    position: Vec<f64>,
    weight: Option<f64>,
    #[serde(default)]
    aliases: Vec<String>,
    note: Option<String>,
}

/// A body given by name or number.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum BodyKey {
    Name(String),
    Number(u64),
}

/// The syntax error of a TOML or JSON text, located.
pub(crate) fn syntax_error(text: &str, syntax: Syntax, e: SyntaxFailure) -> MarkerSetError {
    let mut err;
    match e {
        SyntaxFailure::Toml(e) => {
            err = MarkerSetError::new(MarkerSetErrorKind::Syntax(e.message().to_string()));
            if let Some(span) = e.span() {
                let map = SourceMap::lines(text);
                err.line = Some(map.line(span.start));
                err.column = Some(map.column(span.start));
            }
        }
        SyntaxFailure::Json(e) => {
            let msg = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let msg = msg.strip_suffix(&suffix).unwrap_or(&msg).to_string();
            err = MarkerSetError::new(MarkerSetErrorKind::Syntax(msg));
            if e.line() > 0 {
                err.line = Some(e.line());
                err.column = Some(e.column().max(1));
            }
        }
    }
    let _ = syntax;
    err
}

/// A TOML or JSON parse failure.
pub(crate) enum SyntaxFailure {
    Toml(toml::de::Error),
    Json(serde_json::Error),
}

/// Deserialize a TOML or JSON text.
pub(crate) fn deserialize<T: serde::de::DeserializeOwned>(
    text: &str,
    syntax: Syntax,
) -> Result<T, MarkerSetError> {
    match syntax {
        Syntax::Toml => {
            toml::from_str(text).map_err(|e| syntax_error(text, syntax, SyntaxFailure::Toml(e)))
        }
        Syntax::Json => serde_json::from_str(text)
            .map_err(|e| syntax_error(text, syntax, SyntaxFailure::Json(e))),
    }
}

/// Parse a marker-set file's text for `model`; `name` is the set's name (and the file's in
/// errors).
pub fn parse_marker_set(
    model: &Model,
    text: &str,
    syntax: Syntax,
    name: &str,
) -> Result<MarkerSet, MarkerSetError> {
    let raw: RawSet = deserialize(text, syntax).map_err(|e| e.in_file(Some(name)))?;
    let map = SourceMap::new(text, syntax);
    build::build(model, &raw, &map, name).map_err(|e| e.in_file(Some(name)))
}

/// Read a marker-set file for `model`; TOML unless the name ends in `.json`.
pub fn load_marker_set_file(model: &Model, path: &Path) -> Result<MarkerSet, MarkerSetError> {
    let name = path.display().to_string();
    let text = read_text(path, TEXT_CAP)
        .map_err(|e| MarkerSetError::new(MarkerSetErrorKind::Io(e)).in_file(Some(&name)))?;
    parse_marker_set(model, &text, Syntax::from_path(path), &name)
}

/// The one resolution rule for a marker-set argument (as for models, `crate::io::read`):
/// `builtin:NAME` is the built-in; a regular file of that name is the file; else the built-in
/// of that name; else the file (so that the error says what is there).
pub fn load_marker_set(model: &Model, arg: &str) -> Result<MarkerSet, MarkerSetError> {
    match resolve_source(arg, None, |n| builtin_marker_set(n).is_some()) {
        Source::Builtin(n) => match builtin_marker_set(n) {
            Some(b) => b.load(model),
            None => Err(MarkerSetError::new(MarkerSetErrorKind::NotBuiltin {
                name: n.to_string(),
                known: BUILTIN_MARKER_SETS
                    .iter()
                    .map(|b| b.name)
                    .collect::<Vec<_>>()
                    .join(", "),
            })),
        },
        Source::File(p) => load_marker_set_file(model, &p),
    }
}

#[cfg(test)]
mod tests;
