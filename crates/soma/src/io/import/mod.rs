//! Import motions from the file formats of other tools (docs/motion-import.md):
//!
//! | file | format |
//! |---|---|
//! | `storage.rs` | OpenSim `.mot` / `.sto` (Storage), both the OpenSim 4 and the SIMM / OpenSim 3 headers |
//! | `mapping.rs` | the mapping of a `.mot` coordinate set onto soma's joints (TOML), soma's own and OpenSim's full-body defaults |
//! | `bvh.rs` | Biovision Hierarchy `.bvh`: skeleton and motion, any channel order |
//! | `skeleton.rs` | the mapping of a BVH skeleton onto soma's 17 bodies, the CMU default |
//! | `c3d/` | C3D files: markers, analog channels, events, force platforms (soma's own parser) |
//! | `trc.rs` | TRC marker trajectories (OpenSim / Motion Analysis, as soma writes them) |
//!
//! Every importer returns a [`crate::motion::Motion`] for a given model (or, for C3D and TRC,
//! the markers), or an [`ImportError`] that names the file and the 1-based line.

#![allow(non_snake_case)]

mod bvh;
mod c3d;
mod mapping;
mod skeleton;
mod storage;
mod trc;

pub use bvh::{parse_bvh, Bvh, BvhAxes, BvhJoint, Channel, MAX_BVH_DEPTH};
pub use c3d::{
    ground_reactions, load_c3d, load_c3d_file, parse_c3d, parse_c3d_file, AnalogChannel, Analogs,
    C3dEvent, C3dFile, ForcePlatform, Markers, PlatformLoads, Processor,
};
pub use mapping::{CoordinateMapping, JointMap, RotationStep, SignedAxis, OPENSIM_FULL_BODY};
pub use skeleton::{reference_axis, smallest_rotation, Align, SegmentMap, SkeletonMapping, CMU};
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
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            format: None,
            mapping: None,
            scale: 1.0,
            bvh_axes: bvh::BvhAxes::default(),
        }
    }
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

/// Import a motion file (`.mot`, `.sto` or `.bvh`) for `model`, with `options`.
pub fn load_motion(
    model: &Model,
    path: &Path,
    options: &ImportOptions,
) -> Result<Motion, ImportError> {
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
    let text = read_text(path)?;
    let mapping_text = match &options.mapping {
        Some(p) => Some((p.display().to_string(), read_text(p)?)),
        None => None,
    };
    let mapping = mapping_text.as_ref().map(|(f, t)| (f.as_str(), t.as_str()));
    parse_motion(model, &text, &shown, format, mapping, options)
}

/// Import a motion from its text (what [`load_motion`] does once the files are read): `file`
/// names it in messages; `mapping` is a mapping file's (name, text), `None`: the defaults;
/// `options.format` and `options.mapping` are not used (the format is `format`).
pub fn parse_motion(
    model: &Model,
    text: &str,
    file: &str,
    format: MotionFormat,
    mapping: Option<(&str, &str)>,
    options: &ImportOptions,
) -> Result<Motion, ImportError> {
    match format {
        MotionFormat::Storage => {
            let table = storage::parse_storage(text, file)?;
            let map = match mapping {
                Some((f, t)) => mapping::CoordinateMapping::parse(t, f)?,
                None => mapping::CoordinateMapping::default_for(model, &table)?,
            };
            map.apply(model, &table)
        }
        MotionFormat::Bvh => {
            let b = bvh::parse_bvh(text, file)?;
            let map = match mapping {
                Some((f, t)) => skeleton::SkeletonMapping::parse(t, f)?,
                None => skeleton::SkeletonMapping::cmu(),
            };
            map.apply(model, &b, options.scale, options.bvh_axes)
        }
    }
}

#[cfg(test)]
mod tests;
