//! The scenario file's keys as serde reads them (docs/scenario-format.md), before any rule is
//! checked.

use serde::Deserialize;
use std::collections::BTreeMap;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct Raw {
    pub(super) name: String,
    #[serde(default)]
    pub(super) description: String,
    pub(super) model: Option<String>,
    pub(super) duration: f64,
    pub(super) output_rate: Option<f64>,
    pub(super) gravity: Option<Vec<f64>>,
    /// Angle unit of the scenario's angles (drivers, neutral postures, limits): deg default.
    pub(super) units: Option<String>,
    #[serde(default)]
    pub(super) integrator: RawIntegrator,
    /// The initial state: the keys of a pose/state file (docs/pose-format.md).
    pub(super) initial: Option<toml::Table>,
    /// "as_given" (default) or "zero_momentum": how the free speeds start.
    pub(super) initial_speeds: Option<String>,
    /// Hold every joint (and the root) that no driver drives at its initial posture: a fully
    /// prescribed motion, i.e. inverse dynamics along the whole motion.
    pub(super) hold_undriven: Option<bool>,
    #[serde(default)]
    pub(super) joints: BTreeMap<String, RawJoint>,
    #[serde(default)]
    pub(super) driver: Vec<RawDriver>,
    pub(super) contact: Option<RawContact>,
    #[serde(default)]
    pub(super) external_force: Vec<RawLoad>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawIntegrator {
    pub(super) method: Option<String>,
    pub(super) rtol: Option<f64>,
    pub(super) atol: Option<f64>,
    pub(super) max_step: Option<f64>,
    pub(super) min_step: Option<f64>,
    pub(super) step: Option<f64>,
}

#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawJoint {
    pub(super) stiffness: Option<f64>,
    pub(super) stiffness_cubic: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) friction: Option<f64>,
    pub(super) friction_speed: Option<f64>,
    pub(super) neutral: Option<Vec<f64>>,
    pub(super) limits: Option<RawLimits>,
    pub(super) limit_stiffness: Option<f64>,
    pub(super) limit_damping: Option<f64>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLimits {
    pub(super) sequence: Option<String>,
    pub(super) alpha: Option<Vec<f64>>,
    pub(super) beta: Option<Vec<f64>>,
    pub(super) gamma: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawDriver {
    pub(super) joint: String,
    pub(super) alpha: Option<RawFunction>,
    pub(super) beta: Option<RawFunction>,
    pub(super) gamma: Option<RawFunction>,
    pub(super) x: Option<RawFunction>,
    pub(super) y: Option<RawFunction>,
    pub(super) z: Option<RawFunction>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawFunction {
    pub(super) kind: String,
    pub(super) value: Option<f64>,
    pub(super) from: Option<f64>,
    pub(super) to: Option<f64>,
    pub(super) start: Option<f64>,
    pub(super) end: Option<f64>,
    pub(super) amplitude: Option<f64>,
    pub(super) frequency: Option<f64>,
    pub(super) phase: Option<f64>,
    pub(super) offset: Option<f64>,
    pub(super) times: Option<Vec<f64>>,
    pub(super) values: Option<Vec<f64>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawContact {
    pub(super) spheres: Option<String>,
    pub(super) stiffness: Option<f64>,
    pub(super) exponent: Option<f64>,
    pub(super) damping: Option<f64>,
    pub(super) friction: Option<f64>,
    pub(super) slip_speed: Option<f64>,
    #[serde(default)]
    pub(super) sphere: Vec<RawSphere>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawSphere {
    pub(super) name: String,
    pub(super) body: String,
    pub(super) center: Vec<f64>,
    pub(super) radius: f64,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLoad {
    pub(super) body: String,
    pub(super) point: Option<Vec<f64>>,
    pub(super) force: Option<Vec<f64>>,
    pub(super) moment: Option<Vec<f64>>,
    pub(super) frame: Option<String>,
    pub(super) start: Option<f64>,
    pub(super) end: Option<f64>,
}
