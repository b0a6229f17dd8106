//! The soma model file format (TOML, JSON accepted): documented in `docs/model-format.md`, with
//! a JSON Schema in `docs/model.schema.json`.
//!
//! Units are declared in the file (`[units]`): SI by default; lengths in m, cm, mm, ft or in;
//! masses in kg, g, lb or slug; inertias in any `<mass> <length>^2`. Values are converted to SI
//! once, here; everything after this module is SI.

use super::{Body, BuildError, Erratum, Model, ModelInfo, ModelRule, Provenance};
use crate::inertia::{Inertia, Tolerance};
use crate::io::located::{column_of, line_of, Located, Place, SourceMap};
use crate::io::read::{read_text, ReadError, TEXT_CAP};
use crate::units::{self, UnitError};
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use thiserror::Error;

/// The format tag a model file may carry as `format = "soma-model/1"`.
pub const FORMAT_TAG: &str = "soma-model/1";

/// What went wrong in a model file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FileErrorKind {
    /// The file cannot be read (missing, a symbolic link loop, not a regular file, too large).
    #[error("cannot read the file: {0}")]
    Io(#[from] ReadError),
    /// A name that is neither a model file nor a built-in model (`file_checked`: a bare name,
    /// for which no file was found either; false for `builtin:NAME`).
    #[error("{}not a built-in model (built-ins: {builtins})", if *.file_checked { "no such file, and " } else { "" })]
    NotBuiltin {
        /// Whether a file of that name was looked for.
        file_checked: bool,
        /// The built-in names, comma-separated.
        builtins: String,
    },
    /// TOML or JSON syntax, a missing or unknown field, a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// An unknown unit.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A rule of the model (mass, inertia, numbering, names).
    #[error(transparent)]
    Rule(#[from] ModelRule),
    /// An unsupported format tag.
    #[error("unsupported format '{0}' (this soma reads '{FORMAT_TAG}')")]
    Format(String),
}

/// A model file that cannot be loaded: the file, the line (where the parser knows it), the body,
/// the field (`key`) and the rule (`kind`). The details are boxed; read them through `Deref`:
/// `err.line`, `err.body`, `err.key`, `err.kind`.
pub type ModelFileError = Located<FileErrorKind>;

pub use crate::io::located::Syntax;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawModel {
    format: Option<String>,
    name: String,
    #[serde(default)]
    description: String,
    #[serde(default)]
    provenance: RawProvenance,
    #[serde(default)]
    units: RawUnits,
    #[serde(default)]
    tolerance: RawTolerance,
    body: Vec<RawBody>,
    #[serde(default)]
    erratum: Vec<RawErratum>,
    #[serde(default)]
    landmark: Vec<RawLandmark>,
    /// "free" (default) or "pinned".
    root: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLandmark {
    name: String,
    body: usize,
    #[serde(deserialize_with = "triple")]
    position: [f64; 3],
    note: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProvenance {
    source: Option<String>,
    tables: Option<String>,
    pages: Option<String>,
    notes: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnits {
    length: Option<String>,
    mass: Option<String>,
    inertia: Option<String>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawTolerance {
    /// Half a unit of the last printed digit of the inertia values, in the file's inertia unit.
    inertia_rounding: Option<f64>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBody {
    number: usize,
    name: String,
    lower_body: usize,
    mass: f64,
    #[serde(deserialize_with = "triple")]
    origin: [f64; 3],
    #[serde(deserialize_with = "triple")]
    mass_center: [f64; 3],
    inertia: RawInertia,
    source: Option<String>,
    #[serde(default)]
    printed: BTreeMap<String, f64>,
    joint: Option<String>,
}

/// An `[x, y, z]` array of exactly three numbers ("expected 3 numbers, found 4", as the pose and
/// scenario readers say; serde's `[f64; 3]` would silently drop a fourth entry in TOML).
fn triple<'de, D: serde::Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; 3]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::custom(format!("expected 3 numbers [x, y, z], found {}", v.len()))
    })
}

/// The largest accepted `inertia_rounding`, kg m^2 (after unit conversion): the rounding of a
/// printed table is a few units of its last digit, far below this. A larger value would turn the
/// inertia rules off (an infinite or NaN one disables them all).
pub const MAX_INERTIA_ROUNDING: f64 = 1e-3;

#[derive(Debug, Deserialize)]
#[serde(untagged)]
enum RawInertia {
    Diagonal([f64; 3]),
    Matrix([[f64; 3]; 3]),
    /// `{ xx, yy, zz, xy, xz, yz }`: a table only (a map, so that an array of 4 to 6 numbers is
    /// not silently read as one), checked in `elements`.
    Elements(BTreeMap<String, f64>),
}

/// The matrix elements of an `inertia = { xx = .., .. }` table; products default to 0.
fn elements(map: &BTreeMap<String, f64>) -> Result<Inertia, String> {
    const KEYS: [&str; 6] = ["xx", "yy", "zz", "xy", "xz", "yz"];
    if let Some(k) = map.keys().find(|k| !KEYS.contains(&k.as_str())) {
        return Err(format!(
            "unknown inertia element `{k}`, expected one of `xx`, `yy`, `zz`, `xy`, `xz`, `yz`"
        ));
    }
    let get = |k: &str, required: bool| match map.get(k) {
        Some(v) => Ok(*v),
        None if required => Err(format!("missing inertia element `{k}`")),
        None => Ok(0.0),
    };
    Ok(Inertia::from_elements(
        get("xx", true)?,
        get("yy", true)?,
        get("zz", true)?,
        get("xy", false)?,
        get("xz", false)?,
        get("yz", false)?,
    ))
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct RawErratum {
    table: Option<String>,
    body: Option<usize>,
    cell: String,
    printed: Option<f64>,
    used: Option<f64>,
    decision: String,
    reason: String,
}

/// The [[body]] table (1-based, in file order) that the byte offset falls in, if any: the
/// number of `[[body]]` headers before it, provided no other table header came after the last.
fn body_at(text: &str, offset: usize) -> Option<usize> {
    let mut count = 0;
    let mut inside = false;
    for (start, line) in text.split_inclusive('\n').scan(0, |pos, l| {
        let s = *pos;
        *pos += l.len();
        Some((s, l))
    }) {
        if start > offset {
            break;
        }
        let t = line.trim();
        if t.starts_with("[[body]]") {
            count += 1;
            inside = true;
        } else if t.starts_with('[') {
            inside = false;
        }
    }
    inside.then_some(count)
}

/// Parse a model file's text. `file` names the file in error messages.
pub fn parse_model(
    text: &str,
    syntax: Syntax,
    file: Option<&str>,
) -> Result<Model, ModelFileError> {
    let with_file = |e: ModelFileError| e.in_file(file);
    let raw: RawModel = match syntax {
        Syntax::Toml => toml::from_str(text).map_err(|e| {
            let mut err = ModelFileError::new(FileErrorKind::Syntax(e.message().to_string()));
            if let Some(span) = e.span() {
                err.line = Some(line_of(text, span.start));
                err.column = Some(column_of(text, span.start));
                err.body = body_at(text, span.start);
            }
            with_file(err)
        })?,
        Syntax::Json => serde_json::from_str(text).map_err(|e| {
            let mut err = ModelFileError::new(FileErrorKind::Syntax(e.to_string()));
            if e.line() > 0 {
                err.line = Some(e.line());
                err.column = Some(e.column());
            }
            with_file(err)
        })?,
    };
    let lines = LazyLines {
        text,
        syntax,
        cell: std::cell::OnceCell::new(),
    };
    build(raw, &lines).map_err(with_file)
}

/// The [`SourceMap`] of a text, made only when an error needs it (a second pass over the
/// text, which would cost as much as the parse itself on every valid file).
struct LazyLines<'a> {
    text: &'a str,
    syntax: Syntax,
    cell: std::cell::OnceCell<SourceMap>,
}

impl LazyLines<'_> {
    fn map(&self) -> &SourceMap {
        self.cell
            .get_or_init(|| SourceMap::new(self.text, self.syntax))
    }

    /// The line of a key path, TOML only (the JSON reader has always named the body's line
    /// only: its messages stay as they were).
    fn key(&self, path: &str) -> Option<usize> {
        match self.syntax {
            Syntax::Toml => self.map().key_line(path),
            Syntax::Json => None,
        }
    }

    /// The line of body `index` (0-based, in file order): its table (TOML) or its `"number"`
    /// key (JSON).
    fn body(&self, index: usize) -> Option<usize> {
        match self.syntax {
            Syntax::Toml => self.map().key_line(&format!("body[{index}]")),
            Syntax::Json => self.map().key_line(&format!("body[{index}].number")),
        }
    }

    /// The line of field `field` of body `index`, else the body's line.
    fn body_field(&self, index: usize, field: Option<&str>) -> Option<usize> {
        field
            .and_then(|f| self.key(&format!("body[{index}].{f}")))
            .or_else(|| self.body(index))
    }
}

/// Read and parse a model file; TOML unless the name ends in `.json`.
pub fn load_model(path: &Path) -> Result<Model, ModelFileError> {
    read_model(path).map(|(m, _)| m)
}

/// Read and parse a model file (as [`load_model`]); also returns the text read, the very
/// bytes the model was built from (for [`content_hash`]).
pub fn read_model(path: &Path) -> Result<(Model, String), ModelFileError> {
    let name = path.display().to_string();
    let text = read_text(path, TEXT_CAP)
        .map_err(|e| ModelFileError::new(FileErrorKind::Io(e)).in_file(Some(&name)))?;
    let model = parse_model(&text, Syntax::from_path(path), Some(&name))?;
    Ok((model, text))
}

/// The content hash of a model file's bytes: 64-bit FNV-1a, written `fnv1a64:` and 16 hex
/// digits. It tells whether a file is the one a run used (not a cryptographic hash).
pub fn content_hash(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("fnv1a64:{h:016x}")
}

/// Where a model came from: a built-in or a model file, and the content hash of the text it
/// was built from. Written into a results folder's `summary.json` (`run.model_source`,
/// `run.model_hash`) so that the run's model can be found again.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ModelSource {
    /// `builtin:NAME`, or the model file's absolute path.
    pub source: String,
    /// [`content_hash`] of the built-in's or the file's text.
    pub hash: String,
}

impl ModelSource {
    /// The source of the built-in model `b`.
    pub fn builtin(b: &crate::anthropometry::Builtin) -> ModelSource {
        ModelSource {
            source: format!("{BUILTIN_PREFIX}{}", b.name),
            hash: content_hash(b.text.as_bytes()),
        }
    }

    /// The source of a model read from `path` with the text `text`: the path made absolute
    /// (from the current folder; not resolving links).
    pub fn file(path: &Path, text: &str) -> ModelSource {
        let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_path_buf());
        ModelSource {
            source: abs.display().to_string(),
            hash: content_hash(text.as_bytes()),
        }
    }
}

/// The prefix of a built-in model's [`ModelSource::source`] (the one `builtin:` of
/// [`crate::io::read`]).
pub use crate::io::read::BUILTIN_PREFIX;

fn unit_error(e: UnitError, lines: &LazyLines, key: &str) -> ModelFileError {
    let field = format!("units.{}", e.kind);
    ModelFileError::new(FileErrorKind::Unit(e))
        .at_line(lines.key(&format!("units.{key}")))
        .at_key(Some(&field))
}

fn build(raw: RawModel, lines: &LazyLines) -> Result<Model, ModelFileError> {
    if let Some(f) = &raw.format {
        if f != FORMAT_TAG {
            return Err(ModelFileError::new(FileErrorKind::Format(f.clone())));
        }
    }
    let lf = units::length_factor(raw.units.length.as_deref().unwrap_or("m"))
        .map_err(|e| unit_error(e, lines, "length"))?;
    let mf = units::mass_factor(raw.units.mass.as_deref().unwrap_or("kg"))
        .map_err(|e| unit_error(e, lines, "mass"))?;
    let inf = match &raw.units.inertia {
        Some(s) => units::inertia_factor(s).map_err(|e| unit_error(e, lines, "inertia"))?,
        None => mf * lf * lf,
    };
    let tolerance = match raw.tolerance.inertia_rounding {
        None => None,
        Some(h) => {
            let si = h * inf;
            if !(si.is_finite() && (0.0..=MAX_INERTIA_ROUNDING).contains(&si)) {
                const KEY: &str = "tolerance.inertia_rounding";
                return Err(ModelFileError::new(FileErrorKind::Syntax(format!(
                    "{h} (= {si:e} kg m^2) is not a rounding: it must be a finite number from 0 to {MAX_INERTIA_ROUNDING:e} kg m^2 (a larger one would turn the inertia rules off)"
                )))
                .at_line(lines.key(KEY))
                .at_key(Some(KEY)));
            }
            Some(Tolerance::printed(si))
        }
    };
    let mut bodies = Vec::with_capacity(raw.body.len());
    for (index, rb) in raw.body.into_iter().enumerate() {
        let inertia = match rb.inertia {
            RawInertia::Diagonal([a, b, c]) => Inertia::from_diagonal(a, b, c),
            RawInertia::Matrix(m) => {
                Inertia::from_matrix(nalgebra::Matrix3::from_fn(|r, c| m[r][c]))
            }
            RawInertia::Elements(e) => elements(&e).map_err(|msg| {
                ModelFileError::from(Place {
                    line: lines.body_field(index, Some("inertia")),
                    body: Some(rb.number),
                    name: Some(rb.name.clone()),
                    key: Some("inertia".into()),
                    ..Place::new(FileErrorKind::Syntax(msg))
                })
            })?,
        };
        bodies.push(Body {
            number: rb.number,
            name: rb.name.trim().to_string(),
            lower: rb.lower_body,
            p_OjOk_J: Vector3::from(rb.origin) * lf,
            mass: rb.mass * mf,
            p_OkGk_K: Vector3::from(rb.mass_center) * lf,
            I_Gk_K: Inertia::from_matrix(inertia.matrix * inf),
            source: rb.source,
            printed: rb.printed.into_iter().collect(),
            joint: rb.joint.unwrap_or_default().trim().to_string(),
        });
    }
    let info = ModelInfo {
        name: raw.name,
        description: raw.description,
        provenance: Provenance {
            source: raw.provenance.source,
            tables: raw.provenance.tables,
            pages: raw.provenance.pages,
            notes: raw.provenance.notes,
        },
        errata: raw
            .erratum
            .into_iter()
            .map(|e| Erratum {
                table: e.table,
                body: e.body,
                cell: e.cell,
                printed: e.printed,
                used: e.used,
                decision: e.decision,
                reason: e.reason,
            })
            .collect(),
        tolerance,
        root: match raw.root.as_deref().unwrap_or("free") {
            "free" => super::RootJoint::Free,
            "pinned" => super::RootJoint::Pinned,
            other => {
                return Err(ModelFileError::new(FileErrorKind::Syntax(format!(
                    "root = '{other}': expected \"free\" (six degrees of freedom) or \"pinned\" (O1 fixed in R)"
                ))))
            }
        },
        landmarks: raw
            .landmark
            .into_iter()
            .map(|l| super::Landmark {
                name: l.name,
                body: l.body,
                p_OkP_K: Vector3::from(l.position) * lf,
                note: l.note,
            })
            .collect(),
    };
    // Position in the file of each body, for the error's line (bodies are in file order).
    let numbers: Vec<usize> = bodies.iter().map(|b| b.number).collect();
    Model::new(info, bodies).map_err(|e: BuildError| {
        let idx = e.body.and_then(|k| numbers.iter().position(|&n| n == k));
        ModelFileError::from(Place {
            line: idx.and_then(|i| lines.body_field(i, e.field)),
            body: e.body,
            name: e.name,
            key: e.field.map(str::to_string),
            ..Place::new(FileErrorKind::Rule(e.rule))
        })
    })
}

/// Write a model in the soma model format (TOML, SI units), so that it loads back as it is.
pub fn to_toml(model: &Model) -> String {
    use std::fmt::Write;
    let q = |s: &str| toml::Value::String(s.to_string()).to_string();
    let mut s = String::new();
    let _ = writeln!(s, "format = {}", q(FORMAT_TAG));
    let _ = writeln!(s, "name = {}", q(model.name()));
    let _ = writeln!(s, "description = {}", q(model.description()));
    if model.root() == super::RootJoint::Pinned {
        let _ = writeln!(s, "root = \"pinned\"");
    }
    let p = model.provenance();
    let _ = writeln!(s, "\n[provenance]");
    for (k, v) in [
        ("source", &p.source),
        ("tables", &p.tables),
        ("pages", &p.pages),
        ("notes", &p.notes),
    ] {
        if let Some(v) = v {
            let _ = writeln!(s, "{k} = {}", q(v));
        }
    }
    let _ = writeln!(
        s,
        "\n[units]\nlength = \"m\"\nmass = \"kg\"\ninertia = \"kg m^2\""
    );
    let v3 = |v: &Vector3<f64>| format!("[{:?}, {:?}, {:?}]", v.x, v.y, v.z);
    for b in model.bodies() {
        let _ = writeln!(s, "\n[[body]]");
        let _ = writeln!(s, "number = {}", b.number);
        let _ = writeln!(s, "name = {}", q(&b.name));
        let _ = writeln!(s, "lower_body = {}", b.lower);
        let _ = writeln!(s, "mass = {:?}", b.mass);
        let _ = writeln!(s, "origin = {}", v3(&b.p_OjOk_J));
        let _ = writeln!(s, "mass_center = {}", v3(&b.p_OkGk_K));
        let m = &b.I_Gk_K.matrix;
        let _ = writeln!(
            s,
            "inertia = {{ xx = {:?}, yy = {:?}, zz = {:?}, xy = {:?}, xz = {:?}, yz = {:?} }}",
            m[(0, 0)],
            m[(1, 1)],
            m[(2, 2)],
            m[(0, 1)],
            m[(0, 2)],
            m[(1, 2)]
        );
        let _ = writeln!(s, "joint = {}", q(&b.joint));
        if let Some(src) = &b.source {
            let _ = writeln!(s, "source = {}", q(src));
        }
    }
    for l in model.landmarks() {
        let _ = writeln!(s, "\n[[landmark]]");
        let _ = writeln!(s, "name = {}", q(&l.name));
        let _ = writeln!(s, "body = {}", l.body);
        let _ = writeln!(s, "position = {}", v3(&l.p_OkP_K));
        if let Some(n) = &l.note {
            let _ = writeln!(s, "note = {}", q(n));
        }
    }
    for e in model.errata() {
        let _ = writeln!(s, "\n[[erratum]]");
        if let Some(t) = &e.table {
            let _ = writeln!(s, "table = {}", q(t));
        }
        if let Some(b) = e.body {
            let _ = writeln!(s, "body = {b}");
        }
        let _ = writeln!(s, "cell = {}", q(&e.cell));
        if let Some(v) = e.printed {
            let _ = writeln!(s, "printed = {v:?}");
        }
        if let Some(v) = e.used {
            let _ = writeln!(s, "used = {v:?}");
        }
        let _ = writeln!(s, "decision = {}", q(&e.decision));
        let _ = writeln!(s, "reason = {}", q(&e.reason));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_hash_is_fnv1a_64() {
        // The published FNV-1a 64 test vectors.
        assert_eq!(content_hash(b""), "fnv1a64:cbf29ce484222325");
        assert_eq!(content_hash(b"a"), "fnv1a64:af63dc4c8601ec8c");
        assert_eq!(content_hash(b"foobar"), "fnv1a64:85944171f73967e8");
        let b = crate::anthropometry::builtin("huston-male-50").expect("built in");
        let s = ModelSource::builtin(b);
        assert_eq!(s.source, "builtin:huston-male-50");
        assert_eq!(s.hash, content_hash(b.text.as_bytes()));
        let f = ModelSource::file(Path::new("models/x.toml"), "text");
        assert!(Path::new(&f.source).is_absolute(), "{}", f.source);
        assert!(f.source.ends_with("models/x.toml"), "{}", f.source);
    }

    const GOOD: &str = r#"
name = "two"
[units]
length = "ft"
mass = "slug"
[[body]]
number = 1
name = "trunk"
lower_body = 0
mass = 1.0
origin = [0, 0, 0]
mass_center = [0, 0, 0.5]
inertia = [0.1, 0.1, 0.05]
[[body]]
number = 2
name = "leg"
lower_body = 1
mass = 0.5
origin = [0, 0, -0.1]
mass_center = [0, 0, -1]
inertia = { xx = 0.2, yy = 0.2, zz = 0.01, xy = 0.001 }
"#;

    #[test]
    fn units_convert_exactly() {
        let m = parse_model(GOOD, Syntax::Toml, None).unwrap();
        let b = m.body(2).unwrap();
        assert_eq!(b.p_OkGk_K.z, -0.3048);
        assert!((b.mass - 0.5 * units::SLUG).abs() < 1e-12);
        assert!((b.I_Gk_K.matrix[(0, 1)] - 0.001 * units::SLUG * 0.3048 * 0.3048).abs() < 1e-15);
    }

    #[test]
    fn round_trip_through_to_toml() {
        let m = parse_model(GOOD, Syntax::Toml, None).unwrap();
        let again = parse_model(&to_toml(&m), Syntax::Toml, None).unwrap();
        assert_eq!(m.bodies(), again.bodies());
    }

    fn err(text: &str) -> ModelFileError {
        parse_model(text, Syntax::Toml, Some("x.toml")).unwrap_err()
    }

    #[test]
    fn errors_name_file_line_body_rule() {
        let e = err(&GOOD.replace("mass = 0.5", "mass = -0.5"));
        assert_eq!(e.body, Some(2));
        assert_eq!(e.line, Some(18));
        assert!(
            e.to_string()
                .starts_with("x.toml:18: body 2 (leg): mass: mass -"),
            "{e}"
        );

        let e = err(&GOOD.replace("mass = 0.5", "mass = nan"));
        assert!(matches!(e.kind, FileErrorKind::Rule(ModelRule::Mass(_))));

        let e = err(&GOOD.replace("lower_body = 1", "lower_body = 2"));
        assert!(e.to_string().contains("own lower body"), "{e}");
        let e = err(&GOOD.replace("lower_body = 1", "lower_body = 9"));
        assert!(e.to_string().contains("does not exist"), "{e}");

        let e = err(&GOOD.replace("name = \"leg\"", "name = \"Trunk\""));
        assert!(matches!(
            e.kind,
            FileErrorKind::Rule(ModelRule::DuplicateName { .. })
        ));

        let e = err(&GOOD.replace("slug", "stone"));
        assert!(e.to_string().contains("unknown mass unit 'stone'"), "{e}");

        let e = err(&GOOD.replace("mass_center = [0, 0, -1]\n", ""));
        assert!(e.to_string().contains("missing field `mass_center`"), "{e}");
        assert!(e.line.is_some());

        let e = err(&GOOD.replace("origin = [0, 0, -0.1]", "origin = [0, 0"));
        assert!(matches!(e.kind, FileErrorKind::Syntax(_)));
        assert_eq!(e.line, Some(20));

        let e = err(&GOOD.replace("xy = 0.001", "xyz = 0.5"));
        assert!(
            e.to_string()
                .contains("body 2 (leg): inertia: unknown inertia element `xyz`"),
            "{e}"
        );
        let e = err(&GOOD.replace(
            "inertia = [0.1, 0.1, 0.05]",
            "inertia = [0.1, 0.1, 0.05, 0.0]",
        ));
        assert!(matches!(e.kind, FileErrorKind::Syntax(_)), "{e}");

        let e = err(&GOOD.replace("xy = 0.001", "xy = 0.5"));
        assert!(
            matches!(e.kind, FileErrorKind::Rule(ModelRule::Inertia(_))),
            "{e}"
        );
        assert_eq!(e.key.as_deref(), Some("inertia"));
    }

    #[test]
    fn model_vector_with_four_or_six_entries_is_an_error() {
        for (from, to, line) in [
            ("origin = [0, 0, -0.1]", "origin = [0, 0, -0.1, 7]", 19),
            (
                "mass_center = [0, 0, -1]",
                "mass_center = [0, 0, -1, 1, 2, 3]",
                20,
            ),
        ] {
            let e = err(&GOOD.replace(from, to));
            assert!(matches!(e.kind, FileErrorKind::Syntax(_)), "{e}");
            let found = to.matches(',').count() + 1;
            assert!(
                e.to_string()
                    .contains(&format!("expected 3 numbers [x, y, z], found {found}")),
                "{e}"
            );
            assert_eq!(e.line, Some(line), "{e}");
        }
        let landmark =
            format!("{GOOD}\n[[landmark]]\nname = \"tip\"\nbody = 2\nposition = [0, 0, 0, 0]\n");
        let e = err(&landmark);
        assert!(e.to_string().contains("found 4"), "{e}");
        let j = r#"{"name": "one", "body": [{"number": 1, "name": "b", "lower_body": 0,
            "mass": 2.0, "origin": [0,0,0,0], "mass_center": [0,0,0], "inertia": [1,1,1]}]}"#;
        let e = parse_model(j, Syntax::Json, Some("m.json")).unwrap_err();
        assert!(
            e.to_string()
                .contains("expected 3 numbers [x, y, z], found 4"),
            "{e}"
        );
        assert!(!e.to_string().contains("trailing"), "{e}");
    }

    #[test]
    fn inertia_rounding_inf_nan_or_huge_is_an_error() {
        // A negative principal moment of -0.05 in the leg's inertia: loads only with a
        // rounding that turns the rules off.
        let bad = GOOD.replace("xy = 0.001", "xy = 0.25");
        for h in ["inf", "nan", "1e300", "-1"] {
            let text = bad.replace(
                "[units]",
                &format!("[tolerance]\ninertia_rounding = {h}\n[units]"),
            );
            let e = err(&text);
            assert_eq!(
                e.key.as_deref(),
                Some("tolerance.inertia_rounding"),
                "{h}: {e}"
            );
            assert!(e.to_string().contains("from 0 to 1e-3 kg m^2"), "{e}");
            assert_eq!(e.line, Some(4), "{e}");
        }
        let ok = GOOD.replace(
            "[units]",
            "[tolerance]\ninertia_rounding = 0.00005\n[units]",
        );
        assert!(parse_model(&ok, Syntax::Toml, None).is_ok());
    }

    #[test]
    fn joint_named_root_is_an_error() {
        for name in ["root", "Root"] {
            let e = err(&GOOD.replace(
                "name = \"leg\"",
                &format!("name = \"leg\"\njoint = \"{name}\""),
            ));
            assert!(
                matches!(e.kind, FileErrorKind::Rule(ModelRule::BadName { .. })),
                "{e}"
            );
            assert_eq!(e.key.as_deref(), Some("joint"));
            assert!(e.to_string().contains("is reserved"), "{e}");
        }
        let e = err(&GOOD.replace("name = \"leg\"", "name = \"root\""));
        assert!(
            e.to_string().contains("body name 'root' is reserved"),
            "{e}"
        );
    }

    #[test]
    fn joint_name_colliding_with_a_coordinate_name_is_an_error() {
        let e = err(&GOOD.replace("name = \"leg\"", "name = \"leg\"\njoint = \"hip.alpha\""));
        assert!(e.to_string().contains("contains '.'"), "{e}");
        // Joints are addressed case-insensitively: two that differ only in case collide.
        let text = GOOD
            .replace("name = \"trunk\"", "name = \"trunk\"\njoint = \"Hip\"")
            .replace("name = \"leg\"", "name = \"leg\"\njoint = \"hip\"");
        let e = err(&text);
        assert!(
            matches!(
                e.kind,
                FileErrorKind::Rule(ModelRule::DuplicateJoint { .. })
            ),
            "{e}"
        );
    }

    #[test]
    fn control_characters_in_names_are_an_error() {
        for (from, to) in [
            ("name = \"leg\"", "name = \"le\\u001b[31mg\""),
            ("name = \"leg\"", "name = \"leg\"\njoint = \"h\\u0000ip\""),
            ("name = \"two\"", "name = \"t\\u0007wo\""),
        ] {
            let e = err(&GOOD.replace(from, to));
            assert!(e.to_string().contains("control character"), "{e}");
            // The rule quotes the name escaped (the CLI escapes the whole message).
            let rule = e.kind.to_string();
            assert!(!rule.chars().any(char::is_control), "{rule:?}");
        }
    }

    #[test]
    fn mass_1e308_is_an_error_naming_the_body() {
        // 1e308 slug overflows to inf kg.
        let e = err(&GOOD.replace("mass = 0.5", "mass = 1e308"));
        assert_eq!(e.body, Some(2));
        assert_eq!(e.line, Some(18));
        assert!(
            e.to_string().starts_with(
                "x.toml:18: body 2 (leg): mass: mass inf kg is beyond the bound of 1e6 kg"
            ),
            "{e}"
        );
        let e = err(&GOOD
            .replace("mass = \"slug\"", "mass = \"kg\"")
            .replace("mass = 0.5", "mass = 1e308"));
        assert!(
            e.to_string()
                .contains("mass 1e308 kg is beyond the bound of 1e6 kg"),
            "{e}"
        );
    }

    #[test]
    fn origin_1e308_is_an_error_naming_the_body() {
        let e = err(&GOOD.replace("origin = [0, 0, -0.1]", "origin = [1e308, 0, -0.1]"));
        assert!(
            e.to_string().starts_with(
                "x.toml:19: body 2 (leg): origin: origin x 3.048e307 m is beyond the bound of 1e3 m"
            ),
            "{e}"
        );
        let e = err(&GOOD.replace(
            "inertia = [0.1, 0.1, 0.05]",
            "inertia = [1e300, 1e300, 1e300]",
        ));
        assert!(
            e.to_string()
                .contains("body 1 (trunk): inertia: inertia entry"),
            "{e}"
        );
    }

    #[test]
    fn json_is_accepted() {
        let j = r#"{"name": "one", "body": [{"number": 1, "name": "b", "lower_body": 0,
            "mass": 2.0, "origin": [0,0,0], "mass_center": [0,0,0], "inertia": [1,1,1]}]}"#;
        let m = parse_model(j, Syntax::Json, None).unwrap();
        assert_eq!(m.total_mass(), 2.0);
        let e = parse_model(&j.replace("2.0", "-2.0"), Syntax::Json, Some("m.json")).unwrap_err();
        assert!(
            e.to_string().starts_with("m.json:1: body 1 (b): mass"),
            "{e}"
        );
        let e = parse_model("{\"name\": ", Syntax::Json, Some("m.json")).unwrap_err();
        assert!(matches!(e.kind, FileErrorKind::Syntax(_)));
    }
}
