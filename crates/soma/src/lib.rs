//! soma: computational human body models after R. L. Huston, *Principles of Biomechanics*,
//! chapters 10 and 11.
//!
//! The library never prints and never exits: every fallible call returns a typed error.
//! See [`notation`] for the symbols, frames and units used throughout.

pub mod anthropometry;
pub mod check;
pub mod dynamics;
mod fast_math;
pub mod inertia;
pub mod inverse_motion;
pub mod io;
pub mod kinematics;
pub mod model;
pub mod motion;
pub mod notation;
pub mod pose;
pub mod results;
pub mod rotation;
pub mod signal;
pub mod simulate;
pub mod spatial;
#[cfg(test)]
pub(crate) mod test_util;
pub mod topology;
pub mod units;
pub mod view;
pub mod whole_body;
