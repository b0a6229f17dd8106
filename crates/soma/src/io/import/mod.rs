//! Import motions from the file formats of other tools (docs/motion-import.md):
//!
//! | file | format |
//! |---|---|
//! | `storage.rs` | OpenSim `.mot` / `.sto` (Storage), both the OpenSim 4 and the SIMM / OpenSim 3 headers |
//! | `mapping.rs` | the mapping of a `.mot` coordinate set onto soma's joints (TOML), soma's own and OpenSim's full-body defaults |
//! | `soma_mot.rs` | soma's own `.mot`: angles in each joint's clinical sequence (flexion first at hips, knees, elbows), unwrapped |
//! | `bvh.rs` | Biovision Hierarchy `.bvh`: skeleton and motion, any channel order |
//! | `bvh_prep.rs` | a BVH made ready for mapping: a name prefix stripped, leading rest-pose frames dropped, the rest pose's stature |
//! | `skeleton.rs` | the mapping of a BVH skeleton onto soma's 17 bodies; the built-in mappings (CMU, 3ds Max, Mixamo, Poser/DAZ, HumanIK) |
//! | `c3d/` | C3D files: markers, analog channels, events, force platforms (soma's own parser) |
//! | `grf.rs` | OpenSim ground-reaction `.mot` / `.sto` (force plates) |
//! | `external_loads.rs` | OpenSim ExternalLoads `.xml` (which body each plate loads) |
//! | `trc.rs` | TRC marker trajectories (OpenSim / Motion Analysis, as soma writes them) |
//!
//! Every importer returns a [`crate::motion::Motion`] for a given model (or, for C3D and TRC,
//! the markers), or an [`ImportError`] that names the file and the 1-based line;
//! [`load_motion_report`] also returns the warnings (what was assumed or dropped) as data.

#![allow(non_snake_case)]

mod bvh;
mod bvh_prep;
mod c3d;
mod external_loads;
mod grf;
mod mapping;
mod skeleton;
mod soma_mot;
mod storage;
mod trc;

pub use bvh::{parse_bvh, Bvh, BvhAxes, BvhJoint, Channel, MAX_BVH_DEPTH};
pub use bvh_prep::{
    JUMP_WINDOW, PLAUSIBLE_STATURE_M, REST_POSE_JUMP_DEG, REST_POSE_JUMP_RATIO,
    REST_POSE_TOLERANCE_DEG,
};
pub use c3d::{
    ground_reactions, load_c3d, load_c3d_file, parse_c3d, parse_c3d_file, AnalogChannel, Analogs,
    C3dEvent, C3dFile, ForcePlatform, Markers, PlatformLoads, Processor,
};
pub use external_loads::{
    load_external_loads, parse_external_loads, soma_body_of, ExternalForceEntry, ExternalLoads,
    MAX_XML_BYTES, MAX_XML_DEPTH,
};
pub use grf::{grf_from_storage, load_grf, parse_grf, plate_columns, GrfFile, PlateColumns};
pub use mapping::{CoordinateMapping, JointMap, RotationStep, SignedAxis, OPENSIM_FULL_BODY};
pub use skeleton::{
    reference_axis, smallest_rotation, Align, BvhOptions, SegmentMap, SkeletonMapping, CMU,
};
pub use soma_mot::{
    angles_about_axes, clinical_sequence, clinical_sequences, matrix_about_axes, motion_angles,
    parse_sequences, sequences_value, soma_mot, SEQUENCE_KEY,
};
pub use storage::{parse_storage, Storage};
pub use trc::{load_trc, parse_trc, parse_trc_bytes};

use crate::model::Model;
use crate::motion::Motion;
use std::path::Path;
use thiserror::Error;

/// A motion file that cannot be imported: the file, the 1-based line where there is one, and
/// what is wrong.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{file}{}: {message}", line.map(|l| format!(":{l}")).unwrap_or_default())]
pub struct ImportError {
    /// The file (as given).
    pub file: String,
    /// 1-based line, where the fault has one.
    pub line: Option<usize>,
    /// What is wrong.
    pub message: String,
}

impl ImportError {
    /// An error at a line of a file.
    pub fn at(file: &str, line: usize, message: impl Into<String>) -> ImportError {
        ImportError {
            file: file.to_string(),
            line: Some(line),
            message: message.into(),
        }
    }

    /// An error about a whole file.
    pub fn file(file: &str, message: impl Into<String>) -> ImportError {
        ImportError {
            file: file.to_string(),
            line: None,
            message: message.into(),
        }
    }
}

/// The motion file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MotionFormat {
    /// OpenSim `.mot` / `.sto`.
    Storage,
    /// Biovision Hierarchy `.bvh`.
    Bvh,
}

impl MotionFormat {
    /// The format of a file from its name (`.mot`, `.sto`, `.bvh`, any case).
    pub fn from_path(path: &Path) -> Option<MotionFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "mot" | "sto" => Some(MotionFormat::Storage),
            "bvh" => Some(MotionFormat::Bvh),
            _ => None,
        }
    }
}

/// How to import a motion file.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// The format; `None`: from the file name.
    pub format: Option<MotionFormat>,
    /// A mapping file (TOML): a `.mot` coordinate mapping (`mapping`) or a BVH skeleton
    /// mapping (`skeleton`); `None`: the defaults.
    pub mapping: Option<std::path::PathBuf>,
    /// BVH: metres per file length unit (0.01 for cm, 0.0254 for inches).
    pub scale: f64,
    /// BVH: the file's axes.
    pub bvh_axes: bvh::BvhAxes,
    /// The time window, s on the file's time base: keep the samples from `start_s` (`None`:
    /// the first) to `end_s` (`None`: the last) ([`Motion::window`]).
    pub start_s: Option<f64>,
    /// The end of the time window, s.
    pub end_s: Option<f64>,
    /// BVH: drop the rest-pose (T-pose) frames the file begins with
    /// ([`Bvh::leading_rest_frames`]), saying how many in a warning.
    pub drop_tpose: bool,
    /// BVH: strip this prefix from the joint names (`mixamorig:`), so that a mapping written
    /// without it matches ([`Bvh::strip_prefix`]).
    pub bvh_prefix: Option<String>,
    /// BVH: leave the ROOT's OFFSET out of the positions ([`BvhOptions::ignore_root_offset`]).
    pub bvh_ignore_root_offset: bool,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            format: None,
            mapping: None,
            scale: 1.0,
            bvh_axes: bvh::BvhAxes::default(),
            start_s: None,
            end_s: None,
            drop_tpose: false,
            bvh_prefix: None,
            bvh_ignore_root_offset: false,
        }
    }
}

/// An imported motion and what the import assumed or dropped on the way (a coordinate taken
/// as 0, a row count that differs from the header's, T-pose frames dropped, a length unit that
/// looks wrong), one sentence each, for the caller to show.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The motion.
    pub motion: Motion,
    /// The warnings, in the order they arose.
    pub warnings: Vec<String>,
}

/// Read a file's text, as an [`ImportError`] on failure.
pub(crate) fn read_text(path: &Path) -> Result<String, ImportError> {
    utf8_text(read_bytes(path)?, &path.display().to_string())
}

/// Read a recorded file's bytes by the one reader of user files ([`crate::io::read`]: regular
/// files only, at most [`DATA_CAP`](crate::io::read::DATA_CAP)), as an [`ImportError`].
pub(crate) fn read_bytes(path: &Path) -> Result<Vec<u8>, ImportError> {
    crate::io::read::read_bytes(path, crate::io::read::DATA_CAP).map_err(|e| {
        ImportError::file(
            &path.display().to_string(),
            format!("cannot read the file: {e}"),
        )
    })
}

/// The bytes of a file named `shown` as text: an error at the line of the first byte that is
/// not UTF-8.
pub(crate) fn utf8_text(bytes: Vec<u8>, shown: &str) -> Result<String, ImportError> {
    String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let text = String::from_utf8_lossy(&e.as_bytes()[..at]).into_owned();
        ImportError::at(
            shown,
            crate::io::located::line_of(&text, at),
            "not UTF-8 text",
        )
    })
}

/// `Some("C3D")` or `Some("TRC")` for a marker file's name (any case), else `None`.
fn marker_file(path: &Path) -> Option<&'static str> {
    let ext = path.extension()?.to_str()?;
    if ext.eq_ignore_ascii_case("c3d") {
        Some("C3D")
    } else if ext.eq_ignore_ascii_case("trc") {
        Some("TRC")
    } else {
        None
    }
}

/// Import a motion file (`.mot`, `.sto` or `.bvh`) for `model`, with `options` (the
/// warnings of [`load_motion_report`] dropped).
pub fn load_motion(
    model: &Model,
    path: &Path,
    options: &ImportOptions,
) -> Result<Motion, ImportError> {
    load_motion_report(model, path, options).map(|i| i.motion)
}

/// The built-in mappings, (name, TOML text): a `.mot` coordinate mapping (`opensim-full-body`)
/// and the BVH skeletons (data/mappings/NAME.toml), each selectable by name with `--mapping`.
pub const BUILTIN_MAPPINGS: [(&str, &str); 6] = [
    ("opensim-full-body", OPENSIM_FULL_BODY),
    ("cmu-bvh", CMU),
    (
        "cmu-3dsmax-bvh",
        include_str!("../../../../../data/mappings/cmu-3dsmax-bvh.toml"),
    ),
    (
        "mixamo-bvh",
        include_str!("../../../../../data/mappings/mixamo-bvh.toml"),
    ),
    (
        "poser-bvh",
        include_str!("../../../../../data/mappings/poser-bvh.toml"),
    ),
    (
        "humanik-bvh",
        include_str!("../../../../../data/mappings/humanik-bvh.toml"),
    ),
];

/// The TOML text of the built-in mapping `name` ([`BUILTIN_MAPPINGS`]), if there is one.
pub fn builtin_mapping(name: &str) -> Option<&'static str> {
    BUILTIN_MAPPINGS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
}

/// The text of the mapping `options.mapping` names: a built-in one by its name
/// ([`BUILTIN_MAPPINGS`], or `builtin:NAME`), else a file; (its name for messages, its text).
fn mapping_text(mapping: &Path) -> Result<(String, String), ImportError> {
    let given = mapping.to_str().unwrap_or_default();
    let name = given.strip_prefix("builtin:").unwrap_or(given);
    if let Some(text) = builtin_mapping(name) {
        return Ok((format!("builtin:{name}"), text.to_string()));
    }
    let looks_like_a_name = !given.contains(['/', '\\', '.']);
    if given.starts_with("builtin:") || (looks_like_a_name && !mapping.exists()) {
        let names: Vec<&str> = BUILTIN_MAPPINGS.iter().map(|(n, _)| *n).collect();
        return Err(ImportError::file(
            given,
            format!(
                "no built-in mapping is named `{name}` and there is no such file (the built-in ones: {})",
                names.join(", ")
            ),
        ));
    }
    Ok((mapping.display().to_string(), read_text(mapping)?))
}

/// Import a motion file (`.mot`, `.sto` or `.bvh`) for `model`, with `options`: the motion
/// and the warnings.
pub fn load_motion_report(
    model: &Model,
    path: &Path,
    options: &ImportOptions,
) -> Result<Imported, ImportError> {
    let shown = path.display().to_string();
    let format = match options.format.or_else(|| MotionFormat::from_path(path)) {
        Some(f) => f,
        None if marker_file(path).is_some() => {
            return Err(ImportError::file(
                &shown,
                format!(
                    "a {} file holds marker trajectories, not a motion of the model (segment frames from markers are not available): read the markers with `soma import`",
                    marker_file(path).unwrap_or_default()
                ),
            ))
        }
        None => {
            return Err(ImportError::file(
                &shown,
                "cannot tell the motion format from the file name (use .mot, .sto or .bvh, or give the format)",
            ))
        }
    };
    let mapping = match &options.mapping {
        Some(p) => Some(mapping_text(p)?),
        None => None,
    };
    let text = read_text(path)?;
    let mapping = mapping.as_ref().map(|(f, t)| (f.as_str(), t.as_str()));
    parse_motion_report(model, &text, &shown, format, mapping, options)
}

/// Import a motion from its text (what [`load_motion`] does once the files are read), the
/// warnings dropped: see [`parse_motion_report`].
pub fn parse_motion(
    model: &Model,
    text: &str,
    file: &str,
    format: MotionFormat,
    mapping: Option<(&str, &str)>,
    options: &ImportOptions,
) -> Result<Motion, ImportError> {
    parse_motion_report(model, text, file, format, mapping, options).map(|i| i.motion)
}

/// Import a motion from its text (what [`load_motion_report`] does once the files are read):
/// `file` names it in messages; `mapping` is a mapping file's (name, text), `None`: the
/// defaults; `options.format` and `options.mapping` are not used (the format is `format`).
/// The BVH options act in this order: the name prefix stripped, the leading T-pose frames
/// dropped, the skeleton mapped; then the time window is cut (on the file's time base).
pub fn parse_motion_report(
    model: &Model,
    text: &str,
    file: &str,
    format: MotionFormat,
    mapping: Option<(&str, &str)>,
    options: &ImportOptions,
) -> Result<Imported, ImportError> {
    let (motion, warnings) = match format {
        MotionFormat::Storage => {
            let table = storage::parse_storage(text, file)?;
            let map = match mapping {
                Some((f, t)) => mapping::CoordinateMapping::parse(t, f)?,
                None => mapping::CoordinateMapping::default_for(model, &table)?,
            };
            let (motion, mut warnings) = map.apply_with_warnings(model, &table)?;
            let bvh_only = [
                (options.drop_tpose, "--drop-tpose"),
                (options.bvh_prefix.is_some(), "--bvh-prefix"),
                (options.bvh_ignore_root_offset, "--bvh-ignore-root-offset"),
            ];
            for (_, flag) in bvh_only.iter().filter(|(on, _)| *on) {
                warnings.push(format!("{flag} applies to BVH files only: not used"));
            }
            (motion, warnings)
        }
        MotionFormat::Bvh => bvh_motion(model, text, file, mapping, options)?,
    };
    let motion = match (options.start_s, options.end_s) {
        (None, None) => motion,
        (start, end) => motion
            .window(start, end)
            .map_err(|e| ImportError::file(file, format!("time window: {e}")))?,
    };
    Ok(Imported { motion, warnings })
}

/// A BVH file's motion under `options`, with the warnings.
fn bvh_motion(
    model: &Model,
    text: &str,
    file: &str,
    mapping: Option<(&str, &str)>,
    options: &ImportOptions,
) -> Result<(Motion, Vec<String>), ImportError> {
    let mut b = bvh::parse_bvh(text, file)?;
    let mut warnings = Vec::new();
    if let Some(p) = &options.bvh_prefix {
        b.strip_prefix(p)?;
    }
    if options.drop_tpose {
        let n = b.leading_rest_frames();
        b.drop_leading_frames(n);
        warnings.push(match n {
            0 => "--drop-tpose: the file does not begin with a rest pose (T-pose): no frame dropped".to_string(),
            _ => format!(
                "--drop-tpose: dropped {n} leading rest-pose (T-pose) frame(s) (t = 0 s to {} s); the motion starts at frame {}, t = {} s",
                (n - 1) as f64 * b.frame_time,
                n + 1,
                n as f64 * b.frame_time
            ),
        });
    }
    let map = match mapping {
        Some((f, t)) => skeleton::SkeletonMapping::parse(t, f)?,
        None => skeleton::SkeletonMapping::cmu(),
    };
    let o = BvhOptions {
        scale: options.scale,
        axes: options.bvh_axes,
        ignore_root_offset: options.bvh_ignore_root_offset,
    };
    let (motion, w) = map.apply_with_warnings(model, &b, &o)?;
    warnings.extend(w);
    Ok((motion, warnings))
}

#[cfg(test)]
mod real_tests;
#[cfg(test)]
mod tests;
