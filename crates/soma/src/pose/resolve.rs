//! Body, joint and coordinate names of a model, as a posture's keys give them.

use super::PostureError;
use crate::model::{coordinate_names, Model, ANGLE_NAMES};

/// The edit distance between two strings (case-insensitive), for suggestions.
pub(super) fn distance(a: &str, b: &str) -> usize {
    let a: Vec<char> = a.to_lowercase().chars().collect();
    let b: Vec<char> = b.to_lowercase().chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The body a key names: a number ("5"), a body name (any case), or a joint name (any case).
/// A name that is both one body's name and another's joint name means the body. Returns the
/// body number.
pub fn resolve_body(model: &Model, key: &str) -> Result<usize, PostureError> {
    if let Some(b) = model.find_body(key) {
        return Ok(b.number);
    }
    let k = key.trim();
    if let Some(b) = model
        .bodies()
        .iter()
        .find(|b| b.joint.eq_ignore_ascii_case(k))
    {
        return Ok(b.number);
    }
    let n = model.len();
    let few = |v: Vec<&str>| {
        let mut s: Vec<String> = v.iter().take(3).map(|x| format!("'{x}'")).collect();
        if v.len() > 3 {
            s.push("...".into());
        }
        s.join(", ")
    };
    let names: Vec<&str> = model.bodies().iter().map(|b| b.name.as_str()).collect();
    let joints: Vec<&str> = model.bodies().iter().map(|b| b.joint.as_str()).collect();
    let suggestion = if k.parse::<usize>().is_ok() {
        String::new()
    } else {
        names
            .iter()
            .chain(&joints)
            .map(|c| (distance(k, c), *c))
            .filter(|(d, c)| *d <= 3.max(c.len() / 4))
            .min_by_key(|(d, _)| *d)
            .map(|(_, c)| format!(" (did you mean '{c}'?)"))
            .unwrap_or_default()
    };
    Err(PostureError::UnknownBody {
        key: key.to_string(),
        suggestion,
        valid: format!(
            "model '{}' has bodies 1 to {n}, named {}, with joints {}",
            model.name(),
            few(names),
            few(joints)
        ),
    })
}

/// A body's label in messages: `body 5 (lower left arm)`.
pub(crate) fn body_label(model: &Model, k: usize) -> String {
    match model.body(k) {
        Some(b) => format!("body {k} ({})", b.name),
        None => format!("body {k}"),
    }
}

/// What a coordinate measures: a length (the root's translation) or an angle (a joint's).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum CoordinateKind {
    /// `root.x`, `root.y`, `root.z`: a length.
    Length,
    /// `<body or joint>.alpha|beta|gamma`: an angle.
    Angle,
}

/// The index in q of a coordinate named `root.x|y|z` (any case for `root`) or
/// `<body or joint>.alpha|beta|gamma` (the body as [`resolve_body`] takes it), and what it
/// measures.
pub(crate) fn coordinate(
    model: &Model,
    key: &str,
) -> Result<(usize, CoordinateKind), PostureError> {
    let unknown = |reason: String| PostureError::UnknownCoordinate {
        key: key.to_string(),
        reason,
    };
    let Some((prefix, comp)) = key.trim().rsplit_once('.') else {
        let names = coordinate_names(model);
        return Err(unknown(format!(
            "expected <joint>.alpha, .beta or .gamma, or root.x, .y or .z (e.g. '{}', '{}')",
            names[names.len() - 2],
            names[2]
        )));
    };
    let layout = model.layout();
    if prefix.trim().eq_ignore_ascii_case("root") {
        return match ["x", "y", "z"].iter().position(|c| *c == comp) {
            Some(m) => Ok((layout.root().start + m, CoordinateKind::Length)),
            None => Err(unknown(format!("root has x, y and z, not '{comp}'"))),
        };
    }
    let k = resolve_body(model, prefix)?;
    match ANGLE_NAMES.iter().position(|c| *c == comp) {
        Some(m) => Ok((layout.joint(k).start + m, CoordinateKind::Angle)),
        None => Err(unknown(format!(
            "a joint has alpha, beta and gamma, not '{comp}'"
        ))),
    }
}
