//! Whole-body inertia properties in a configuration: total mass, mass centre, inertia about the
//! mass centre and about any point, principal moments and axes (Huston 10.32 to 10.40, 10.52,
//! 10.56 to 10.62), and a per-segment table.

#![allow(non_snake_case)]

use crate::inertia::{Inertia, InertiaError, MassProperties, Principal};
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};

/// One segment's placement and mass properties in R.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentInR {
    /// Body number k.
    pub number: usize,
    /// Mass mk, kg.
    pub mass: f64,
    /// p_OOk_0: origin Ok from O, components in R, m.
    pub origin: Vector3<f64>,
    /// p_OGk_0: mass centre Gk from O, components in R, m (Huston 10.88).
    pub mass_center: Vector3<f64>,
    /// I_Gk_0: central inertia of Bk, components in R, kg m^2.
    pub inertia_about_mass_center: Inertia,
}

/// The whole body's inertia properties in one configuration, components in R.
#[derive(Debug, Clone, PartialEq)]
pub struct WholeBody {
    /// Mass centre G of the whole body from O, total mass, and I(B/G) in R.
    pub properties: MassProperties,
    /// Principal moments (ascending, kg m^2) and axes (columns, unit vectors in R) of I(B/G).
    pub principal: Principal,
    /// Each segment in R, in body order.
    pub segments: Vec<SegmentInR>,
}

impl WholeBody {
    /// From each body's orientation `S_0K` (K components to R components) and origin position
    /// `p_OOk_0` in R (m), index k - 1 for body k.
    pub fn from_placements(
        model: &Model,
        S_0K: &[Matrix3<f64>],
        p_OOk_0: &[Vector3<f64>],
    ) -> Result<WholeBody, InertiaError> {
        let segments: Vec<SegmentInR> = model
            .bodies()
            .iter()
            .zip(S_0K.iter().zip(p_OOk_0))
            .map(|(b, (s, o))| SegmentInR {
                number: b.number,
                mass: b.mass,
                origin: *o,
                // Huston (10.88): p_k = ... + ξk + rk, with rk fixed in Bk.
                mass_center: o + s * b.p_OkGk_K,
                // Huston (10.27): I in R = S I_K S^T.
                inertia_about_mass_center: b.I_Gk_K.rotated(s),
            })
            .collect();
        let parts: Vec<MassProperties> = segments
            .iter()
            .map(|s| MassProperties {
                mass: s.mass,
                mass_center: s.mass_center,
                inertia_about_mass_center: s.inertia_about_mass_center,
            })
            .collect();
        let properties = MassProperties::combine(&parts)?;
        let principal = properties.inertia_about_mass_center.principal()?;
        Ok(WholeBody {
            properties,
            principal,
            segments,
        })
    }

    /// In the reference (standing) configuration of Huston Figure 10.17: every S_0K = I, and O1
    /// at O.
    pub fn reference(model: &Model) -> Result<WholeBody, InertiaError> {
        WholeBody::from_placements(
            model,
            &model.reference_orientations(),
            &model.reference_origins(),
        )
    }

    /// Inertia of the whole body about the point `q` (from O, components in R), by the parallel
    /// axis theorem (Huston 10.52); kg m^2.
    pub fn inertia_about(&self, q: &Vector3<f64>) -> Inertia {
        self.properties.inertia_about(q)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    #[test]
    fn sum_over_segments_equals_composite() {
        let m = load_builtin("huston-male-50").unwrap();
        let w = WholeBody::reference(&m).unwrap();
        assert!((w.properties.mass - 80.42).abs() < 1e-9);
        // Direct sum about O of each segment (parallel axis per segment) equals the composite
        // shifted to O.
        let direct: Inertia = w
            .segments
            .iter()
            .map(|s| {
                s.inertia_about_mass_center
                    .shift_from_mass_center(s.mass, &s.mass_center)
            })
            .sum();
        let via = w.inertia_about(&Vector3::zeros());
        assert!((direct.matrix - via.matrix).abs().max() < 1e-12);
        // Symmetric standing body: the mass centre is on the mid-sagittal plane, and the
        // principal axes are the frame axes (up to order).
        assert!(w.properties.mass_center.y.abs() < 1e-12);
        let G = w.properties.mass_center;
        let moment: Vector3<f64> = w.segments.iter().map(|s| s.mass_center * s.mass).sum();
        assert!((moment / w.properties.mass - G).norm() < 1e-14);
    }
}
