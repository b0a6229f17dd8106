//! What is wrong with a posture: the checks of [`super::Slots`] and [`super::resolve_body`].

use crate::kinematics::KinematicsError;
use thiserror::Error;

/// A posture that breaks a rule: an unknown body, joint or coordinate, a list of the wrong
/// length, a value that is not finite or out of range, an entry given twice.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PostureError {
    /// A key that names no body or joint of the model.
    #[error("unknown body or joint '{key}'{suggestion}; {valid}")]
    UnknownBody {
        /// The key as written.
        key: String,
        /// ` (did you mean 'x'?)` or empty.
        suggestion: String,
        /// A few valid keys.
        valid: String,
    },
    /// A `coordinates` key that is not `<body or joint>.alpha|beta|gamma` or `root.x|y|z`.
    #[error("unknown coordinate '{key}': {reason}")]
    UnknownCoordinate {
        /// The key as written.
        key: String,
        /// Why, with the valid forms.
        reason: String,
    },
    /// A list of the wrong length.
    #[error("expected {expected} numbers ({what}), found {found}")]
    WrongCount {
        /// What the numbers are.
        what: &'static str,
        /// How many are needed.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A NaN or infinite value.
    #[error("{value} is not a finite number (entry {index})")]
    NotFinite {
        /// 0-based position in the list (0 for a single number).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A root position beyond [`super::MAX_ROOT_POSITION`]: the whole-body inertia about O and the
    /// dynamics would overflow.
    #[error("{value:e} m is beyond the bound of {max:e} m (rule: the root position is at most 1e6 m from O in each component)")]
    OutOfRange {
        /// The value, m.
        value: f64,
        /// The bound, m.
        max: f64,
    },
    /// A frame name that is not one of the accepted ones.
    #[error("unknown frame '{name}' (expected {expected})")]
    Frame {
        /// The name as written.
        name: String,
        /// The accepted names.
        expected: &'static str,
    },
    /// The same body (or coordinate) given twice.
    #[error("{what} is given twice: also as {first}")]
    Duplicate {
        /// The body or coordinate, e.g. `body 5 (lower left arm)` or `root.z`.
        what: String,
        /// The key path of its first appearance, e.g. `angles."5"`.
        first: String,
    },
    /// The coordinates do not make a configuration (a vector of the wrong length).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
}
