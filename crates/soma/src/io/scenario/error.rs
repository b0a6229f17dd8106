//! The error of a scenario that cannot be loaded.

use crate::io::located::Located;
use crate::io::model_file::ModelFileError;
use crate::io::pose_file::PoseErrorKind;
use crate::io::read::ReadError;
use crate::pose::PostureError;
use crate::simulate::FunctionError;
use crate::units::UnitError;
use thiserror::Error;

/// A scenario that cannot be loaded: the file (or `builtin:NAME`), the line where known, the
/// key path (e.g. `driver[0].alpha`) and the rule ([`ScenarioErrorKind`]), read through
/// `Deref` (`e.file`, `e.line`, `e.key`, `e.kind`).
pub type ScenarioError = Located<ScenarioErrorKind>;

/// What is wrong in a scenario; the errors of the readers it calls are kept as they are.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScenarioErrorKind {
    /// TOML syntax, an unknown key, a value of the wrong type (the TOML reader's message).
    #[error("{0}")]
    Syntax(String),
    /// A rule of the scenario format (a range, a name, a choice among keywords).
    #[error("{0}")]
    Rule(String),
    /// The scenario file cannot be read.
    #[error("cannot read the file: {0}")]
    Read(#[source] ReadError),
    /// The scenario's model cannot be loaded.
    #[error(transparent)]
    Model(#[from] ModelFileError),
    /// The initial state (`[initial]`, the keys of a pose file) is wrong.
    #[error(transparent)]
    Pose(#[from] PoseErrorKind),
    /// A key names no body or joint of the model.
    #[error(transparent)]
    Body(#[from] PostureError),
    /// An unknown angle unit.
    #[error(transparent)]
    Unit(#[from] UnitError),
    /// A driver's time function is wrong.
    #[error(transparent)]
    Function(#[from] FunctionError),
}

impl From<String> for ScenarioErrorKind {
    fn from(message: String) -> ScenarioErrorKind {
        ScenarioErrorKind::Rule(message)
    }
}
