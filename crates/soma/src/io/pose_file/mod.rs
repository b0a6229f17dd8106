//! Pose and state files, the format: a posture and, optionally, speeds (see
//! `docs/pose-format.md`, with a JSON Schema in `docs/pose.schema.json`); the posture itself is
//! [`crate::pose::Pose`].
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
//!   names of [`crate::model::coordinate_names`].
//! - `root_position`: O1 from O in R, in `length_unit` (m by default); by default body 1's ξ1,
//!   as in the reference configuration.
//! - `root_velocity` (y1..y3, velocity of O1 in R, `length_unit` per second) and `speeds`
//!   (ŷk, angular velocity of Bk relative to Bj, components in Bj's frame, always rad/s).
//!
//! Everything is converted to SI here. The reader reads the raw serde struct (`raw`), locates
//! its keys in the text ([`SourceMap`]), then resolves the body keys with located errors (`build`), so
//! that a state file can add keys (speed rates, joint moments, external forces) to the raw
//! struct and resolve them with the same body-key and triplet helpers of [`crate::pose`].

mod build;
mod raw;

use crate::io::located::{Located, SourceMap};
use crate::io::model_file::Syntax;
use crate::model::Model;
use crate::pose::{Pose, PostureError};
use crate::units::UnitError;
use std::path::Path;
use thiserror::Error;

/// The format tag a pose file may carry as `format = "soma-pose/1"`.
pub const FORMAT_TAG: &str = "soma-pose/1";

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
    /// A posture that breaks a rule (an unknown body or joint, a wrong count, a duplicate ...).
    #[error(transparent)]
    Posture(#[from] PostureError),
}

/// A pose file that cannot be loaded: the file, the line and column (where known), the key
/// (a path: `angles."lower left arm"`, `root_position`, `units`) and the rule; read the details
/// through `Deref`: `err.line`, `err.key`, `err.kind`.
pub type PoseError = Located<PoseErrorKind>;

/// Parse a pose file's text for `model`. `file_name` names the file in error messages.
pub fn parse_pose(
    model: &Model,
    text: &str,
    syntax: Syntax,
    file_name: Option<&str>,
) -> Result<Pose, PoseError> {
    let raw: raw::RawPose = match syntax {
        Syntax::Toml => toml::from_str(text).map_err(|e| {
            let mut err = PoseError::new(PoseErrorKind::Syntax(e.message().to_string()));
            if let Some(span) = e.span() {
                let map = SourceMap::lines(text);
                err.line = Some(map.line(span.start));
                err.column = Some(map.column(span.start));
            }
            err.in_file(file_name)
        })?,
        Syntax::Json => serde_json::from_str(text).map_err(|e| {
            let msg = e.to_string();
            let suffix = format!(" at line {} column {}", e.line(), e.column());
            let msg = msg.strip_suffix(&suffix).unwrap_or(&msg).to_string();
            let mut err = PoseError::new(PoseErrorKind::Syntax(msg));
            if e.line() > 0 {
                err.line = Some(e.line());
                err.column = Some(e.column().max(1));
            }
            err.in_file(file_name)
        })?,
    };
    let map = SourceMap::new(text, syntax);
    build::build(model, &raw, &map).map_err(|e| e.in_file(file_name))
}

/// Read and parse a pose file; TOML unless the name ends in `.json`.
pub fn load_pose(model: &Model, path: &Path) -> Result<Pose, PoseError> {
    let name = path.display().to_string();
    let text = crate::io::read::read_text(path, crate::io::read::TEXT_CAP)
        .map_err(|e| PoseError::new(PoseErrorKind::Io(e)).in_file(Some(&name)))?;
    parse_pose(model, &text, Syntax::from_path(path), Some(&name))
}

#[cfg(test)]
mod tests;
