//! Yeadon's 95 body measurements (lengths, perimeters, widths, depths) of one person, in
//! metres, the density sets, and the error of a measurement that is not usable. The file
//! format (soma's TOML and the `yeadon` package's text, `docs/measurements.md`) is read by
//! [`crate::io::measurements`].
//!
//! Every value is a positive finite number (checked when read); the geometric rules (stadia
//! that can exist, lengths in order) are checked where the solids are made
//! ([`super::yeadon`]), with the same error type, naming the file, the line, the measurement and
//! the rule.

use super::solids::SolidError;
use crate::inertia::InertiaError;
use crate::io::located::Located;
use crate::io::read::ReadError;
use crate::model::BuildError;
use crate::units::UnitError;
use std::fmt;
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
    Io(#[from] ReadError),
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
    Model(#[source] BuildError),
    /// The solids of one body cannot be combined (a bug in soma).
    #[error("the model made from the measurements is invalid: body {body}: {source}")]
    Combine {
        /// The body.
        body: usize,
        /// Why.
        #[source]
        source: InertiaError,
    },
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

/// A measurement file, or a set of measurements, that cannot be used: the file, the line, the
/// measurement (`key`) and the rule (`kind`). Details boxed; read them through `Deref`.
pub type MeasurementError = Located<MeasurementRule>;

/// The error of rule `rule` in `file` at `line`, about `measurement`.
pub(crate) fn error(
    file: Option<&str>,
    line: Option<usize>,
    measurement: Option<&str>,
    rule: MeasurementRule,
) -> MeasurementError {
    Located::new(rule)
        .in_file(file)
        .at_line(line)
        .at_key(measurement)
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

    /// From the 95 values in metres, in the order of [`NAMES`], and the line each was read from
    /// (a file reader's result: the values are checked there); no name, Dempster densities, no
    /// mass, not symmetric.
    pub(crate) fn read(values: [f64; 95], lines: [Option<usize>; 95]) -> Measurements {
        Measurements {
            name: None,
            description: None,
            file: None,
            density: DensitySet::Dempster,
            mass: None,
            symmetric: false,
            values,
            lines,
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_95_and_unique() {
        let mut v = NAMES.to_vec();
        v.sort();
        v.dedup();
        assert_eq!(v.len(), 95);
    }

    #[test]
    fn averaging_pairs_left_and_right() {
        let mut vals = [1.0; 95];
        vals[index_of("La2L").unwrap()] = 3.0;
        let m = Measurements::from_values(vals).unwrap().averaged();
        assert_eq!(m.get("La2L"), 2.0);
        assert_eq!(m.get("Lb2L"), 2.0);
        assert_eq!(m.get("Ls1L"), 1.0);
        assert!(Measurements::from_values([0.0; 95]).is_err());
    }
}
