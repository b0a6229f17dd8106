//! Simulations of gross human motion: integrators, drivers, contact, results (scenario files are
//! read by `io::scenario`, above the engine).

pub mod contact;
pub mod dop853;
pub mod functions;
pub mod integrate;
pub mod output;
pub mod record;
pub mod run;
mod sci;
pub mod semi_implicit;
pub mod system;
pub mod work;

pub use record::{ContactSample, EnergySample, Memory, Recorder, Sample};
pub use run::{run, Method, Outcome, RunSettings};
pub use system::{Driver, Setup, SimError, System, TimedLoad, MAX_SPEED};
pub use work::{estimate_work, WorkError, WorkEstimate, WorkLimits};

#[cfg(test)]
mod tests;
