//! Measured ground reactions: the force plates of a gait laboratory, as read from an OpenSim
//! GRF `.mot`/`.sto` or a C3D file's force platforms (`crate::io::import`), in soma's R
//! (X forward, Y left, Z up), SI units, on the file's own time base.
//!
//! Each plate gives, per sample, the force F it applies to the subject, the centre of
//! pressure P (the point on the plate's surface where the moment of the plate's load has no
//! horizontal component) and the free moment T about P; the load's moment about R's origin O
//! is M_O = p_OP × F + T.
//!
//! One algorithm per file (docs/motion-import.md, "Measured ground reactions"):
//!
//! | file | what |
//! |---|---|
//! | `assign.rs` | each plate's loaded intervals (F_z above a threshold) given to a foot: the nearest to the centre of pressure, or the body an ExternalLoads file names |
//! | `filter.rs` | per (plate, body): zero outside the intervals, F and M_O filtered as the kinematics, resampled at the motion's times |
//! | `apply.rs` | the loads of one motion sample as RNEA's external loads on the bodies' origins |
//! | `residual.rs` | the root residual force and moment, RMS and peak, beside the body weight |

#![allow(non_snake_case)]

use nalgebra::Vector3;
use thiserror::Error;

pub mod apply;
pub mod assign;
pub mod filter;
pub mod residual;

pub use assign::{
    assign_explicit, assign_nearest_foot, loaded_runs, LoadedInterval, DEFAULT_THRESHOLD_N,
};
pub use filter::{assigned_loads, AssignedLoads, LoadSeries, GRF_TIME_TOLERANCE};
pub use residual::{mean_com_height, root_residual, RootResidual};

/// One force plate's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// The plate's name: the column prefix of a GRF file (`""`, `"1_"`, `"2_"`), or `"1"`,
    /// `"2"`, ... for a C3D file's platforms in their order.
    pub name: String,
    /// F per sample: the force the plate applies to the subject, N, components in R.
    pub force: Vec<Vector3<f64>>,
    /// P per sample: the centre of pressure, m, from O, components in R. Meaningless (but
    /// finite) where the plate is unloaded.
    pub cop: Vec<Vector3<f64>>,
    /// T per sample: the free moment about P, N m, components in R.
    pub free_moment: Vec<Vector3<f64>>,
}

impl Plate {
    /// M_O at sample `i`: the moment of the plate's load about O, N m, in R.
    pub fn moment_about_origin(&self, i: usize) -> Vector3<f64> {
        self.cop[i].cross(&self.force[i]) + self.free_moment[i]
    }
}

/// The force plates of one trial on one time base.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundReactions {
    /// The file (as given).
    pub source: String,
    /// Sample times, s, increasing, on the file's time origin.
    pub time_s: Vec<f64>,
    /// The plates, each with one value per sample.
    pub plates: Vec<Plate>,
}

/// Why measured loads cannot be assigned or prepared.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum GroundReactionError {
    /// The model has no body of this name (the automatic rule needs both feet).
    #[error("the model has no body named `{0}`: the automatic assignment of plates to feet needs `right foot` and `left foot` (or give an ExternalLoads file)")]
    NoFoot(String),
    /// The motion's postures cannot be evaluated.
    #[error("the motion: {0}")]
    Motion(String),
    /// Too few samples to filter.
    #[error("the ground reactions have {0} samples; filtering needs at least 3")]
    TooShort(usize),
    /// The GRF's times are not uniform enough to filter.
    #[error("ground-reaction sample times deviate by up to {deviation_s} s from a uniform grid of {interval_s} s: the filter needs uniform sampling (or give no cut-off)")]
    NonUniform {
        /// The mean interval, s.
        interval_s: f64,
        /// The largest deviation, s.
        deviation_s: f64,
    },
    /// A filter that cannot be applied at the GRF's rate.
    #[error("filtering the ground reactions: {0}")]
    Filter(#[from] crate::signal::FilterError),
    /// Loads prepared for another motion.
    #[error("the measured loads are on {loads} samples, the motion has {motion} (or other times): prepare them for this motion")]
    TimeBase {
        /// The loads' sample count.
        loads: usize,
        /// The motion's.
        motion: usize,
    },
}

/// How each plate's loaded intervals are given to bodies.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Assignment<'a> {
    /// To the foot nearest the centre of pressure over each interval ([`assign_nearest_foot`]).
    NearestFoot,
    /// To `bodies[plate]` (1..=N; `None`: the plate is not used), as an ExternalLoads file
    /// says.
    Bodies(&'a [Option<usize>]),
}

/// The measured loads of `grf` for `motion`: assigned (plates loaded above `threshold_n`, N),
/// filtered at `cutoff_hz` (the kinematics' cut-off; `None`: not filtered) and resampled at
/// the motion's times, ready for [`crate::inverse_motion::InverseSettings::measured`].
pub fn measured_loads(
    model: &crate::model::Model,
    motion: &crate::motion::Motion,
    grf: &GroundReactions,
    assignment: Assignment,
    threshold_n: f64,
    cutoff_hz: Option<f64>,
) -> Result<AssignedLoads, GroundReactionError> {
    let (intervals, unused) = match assignment {
        Assignment::NearestFoot => assign_nearest_foot(model, motion, grf, threshold_n)?,
        Assignment::Bodies(b) => (assign_explicit(grf, b, threshold_n), Vec::new()),
    };
    let mut out = assigned_loads(grf, intervals, cutoff_hz, &motion.time_s)?;
    for (p, a, b) in unused {
        out.warnings.push(format!(
            "{}: plate `{}` is loaded from {a} s to {b} s, outside the motion: not used",
            grf.source, grf.plates[p].name
        ));
    }
    Ok(out)
}
