//! Weight files: `[weights] "R.ASIS" = 10`, each a marker of the set (by name or alias) and its
//! new weight (a finite number ≥ 0; 0 leaves the marker out of the fit).

use super::{deserialize, MarkerSetError, MarkerSetErrorKind};
use crate::ik::MarkerSet;
use crate::io::located::{SourceMap, Syntax};
use crate::io::read::{read_text, TEXT_CAP};
use serde::Deserialize;
use std::path::Path;

/// The keys of a weights file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWeights {
    weights: toml::Table,
}

/// The (marker, weight) pairs of a weights file's text, in file order; `file` names it in
/// errors. Names are checked against a set by [`apply_weights`].
pub fn parse_weights(
    text: &str,
    syntax: Syntax,
    file: &str,
) -> Result<Vec<(String, f64, Option<usize>)>, MarkerSetError> {
    let raw: RawWeights = deserialize(text, syntax).map_err(|e| e.in_file(Some(file)))?;
    let map = SourceMap::new(text, syntax);
    let mut out = Vec::with_capacity(raw.weights.len());
    for (name, v) in &raw.weights {
        let key = format!("weights.{}", toml::Value::String(name.clone()));
        let line = map.key_line(&format!("weights.{name}"));
        let w = match v {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            _ => f64::NAN,
        };
        if !(w.is_finite() && w >= 0.0) {
            return Err(MarkerSetError::new(MarkerSetErrorKind::Weight {
                marker: name.clone(),
                weight: w,
            })
            .at_line(line)
            .at_key(Some(&key))
            .in_file(Some(file)));
        }
        out.push((name.clone(), w, line));
    }
    // toml::Table is sorted by key: put the pairs back in file order where lines are known.
    out.sort_by_key(|(_, _, l)| l.unwrap_or(0));
    Ok(out)
}

/// Read a weights file (TOML, or JSON by its name).
pub fn load_weights(path: &Path) -> Result<Vec<(String, f64, Option<usize>)>, MarkerSetError> {
    let name = path.display().to_string();
    let text = read_text(path, TEXT_CAP)
        .map_err(|e| MarkerSetError::new(MarkerSetErrorKind::Io(e)).in_file(Some(&name)))?;
    parse_weights(&text, Syntax::from_path(path), &name)
}

/// Set the weights of `set`'s markers; an unknown marker is an error at its line of `file`.
pub fn apply_weights(
    set: &mut MarkerSet,
    weights: &[(String, f64, Option<usize>)],
    file: &str,
) -> Result<(), MarkerSetError> {
    for (name, w, line) in weights {
        let set_name = set.name.clone();
        let Some(m) = set
            .markers
            .iter_mut()
            .find(|m| m.names().any(|n| n.eq_ignore_ascii_case(name)))
        else {
            return Err(MarkerSetError::new(MarkerSetErrorKind::UnknownMarker {
                name: name.clone(),
                set: set_name,
            })
            .at_line(*line)
            .in_file(Some(file)));
        };
        m.weight = *w;
    }
    Ok(())
}
