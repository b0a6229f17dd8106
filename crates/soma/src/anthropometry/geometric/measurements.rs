//! The measurement file: Yeadon's 95 body measurements (lengths, perimeters, widths, depths),
//! documented in `docs/measurements.md` with a JSON Schema in `docs/measurements.schema.json`.
//!
//! Two syntaxes are read:
//! - **soma's** (TOML, `format = "soma-measurements/1"`): a `units` key for every length (m,
//!   cm, mm, in, ft) and a `[measurements]` table keyed by Yeadon's names (`Ls1L`, `La0p`, …);
//! - **the `yeadon` package's** (`.txt`/`.yml`/`.yaml`: one `name: value` a line, `#`
//!   comments, `measurementconversionfactor` converting the values to m, an optional
//!   `totalmass` in kg).
//!
//! Every value is converted to metres here. The reader checks that each of the 95 names is
//! given once, that no other name is, and that each value is a positive finite number; the
//! geometric rules (stadia that can exist, lengths in order) are checked where the solids are
//! made ([`super::yeadon`]), with the same error type, naming the file, the line, the
//! measurement and the rule.

use super::solids::SolidError;
use crate::model::file::{col_of, line_of};
use crate::units::{length_factor, UnitError};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;
use thiserror::Error;

/// The format tag a soma measurement file carries.
pub const FORMAT_TAG: &str = "soma-measurements/1";

/// Yeadon's 95 measurement names, in the order of his Fig. 1 and of the `yeadon` package:
/// torso (s), left arm (a), right arm (b), left leg (j), right leg (k). `L` is a length, `p` a
/// perimeter, `w` a width, `d` a depth.
pub const NAMES: [&str; 95] = [
    "Ls1L", "Ls2L", "Ls3L", "Ls4L", "Ls5L", "Ls6L", "Ls7L", "Ls8L", "Ls0p", "Ls1p", "Ls2p", "Ls3p",
    "Ls5p", "Ls6p", "Ls7p", "Ls0w", "Ls1w", "Ls2w", "Ls3w", "Ls4w", "Ls4d", //
    "La2L", "La3L", "La4L", "La5L", "La6L", "La7L", "La0p", "La1p", "La2p", "La3p", "La4p", "La5p",
    "La6p", "La7p", "La4w", "La5w", "La6w", "La7w", //
    "Lb2L", "Lb3L", "Lb4L", "Lb5L", "Lb6L", "Lb7L", "Lb0p", "Lb1p", "Lb2p", "Lb3p", "Lb4p", "Lb5p",
    "Lb6p", "Lb7p", "Lb4w", "Lb5w", "Lb6w", "Lb7w", //
    "Lj1L", "Lj3L", "Lj4L", "Lj5L", "Lj6L", "Lj8L", "Lj9L", "Lj1p", "Lj2p", "Lj3p", "Lj4p", "Lj5p",
    "Lj6p", "Lj7p", "Lj8p", "Lj9p", "Lj8w", "Lj9w", "Lj6d", //
    "Lk1L", "Lk3L", "Lk4L", "Lk5L", "Lk6L", "Lk8L", "Lk9L", "Lk1p", "Lk2p", "Lk3p", "Lk4p", "Lk5p",
    "Lk6p", "Lk7p", "Lk8p", "Lk9p", "Lk8w", "Lk9w", "Lk6d",
];

/// The index of a measurement name in [`NAMES`].
pub fn index_of(name: &str) -> Option<usize> {
    NAMES.iter().position(|n| *n == name)
}

/// A set of segment densities (kg/m³) for Yeadon's ten density groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DensitySet {
    /// Dempster (1955), as tabulated by Yeadon (1990) and the `yeadon` package's default.
    Dempster,
    /// Chandler et al. (1975).
    Chandler,
    /// Clauser et al. (1969).
    Clauser,
}

/// Yeadon's density groups, in the order of [`DensitySet::densities`].
pub const DENSITY_GROUPS: [&str; 10] = [
    "head-neck",
    "shoulders",
    "thorax",
    "abdomen-pelvis",
    "upper-arm",
    "forearm",
    "hand",
    "thigh",
    "lower-leg",
    "foot",
];

impl DensitySet {
    /// The names a user may give.
    pub const NAMES: [&'static str; 3] = ["dempster", "chandler", "clauser"];

    /// From `dempster`, `chandler`, `clauser` (any case).
    pub fn parse(s: &str) -> Option<DensitySet> {
        match s.trim().to_ascii_lowercase().as_str() {
            "dempster" => Some(DensitySet::Dempster),
            "chandler" => Some(DensitySet::Chandler),
            "clauser" => Some(DensitySet::Clauser),
            _ => None,
        }
    }

    /// The key: `dempster`, `chandler` or `clauser`.
    pub fn key(&self) -> &'static str {
        match self {
            DensitySet::Dempster => "dempster",
            DensitySet::Chandler => "chandler",
            DensitySet::Clauser => "clauser",
        }
    }

    /// The densities of [`DENSITY_GROUPS`], kg/m³ (Yeadon 1990's values in kg/L, × 1000, as
    /// the `yeadon` package 2.0.1 gives them).
    pub fn densities(&self) -> [f64; 10] {
        match self {
            DensitySet::Dempster => [
                1110.0, 1040.0, 920.0, 1010.0, 1070.0, 1130.0, 1160.0, 1050.0, 1090.0, 1100.0,
            ],
            DensitySet::Chandler => [
                1056.0, 853.0, 853.0, 853.0, 1005.0, 1052.0, 1080.0, 1020.0, 1078.0, 1091.0,
            ],
            DensitySet::Clauser => [
                1070.0, 1019.0, 1019.0, 1019.0, 1056.0, 1089.0, 1109.0, 1044.0, 1085.0, 1084.0,
            ],
        }
    }

    /// The density of one group (a name of [`DENSITY_GROUPS`]), kg/m³.
    pub fn density(&self, group: &str) -> Option<f64> {
        DENSITY_GROUPS
            .iter()
            .position(|g| *g == group)
            .map(|i| self.densities()[i])
    }
}

/// Why a measurement file, or one measurement in it, is not usable.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum MeasurementRule {
    /// The file cannot be read.
    #[error("cannot read the file: {0}")]
    Io(String),
    /// TOML syntax, a misplaced key or a value of the wrong type.
    #[error("{0}")]
    Syntax(String),
    /// An unsupported format tag.
    #[error("unsupported format '{0}' (this soma reads '{FORMAT_TAG}')")]
    Format(String),
    /// An unknown length unit.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// No `units` key in a soma measurement file.
    #[error("no 'units' key: say which unit the lengths are in (m, cm, mm, in, ft)")]
    NoUnits,
    /// A name that is not one of Yeadon's 95.
    #[error("unknown measurement '{name}' (Yeadon's names are Ls1L ... Lk6d, docs/measurements.md){}", hint.as_ref().map(|h| format!("; did you mean '{h}'?")).unwrap_or_default())]
    Unknown {
        /// The name as written.
        name: String,
        /// A known name it is close to.
        hint: Option<&'static str>,
    },
    /// A name given twice (the `yeadon` package's text format).
    #[error("given twice (first on line {first})")]
    Duplicate {
        /// The line of the first.
        first: usize,
    },
    /// Measurements that are not given.
    #[error("{} of the 95 measurements missing: {}", names.len(), names.join(", "))]
    Missing {
        /// Their names.
        names: Vec<&'static str>,
    },
    /// A value that is not a positive finite number.
    #[error("{value} is not a positive finite number")]
    NotPositive {
        /// The value as read.
        value: f64,
    },
    /// A value that is not a number.
    #[error("'{0}' is not a number")]
    NotANumber(String),
    /// An unknown density set.
    #[error("unknown density set '{0}' (known: dempster, chandler, clauser)")]
    UnknownDensity(String),
    /// A stadium that cannot exist.
    #[error(transparent)]
    Stadium(#[from] SolidError),
    /// The model made from the measurements breaks a rule of models (a bug in soma).
    #[error("the model made from the measurements is invalid: {0}")]
    Model(String),
    /// A length from the same level that is not beyond the previous level's.
    #[error("{value:.4} m is not more than {below} = {below_value:.4} m (lengths from a level increase along the segment)")]
    Order {
        /// The previous length's name.
        below: &'static str,
        /// Its value (m).
        below_value: f64,
        /// This length (m).
        value: f64,
    },
}

/// A measurement file that cannot be used: the file, the line, the measurement and the rule.
/// Details boxed; read them through `Deref`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{}{}", self.0.location(), self.0.rule)]
pub struct MeasurementError(pub Box<MeasurementErrorDetail>);

impl std::ops::Deref for MeasurementError {
    type Target = MeasurementErrorDetail;
    fn deref(&self) -> &MeasurementErrorDetail {
        &self.0
    }
}

/// Where and why.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasurementErrorDetail {
    /// The file, as given.
    pub file: Option<String>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known.
    pub column: Option<usize>,
    /// The measurement or key concerned.
    pub measurement: Option<String>,
    /// The rule.
    pub rule: MeasurementRule,
}

impl MeasurementErrorDetail {
    fn location(&self) -> String {
        let mut s = String::new();
        match (&self.file, self.line) {
            (Some(f), Some(l)) => s.push_str(&format!("{f}:{l}: ")),
            (Some(f), None) => s.push_str(&format!("{f}: ")),
            (None, Some(l)) => s.push_str(&format!("line {l}: ")),
            (None, None) => {}
        }
        if let Some(m) = &self.measurement {
            s.push_str(&format!("{m}: "));
        }
        s
    }
}

fn error(
    file: Option<&str>,
    line: Option<usize>,
    measurement: Option<&str>,
    rule: MeasurementRule,
) -> MeasurementError {
    MeasurementError(Box::new(MeasurementErrorDetail {
        file: file.map(str::to_string),
        line,
        column: None,
        measurement: measurement.map(str::to_string),
        rule,
    }))
}

/// The syntax of a measurement file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeasurementSyntax {
    /// soma's TOML format.
    Toml,
    /// The `yeadon` package's `name: value` text format.
    YeadonText,
}

impl MeasurementSyntax {
    /// From a file name: `.txt`, `.yml`, `.yaml` are the `yeadon` package's; anything else
    /// soma's TOML.
    pub fn from_path(path: &Path) -> MeasurementSyntax {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref()
        {
            Some("txt" | "yml" | "yaml") => MeasurementSyntax::YeadonText,
            _ => MeasurementSyntax::Toml,
        }
    }
}

/// Yeadon's 95 measurements of one person, in metres, with where each was read.
#[derive(Debug, Clone, PartialEq)]
pub struct Measurements {
    /// The subject's name (the file's `name`, or its stem).
    pub name: Option<String>,
    /// One line on the subject.
    pub description: Option<String>,
    /// The file, as given.
    pub file: Option<String>,
    /// The density set (default Dempster).
    pub density: DensitySet,
    /// A measured body mass (kg): the densities are scaled by one factor to give it.
    pub mass: Option<f64>,
    /// Average each left and right limb measurement (as the `yeadon` package does by default).
    pub symmetric: bool,
    values: [f64; 95],
    lines: [Option<usize>; 95],
}

impl Measurements {
    /// From the 95 values in metres, in the order of [`NAMES`] (no file, no lines). Values are
    /// checked here as in a file: each a positive finite number.
    pub fn from_values(values: [f64; 95]) -> Result<Measurements, MeasurementError> {
        for (i, v) in values.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0) {
                return Err(error(
                    None,
                    None,
                    Some(NAMES[i]),
                    MeasurementRule::NotPositive { value: *v },
                ));
            }
        }
        Ok(Measurements {
            name: None,
            description: None,
            file: None,
            density: DensitySet::Dempster,
            mass: None,
            symmetric: false,
            values,
            lines: [None; 95],
        })
    }

    /// The value of a measurement (m). Panics on a name not in [`NAMES`] (a bug, not input).
    pub fn get(&self, name: &str) -> f64 {
        self.values[index_of(name).expect("a Yeadon measurement name")]
    }

    /// All 95 values (m), in the order of [`NAMES`].
    pub fn values(&self) -> &[f64; 95] {
        &self.values
    }

    /// The line a measurement was read from, if it came from a file.
    pub fn line(&self, name: &str) -> Option<usize> {
        index_of(name).and_then(|i| self.lines[i])
    }

    /// An error about one measurement, naming the file and the line it was read from.
    pub fn error(&self, name: &str, rule: MeasurementRule) -> MeasurementError {
        error(self.file.as_deref(), self.line(name), Some(name), rule)
    }

    /// These measurements with each left limb value and its right counterpart replaced by
    /// their mean (La* with Lb*, Lj* with Lk*); the lines stay those of the left values.
    pub fn averaged(&self) -> Measurements {
        let mut out = self.clone();
        for (i, n) in NAMES.iter().enumerate() {
            let other = match &n[..2] {
                "La" => format!("Lb{}", &n[2..]),
                "Lj" => format!("Lk{}", &n[2..]),
                _ => continue,
            };
            let j = index_of(&other).expect("left and right names match");
            let mean = 0.5 * (self.values[i] + self.values[j]);
            out.values[i] = mean;
            out.values[j] = mean;
        }
        out
    }
}

impl fmt::Display for DensitySet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawToml {
    format: Option<String>,
    name: Option<String>,
    description: Option<String>,
    units: Option<toml::Spanned<String>>,
    density: Option<toml::Spanned<String>>,
    mass: Option<toml::Spanned<f64>>,
    symmetric: Option<bool>,
    #[serde(default)]
    measurements: BTreeMap<toml::Spanned<String>, toml::Spanned<f64>>,
}

/// The known name nearest to an unknown one (case, or one character off), for the message.
fn hint(name: &str) -> Option<&'static str> {
    if let Some(n) = NAMES.iter().find(|n| n.eq_ignore_ascii_case(name)) {
        return Some(n);
    }
    NAMES.iter().copied().find(|n| {
        n.len() == name.len() && n.chars().zip(name.chars()).filter(|(a, b)| a != b).count() == 1
    })
}

/// Parse a measurement file's text. `file` names it in error messages; its stem is the
/// default name.
pub fn parse_measurements(
    text: &str,
    syntax: MeasurementSyntax,
    file: Option<&str>,
) -> Result<Measurements, MeasurementError> {
    let mut m = match syntax {
        MeasurementSyntax::Toml => parse_toml(text, file)?,
        MeasurementSyntax::YeadonText => parse_yeadon_text(text, file)?,
    };
    m.file = file.map(str::to_string);
    if m.name.is_none() {
        m.name = file.and_then(|f| {
            Path::new(f)
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
        });
    }
    Ok(m)
}

/// Read and parse a measurement file (syntax from its name: [`MeasurementSyntax::from_path`]).
pub fn load_measurements(path: &Path) -> Result<Measurements, MeasurementError> {
    let name = path.display().to_string();
    let text = crate::io::read::read_text(path, crate::io::read::TEXT_CAP)
        .map_err(|e| error(Some(&name), None, None, MeasurementRule::Io(e.to_string())))?;
    parse_measurements(&text, MeasurementSyntax::from_path(path), Some(&name))
}

fn finish(
    file: Option<&str>,
    values: [Option<f64>; 95],
    lines: [Option<usize>; 95],
    table_line: Option<usize>,
) -> Result<([f64; 95], [Option<usize>; 95]), MeasurementError> {
    let missing: Vec<&'static str> = NAMES
        .iter()
        .zip(values.iter())
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| *n)
        .collect();
    if !missing.is_empty() {
        return Err(error(
            file,
            table_line,
            None,
            MeasurementRule::Missing { names: missing },
        ));
    }
    Ok((values.map(|v| v.unwrap_or_default()), lines))
}

fn parse_toml(text: &str, file: Option<&str>) -> Result<Measurements, MeasurementError> {
    let raw: RawToml = toml::from_str(text).map_err(|e| {
        let mut err = error(
            file,
            None,
            None,
            MeasurementRule::Syntax(e.message().to_string()),
        );
        if let Some(span) = e.span() {
            let line = line_of(text, span.start);
            err.0.line = Some(line);
            err.0.column = Some(col_of(text, span.start));
            // A value of the wrong type: name the key on that line.
            let key = text.lines().nth(line - 1).and_then(|l| l.split_once('='));
            err.0.measurement = key.map(|(k, _)| k.trim().to_string()).filter(|k| {
                !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            });
        }
        err
    })?;
    let at = |span: std::ops::Range<usize>| Some(line_of(text, span.start));
    if let Some(f) = &raw.format {
        if f != FORMAT_TAG {
            let line = text
                .lines()
                .position(|l| l.trim_start().starts_with("format"))
                .map(|i| i + 1);
            return Err(error(
                file,
                line,
                Some("format"),
                MeasurementRule::Format(f.clone()),
            ));
        }
    }
    let units = raw
        .units
        .ok_or_else(|| error(file, None, Some("units"), MeasurementRule::NoUnits))?;
    let factor = length_factor(units.get_ref())
        .map_err(|e| error(file, at(units.span()), Some("units"), e.into()))?;
    let density = match &raw.density {
        None => DensitySet::Dempster,
        Some(d) => DensitySet::parse(d.get_ref()).ok_or_else(|| {
            error(
                file,
                at(d.span()),
                Some("density"),
                MeasurementRule::UnknownDensity(d.get_ref().clone()),
            )
        })?,
    };
    let mass = match &raw.mass {
        None => None,
        Some(m) => {
            let v = *m.get_ref();
            if !(v.is_finite() && v > 0.0) {
                return Err(error(
                    file,
                    at(m.span()),
                    Some("mass"),
                    MeasurementRule::NotPositive { value: v },
                ));
            }
            Some(v)
        }
    };
    let mut values = [None; 95];
    let mut lines = [None; 95];
    for (k, v) in &raw.measurements {
        let name = k.get_ref();
        let line = at(k.span());
        let Some(i) = index_of(name) else {
            return Err(error(
                file,
                line,
                Some(name),
                MeasurementRule::Unknown {
                    name: name.clone(),
                    hint: hint(name),
                },
            ));
        };
        let x = *v.get_ref();
        if !(x.is_finite() && x > 0.0) {
            return Err(error(
                file,
                line,
                Some(name),
                MeasurementRule::NotPositive { value: x },
            ));
        }
        values[i] = Some(x * factor);
        lines[i] = line;
    }
    let table_line = text
        .lines()
        .position(|l| l.trim_start().starts_with("[measurements]"))
        .map(|i| i + 1);
    let (values, lines) = finish(file, values, lines, table_line)?;
    Ok(Measurements {
        name: raw.name,
        description: raw.description,
        file: None,
        density,
        mass,
        symmetric: raw.symmetric.unwrap_or(false),
        values,
        lines,
    })
}

fn parse_yeadon_text(text: &str, file: Option<&str>) -> Result<Measurements, MeasurementError> {
    let mut values = [None; 95];
    let mut lines = [None; 95];
    let mut factor: Option<(f64, usize)> = None;
    let mut mass = None;
    for (i, raw_line) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw_line.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        let Some((key, value)) = content.split_once(':') else {
            return Err(error(
                file,
                Some(line),
                None,
                MeasurementRule::Syntax(format!("expected 'name: value', found '{content}'")),
            ));
        };
        let (key, value) = (key.trim(), value.trim());
        let x: f64 = value.parse().map_err(|_| {
            error(
                file,
                Some(line),
                Some(key),
                MeasurementRule::NotANumber(value.to_string()),
            )
        })?;
        if !(x.is_finite() && x > 0.0) {
            return Err(error(
                file,
                Some(line),
                Some(key),
                MeasurementRule::NotPositive { value: x },
            ));
        }
        match key {
            "measurementconversionfactor" => factor = Some((x, line)),
            "totalmass" => mass = Some(x),
            _ => {
                let Some(k) = index_of(key) else {
                    return Err(error(
                        file,
                        Some(line),
                        Some(key),
                        MeasurementRule::Unknown {
                            name: key.to_string(),
                            hint: hint(key),
                        },
                    ));
                };
                if let Some(first) = lines[k] {
                    return Err(error(
                        file,
                        Some(line),
                        Some(key),
                        MeasurementRule::Duplicate { first },
                    ));
                }
                values[k] = Some(x);
                lines[k] = Some(line);
            }
        }
    }
    let Some((factor, _)) = factor else {
        return Err(error(
            file,
            None,
            Some("measurementconversionfactor"),
            MeasurementRule::Syntax(
                "not given: the factor from the file's unit to metres (1 for m, 0.01 for cm, 0.001 for mm)".into(),
            ),
        ));
    };
    let (values, lines) = finish(file, values, lines, None)?;
    Ok(Measurements {
        name: None,
        description: None,
        file: None,
        density: DensitySet::Dempster,
        mass,
        symmetric: false,
        values: values.map(|v| v * factor),
        lines,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A TOML file from a list of (name, value) pairs, in cm.
    pub(crate) fn toml_text(values: &[f64; 95]) -> String {
        let mut s =
            String::from("format = \"soma-measurements/1\"\nunits = \"cm\"\n\n[measurements]\n");
        for (n, v) in NAMES.iter().zip(values) {
            s.push_str(&format!("{n} = {v}\n"));
        }
        s
    }

    fn ones() -> [f64; 95] {
        [1.0; 95]
    }

    #[test]
    fn names_are_95_and_unique() {
        let mut v = NAMES.to_vec();
        v.sort();
        v.dedup();
        assert_eq!(v.len(), 95);
    }

    #[test]
    fn toml_reads_units_and_lines() {
        let mut vals = ones();
        vals[0] = 4.9;
        let m =
            parse_measurements(&toml_text(&vals), MeasurementSyntax::Toml, Some("x.toml")).unwrap();
        assert!((m.get("Ls1L") - 0.049).abs() < 1e-15);
        assert_eq!(m.line("Ls1L"), Some(5));
        assert_eq!(m.line("Lk6d"), Some(99));
        assert_eq!(m.name.as_deref(), Some("x"));
        assert_eq!(m.density, DensitySet::Dempster);
    }

    fn toml_err(text: &str) -> MeasurementError {
        parse_measurements(text, MeasurementSyntax::Toml, Some("m.toml")).unwrap_err()
    }

    #[test]
    fn toml_bad_input() {
        let good = toml_text(&ones());
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = -3"));
        assert_eq!((e.line, e.measurement.as_deref()), (Some(6), Some("Ls2L")));
        assert!(matches!(e.rule, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = 0"));
        assert!(matches!(e.rule, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = nan"));
        assert!(matches!(e.rule, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2l = 1"));
        assert!(
            matches!(
                e.rule,
                MeasurementRule::Unknown {
                    hint: Some("Ls2L"),
                    ..
                }
            ),
            "{e}"
        );
        let e = toml_err(&good.replace("Ls2L = 1\n", ""));
        assert!(matches!(&e.rule, MeasurementRule::Missing { names } if names == &vec!["Ls2L"]));
        assert_eq!(e.line, Some(4));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"furlong\""));
        assert!(matches!(e.rule, MeasurementRule::Unit(_)));
        assert_eq!(e.line, Some(2));
        let e = toml_err(&good.replace("units = \"cm\"\n", ""));
        assert!(matches!(e.rule, MeasurementRule::NoUnits));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\ndensity = \"lead\""));
        assert!(matches!(e.rule, MeasurementRule::UnknownDensity(_)));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\nmass = -70"));
        assert!(matches!(e.rule, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("soma-measurements/1", "soma-measurements/9"));
        assert!(matches!(e.rule, MeasurementRule::Format(_)));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = \"tall\""));
        assert!(matches!(e.rule, MeasurementRule::Syntax(_)));
        assert_eq!(e.line, Some(6));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\ncolour = 1"));
        assert!(matches!(e.rule, MeasurementRule::Syntax(_)));
        assert!(e.to_string().starts_with("m.toml:3: "), "{e}");
    }

    fn yeadon_text(values: &[f64; 95]) -> String {
        let mut s = String::from("# test\nmeasurementconversionfactor: .01\ntotalmass: 70\n");
        for (n, v) in NAMES.iter().zip(values) {
            s.push_str(&format!("{n}: {v}  # comment\n"));
        }
        s
    }

    #[test]
    fn yeadon_text_format() {
        let m = parse_measurements(
            &yeadon_text(&ones()),
            MeasurementSyntax::YeadonText,
            Some("p.txt"),
        )
        .unwrap();
        assert!((m.get("Lk6d") - 0.01).abs() < 1e-15);
        assert_eq!(m.mass, Some(70.0));
        assert_eq!(m.line("Ls1L"), Some(4));
        let bad = |t: String| {
            parse_measurements(&t, MeasurementSyntax::YeadonText, Some("p.txt")).unwrap_err()
        };
        let good = yeadon_text(&ones());
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L: x")).rule,
            MeasurementRule::NotANumber(_)
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L: -1")).rule,
            MeasurementRule::NotPositive { .. }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L 1")).rule,
            MeasurementRule::Syntax(_)
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3X: 1")).rule,
            MeasurementRule::Unknown { .. }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L: 1\nLs3L: 2")).rule,
            MeasurementRule::Duplicate { first: 6 }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1  # comment\n", "")).rule,
            MeasurementRule::Missing { .. }
        ));
        let e = bad(good.replace("measurementconversionfactor: .01\n", ""));
        assert_eq!(
            e.measurement.as_deref(),
            Some("measurementconversionfactor")
        );
    }

    #[test]
    fn averaging_pairs_left_and_right() {
        let mut vals = ones();
        vals[index_of("La2L").unwrap()] = 3.0;
        let m = Measurements::from_values(vals).unwrap().averaged();
        assert_eq!(m.get("La2L"), 2.0);
        assert_eq!(m.get("Lb2L"), 2.0);
        assert_eq!(m.get("Ls1L"), 1.0);
        assert!(Measurements::from_values([0.0; 95]).is_err());
    }
}
