//! Simulations of gross human motion: scenarios, integrators, drivers, contact (the results
//! folder is [`crate::results`]).

pub mod contact;
pub mod dop853;
pub mod functions;
pub mod integrate;
pub mod record;
pub mod run;
pub mod scenario;
pub mod semi_implicit;
pub mod system;
pub mod work;

pub use record::{ContactSample, EnergySample, Memory, Recorder, Sample, DRIFT_FLOOR_J};
pub use run::{run, Method, Outcome, RunSettings};
pub use scenario::{
    load_scenario, parse_scenario, Scenario, ScenarioError, BUILTIN_SCENARIOS, DEFAULT_SCENARIO,
};
pub use system::{Driver, Setup, SimError, System, TimedLoad, MAX_SPEED};
pub use work::{estimate_work, RowSize, WorkError, WorkEstimate, WorkLimits};

#[cfg(test)]
mod tests;
