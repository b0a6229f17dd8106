//! soma: computational human body models after R. L. Huston, *Principles of Biomechanics*,
//! chapters 10 and 11.
//!
//! The library never prints and never exits: every fallible call returns a typed error.
//! See [`notation`] for the symbols, frames and units used throughout, and `ARCHITECTURE.md`
//! in the repository for the layers of the modules below.
//!
//! Load the built-in 50th percentile male, bend the left elbow (its Bryant angle β) and find
//! the accelerations ẏ with the articulated-body algorithm:
//!
//! ```
//! use soma::{forward_dynamics_aba, load_builtin, Configuration, Forces, Workspace};
//!
//! let model = load_builtin("huston-male-50")?;
//! let mut q = vec![0.0; model.layout().dof()];
//! q[model.coordinate_index("left_elbow.beta")?] = 1.2;
//! let cfg = Configuration::from_coordinates(&model, &q)?;
//! let mut ws = Workspace::new(&model);
//! let ydot = forward_dynamics_aba(&model, &cfg, &vec![0.0; q.len()], &Forces::default(), &mut ws)?;
//! // Standing free in gravity, the body falls: O1 accelerates at g downwards.
//! assert!((ydot[2] + 9.80665).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! More in `crates/soma/examples/` (forward dynamics, a simulation, the inverse dynamics of a
//! motion), each run by the tests.

#![warn(missing_docs)]

pub mod anthropometry;
pub mod check;
pub mod dynamics;
mod fast_math;
pub mod ground_reaction;
pub mod ik;
pub mod inertia;
pub mod inverse_motion;
pub mod io;
pub mod kinematics;
pub mod markers;
pub mod model;
pub mod motion;
pub mod notation;
pub mod pose;
pub mod results;
pub mod rotation;
pub mod signal;
pub mod simulate;
pub mod spatial;
pub mod study;
#[cfg(test)]
pub(crate) mod test_util;
pub mod topology;
pub mod units;
pub mod view;
pub mod whole_body;

pub use dynamics::{
    forward_dynamics_aba, inverse_dynamics, mass_matrix_crba, DynamicsError, Forces, Workspace,
    DEFAULT_GRAVITY,
};
pub use inverse_motion::{inverse_dynamics_of_motion, InverseMotion, InverseSettings};
pub use io::model_file::{load_builtin, load_named};
pub use kinematics::Configuration;
pub use model::{Body, Model, StateLayout};
pub use results::OutputFolder;
pub use simulate::{run, Outcome, RunSettings, Setup};
