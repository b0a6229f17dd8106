//! The keys of a pose or state file as serde reads them, before any rule is checked.

use serde::de::{Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use std::fmt;
use std::marker::PhantomData;

/// A table's entries in file order, repeated keys kept (JSON allows a key twice; TOML does not),
/// so that a body given twice is reported rather than silently overwritten.
#[derive(Debug)]
pub(super) struct Entries<T>(pub(super) Vec<(String, T)>);

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Entries<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V<T>(PhantomData<T>);
        impl<'de, T: Deserialize<'de>> Visitor<'de> for V<T> {
            type Value = Entries<T>;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str("a table keyed by body number, body name or joint name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Entries<T>, A::Error> {
                let mut v = Vec::new();
                while let Some((k, x)) = m.next_entry::<String, T>()? {
                    v.push((k, x));
                }
                Ok(Entries(v))
            }
        }
        d.deserialize_map(V(PhantomData))
    }
}

/// The keys of a pose file. A state file adds its keys here (and to the docs and schema).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPose {
    pub(super) format: Option<String>,
    pub(super) units: Option<String>,
    pub(super) length_unit: Option<String>,
    pub(super) root_position: Option<Vec<f64>>,
    pub(super) angles: Option<Entries<Vec<f64>>>,
    pub(super) coordinates: Option<Entries<f64>>,
    pub(super) root_velocity: Option<Vec<f64>>,
    pub(super) speeds: Option<Entries<Vec<f64>>>,
    // State files (docs/pose-format.md, "State files").
    pub(super) root_acceleration: Option<Vec<f64>>,
    pub(super) speed_rates: Option<Entries<Vec<f64>>>,
    pub(super) root_force: Option<Vec<f64>>,
    pub(super) root_moment: Option<Vec<f64>>,
    pub(super) joint_moments: Option<Entries<Vec<f64>>>,
    pub(super) joint_moment_frame: Option<String>,
    pub(super) external_forces: Option<Vec<RawLoad>>,
    pub(super) gravity: Option<Vec<f64>>,
}

/// One entry of `external_forces`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLoad {
    /// Body number, name or joint name.
    pub(super) body: String,
    /// Point of application from the body's origin, in the body's frame (file length unit);
    /// default the origin.
    pub(super) point: Option<Vec<f64>>,
    /// Force, N.
    pub(super) force: Option<Vec<f64>>,
    /// Couple, N m.
    pub(super) moment: Option<Vec<f64>>,
    /// "inertial" (default) or "body": the frame of `force` and `moment`.
    pub(super) frame: Option<String>,
}
