//! The mapping of a `.mot` / `.sto` coordinate set onto soma's joints (a TOML file,
//! docs/motion-import.md):
//!
//! ```toml
//! description = "..."
//! in_degrees = true            # optional: overrides the file's inDegrees
//! [root]                       # soma's root position p_OO1_0 (m) from columns; `-` negates
//! x = "pelvis_tx"
//! y = "-pelvis_tz"
//! z = "pelvis_ty"
//! [[joint]]
//! joint = "right_knee"         # a soma joint (the pelvis joint is body 1 in R)
//! optional = false             # true: held in the reference posture if none of its columns is there
//! rotations = [{ column = "knee_angle_r", axis = "-y" }]
//! ```
//!
//! Each joint's S_JK is the product, in the order listed, of the rotations by each column's
//! angle about its axis (`x`, `y`, `z`, `-x`, `-y`, `-z`, soma axes, in the lower body's frame
//! as rotated by the rotations before it: body-fixed). Joints not named stay in the reference
//! posture (S_JK = I). Two defaults: soma's own columns (`root_tx`..., `<joint>_alpha`,
//! `_beta`, `_gamma`, as `soma simulate` writes `trajectory.mot`), and OpenSim's full-body
//! coordinate names (`data/mappings/opensim-full-body.toml`).

use super::soma_mot::{parse_sequences, SEQUENCE_KEY};
use super::storage::Storage;
use super::ImportError;
use crate::io::located::line_of;
use crate::kinematics::Configuration;
use crate::model::{coordinate_names, from_opensim, mot_names, Model};
use crate::motion::Motion;
use crate::rotation::{Axis, Sequence};
use nalgebra::{Matrix3, Vector3};
use serde::Deserialize;
use toml::Spanned;

/// The default mapping for OpenSim's full-body coordinate names.
pub const OPENSIM_FULL_BODY: &str =
    include_str!("../../../../../data/mappings/opensim-full-body.toml");

/// An axis of soma's frames with a sign: a rotation by θ about `-y` is one by −θ about `y`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SignedAxis {
    /// The axis.
    pub axis: Axis,
    /// +1 or −1.
    pub sign: f64,
}

impl SignedAxis {
    /// From `x`, `+x`, `-x`, ... (any case).
    pub fn parse(s: &str) -> Option<SignedAxis> {
        let t = s.trim().to_ascii_lowercase();
        let (sign, a) = match t.strip_prefix('-') {
            Some(r) => (-1.0, r),
            None => (1.0, t.strip_prefix('+').unwrap_or(&t)),
        };
        let axis = match a {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        Some(SignedAxis { axis, sign })
    }

    /// The unit vector (sign included).
    pub fn unit_vector(self) -> Vector3<f64> {
        self.axis.unit_vector() * self.sign
    }

    /// The rotation matrix by `angle` (rad) about this axis.
    pub fn rotation_matrix(self, angle: f64) -> Matrix3<f64> {
        self.axis.rotation_matrix(self.sign * angle)
    }
}

/// One rotation of a joint: a column's angle about an axis.
#[derive(Debug, Clone, PartialEq)]
pub struct RotationStep {
    /// The column label.
    pub column: String,
    /// The axis.
    pub axis: SignedAxis,
}

/// The rotations that make one soma joint's S_JK.
#[derive(Debug, Clone, PartialEq)]
pub struct JointMap {
    /// The soma joint name.
    pub joint: String,
    /// Held in the reference posture if none of its columns is in the file.
    pub optional: bool,
    /// Composed body-fixed, in order.
    pub rotations: Vec<RotationStep>,
    /// The 1-based line in the mapping file, if from a file.
    pub line: Option<usize>,
}

/// One mapped joint as applied to a file: its body index (0-based) and its steps, each a
/// column (`None`: the file lacks it, the angle is 0) and an axis.
type JointSteps = (usize, Vec<(Option<usize>, SignedAxis)>);

/// A mapping of Storage columns onto soma's coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct CoordinateMapping {
    /// Where it comes from (a file, or `default: ...`).
    pub source: String,
    /// One line on what it is for.
    pub description: String,
    /// Overrides the file's `inDegrees`.
    pub in_degrees: Option<bool>,
    /// The root position components x, y, z (m): a column and a sign, or none (0).
    pub root: [Option<(String, f64)>; 3],
    /// The 1-based line of `[root]` in the mapping file.
    pub root_line: Option<usize>,
    /// The joints.
    pub joints: Vec<JointMap>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSpec {
    description: Option<String>,
    in_degrees: Option<bool>,
    root: Option<Spanned<RootSpec>>,
    #[serde(default)]
    joint: Vec<Spanned<JointSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RootSpec {
    x: Option<String>,
    y: Option<String>,
    z: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct JointSpec {
    joint: String,
    #[serde(default)]
    optional: bool,
    rotations: Vec<Spanned<StepSpec>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct StepSpec {
    column: String,
    axis: String,
}

fn signed_column(s: &str) -> (String, f64) {
    let t = s.trim();
    match t.strip_prefix('-') {
        Some(r) => (r.trim().to_string(), -1.0),
        None => (t.strip_prefix('+').unwrap_or(t).trim().to_string(), 1.0),
    }
}

/// A TOML parse error as an [`ImportError`] at its line.
pub(crate) fn toml_error(text: &str, file: &str, e: &toml::de::Error) -> ImportError {
    let line = e.span().map(|s| line_of(text, s.start));
    ImportError {
        file: file.to_string(),
        line,
        message: e.message().trim().to_string(),
    }
}

impl CoordinateMapping {
    /// Parse a mapping file's text (`file` names it in messages).
    pub fn parse(text: &str, file: &str) -> Result<CoordinateMapping, ImportError> {
        let spec: FileSpec = toml::from_str(text).map_err(|e| toml_error(text, file, &e))?;
        let mut joints = Vec::new();
        for j in &spec.joint {
            let line = line_of(text, j.span().start);
            let js = j.get_ref();
            if js.rotations.is_empty() {
                return Err(ImportError::at(
                    file,
                    line,
                    format!("joint {}: no rotations", js.joint),
                ));
            }
            let mut rotations = Vec::new();
            for s in &js.rotations {
                let axis = SignedAxis::parse(&s.get_ref().axis).ok_or_else(|| {
                    ImportError::at(
                        file,
                        line_of(text, s.span().start),
                        format!(
                            "joint {}: axis `{}` is not one of x, y, z, -x, -y, -z",
                            js.joint,
                            s.get_ref().axis
                        ),
                    )
                })?;
                rotations.push(RotationStep {
                    column: s.get_ref().column.clone(),
                    axis,
                });
            }
            joints.push(JointMap {
                joint: js.joint.clone(),
                optional: js.optional,
                rotations,
                line: Some(line),
            });
        }
        let (root, root_line) = match &spec.root {
            Some(r) => {
                let g = r.get_ref();
                (
                    [&g.x, &g.y, &g.z].map(|c| c.as_deref().map(signed_column)),
                    Some(line_of(text, r.span().start)),
                )
            }
            None => ([None, None, None], None),
        };
        Ok(CoordinateMapping {
            source: file.to_string(),
            description: spec.description.unwrap_or_default(),
            in_degrees: spec.in_degrees,
            root,
            root_line,
            joints,
        })
    }

    /// soma's own columns for `model`, as `soma simulate` wrote them in `trajectory.mot` before
    /// the angle sequences: `root_tx root_ty root_tz` in OpenSim's axes (soma's (x, y, z) =
    /// (tx, −tz, ty)), then `<joint>_alpha`, `_beta`, `_gamma` (Bryant angles, S_JK = Rx(α)
    /// Ry(β) Rz(γ)) at every joint: [`CoordinateMapping::soma_in`] with `XYZ` everywhere.
    pub fn soma(model: &Model) -> CoordinateMapping {
        CoordinateMapping::soma_in(model, &vec![Sequence::XYZ; model.len()])
    }

    /// soma's own columns for `model` with each body's angles taken in its sequence (by body
    /// index; missing ones `XYZ`): `<joint>_alpha`, `_beta`, `_gamma` are the angles about X,
    /// Y and Z, composed body-fixed in the order of the sequence (`YXZ`: S_JK = Ry(β) Rx(α)
    /// Rz(γ); soma_mot.rs).
    pub fn soma_in(model: &Model, sequences: &[Sequence]) -> CoordinateMapping {
        let columns = mot_names(&coordinate_names(model));
        let layout = model.layout();
        // soma's axis i is OpenSim's column j with the sign that `from_opensim` gives it.
        let root = std::array::from_fn(|i| {
            (0..3).find_map(|j| {
                let s = from_opensim(Vector3::ith(j, 1.0))[i];
                (s != 0.0).then(|| (columns[j].clone(), s))
            })
        });
        let mixed = sequences.iter().any(|s| *s != Sequence::XYZ);
        CoordinateMapping {
            source: if mixed {
                "default: soma's own coordinates, angles in the file's sequences".into()
            } else {
                "default: soma's own coordinates".into()
            },
            description: "soma's angles per joint and the root position".into(),
            in_degrees: None,
            root,
            root_line: None,
            joints: model
                .bodies()
                .iter()
                .enumerate()
                .map(|(i, b)| {
                    let cols = &columns[layout.joint(b.number)];
                    let seq = sequences.get(i).copied().unwrap_or(Sequence::XYZ);
                    JointMap {
                        joint: b.joint.clone(),
                        optional: false,
                        rotations: seq
                            .axes()
                            .iter()
                            .map(|a| RotationStep {
                                column: cols[a.index()].clone(),
                                axis: SignedAxis {
                                    axis: *a,
                                    sign: 1.0,
                                },
                            })
                            .collect(),
                        line: None,
                    }
                })
                .collect(),
        }
    }

    /// OpenSim's full-body coordinate names (gait2392, Hamner, Rajagopal).
    pub fn opensim_full_body() -> CoordinateMapping {
        let mut m = CoordinateMapping::parse(OPENSIM_FULL_BODY, "opensim-full-body.toml")
            .unwrap_or_else(|_| CoordinateMapping {
                source: String::new(),
                description: String::new(),
                in_degrees: None,
                root: [None, None, None],
                root_line: None,
                joints: vec![],
            });
        m.source =
            "default: OpenSim full-body coordinates (data/mappings/opensim-full-body.toml)".into();
        for j in &mut m.joints {
            j.line = None;
        }
        m
    }

    /// The default mapping for a file's columns: soma's own if it has `root_tx` and
    /// `<joint>_alpha` columns, OpenSim's full-body one if it has `pelvis_tilt`; else an
    /// error at the labels line asking for a mapping file.
    pub fn default_for(model: &Model, table: &Storage) -> Result<CoordinateMapping, ImportError> {
        let first = model.bodies().first().map(|b| format!("{}_alpha", b.joint));
        if table.column("root_tx").is_some() && first.is_some_and(|c| table.column(&c).is_some()) {
            return match table.metadata.iter().find(|(k, _)| k == SEQUENCE_KEY) {
                Some((_, v)) => Ok(CoordinateMapping::soma_in(
                    model,
                    &parse_sequences(model, v, &table.file)?,
                )),
                None => Ok(CoordinateMapping::soma(model)),
            };
        }
        if table.column("pelvis_tilt").is_some() {
            return Ok(CoordinateMapping::opensim_full_body());
        }
        let shown: Vec<&str> = table
            .labels
            .iter()
            .skip(1)
            .take(6)
            .map(String::as_str)
            .collect();
        Err(ImportError::at(
            &table.file,
            table.labels_line,
            format!(
                "the columns ({}{}) are neither soma's own (root_tx, pelvis_alpha, ...) nor OpenSim's full-body coordinates (pelvis_tilt, hip_flexion_r, ...): give a mapping file (--mapping, docs/motion-import.md)",
                shown.join(", "),
                if table.labels.len() > 7 { ", ..." } else { "" }
            ),
        ))
    }

    /// The columns of `table` that this mapping does not use (besides `time`).
    pub fn unused_columns(&self, table: &Storage) -> Vec<String> {
        let used: Vec<&str> = self
            .root
            .iter()
            .flatten()
            .map(|(c, _)| c.as_str())
            .chain(
                self.joints
                    .iter()
                    .flat_map(|j| j.rotations.iter().map(|r| r.column.as_str())),
            )
            .collect();
        table
            .labels
            .iter()
            .skip(1)
            .filter(|l| !used.iter().any(|u| u.eq_ignore_ascii_case(l)))
            .cloned()
            .collect()
    }

    /// The motion of `model` that the rows of `table` describe under this mapping (the
    /// warnings of [`CoordinateMapping::apply_with_warnings`] dropped).
    pub fn apply(&self, model: &Model, table: &Storage) -> Result<Motion, ImportError> {
        self.apply_with_warnings(model, table).map(|(m, _)| m)
    }

    /// The motion of `model` that the rows of `table` describe under this mapping, and what
    /// was assumed: a column the mapping names but the file lacks (a planar model's
    /// `pelvis_list`, a tutorial file's `pelvis_tx`) is taken as 0 (m or deg), named in one
    /// warning; an `optional` joint none of whose columns is there stays in the reference
    /// posture without one. A mapping none of whose columns is in the file is an error.
    pub fn apply_with_warnings(
        &self,
        model: &Model,
        table: &Storage,
    ) -> Result<(Motion, Vec<String>), ImportError> {
        let file = table.file.as_str();
        let here = |line: Option<usize>, msg: String| match line {
            Some(l) => ImportError::at(&self.source, l, msg),
            None => ImportError::at(file, table.labels_line, msg),
        };
        // The columns named but absent, with what they were for; and whether any was found.
        let mut absent: Vec<String> = Vec::new();
        let mut found_any = false;
        let mut root = [None; 3];
        for (i, r) in self.root.iter().enumerate() {
            if let Some((c, s)) = r {
                match table.column(c) {
                    Some(j) => {
                        root[i] = Some((j, *s));
                        found_any = true;
                    }
                    None => absent.push(format!("{c} (root {}, m)", ["x", "y", "z"][i])),
                }
            }
        }
        // (body index, [(column or none: 0, axis)])
        let mut joints: Vec<JointSteps> = Vec::new();
        for jm in &self.joints {
            let body = model.find_joint(&jm.joint).ok_or_else(|| {
                let names: Vec<&str> = model.bodies().iter().map(|b| b.joint.as_str()).collect();
                here(
                    jm.line,
                    format!(
                        "joint `{}` is not a joint of model {} (its joints: {})",
                        jm.joint,
                        model.name(),
                        names.join(", ")
                    ),
                )
            })?;
            if joints.iter().any(|(b, _)| *b == body.number - 1) {
                return Err(here(
                    jm.line,
                    format!("joint `{}` is mapped twice", jm.joint),
                ));
            }
            let found: Vec<Option<usize>> = jm
                .rotations
                .iter()
                .map(|r| table.column(&r.column))
                .collect();
            if jm.optional && found.iter().all(Option::is_none) {
                continue;
            }
            for (r, f) in jm.rotations.iter().zip(&found) {
                if f.is_none() {
                    absent.push(format!("{} ({}, deg)", r.column, jm.joint));
                }
            }
            found_any |= found.iter().any(Option::is_some);
            let steps = jm.rotations.iter().zip(&found).map(|(r, f)| (*f, r.axis));
            joints.push((body.number - 1, steps.collect()));
        }
        if !found_any {
            return Err(here(
                self.root_line.or(self.joints.first().and_then(|j| j.line)),
                format!(
                    "none of the mapping's columns is in the file (its labels are on line {}; missing: {})",
                    table.labels_line,
                    absent.join(", ")
                ),
            ));
        }
        let mut warnings = table.warnings.clone();
        if !absent.is_empty() {
            warnings.push(format!(
                "{} column(s) of the mapping not in the file, taken as 0: {}",
                absent.len(),
                absent.join(", ")
            ));
        }
        let degrees = self.in_degrees.or(table.in_degrees).unwrap_or(true);
        let to_rad = if degrees {
            std::f64::consts::PI / 180.0
        } else {
            1.0
        };
        let frames = self.frames(model, table, &root, &joints, to_rad);
        Ok((
            Motion {
                source: format!(
                    "{} ({})",
                    table.name.clone().unwrap_or_default(),
                    self.source
                )
                .trim()
                .to_string(),
                time_s: table.times(),
                frames,
            },
            warnings,
        ))
    }

    /// One configuration per row of `table`: the root components from their columns
    /// (`root`: column and sign), each joint's S_JK from its steps (a column, or none: 0,
    /// and an axis), angles times `to_rad`.
    fn frames(
        &self,
        model: &Model,
        table: &Storage,
        root: &[Option<(usize, f64)>; 3],
        joints: &[JointSteps],
        to_rad: f64,
    ) -> Vec<Configuration> {
        let mut frames = Vec::with_capacity(table.rows.len());
        for row in &table.rows {
            let mut c = Configuration {
                p_OO1_0: Vector3::zeros(),
                S_JK: vec![Matrix3::identity(); model.len()],
            };
            for (i, r) in root.iter().enumerate() {
                if let Some((j, s)) = r {
                    c.p_OO1_0[i] = s * row[*j] + 0.0; // no -0
                }
            }
            if self.root.iter().all(Option::is_none) {
                c.p_OO1_0 = Configuration::reference(model).p_OO1_0;
            }
            for (b, steps) in joints {
                let mut s = Matrix3::identity();
                for (j, axis) in steps {
                    if let Some(j) = j {
                        s *= axis.rotation_matrix(row[*j] * to_rad);
                    }
                }
                c.S_JK[*b] = s;
            }
            frames.push(c);
        }
        frames
    }
}
