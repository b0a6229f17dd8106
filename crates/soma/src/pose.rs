//! Pose and state files: a posture and, optionally, speeds (see `docs/pose-format.md`, with a
//! JSON Schema in `docs/pose.schema.json`).
//!
//! A pose file gives the generalized coordinates (Huston Table 11.2, Eq. 11.15) and, optionally,
//! the generalized speeds (Huston Table 11.5) of a model, by body:
//!
//! ```json
//! {"units": "deg", "root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90]},
//!  "root_velocity": [0, 0, 0], "speeds": {"1": [0, 0, 1.5]}}
//! ```
//!
//! - `angles`: for each body (keyed by number `"5"`, name `"lower left arm"` (any case) or joint
//!   name `"left_elbow"`) its Bryant angles [α, β, γ] relative to its lower body, so
//!   S_JK = Rx(α) Ry(β) Rz(γ) (Huston 11.30, 11.33), in the file's angle unit (`units`, degrees
//!   by default). Bodies left out have zero angles.
//! - `coordinates`: single named coordinates (`"left_elbow.beta" = 30`, `"root.z" = 1.0`), the
//!   names of [`crate::kinematics::coordinate_names`].
//! - `root_position`: O1 from O in R, in `length_unit` (m by default); by default body 1's ξ1,
//!   as in the reference configuration.
//! - `root_velocity` (y1..y3, velocity of O1 in R, `length_unit` per second) and `speeds`
//!   (ŷk, angular velocity of Bk relative to Bj, components in Bj's frame, always rad/s).
//!
//! Everything is converted to SI here. The reader is one function of the raw file ([`build`]
//! style: raw serde struct, then resolution of body keys with located errors), so that a state
//! file can add keys (speed rates, joint moments, external forces) to the raw struct and resolve
//! them with the same body-key and triplet helpers.

#![allow(non_snake_case)]

use crate::dynamics::{ExternalLoad, LoadFrame};
use crate::io::located::{column_of as col_of, line_of, SourceMap};
use crate::io::model_file::Syntax;
use crate::kinematics::{coordinate_names, Configuration};
use crate::model::Model;
use crate::units::{self, UnitError};
use nalgebra::Vector3;
use serde::de::{Deserializer, IgnoredAny, MapAccess, Visitor};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::collections::HashMap;
use std::fmt;
use std::marker::PhantomData;
use std::path::Path;
use thiserror::Error;

/// The format tag a pose file may carry as `format = "soma-pose/1"`.
pub const FORMAT_TAG: &str = "soma-pose/1";

/// The largest magnitude of a component of `root_position` (O1 from O in R), m: a thousand
/// kilometres, far beyond any motion soma simulates, far below what overflows the whole-body
/// inertia about O.
pub const MAX_ROOT_POSITION: f64 = 1e6;

/// A posture and, optionally, the generalized speeds, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The posture: p_OO1_0 and each S_JK.
    pub configuration: Configuration,
    /// The generalized coordinates q (length 3N+3): x, y, z of O1 in R (m), then each body's
    /// Bryant angles α, β, γ relative to its lower body (rad), Huston (11.15).
    pub q: Vec<f64>,
    /// The generalized speeds y (length 3N+3, Huston Table 11.5): y1..y3 velocity of O1 in R
    /// (m/s), then each body's angular velocity relative to its lower body, components in the
    /// lower body's frame (rad/s). `None` when the file gives neither `root_velocity` nor
    /// `speeds`.
    pub speeds: Option<Vec<f64>>,
    /// State files: the speed rates ẏ (length 3N+3): the acceleration of O1 in R (m/s^2),
    /// then each body's relative angular acceleration components in the lower body's frame
    /// (rad/s^2). `None` when the file gives neither `root_acceleration` nor `speed_rates`.
    pub speed_rates: Option<Vec<f64>>,
    /// State files: the generalized applied forces τ (length 3N+3, the order of the speeds):
    /// `root_force` on B1 at O1 (N, R), `root_moment` on B1 (N m, R), then each joint's moment
    /// applied by the lower body Bj on Bk, components in Bj's frame (N m; a file may give them
    /// in Bk's frame with `joint_moment_frame = "body"`). `None` when none are given.
    pub tau: Option<Vec<f64>>,
    /// State files: external forces and couples at points of bodies.
    pub external: Vec<ExternalLoad>,
    /// State files: gravity in R, m/s^2 (default 9.80665 m/s^2 along -Z).
    pub gravity: Vector3<f64>,
}

/// What went wrong in a pose file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PoseErrorKind {
    /// The file cannot be read (missing, a symbolic link loop, not a regular file, too large).
    #[error("cannot read the file: {0}")]
    Io(#[from] crate::io::read::ReadError),
    /// TOML or JSON syntax, an unknown key, a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// An unsupported format tag.
    #[error("unsupported format '{0}' (this soma reads '{FORMAT_TAG}')")]
    Format(String),
    /// An unknown angle or length unit.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A key that names no body or joint of the model.
    #[error("unknown body or joint '{key}'{suggestion}; {valid}")]
    UnknownBody {
        /// The key as written.
        key: String,
        /// ` (did you mean 'x'?)` or empty.
        suggestion: String,
        /// A few valid keys.
        valid: String,
    },
    /// A `coordinates` key that is not `<body or joint>.alpha|beta|gamma` or `root.x|y|z`.
    #[error("unknown coordinate '{key}': {reason}")]
    UnknownCoordinate {
        /// The key as written.
        key: String,
        /// Why, with the valid forms.
        reason: String,
    },
    /// A list of the wrong length.
    #[error("expected {expected} numbers ({what}), found {found}")]
    WrongCount {
        /// What the numbers are.
        what: &'static str,
        /// How many are needed.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A NaN or infinite value.
    #[error("{value} is not a finite number (entry {index})")]
    NotFinite {
        /// 0-based position in the list (0 for a single number).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A root position beyond [`MAX_ROOT_POSITION`]: the whole-body inertia about O and the
    /// dynamics would overflow.
    #[error("{value:e} m is beyond the bound of {max:e} m (rule: the root position is at most 1e6 m from O in each component)")]
    OutOfRange {
        /// The value, m.
        value: f64,
        /// The bound, m.
        max: f64,
    },
    /// A frame name that is not one of the accepted ones.
    #[error("unknown frame '{name}' (expected {expected})")]
    Frame {
        /// The name as written.
        name: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// The same body (or coordinate) given twice.
    #[error("{what} is given twice: also as {first}")]
    Duplicate {
        /// The body or coordinate, e.g. `body 5 (lower left arm)` or `root.z`.
        what: String,
        /// The key path of its first appearance, e.g. `angles."5"`.
        first: String,
    },
}

/// Where and why a pose file failed.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseErrorDetail {
    /// The file name, as given.
    pub file: Option<String>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// The key concerned, as a path: `angles."lower left arm"`, `root_position`, `units`.
    pub key: Option<String>,
    /// The rule.
    pub kind: PoseErrorKind,
}

/// A pose file that cannot be loaded: the file, the line (where known), the key and the rule.
/// The details are boxed (an error is rare; a `Result` stays small); read them through `Deref`:
/// `err.line`, `err.key`, `err.kind`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}{}", self.0.location(), self.0.kind)]
pub struct PoseError(pub Box<PoseErrorDetail>);

impl std::ops::Deref for PoseError {
    type Target = PoseErrorDetail;
    fn deref(&self) -> &PoseErrorDetail {
        &self.0
    }
}

impl From<PoseErrorDetail> for PoseError {
    fn from(d: PoseErrorDetail) -> PoseError {
        PoseError(Box::new(d))
    }
}

impl PoseErrorDetail {
    fn new(kind: PoseErrorKind) -> PoseErrorDetail {
        PoseErrorDetail {
            file: None,
            line: None,
            column: None,
            key: None,
            kind,
        }
    }

    fn location(&self) -> String {
        let mut s = String::new();
        if let Some(f) = &self.file {
            s.push_str(f);
            if let Some(l) = self.line {
                s.push_str(&format!(":{l}"));
                if let Some(c) = self.column {
                    s.push_str(&format!(":{c}"));
                }
            }
            s.push_str(": ");
        } else if let Some(l) = self.line {
            s.push_str(&format!("line {l}: "));
        }
        if let Some(k) = &self.key {
            s.push_str(&format!("{k}: "));
        }
        s
    }
}

// ---- The raw file ----

/// A table's entries in file order, repeated keys kept (JSON allows a key twice; TOML does not),
/// so that a body given twice is reported rather than silently overwritten.
#[derive(Debug)]
struct Entries<T>(Vec<(String, T)>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Entries<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Entries<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table keyed by body number, body name or joint name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Entries<T>, A::Error> {
                let mut v = Vec::new();
                while let Some((k, x)) = m.next_entry::<String, T>()? {
                    v.push((k, x));
                }
                Ok(Entries(v))
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

/// The keys of a pose file. A state file adds its keys here (and to the docs and schema).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPose {
    format: Option<String>,
    units: Option<String>,
    length_unit: Option<String>,
    root_position: Option<Vec<f64>>,
    angles: Option<Entries<Vec<f64>>>,
    coordinates: Option<Entries<f64>>,
    root_velocity: Option<Vec<f64>>,
    speeds: Option<Entries<Vec<f64>>>,
    // State files (docs/pose-format.md, "State files").
    root_acceleration: Option<Vec<f64>>,
    speed_rates: Option<Entries<Vec<f64>>>,
    root_force: Option<Vec<f64>>,
    root_moment: Option<Vec<f64>>,
    joint_moments: Option<Entries<Vec<f64>>>,
    joint_moment_frame: Option<String>,
    external_forces: Option<Vec<RawLoad>>,
    gravity: Option<Vec<f64>>,
}

/// One entry of `external_forces`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLoad {
    /// Body number, name or joint name.
    body: String,
    /// Point of application from the body's origin, in the body's frame (file length unit);
    /// default the origin.
    point: Option<Vec<f64>>,
    /// Force, N.
    force: Option<Vec<f64>>,
    /// Couple, N m.
    moment: Option<Vec<f64>>,
    /// "inertial" (default) or "body": the frame of `force` and `moment`.
    frame: Option<String>,
}

/// Lines of the top-level keys and of each entry of the keyed sections.
#[derive(Default)]
struct Lines {
    top: BTreeMap<String, usize>,
    /// section -> key -> the lines of its entries in file order (JSON may repeat a key). A map,
    /// so that locating every key of a large file is linear, not quadratic.
    entries: BTreeMap<String, HashMap<String, Vec<usize>>>,
}

impl Lines {
    fn top(&self, key: &str) -> Option<usize> {
        self.top.get(key).copied()
    }
    /// The line of the `nth` (0-based) entry with key `key` of a section (JSON may repeat a
    /// key), else the section's line.
    fn entry(&self, section: &str, nth: usize, key: &str) -> Option<usize> {
        self.entries
            .get(section)
            .and_then(|m| m.get(key))
            .and_then(|v| v.get(nth))
            .copied()
            .or_else(|| self.top(section))
    }
}

type SpanMap = BTreeMap<String, toml::Spanned<IgnoredAny>>;

fn toml_lines(text: &str) -> Lines {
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
fn json_lines(text: &str, raw: &RawPose) -> Lines {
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

// ---- Reading ----

/// Parse a pose file's text for `model`. `file_name` names the file in error messages.
pub fn parse_pose(
    model: &Model,
    text: &str,
    syntax: Syntax,
    file_name: Option<&str>,
) -> Result<Pose, PoseError> {
    let with_file = |mut e: PoseErrorDetail| {
        e.file = file_name.map(str::to_string);
        PoseError::from(e)
    };
    let raw: RawPose = match syntax {
        Syntax::Toml => toml::from_str(text).map_err(|e| {
            let mut err = PoseErrorDetail::new(PoseErrorKind::Syntax(e.message().to_string()));
            if let Some(span) = e.span() {
                err.line = Some(line_of(text, span.start));
                err.column = Some(col_of(text, span.start));
            }
            with_file(err)
        })?,
        Syntax::Json => serde_json::from_str(text).map_err(|e| {
            let msg = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let msg = msg.strip_suffix(&suffix).unwrap_or(&msg).to_string();
            let mut err = PoseErrorDetail::new(PoseErrorKind::Syntax(msg));
            if e.line() > 0 {
                err.line = Some(e.line());
                err.column = Some(e.column().max(1));
            }
            with_file(err)
        })?,
    };
    let lines = match syntax {
        Syntax::Toml => toml_lines(text),
        Syntax::Json => json_lines(text, &raw),
    };
    build(model, &raw, &lines).map_err(|e| with_file(*e.0))
}

/// Read and parse a pose file; TOML unless the name ends in `.json`.
pub fn load_pose(model: &Model, path: &Path) -> Result<Pose, PoseError> {
    let name = path.display().to_string();
    let text = crate::io::read::read_text(path, crate::io::read::TEXT_CAP).map_err(|e| {
        PoseError::from(PoseErrorDetail {
            file: Some(name.clone()),
            ..PoseErrorDetail::new(PoseErrorKind::Io(e))
        })
    })?;
    parse_pose(model, &text, Syntax::from_path(path), Some(&name))
}

/// An error at a key (path) and line.
fn at(key: String, line: Option<usize>, kind: PoseErrorKind) -> PoseError {
    PoseError::from(PoseErrorDetail {
        line,
        key: Some(key),
        ..PoseErrorDetail::new(kind)
    })
}

/// `section."key"`.
fn path(section: &str, key: &str) -> String {
    format!("{section}.{}", toml::Value::String(key.to_string()))
}

/// The edit distance between two strings (case-insensitive), for suggestions.
fn distance(a: &str, b: &str) -> usize {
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
pub fn resolve_body(model: &Model, key: &str) -> Result<usize, PoseErrorKind> {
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
    Err(PoseErrorKind::UnknownBody {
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

/// Check a list of numbers: exactly `expected` entries, all finite.
fn check_list(values: &[f64], expected: usize, what: &'static str) -> Result<(), PoseErrorKind> {
    if values.len() != expected {
        return Err(PoseErrorKind::WrongCount {
            what,
            expected,
            found: values.len(),
        });
    }
    check_finite(values)
}

fn check_finite(values: &[f64]) -> Result<(), PoseErrorKind> {
    match values.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(PoseErrorKind::NotFinite {
            index,
            value: values[index],
        }),
        None => Ok(()),
    }
}

fn body_label(model: &Model, k: usize) -> String {
    match model.body(k) {
        Some(b) => format!("body {k} ({})", b.name),
        None => format!("body {k}"),
    }
}

/// A vector of generalized quantities being filled (length 3N+3), with the key path that set
/// each entry, for the duplicate check.
struct Slots {
    values: Vec<f64>,
    seen: Vec<Option<String>>,
}

impl Slots {
    fn new(n_bodies: usize) -> Slots {
        Slots {
            values: vec![0.0; 3 * n_bodies + 3],
            seen: vec![None; 3 * n_bodies + 3],
        }
    }
}

/// How many times `key` came before in its section (0 the first time), counting this one.
fn occurrence<'a>(count: &mut HashMap<&'a str, usize>, key: &'a str) -> usize {
    let c = count.entry(key).or_insert(0);
    *c += 1;
    *c - 1
}

/// Resolve a section of body-keyed triplets into `out` (body k at 3k..3k+3), each value
/// multiplied by `factor`, refusing a body already set. A state file's body-keyed sections
/// (joint moments, speed rates) can use this.
fn body_triplets(
    model: &Model,
    lines: &Lines,
    section: &str,
    entries: &Entries<Vec<f64>>,
    what: &'static str,
    factor: f64,
    out: &mut Slots,
) -> Result<(), PoseError> {
    let mut count: HashMap<&str, usize> = HashMap::new();
    for (key, values) in &entries.0 {
        let p = path(section, key);
        let nth = occurrence(&mut count, key);
        let line = lines.entry(section, nth, key);
        let k = resolve_body(model, key).map_err(|e| at(p.clone(), line, e))?;
        check_list(values, 3, what).map_err(|e| at(p.clone(), line, e))?;
        if let Some(first) = out.seen[3 * k..3 * k + 3].iter().flatten().next() {
            return Err(at(
                p,
                line,
                PoseErrorKind::Duplicate {
                    what: body_label(model, k),
                    first: first.clone(),
                },
            ));
        }
        for (m, v) in values.iter().enumerate() {
            out.values[3 * k + m] = v * factor;
            out.seen[3 * k + m] = Some(p.clone());
        }
    }
    Ok(())
}

/// Resolve the root triplet (`root_position` or `root_velocity`) into out[0..3].
fn root_triplet(
    lines: &Lines,
    key: &str,
    values: &[f64],
    what: &'static str,
    factor: f64,
    out: &mut Slots,
) -> Result<(), PoseError> {
    check_list(values, 3, what).map_err(|e| at(key.to_string(), lines.top(key), e))?;
    for (m, v) in values.iter().enumerate() {
        out.values[m] = v * factor;
        out.seen[m] = Some(key.to_string());
    }
    Ok(())
}

fn unit(
    lines: &Lines,
    key: &str,
    name: Option<&str>,
    default: &str,
    f: fn(&str) -> Result<f64, UnitError>,
) -> Result<f64, PoseError> {
    f(name.unwrap_or(default)).map_err(|e| at(key.to_string(), lines.top(key), e.into()))
}

fn build(model: &Model, raw: &RawPose, lines: &Lines) -> Result<Pose, PoseError> {
    if let Some(f) = &raw.format {
        if f != FORMAT_TAG {
            return Err(at(
                "format".into(),
                lines.top("format"),
                PoseErrorKind::Format(f.clone()),
            ));
        }
    }
    let af = unit(
        lines,
        "units",
        raw.units.as_deref(),
        "deg",
        units::angle_factor,
    )?;
    let lf = unit(
        lines,
        "length_unit",
        raw.length_unit.as_deref(),
        "m",
        units::length_factor,
    )?;
    let n = model.len();
    let mut q = Slots::new(n);
    if let Some(b) = model.body(1) {
        q.values[..3].copy_from_slice(b.p_OjOk_J.as_slice());
    }
    if let Some(v) = &raw.root_position {
        root_triplet(lines, "root_position", v, "x, y, z of O1 in R", lf, &mut q)?;
    }
    if let Some(e) = &raw.angles {
        body_triplets(
            model,
            lines,
            "angles",
            e,
            "Bryant angles alpha, beta, gamma",
            af,
            &mut q,
        )?;
    }
    if let Some(e) = &raw.coordinates {
        coordinates(model, lines, e, af, lf, &mut q)?;
    }
    // Set by `root_position` or by `coordinates` `root.x` ...: either is named.
    if let Some(i) = (0..3).find(|&i| q.values[i].is_nan() || q.values[i].abs() > MAX_ROOT_POSITION)
    {
        let key = q.seen[i].clone().unwrap_or_else(|| "root_position".into());
        let line = if key == "root_position" {
            lines.top("root_position")
        } else {
            lines.top("coordinates")
        };
        return Err(at(
            key,
            line,
            PoseErrorKind::OutOfRange {
                value: q.values[i],
                max: MAX_ROOT_POSITION,
            },
        ));
    }
    let speeds = if raw.root_velocity.is_some() || raw.speeds.is_some() {
        let mut y = Slots::new(n);
        if let Some(v) = &raw.root_velocity {
            root_triplet(lines, "root_velocity", v, "velocity of O1 in R", lf, &mut y)?;
        }
        if let Some(e) = &raw.speeds {
            body_triplets(
                model,
                lines,
                "speeds",
                e,
                "angular velocity components in the lower body's frame",
                1.0,
                &mut y,
            )?;
        }
        Some(y.values)
    } else {
        None
    };
    // Every entry was checked finite and every length is 3N+3, so this cannot fail; map its
    // error anyway rather than panic.
    let q = q.values;
    let configuration = Configuration::from_coordinates(model, &q)
        .map_err(|e| PoseError::from(PoseErrorDetail::new(PoseErrorKind::Syntax(e.to_string()))))?;
    let speed_rates = if raw.root_acceleration.is_some() || raw.speed_rates.is_some() {
        let mut a = Slots::new(n);
        if let Some(v) = &raw.root_acceleration {
            root_triplet(
                lines,
                "root_acceleration",
                v,
                "acceleration of O1 in R",
                lf,
                &mut a,
            )?;
        }
        if let Some(e) = &raw.speed_rates {
            body_triplets(
                model,
                lines,
                "speed_rates",
                e,
                "angular acceleration components in the lower body's frame",
                1.0,
                &mut a,
            )?;
        }
        Some(a.values)
    } else {
        None
    };
    // Checked whether or not the file gives joint moments: an unknown value is a mistake either way.
    let in_body = match raw.joint_moment_frame.as_deref().unwrap_or("lower_body") {
        "lower_body" | "lower" => false,
        "body" => true,
        other => {
            return Err(at(
                "joint_moment_frame".into(),
                lines.top("joint_moment_frame"),
                PoseErrorKind::Frame {
                    name: other.into(),
                    expected: "\"lower_body\" or \"body\"",
                },
            ))
        }
    };
    let tau =
        if raw.root_force.is_some() || raw.root_moment.is_some() || raw.joint_moments.is_some() {
            let mut t = Slots::new(n);
            if let Some(v) = &raw.root_force {
                root_triplet(
                    lines,
                    "root_force",
                    v,
                    "force on B1 at O1, in R",
                    1.0,
                    &mut t,
                )?;
            }
            if let Some(v) = &raw.root_moment {
                check_list(v, 3, "moment on B1, in R")
                    .map_err(|e| at("root_moment".into(), lines.top("root_moment"), e))?;
                t.values[3..6].copy_from_slice(v);
                t.seen[3..6].fill(Some("root_moment".into()));
            }
            if let Some(e) = &raw.joint_moments {
                let mut moments = Slots::new(n);
                body_triplets(
                    model,
                    lines,
                    "joint_moments",
                    e,
                    "moment applied by the lower body, N m",
                    1.0,
                    &mut moments,
                )?;
                for k in 1..=n {
                    let m = Vector3::from_column_slice(&moments.values[3 * k..3 * k + 3]);
                    // Bk's frame to Bj's: M_J = S_JK M_K.
                    let m = if in_body {
                        configuration.S_JK[k - 1] * m
                    } else {
                        m
                    };
                    if moments.seen[3 * k].is_some() {
                        t.values[3 * k..3 * k + 3].copy_from_slice(m.as_slice());
                    }
                }
            }
            Some(t.values)
        } else {
            None
        };
    let gravity = match &raw.gravity {
        Some(v) => {
            check_list(v, 3, "gravity in R, m/s^2")
                .map_err(|e| at("gravity".into(), lines.top("gravity"), e))?;
            Vector3::new(v[0], v[1], v[2])
        }
        None => crate::dynamics::DEFAULT_GRAVITY,
    };
    let mut external = Vec::new();
    for (i, l) in raw.external_forces.iter().flatten().enumerate() {
        let key = format!("external_forces[{i}]");
        let line = lines.top("external_forces");
        let err = |e| at(key.clone(), line, e);
        let body = resolve_body(model, &l.body).map_err(err)?;
        let triple =
            |v: &Option<Vec<f64>>, what: &'static str, f: f64| -> Result<Vector3<f64>, PoseError> {
                match v {
                    None => Ok(Vector3::zeros()),
                    Some(v) => {
                        check_list(v, 3, what).map_err(|e| at(key.clone(), line, e))?;
                        Ok(Vector3::new(v[0], v[1], v[2]) * f)
                    }
                }
            };
        let frame = match l.frame.as_deref().unwrap_or("inertial") {
            "inertial" | "R" | "world" => LoadFrame::Inertial,
            "body" => LoadFrame::Body,
            other => {
                return Err(at(
                    key.clone(),
                    line,
                    PoseErrorKind::Frame {
                        name: other.into(),
                        expected: "\"inertial\" or \"body\"",
                    },
                ))
            }
        };
        external.push(ExternalLoad {
            body,
            p_OkP_K: triple(&l.point, "point in the body's frame", lf)?,
            force: triple(&l.force, "force, N", 1.0)?,
            moment: triple(&l.moment, "moment, N m", 1.0)?,
            frame,
        });
    }
    Ok(Pose {
        configuration,
        q,
        speeds,
        speed_rates,
        tau,
        external,
        gravity,
    })
}

fn coordinates(
    model: &Model,
    lines: &Lines,
    entries: &Entries<f64>,
    af: f64,
    lf: f64,
    q: &mut Slots,
) -> Result<(), PoseError> {
    let names = coordinate_names(model);
    let mut count: HashMap<&str, usize> = HashMap::new();
    for (key, value) in &entries.0 {
        let p = path("coordinates", key);
        let nth = occurrence(&mut count, key);
        let line = lines.entry("coordinates", nth, key);
        let err = |e| at(p.clone(), line, e);
        let unknown = |reason: String| {
            err(PoseErrorKind::UnknownCoordinate {
                key: key.clone(),
                reason,
            })
        };
        let Some((prefix, comp)) = key.trim().rsplit_once('.') else {
            return Err(unknown(format!(
                "expected <joint>.alpha, .beta or .gamma, or root.x, .y or .z (e.g. '{}', '{}')",
                names[names.len() - 2],
                names[2]
            )));
        };
        let (index, factor) = if prefix.trim().eq_ignore_ascii_case("root") {
            match comp {
                "x" => (0, lf),
                "y" => (1, lf),
                "z" => (2, lf),
                _ => return Err(unknown(format!("root has x, y and z, not '{comp}'"))),
            }
        } else {
            let k = resolve_body(model, prefix).map_err(err)?;
            let m = match comp {
                "alpha" => 0,
                "beta" => 1,
                "gamma" => 2,
                _ => {
                    return Err(unknown(format!(
                        "a joint has alpha, beta and gamma, not '{comp}'"
                    )))
                }
            };
            (3 * k + m, af)
        };
        check_finite(&[*value]).map_err(err)?;
        if let Some(first) = &q.seen[index] {
            return Err(err(PoseErrorKind::Duplicate {
                what: format!("coordinate {}", names[index]),
                first: first.clone(),
            }));
        }
        q.values[index] = value * factor;
        q.seen[index] = Some(p.clone());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::rotation::bryant_matrix;
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    fn male() -> Model {
        load_builtin("huston-male-50").unwrap()
    }

    const D: f64 = PI / 180.0;

    fn json(text: &str) -> Result<Pose, PoseError> {
        parse_pose(&male(), text, Syntax::Json, Some("p.json"))
    }

    fn toml(text: &str) -> Result<Pose, PoseError> {
        parse_pose(&male(), text, Syntax::Toml, Some("p.toml"))
    }

    #[test]
    fn minimal_json_form_verbatim() {
        let p = json(r#"{"units": "deg", "root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "lower left arm": [-30, 0, 0]}, "root_velocity": [0, 0, 0], "speeds": {"1": [0, 0, 1.5]}}"#).unwrap();
        assert_eq!(p.q.len(), 54);
        assert_eq!(&p.q[..3], &[0.0, 0.0, 1.0]);
        assert!((p.q[5] - PI / 2.0).abs() < 1e-15);
        assert!((p.q[15] + 30.0 * D).abs() < 1e-15);
        assert_eq!(p.configuration.p_OO1_0, Vector3::new(0.0, 0.0, 1.0));
        assert!((p.configuration.S_JK[0] - bryant_matrix(0.0, 0.0, PI / 2.0)).norm() < 1e-15);
        assert!((p.configuration.S_JK[4] - bryant_matrix(-30.0 * D, 0.0, 0.0)).norm() < 1e-15);
        let y = p.speeds.unwrap();
        assert_eq!(y.len(), 54);
        assert_eq!(y[5], 1.5);
        assert_eq!(y.iter().filter(|v| **v != 0.0).count(), 1);
    }

    #[test]
    fn toml_form_matches_json_form() {
        let t = toml(
            r#"
units = "deg"
root_position = [0, 0, 1.0]
root_velocity = [0, 0, 0]
[angles]
1 = [0, 0, 90]
"Lower Left Arm" = [-30, 0, 0]
[speeds]
pelvis = [0, 0, 1.5]
"#,
        )
        .unwrap();
        let j = json(r#"{"root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "left_elbow": [-30, 0, 0]}, "speeds": {"1": [0, 0, 1.5]}}"#).unwrap();
        assert_eq!(t, j);
    }

    #[test]
    fn defaults_are_the_reference_configuration_at_rest() {
        let m = male();
        let p = parse_pose(&m, "", Syntax::Toml, None).unwrap();
        assert_eq!(p.configuration, Configuration::reference(&m));
        assert_eq!(p.speeds, None);
        let p = json("{}").unwrap();
        assert_eq!(p.configuration, Configuration::reference(&m));
        // root_velocity alone gives speeds.
        let p = json(r#"{"root_velocity": [1, 0, 0]}"#).unwrap();
        assert_eq!(p.speeds.unwrap()[0], 1.0);
    }

    #[test]
    fn radians_lengths_and_named_coordinates() {
        let p = toml(
            r#"
format = "soma-pose/1"
units = "rad"
length_unit = "ft"
root_position = [1, 2, 3]
root_velocity = [1, 0, 0]
coordinates = { "left_elbow.beta" = 0.5, "root.z" = 1.0, "upper left arm.alpha" = 0.25 }
"#,
        )
        .err()
        .unwrap();
        // root.z and root_position both set O1's z.
        assert!(
            matches!(p.kind, PoseErrorKind::Duplicate { ref first, .. } if first == "root_position"),
            "{p}"
        );
        let p = toml(
            r#"
units = "rad"
length_unit = "ft"
root_velocity = [1, 0, 0]
speeds = { 5 = [0, 2, 0] }
coordinates = { "left_elbow.beta" = 0.5, "root.z" = 1.0, "upper left arm.alpha" = 0.25, "Root.x" = -2 }
"#,
        )
        .unwrap();
        assert_eq!(p.q[2], 0.3048);
        assert_eq!(p.q[0], -2.0 * 0.3048);
        assert_eq!(p.q[1], 0.0);
        assert_eq!(p.q[16], 0.5);
        assert_eq!(p.q[12], 0.25);
        let y = p.speeds.unwrap();
        assert_eq!(y[0], 0.3048);
        assert_eq!(y[16], 2.0); // speeds are rad/s whatever `units` says
        let p = toml("coordinates = { \"left_elbow.beta\" = 30 }").unwrap();
        assert!((p.q[16] - 30.0 * D).abs() < 1e-15);
        // A coordinate next to the angles of another body.
        let p = toml("angles = { 4 = [90, 0, 0] }\ncoordinates = { \"left_elbow.beta\" = 30 }")
            .unwrap();
        assert!((p.q[12] - PI / 2.0).abs() < 1e-15);
    }

    fn err_json(text: &str) -> PoseError {
        json(text).unwrap_err()
    }

    fn err_toml(text: &str) -> PoseError {
        toml(text).unwrap_err()
    }

    /// 100 000 keys: the quadratic reader (a scan of the text per key) took over 20 s; the
    /// linear one takes a fraction of a second. The bound is far from both.
    #[test]
    fn pose_with_100000_keys_reports_its_first_key_quickly() {
        let n = 100_000;
        let mut toml_text = String::from("[angles]\na_nobody = [0, 0, 0]\n");
        let mut json_text = String::from("{\"angles\": {\"a_nobody\": [0, 0, 0]");
        for i in 0..n {
            toml_text.push_str(&format!("k{i} = [0, 0, 0]\n"));
            json_text.push_str(&format!(",\n\"k{i}\": [0, 0, 0]"));
        }
        json_text.push_str("}}");
        for (text, syntax) in [(&toml_text, Syntax::Toml), (&json_text, Syntax::Json)] {
            let start = std::time::Instant::now();
            let e = parse_pose(&male(), text, syntax, Some("big")).unwrap_err();
            let took = start.elapsed();
            assert!(
                matches!(&e.kind, PoseErrorKind::UnknownBody { key, .. } if key == "a_nobody"),
                "{e}"
            );
            assert_eq!(
                e.line,
                Some(if syntax == Syntax::Toml { 2 } else { 1 }),
                "{e}"
            );
            assert!(took.as_secs_f64() < 5.0, "{syntax:?}: {took:?}");
        }
    }

    #[test]
    fn root_position_1e300_is_an_error() {
        let e = err_toml("root_position = [1e300, 0, 0]\n");
        assert_eq!(e.key.as_deref(), Some("root_position"));
        assert_eq!(e.line, Some(1));
        assert!(
            e.to_string()
                .contains("1e300 m is beyond the bound of 1e6 m"),
            "{e}"
        );
        assert!(toml("root_position = [1e5, 0, 0]\n").is_ok());
        let e = err_toml("[coordinates]\n\"root.y\" = -2e6\n");
        assert_eq!(e.key.as_deref(), Some("coordinates.\"root.y\""), "{e}");
    }

    #[test]
    fn joint_moment_frame_sideways_is_an_error_without_joint_moments() {
        let e = err_toml("joint_moment_frame = \"sideways\"\n");
        assert!(
            matches!(&e.kind, PoseErrorKind::Frame { name, .. } if name == "sideways"),
            "{e}"
        );
        assert_eq!(e.key.as_deref(), Some("joint_moment_frame"));
        assert_eq!(e.line, Some(1));
        assert!(toml("joint_moment_frame = \"body\"\n").is_ok());
    }

    #[test]
    fn unknown_body_or_joint_names_valid_ones() {
        let e = err_toml("[angles]\n\"lower left legg\" = [1, 2, 3]\n");
        assert!(matches!(e.kind, PoseErrorKind::UnknownBody { .. }));
        assert_eq!(e.line, Some(2));
        assert_eq!(e.key.as_deref(), Some("angles.\"lower left legg\""));
        let s = e.to_string();
        assert!(s.starts_with("p.toml:2: angles.\"lower left legg\": unknown body or joint 'lower left legg' (did you mean 'lower left leg'?); model 'huston-male-50' has bodies 1 to 17, named 'lower torso (pelvis)'"), "{s}");
        assert!(
            s.contains("with joints 'pelvis', 'lumbar', 'thoracic', ..."),
            "{s}"
        );
        let e = err_json(
            "{\n  \"speeds\": {\n    \"1\": [0, 0, 1],\n    \"left_elbw\": [0, 1, 0]\n  }\n}",
        );
        assert_eq!(e.line, Some(4));
        assert!(e.to_string().contains("did you mean 'left_elbow'"), "{e}");
        let e = err_json(r#"{"angles": {"18": [0, 0, 0]}}"#);
        assert!(e.to_string().contains("bodies 1 to 17"), "{e}");
        let e = err_json(r#"{"angles": {"0": [0, 0, 0]}}"#);
        assert!(matches!(e.kind, PoseErrorKind::UnknownBody { .. }));
        let e = err_toml("coordinates = { \"left_knuckle.beta\" = 3 }");
        assert!(matches!(e.kind, PoseErrorKind::UnknownBody { .. }), "{e}");
    }

    #[test]
    fn lines_in_toml_tables_whatever_the_key_order() {
        let e = err_toml("[speeds]\nleft_shoulder = [0, 0, 1]\nleft_elbw = [0, 1, 0]\n");
        assert_eq!(e.line, Some(3));
        let e = err_json("{\"angles\": {\"5\": [1, 2, 3],\n\"5\": [1, 2]}}");
        assert_eq!(e.line, Some(2));
    }

    #[test]
    fn unknown_coordinate() {
        for key in ["left_elbow.delta", "root.w", "left_elbow"] {
            let e = err_toml(&format!("coordinates = {{ \"{key}\" = 3 }}"));
            assert!(
                matches!(e.kind, PoseErrorKind::UnknownCoordinate { .. }),
                "{e}"
            );
            assert_eq!(e.line, Some(1));
        }
    }

    #[test]
    fn wrong_number_of_angles() {
        let e = err_json("{\"angles\": {\n\"5\": [10, 20]}}");
        assert_eq!(
            e.kind,
            PoseErrorKind::WrongCount {
                what: "Bryant angles alpha, beta, gamma",
                expected: 3,
                found: 2
            }
        );
        assert_eq!(e.line, Some(2));
        assert_eq!(
            e.to_string(),
            "p.json:2: angles.\"5\": expected 3 numbers (Bryant angles alpha, beta, gamma), found 2"
        );
        let e = err_toml("root_position = [0, 1]");
        assert!(matches!(e.kind, PoseErrorKind::WrongCount { found: 2, .. }));
        assert_eq!(e.key.as_deref(), Some("root_position"));
        let e = err_toml("root_velocity = [0, 1, 2, 3]");
        assert!(matches!(e.kind, PoseErrorKind::WrongCount { found: 4, .. }));
        let e = err_toml("speeds = { 3 = [] }");
        assert!(matches!(e.kind, PoseErrorKind::WrongCount { found: 0, .. }));
    }

    #[test]
    fn nan_and_infinity_are_rejected() {
        let e = err_toml("\n[angles]\n5 = [0, nan, 0]\n");
        assert!(matches!(e.kind, PoseErrorKind::NotFinite { index: 1, .. }));
        assert_eq!(e.line, Some(3));
        assert!(e.to_string().contains("NaN is not a finite number"), "{e}");
        let e = err_toml("root_position = [0, 0, inf]");
        assert!(matches!(e.kind, PoseErrorKind::NotFinite { index: 2, .. }));
        let e = err_toml("coordinates = { \"root.x\" = -inf }");
        assert!(matches!(e.kind, PoseErrorKind::NotFinite { .. }));
        let e = err_toml("speeds = { 1 = [nan, 0, 0] }");
        assert!(matches!(e.kind, PoseErrorKind::NotFinite { .. }));
        // JSON has no NaN: a syntax error; an overflowing number too.
        let e = err_json(r#"{"angles": {"5": [NaN, 0, 0]}}"#);
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
        let e = err_json(r#"{"angles": {"5": [1e999, 0, 0]}}"#);
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)), "{e}");
    }

    #[test]
    fn unknown_units() {
        let e = err_toml("\nunits = \"grad\"");
        assert!(matches!(e.kind, PoseErrorKind::Unit(_)));
        assert_eq!(e.line, Some(2));
        assert_eq!(
            e.to_string(),
            "p.toml:2: units: unknown angle unit 'grad' (known: deg, rad)"
        );
        let e = err_json("{\"length_unit\": \"furlong\"}");
        assert!(e
            .to_string()
            .starts_with("p.json:1: length_unit: unknown length unit 'furlong'"));
        let e = err_json("{\"format\": \"soma-pose/9\"}");
        assert!(matches!(e.kind, PoseErrorKind::Format(_)));
    }

    #[test]
    fn a_body_given_twice() {
        let e =
            err_json("{\"angles\": {\n  \"5\": [1, 2, 3],\n  \"lower left arm\": [0, 0, 0]\n}}");
        assert_eq!(
            e.to_string(),
            "p.json:3: angles.\"lower left arm\": body 5 (lower left arm) is given twice: also as angles.\"5\""
        );
        // The same key twice in JSON.
        let e = err_json(r#"{"speeds": {"5": [1, 2, 3], "5": [0, 0, 0]}}"#);
        assert!(matches!(e.kind, PoseErrorKind::Duplicate { .. }));
        // By joint name and by name, in TOML.
        let e = err_toml("[angles]\nleft_elbow = [1, 2, 3]\n\"LOWER LEFT ARM\" = [0, 0, 0]\n");
        assert!(matches!(e.kind, PoseErrorKind::Duplicate { .. }));
        // In angles and in coordinates.
        let e = err_toml("angles = { 5 = [1, 2, 3] }\ncoordinates = { \"left_elbow.gamma\" = 3 }");
        assert_eq!(
            e.kind,
            PoseErrorKind::Duplicate {
                what: "coordinate left_elbow.gamma".into(),
                first: "angles.\"5\"".into()
            }
        );
        assert_eq!(e.line, Some(2));
        // The same key twice in TOML is a syntax error.
        let e = err_toml("[angles]\n5 = [1, 2, 3]\n5 = [1, 2, 3]\n");
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
        assert_eq!(e.line, Some(3));
    }

    #[test]
    fn syntax_errors_and_unknown_keys() {
        let e = err_toml("angles = { 5 = [1, 2, 3] \n");
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
        assert!(e.line.is_some());
        let e = err_json("{\"angles\": {\"5\": [1, 2, 3]}");
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
        assert!(!e.to_string().contains(" at line "), "{e}");
        let e = err_toml("\nangle = { 5 = [1, 2, 3] }");
        assert!(
            e.to_string()
                .starts_with("p.toml:2:1: unknown field `angle`, expected one of"),
            "{e}"
        );
        let e = err_json("{\"speed\": {}}");
        assert!(e.to_string().contains("unknown field `speed`"), "{e}");
        let e = err_toml("angles = { 5 = \"up\" }");
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)), "{e}");
        let e = err_toml("angles = [1, 2, 3]");
        assert!(
            e.to_string().contains("a table keyed by body number"),
            "{e}"
        );
        let e = err_toml("units = 3");
        assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
    }

    #[test]
    fn load_from_disk_and_missing_files() {
        let m = male();
        let dir = std::env::temp_dir().join(format!("soma-pose-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("p.json");
        std::fs::write(&f, r#"{"angles": {"4": [90, 0, 0]}}"#).unwrap();
        let p = load_pose(&m, &f).unwrap();
        assert!((p.q[12] - PI / 2.0).abs() < 1e-15);
        let f = dir.join("p.toml");
        std::fs::write(&f, "angles = { 4 = [90, 0, 0] }").unwrap();
        assert_eq!(load_pose(&m, &f).unwrap(), p);
        let e = load_pose(&m, &dir.join("nope.toml")).unwrap_err();
        assert!(matches!(e.kind, PoseErrorKind::Io(_)));
        assert!(e.to_string().contains("nope.toml: cannot read the file"));
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn examples_load_with_the_default_model() {
        let m = male();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/poses");
        let mut count = 0;
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            load_pose(&m, &p).unwrap_or_else(|e| panic!("{e}"));
            count += 1;
        }
        assert!(count >= 3);
        let s = load_pose(&m, &dir.join("spinning.json")).unwrap();
        assert!(s.speeds.is_some());
    }

    #[test]
    fn json_null_is_absent() {
        let p = json(r#"{"format": null, "units": null, "length_unit": null, "root_position": null, "angles": null, "coordinates": null, "root_velocity": null, "speeds": null}"#).unwrap();
        assert_eq!(p, json("{}").unwrap());
    }

    /// The keys of the reader, the schema and the documentation agree.
    #[test]
    fn schema_and_doc_name_every_key() {
        const KEYS: [&str; 16] = [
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
        ];
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
        let schema: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(root.join("pose.schema.json")).unwrap())
                .unwrap();
        let mut props: Vec<&str> = schema["properties"]
            .as_object()
            .unwrap()
            .keys()
            .map(String::as_str)
            .collect();
        props.sort();
        let mut keys = KEYS.to_vec();
        keys.sort();
        assert_eq!(props, keys);
        assert_eq!(schema["additionalProperties"], false);
        assert_eq!(schema["properties"]["format"]["enum"][0], FORMAT_TAG);
        // The reader knows exactly these keys: its unknown-key message lists them.
        let e = err_toml("nope = 1");
        for k in KEYS {
            assert!(e.to_string().contains(&format!("`{k}`")), "{e}");
        }
        let doc = std::fs::read_to_string(root.join("pose-format.md")).unwrap();
        for k in KEYS {
            assert!(doc.contains(&format!("| `{k}` |")), "pose-format.md: {k}");
        }
        // The doc's minimal example is the one every reader accepts.
        let start = doc.find("```json\n").unwrap() + 8;
        let end = start + doc[start..].find("```").unwrap();
        json(&doc[start..end]).unwrap();
        let start = doc.find("```toml\n").unwrap() + 8;
        let end = start + doc[start..].find("```").unwrap();
        let minimal = r#"{"units": "deg", "root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "lower left arm": [-30, 0, 0]}, "root_velocity": [0, 0, 0], "speeds": {"1": [0, 0, 1.5]}}"#;
        assert_eq!(toml(&doc[start..end]).unwrap(), json(minimal).unwrap());
    }

    #[test]
    fn result_is_small() {
        assert!(std::mem::size_of::<PoseError>() <= 16);
    }

    #[test]
    fn state_file_keys() {
        let t = r#"{"angles": {"left_shoulder": [90, 0, 0]},
            "speeds": {"5": [0, 1, 0]},
            "root_acceleration": [0, 0, 1],
            "speed_rates": {"left_elbow": [0, 2, 0]},
            "root_force": [0, 0, 800],
            "joint_moments": {"left_elbow": [1, 2, 3]},
            "external_forces": [{"body": "right foot", "point": [0.1, 0, -0.05], "force": [0, 0, 400], "frame": "inertial"}],
            "gravity": [0, 0, -9.81]}"#;
        let p = json(t).unwrap();
        let yd = p.speed_rates.unwrap();
        assert_eq!(yd[2], 1.0);
        assert_eq!(yd[16], 2.0);
        let tau = p.tau.unwrap();
        assert_eq!(tau[2], 800.0);
        assert_eq!(&tau[15..18], &[1.0, 2.0, 3.0]);
        assert_eq!(p.external.len(), 1);
        assert_eq!(p.external[0].body, 14);
        assert_eq!(p.gravity.z, -9.81);
        // In the body's frame: the upper arm is turned 90° about X, so a moment about the
        // forearm's... the elbow joint (body 5, lower body 4) is not rotated; use the shoulder.
        let t = r#"{"angles": {"left_shoulder": [90, 0, 0]}, "joint_moment_frame": "body",
            "joint_moments": {"left_shoulder": [0, 1, 0]}}"#;
        let tau = json(t).unwrap().tau.unwrap();
        // S_JK = Rx(90°): the body's y axis is the chest's z axis.
        assert!(
            (tau[12] - 0.0).abs() < 1e-12
                && (tau[13]).abs() < 1e-12
                && (tau[14] - 1.0).abs() < 1e-12,
            "{tau:?}"
        );
        let e =
            err_json(r#"{"joint_moment_frame": "sideways", "joint_moments": {"5": [0, 0, 0]}}"#);
        assert!(e.to_string().contains("unknown frame 'sideways'"), "{e}");
        let e = err_json(r#"{"external_forces": [{"body": "tail", "force": [0, 0, 1]}]}"#);
        assert!(e.to_string().contains("external_forces[0]"), "{e}");
        let e = err_json(r#"{"speed_rates": {"5": [0, 0]}}"#);
        assert!(e.to_string().contains("expected 3 numbers"), "{e}");
        let e = err_json(r#"{"gravity": [0, 0]}"#);
        assert!(e.to_string().contains("gravity"), "{e}");
    }
}
