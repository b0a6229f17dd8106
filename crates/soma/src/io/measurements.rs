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
//! geometric rules are checked where the solids are made
//! ([`crate::anthropometry::geometric::yeadon`]), with the same error type
//! ([`MeasurementError`]), naming the file, the line, the measurement and the rule.

use crate::anthropometry::geometric::measurements::{
    error, index_of, DensitySet, MeasurementError, MeasurementRule, Measurements, NAMES,
};
use crate::io::located::{line_of, SourceMap, Syntax};
use crate::units::length_factor;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

pub use crate::anthropometry::geometric::measurements::FORMAT_TAG;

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
        .map_err(|e| error(Some(&name), None, None, MeasurementRule::Io(e)))?;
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
            // The line only: a measurement file's messages name no column.
            let line = line_of(text, span.start);
            err.line = Some(line);
            // A value of the wrong type: name the key on that line.
            let key = text.lines().nth(line - 1).and_then(|l| l.split_once('='));
            err.key = key.map(|(k, _)| k.trim().to_string()).filter(|k| {
                !k.is_empty() && k.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            });
        }
        err
    })?;
    let map = SourceMap::new(text, Syntax::Toml);
    let at = |span: std::ops::Range<usize>| Some(map.line(span.start));
    if let Some(f) = &raw.format {
        if f != FORMAT_TAG {
            return Err(error(
                file,
                map.key_line("format"),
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
    let (values, lines) = finish(file, values, lines, map.key_line("measurements"))?;
    let mut m = Measurements::read(values, lines);
    m.name = raw.name;
    m.description = raw.description;
    m.density = density;
    m.mass = mass;
    m.symmetric = raw.symmetric.unwrap_or(false);
    Ok(m)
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
    let mut m = Measurements::read(values.map(|v| v * factor), lines);
    m.mass = mass;
    Ok(m)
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
        assert_eq!((e.line, e.key.as_deref()), (Some(6), Some("Ls2L")));
        assert!(matches!(e.kind, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = 0"));
        assert!(matches!(e.kind, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = nan"));
        assert!(matches!(e.kind, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2l = 1"));
        assert!(
            matches!(
                e.kind,
                MeasurementRule::Unknown {
                    hint: Some("Ls2L"),
                    ..
                }
            ),
            "{e}"
        );
        let e = toml_err(&good.replace("Ls2L = 1\n", ""));
        assert!(matches!(&e.kind, MeasurementRule::Missing { names } if names == &vec!["Ls2L"]));
        assert_eq!(e.line, Some(4));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"furlong\""));
        assert!(matches!(e.kind, MeasurementRule::Unit(_)));
        assert_eq!(e.line, Some(2));
        let e = toml_err(&good.replace("units = \"cm\"\n", ""));
        assert!(matches!(e.kind, MeasurementRule::NoUnits));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\ndensity = \"lead\""));
        assert!(matches!(e.kind, MeasurementRule::UnknownDensity(_)));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\nmass = -70"));
        assert!(matches!(e.kind, MeasurementRule::NotPositive { .. }));
        let e = toml_err(&good.replace("soma-measurements/1", "soma-measurements/9"));
        assert!(matches!(e.kind, MeasurementRule::Format(_)));
        let e = toml_err(&good.replace("Ls2L = 1", "Ls2L = \"tall\""));
        assert!(matches!(e.kind, MeasurementRule::Syntax(_)));
        assert_eq!(e.line, Some(6));
        let e = toml_err(&good.replace("units = \"cm\"", "units = \"cm\"\ncolour = 1"));
        assert!(matches!(e.kind, MeasurementRule::Syntax(_)));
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
            bad(good.replace("Ls3L: 1", "Ls3L: x")).kind,
            MeasurementRule::NotANumber(_)
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L: -1")).kind,
            MeasurementRule::NotPositive { .. }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L 1")).kind,
            MeasurementRule::Syntax(_)
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3X: 1")).kind,
            MeasurementRule::Unknown { .. }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1", "Ls3L: 1\nLs3L: 2")).kind,
            MeasurementRule::Duplicate { first: 6 }
        ));
        assert!(matches!(
            bad(good.replace("Ls3L: 1  # comment\n", "")).kind,
            MeasurementRule::Missing { .. }
        ));
        let e = bad(good.replace("measurementconversionfactor: .01\n", ""));
        assert_eq!(e.key.as_deref(), Some("measurementconversionfactor"));
    }
}
