//! Simulations of gross human motion: scenarios, integrators, drivers, contact (the results
//! folder is [`crate::results`]).

pub mod contact;
pub mod functions;
mod integrator;
pub mod record;
pub mod run;
mod sampler;
pub mod scenario;
mod stepper;
pub mod system;
pub mod work;

pub use integrator::Tolerances;
pub use record::{ContactSample, EnergySample, Memory, Recorder, Sample, DRIFT_FLOOR_J};
pub use run::{run, Method, Outcome, RunSettings};
pub use scenario::{
    load_scenario, parse_scenario, Scenario, ScenarioError, BUILTIN_SCENARIOS, DEFAULT_SCENARIO,
};
pub use system::{Driver, Setup, SimError, System, TimedLoad, MAX_SPEED};
pub use work::{estimate_work, RowSize, WorkError, WorkEstimate, WorkLimits};

#[cfg(test)]
mod tests;
