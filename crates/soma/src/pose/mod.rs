//! A posture and, optionally, the generalized speeds (and a state file's rates, forces and
//! loads) of a model, in SI: the type, how its entries are set by body, joint or coordinate
//! name, and its checks. The file formats that give one (pose and state files,
//! docs/pose-format.md) are read by [`crate::io::pose_file`].
//!
//! q and y follow [`crate::model::StateLayout`]: the root's translation at 0..3, then body k's
//! three entries at 3k..3k+3 (Huston Table 11.2, Eq. 11.15; Table 11.5).

#![allow(non_snake_case)]

mod error;
mod resolve;
mod slots;

pub use error::PostureError;
pub use resolve::resolve_body;
pub(crate) use resolve::{body_label, coordinate, CoordinateKind};
pub(crate) use slots::{check_list, Slots};

use crate::dynamics::ExternalLoad;
use crate::kinematics::Configuration;
use nalgebra::Vector3;

/// The largest magnitude of a component of `root_position` (O1 from O in R), m: a thousand
/// kilometres, far beyond any motion soma simulates, far below what overflows the whole-body
/// inertia about O.
pub const MAX_ROOT_POSITION: f64 = 1e6;

/// A posture and, optionally, the generalized speeds, in SI.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    /// The posture: p_OO1_0 and each S_JK.
    pub configuration: Configuration,
    /// The generalized coordinates q (length 3N+3): x, y, z of O1 in R (m), then each body's
    /// Bryant angles α, β, γ relative to its lower body (rad), Huston (11.15).
    pub q: Vec<f64>,
    /// The generalized speeds y (length 3N+3, Huston Table 11.5): y1..y3 velocity of O1 in R
    /// (m/s), then each body's angular velocity relative to its lower body, components in the
    /// lower body's frame (rad/s). `None` when the file gives neither `root_velocity` nor
    /// `speeds`.
    pub speeds: Option<Vec<f64>>,
    /// State files: the speed rates ẏ (length 3N+3): the acceleration of O1 in R (m/s^2),
    /// then each body's relative angular acceleration components in the lower body's frame
    /// (rad/s^2). `None` when the file gives neither `root_acceleration` nor `speed_rates`.
    pub speed_rates: Option<Vec<f64>>,
    /// State files: the generalized applied forces τ (length 3N+3, the order of the speeds):
    /// `root_force` on B1 at O1 (N, R), `root_moment` on B1 (N m, R), then each joint's moment
    /// applied by the lower body Bj on Bk, components in Bj's frame (N m; a file may give them
    /// in Bk's frame with `joint_moment_frame = "body"`). `None` when none are given.
    pub tau: Option<Vec<f64>>,
    /// State files: external forces and couples at points of bodies.
    pub external: Vec<ExternalLoad>,
    /// State files: gravity in R, m/s^2 (default 9.80665 m/s^2 along -Z).
    pub gravity: Vector3<f64>,
}
