//! Geometric body models: segments as solids of uniform density, computed from body
//! measurements.
//!
//! - [`solids`]: Yeadon's stadium solid and semi-ellipsoid (mass, mass centre, inertia);
//! - [`measurements`]: the measurement file (`docs/measurements.md`);
//! - [`yeadon`]: Yeadon's (1990) 40-solid model from 95 measurements, as a soma model.

pub mod measurements;
pub mod solids;
pub mod yeadon;

#[cfg(test)]
mod tests;
