//! Reading a model file's text (TOML or JSON) into a checked [`Model`], every value converted to
//! SI once, here; errors located at the file's line, body and field.

use super::{FileErrorKind, ModelFileError, Syntax, FORMAT_TAG, MAX_INERTIA_ROUNDING};
use crate::inertia::{Inertia, Tolerance};
use crate::io::located::{column_of, line_of, Place, SourceMap};
use crate::model::{Body, BuildError, Erratum, Model, ModelInfo, Provenance};
use crate::units::{self, UnitError};
use nalgebra::Vector3;
use serde::Deserialize;
use std::collections::BTreeMap;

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
            "free" => crate::model::RootJoint::Free,
            "pinned" => crate::model::RootJoint::Pinned,
            other => {
                return Err(ModelFileError::new(FileErrorKind::Syntax(format!(
                    "root = '{other}': expected \"free\" (six degrees of freedom) or \"pinned\" (O1 fixed in R)"
                ))))
            }
        },
        landmarks: raw
            .landmark
            .into_iter()
            .map(|l| crate::model::Landmark {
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
