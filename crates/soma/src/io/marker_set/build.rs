//! A marker-set file's raw keys to a [`MarkerSet`] for one model, each error located at its
//! key and line.

use super::{BodyKey, MarkerSetError, MarkerSetErrorKind, RawSet, FORMAT_TAG, MAX_MARKER_DISTANCE};
use crate::ik::{characteristic_length, MarkerDef, MarkerSet};
use crate::io::located::SourceMap;
use crate::io::model_file::builtin;
use crate::markers::LabAxes;
use crate::model::Model;
use crate::pose::resolve_body;
use nalgebra::Vector3;
use std::collections::HashMap;

/// An error at a key path.
fn at(map: &SourceMap, key: &str, kind: MarkerSetErrorKind) -> MarkerSetError {
    MarkerSetError::new(kind)
        .at_line(map.key_line(key))
        .at_key(Some(key))
}

/// A name fit for a marker: not empty, no control characters.
fn good_name(n: &str) -> bool {
    !n.trim().is_empty() && !n.chars().any(char::is_control)
}

/// The per-body factors that carry positions placed on `placed_on` to `model`.
fn placement_scale(
    model: &Model,
    placed_on: Option<&str>,
    map: &SourceMap,
) -> Result<Vec<f64>, MarkerSetError> {
    let ones = vec![1.0; model.len()];
    let Some(name) = placed_on else {
        return Ok(ones);
    };
    if name.eq_ignore_ascii_case(model.name()) {
        return Ok(ones);
    }
    let err = |message: String| {
        at(
            map,
            "placed_on",
            MarkerSetErrorKind::PlacedOn {
                name: name.to_string(),
                message,
            },
        )
    };
    let b = builtin(name).ok_or_else(|| err("not a built-in model".into()))?;
    let reference = b.load().map_err(|e| err(e.to_string()))?;
    if reference.len() != model.len() {
        return Err(err(format!(
            "it has {} bodies and the model '{}' has {}: markers cannot be carried over",
            reference.len(),
            model.name(),
            model.len()
        )));
    }
    Ok((1..=model.len())
        .map(|k| {
            let (a, r) = (
                characteristic_length(model, k),
                characteristic_length(&reference, k),
            );
            if r > 0.0 && a > 0.0 {
                a / r
            } else {
                1.0
            }
        })
        .collect())
}

/// The raw file to a marker set.
pub(super) fn build(
    model: &Model,
    raw: &RawSet,
    map: &SourceMap,
    name: &str,
) -> Result<MarkerSet, MarkerSetError> {
    if let Some(f) = &raw.format {
        if f != FORMAT_TAG {
            return Err(at(map, "format", MarkerSetErrorKind::Format(f.clone())));
        }
    }
    let lab_axes = match (&raw.lab_up, &raw.lab_forward) {
        (None, None) => None,
        (up, fwd) => {
            let (up, fwd) = (up.as_deref().unwrap_or("z"), fwd.as_deref().unwrap_or("x"));
            let key = if raw.lab_up.is_some() {
                "lab_up"
            } else {
                "lab_forward"
            };
            Some(LabAxes::parse(up, fwd).ok_or_else(|| {
                at(
                    map,
                    key,
                    MarkerSetErrorKind::LabAxes {
                        up: up.into(),
                        forward: fwd.into(),
                    },
                )
            })?)
        }
    };
    if raw.marker.is_empty() {
        return Err(MarkerSetError::new(MarkerSetErrorKind::Empty));
    }
    let scale = placement_scale(model, raw.placed_on.as_deref(), map)?;
    let mut seen: HashMap<String, ()> = HashMap::new();
    let mut markers = Vec::with_capacity(raw.marker.len());
    for (i, m) in raw.marker.iter().enumerate() {
        let key = |k: &str| format!("marker[{i}].{k}");
        for n in std::iter::once(&m.name).chain(&m.aliases) {
            let k = if n == &m.name {
                key("name")
            } else {
                key("aliases")
            };
            if !good_name(n) {
                return Err(at(map, &k, MarkerSetErrorKind::BadName(n.clone())));
            }
            if seen.insert(n.to_ascii_lowercase(), ()).is_some() {
                return Err(at(
                    map,
                    &k,
                    MarkerSetErrorKind::Duplicate { name: n.clone() },
                ));
            }
        }
        let body_text = match &m.body {
            BodyKey::Name(s) => s.clone(),
            BodyKey::Number(n) => n.to_string(),
        };
        let body = resolve_body(model, &body_text).map_err(|e| {
            at(
                map,
                &key("body"),
                MarkerSetErrorKind::UnknownBody {
                    marker: m.name.clone(),
                    message: e.to_string(),
                },
            )
        })?;
        if m.position.len() != 3 || m.position.iter().any(|v| !v.is_finite()) {
            return Err(at(
                map,
                &key("position"),
                MarkerSetErrorKind::Position {
                    marker: m.name.clone(),
                    found: format!("{:?}", m.position),
                },
            ));
        }
        let p = Vector3::new(m.position[0], m.position[1], m.position[2]);
        if p.norm() > MAX_MARKER_DISTANCE {
            return Err(at(
                map,
                &key("position"),
                MarkerSetErrorKind::TooFar {
                    marker: m.name.clone(),
                    distance: p.norm(),
                },
            ));
        }
        let weight = m.weight.unwrap_or(1.0);
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(at(
                map,
                &key("weight"),
                MarkerSetErrorKind::Weight {
                    marker: m.name.clone(),
                    weight,
                },
            ));
        }
        markers.push(MarkerDef {
            name: m.name.clone(),
            aliases: m.aliases.clone(),
            body,
            p_OkM_K: p * scale[body - 1],
            weight,
            note: m.note.clone(),
        });
    }
    Ok(MarkerSet {
        name: name.to_string(),
        description: raw.description.clone().unwrap_or_default(),
        lab_axes,
        markers,
    })
}
