//! Signal processing for measured motions: smoothing and differentiation of sampled data.
//!
//! | file | algorithm |
//! |---|---|
//! | `butterworth.rs` | zero-lag low-pass Butterworth filter (2nd order, run forward and back; Winter 2009, section 3.4) |
//! | `finite_difference.rs` | first and second derivatives by three-point (central) differences on any sampling |

mod butterworth;
mod finite_difference;

pub use butterworth::{butterworth_zero_lag, FilterError, DOUBLE_PASS_CORRECTION};
pub use finite_difference::{derivatives, unwrap_angles};
