//! The line locator of a pose file: the line of each top-level key and of each entry of the
//! keyed sections, in TOML (from the parser's spans) and JSON (found in the text).

use super::raw::{Entries, RawPose};
use crate::io::located::SourceMap;
use serde::de::IgnoredAny;
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};

/// Lines of the top-level keys and of each entry of the keyed sections.
#[derive(Default)]
pub(super) struct Lines {
    top: BTreeMap<String, usize>,
    /// section -> key -> the lines of its entries in file order (JSON may repeat a key). A map,
    /// so that locating every key of a large file is linear, not quadratic.
    entries: BTreeMap<String, HashMap<String, Vec<usize>>>,
}

impl Lines {
    pub(super) fn top(&self, key: &str) -> Option<usize> {
        self.top.get(key).copied()
    }
    /// The line of the `nth` (0-based) entry with key `key` of a section (JSON may repeat a
    /// key), else the section's line.
    pub(super) fn entry(&self, section: &str, nth: usize, key: &str) -> Option<usize> {
        self.entries
            .get(section)
            .and_then(|m| m.get(key))
            .and_then(|v| v.get(nth))
            .copied()
            .or_else(|| self.top(section))
    }
}

type SpanMap = BTreeMap<String, toml::Spanned<IgnoredAny>>;

pub(super) fn toml_lines(text: &str) -> Lines {
    #[derive(Deserialize)]
    struct Probe {
        #[serde(default)]
        angles: SpanMap,
        #[serde(default)]
        coordinates: SpanMap,
        #[serde(default)]
        speeds: SpanMap,
        #[serde(default)]
        speed_rates: SpanMap,
        #[serde(default)]
        joint_moments: SpanMap,
    }
    let mut lines = Lines::default();
    let index = SourceMap::lines(text);
    if let Ok(top) = toml::from_str::<SpanMap>(text) {
        lines.top = top
            .iter()
            .map(|(k, v)| (k.clone(), index.line(v.span().start)))
            .collect();
    }
    if let Ok(p) = toml::from_str::<Probe>(text) {
        for (name, m) in [
            ("angles", &p.angles),
            ("coordinates", &p.coordinates),
            ("speeds", &p.speeds),
            ("speed_rates", &p.speed_rates),
            ("joint_moments", &p.joint_moments),
        ] {
            // TOML has no repeated keys: one line per key.
            lines.entries.insert(
                name.to_string(),
                m.iter()
                    .map(|(k, s)| (k.clone(), vec![index.line(s.span().start)]))
                    .collect(),
            );
        }
    }
    lines
}

/// The offset just after `"key"` followed by blanks and a colon, searching from `from`.
fn json_key(text: &str, key: &str, from: usize) -> Option<usize> {
    let pat = format!("\"{key}\"");
    let mut at = from;
    while let Some(i) = text.get(at..)?.find(&pat) {
        let end = at + i + pat.len();
        if text[end..].trim_start().starts_with(':') {
            return Some(end);
        }
        at = end;
    }
    None
}

/// JSON has no spans in serde: find the keys in the text (exact spelling, no escapes).
pub(super) fn json_lines(text: &str, raw: &RawPose) -> Lines {
    let mut lines = Lines::default();
    let index = SourceMap::lines(text);
    for k in [
        "format",
        "units",
        "length_unit",
        "root_position",
        "angles",
        "coordinates",
        "root_velocity",
        "speeds",
        "root_acceleration",
        "speed_rates",
        "root_force",
        "root_moment",
        "joint_moments",
        "joint_moment_frame",
        "external_forces",
        "gravity",
    ] {
        if let Some(o) = json_key(text, k, 0) {
            lines.top.insert(k.to_string(), index.line(o));
        }
    }
    let keys = |e: Option<&Entries<Vec<f64>>>| -> Vec<String> {
        e.map(|e| e.0.iter().map(|(k, _)| k.clone()).collect())
            .unwrap_or_default()
    };
    let sections = [
        ("angles", keys(raw.angles.as_ref())),
        (
            "coordinates",
            raw.coordinates
                .as_ref()
                .map(|e| e.0.iter().map(|(k, _)| k.clone()).collect())
                .unwrap_or_default(),
        ),
        ("speeds", keys(raw.speeds.as_ref())),
        ("speed_rates", keys(raw.speed_rates.as_ref())),
        ("joint_moments", keys(raw.joint_moments.as_ref())),
    ];
    for (name, ks) in sections {
        let Some(mut from) = json_key(text, name, 0) else {
            continue;
        };
        let mut v: HashMap<String, Vec<usize>> = HashMap::new();
        for k in ks {
            match json_key(text, &k, from) {
                Some(o) => {
                    v.entry(k).or_default().push(index.line(o));
                    from = o;
                }
                None => break,
            }
        }
        lines.entries.insert(name.to_string(), v);
    }
    lines
}
