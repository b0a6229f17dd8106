//! Measured ground reactions: the force plates of a gait laboratory, as read from an OpenSim
//! GRF `.mot`/`.sto` or a C3D file's force platforms (`crate::io::import`), in soma's R
//! (X forward, Y left, Z up), SI units, on the file's own time base.
//!
//! Each plate gives, per sample, the force F it applies to the subject, the centre of
//! pressure P (the point on the plate's surface where the moment of the plate's load has no
//! horizontal component) and the free moment T about P; the load's moment about R's origin O
//! is M_O = p_OP × F + T.

use nalgebra::Vector3;

/// One force plate's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Plate {
    /// The plate's name: the column prefix of a GRF file (`""`, `"1_"`, `"2_"`), or `"1"`,
    /// `"2"`, ... for a C3D file's platforms in their order.
    pub name: String,
    /// F per sample: the force the plate applies to the subject, N, components in R.
    pub force: Vec<Vector3<f64>>,
    /// P per sample: the centre of pressure, m, from O, components in R. Meaningless (but
    /// finite) where the plate is unloaded.
    pub cop: Vec<Vector3<f64>>,
    /// T per sample: the free moment about P, N m, components in R.
    pub free_moment: Vec<Vector3<f64>>,
}

impl Plate {
    /// M_O at sample `i`: the moment of the plate's load about O, N m, in R.
    pub fn moment_about_origin(&self, i: usize) -> Vector3<f64> {
        self.cop[i].cross(&self.force[i]) + self.free_moment[i]
    }
}

/// The force plates of one trial on one time base.
#[derive(Debug, Clone, PartialEq)]
pub struct GroundReactions {
    /// The file (as given).
    pub source: String,
    /// Sample times, s, increasing, on the file's time origin.
    pub time_s: Vec<f64>,
    /// The plates, each with one value per sample.
    pub plates: Vec<Plate>,
}
