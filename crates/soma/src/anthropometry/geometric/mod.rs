//! Geometric body models: segments as solids of uniform density, computed from body
//! measurements.
//!
//! - [`solids`]: Yeadon's stadium solid and semi-ellipsoid (mass, mass centre, inertia);
//! - [`measurements`]: Yeadon's 95 measurements and their rules;
//! - [`measurement_file`]: the measurement file (TOML or the yeadon package's text;
//!   `docs/measurements.md`);
//! - [`yeadon`]: Yeadon's (1990) 40-solid model from 95 measurements, as a soma model.

pub mod measurement_file;
pub mod measurements;
pub mod solids;
pub mod yeadon;

#[cfg(test)]
mod tests;
