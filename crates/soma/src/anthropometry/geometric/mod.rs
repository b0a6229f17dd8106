//! Geometric body models: segments as solids of uniform density, computed from body
//! measurements.
//!
//! - `solids`: Yeadon's stadium solid and semi-ellipsoid (mass, mass centre, inertia);
//! - `measurements`: Yeadon's 95 measurements and their rules;
//! - `measurement_file`: the measurement file (TOML or the yeadon package's text;
//!   `docs/measurements.md`);
//! - `yeadon`: Yeadon's (1990) 40-solid model from 95 measurements, as a soma model.

mod measurement_file;
mod measurements;
mod solids;
mod yeadon;

pub use measurement_file::{load_measurements, parse_measurements, MeasurementSyntax};
pub use measurements::{
    index_of, DensitySet, MeasurementError, MeasurementRule, Measurements, DENSITY_GROUPS,
    FORMAT_TAG, NAMES,
};
pub use solids::{semi_ellipsoid, stadium_solid, SolidError, SolidProperties, Stadium};
pub use yeadon::{foot_turn, yeadon_model, Alignment, PlacedSolid, YeadonModel, CITATION};

#[cfg(test)]
mod tests;
