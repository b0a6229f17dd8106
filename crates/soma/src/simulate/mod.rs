//! Simulations of gross human motion: integrators, drivers, contact (scenario files are read
//! by `io::scenario`, above the engine; the results folder is `results`).

pub mod contact;
pub mod functions;
mod integrator;
pub mod record;
pub mod run;
mod sampler;
mod stepper;
pub mod system;
pub mod work;

pub use integrator::Tolerances;
pub use record::{ContactSample, EnergySample, Memory, Recorder, Sample, DRIFT_FLOOR_J};
pub use run::{run, Method, Outcome, RunSettings};
pub use system::{Driver, Setup, SimError, System, MAX_SPEED};
pub use work::{estimate_work, RowSize, WorkError, WorkEstimate, WorkLimits};

#[cfg(test)]
mod tests;
