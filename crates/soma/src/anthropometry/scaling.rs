//! Scaling a model to a subject's stature and mass.
//!
//! Geometric similarity: every length (joint positions ξk = `p_OjOk_J`, mass-centre offsets
//! rk = `p_OkGk_K`, landmarks) is multiplied by the stature ratio λ = H / H_ref, every mass by
//! the mass ratio μ = M / M_ref, and every inertia (moments and products) by μ λ² — the
//! dimensions of mass times length squared. Densities therefore scale by μ / λ³: a tall light
//! subject gets the reference shape, not a thinner one.
//!
//! The reference stature H_ref of a model is computed from the model itself
//! ([`reference_stature`]): in the standing reference configuration (every S_0K = I), the height
//! of the `head_top` landmark above the lower of the `left_heel` / `right_heel` landmarks (the
//! sole). For the built-in models these landmarks are estimates (see their notes); the result
//! is 6.0575 ft = 1.846 m for `huston-male-50` (the left heel, whose leg is printed 0.02 ft
//! longer than the right; from the right heel it would be 6.0375 ft = 1.840 m). The reference mass is the model's total mass
//! (80.42 kg for `huston-male-50`).

#![allow(non_snake_case)]

use crate::inertia::{Inertia, Tolerance};
use crate::model::{BuildError, Landmark, Model, ModelInfo, Provenance};
use nalgebra::Vector3;
use thiserror::Error;

/// The landmark at the top of the head, used for the stature.
pub const HEAD_TOP: &str = "head_top";
/// The heel landmarks; the lower one is taken as the sole.
pub const HEELS: [&str; 2] = ["left_heel", "right_heel"];

/// Humanly possible statures, m: outside these a stature is an error, not a warning.
pub const STATURE_LIMITS: (f64, f64) = (0.5, 2.75);
/// Humanly possible body masses, kg.
pub const MASS_LIMITS: (f64, f64) = (2.0, 650.0);

/// Why a model cannot be scaled, or a subject is impossible.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScaleError {
    /// A measurement that is not a positive finite number.
    #[error("{quantity} {value} is not a positive finite number")]
    NotPositive {
        /// "stature" or "mass".
        quantity: &'static str,
        /// The value given.
        value: f64,
    },
    /// A measurement outside what a human body can have.
    #[error("{quantity} {value} {unit} is not a possible human {quantity} (soma accepts {min} to {max} {unit}){hint}")]
    Impossible {
        /// "stature" or "mass".
        quantity: &'static str,
        /// The value given.
        value: f64,
        /// Its unit.
        unit: &'static str,
        /// The lower limit.
        min: f64,
        /// The upper limit.
        max: f64,
        /// A hint, e.g. about units.
        hint: String,
    },
    /// The model lacks a landmark needed for its stature.
    #[error("model '{model}' has no '{landmark}' landmark, so its stature is unknown (scaling needs {HEAD_TOP} and {} or {})", HEELS[0], HEELS[1])]
    NoLandmark {
        /// The model's name.
        model: String,
        /// The missing landmark.
        landmark: &'static str,
    },
    /// The model's head top is not above its sole.
    #[error("model '{model}': the head top is not above the sole (stature {stature} m)")]
    NoStature {
        /// The model's name.
        model: String,
        /// The computed stature.
        stature: f64,
    },
    /// The scaled model breaks a rule (should not happen for a valid model).
    #[error(transparent)]
    Build(#[from] BuildError),
}

/// A subject: stature (m) and body mass (kg).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Subject {
    /// Standing height, floor to vertex, m.
    pub stature: f64,
    /// Body mass, kg.
    pub mass: f64,
}

impl Subject {
    /// Check that the stature and mass are positive, finite and humanly possible
    /// ([`STATURE_LIMITS`], [`MASS_LIMITS`]).
    pub fn validate(&self) -> Result<(), ScaleError> {
        for (quantity, value, unit, (min, max)) in [
            ("stature", self.stature, "m", STATURE_LIMITS),
            ("mass", self.mass, "kg", MASS_LIMITS),
        ] {
            if !crate::inertia::is_positive_finite(value) {
                return Err(ScaleError::NotPositive { quantity, value });
            }
            if value < min || value > max {
                let hint = if quantity == "stature" && (50.0..=275.0).contains(&value) {
                    format!("; give it in metres ({} m?)", value / 100.0)
                } else if quantity == "stature" && (500.0..=2750.0).contains(&value) {
                    format!("; give it in metres ({} m?)", value / 1000.0)
                } else {
                    String::new()
                };
                return Err(ScaleError::Impossible {
                    quantity,
                    value,
                    unit,
                    min,
                    max,
                    hint,
                });
            }
        }
        Ok(())
    }
}

/// A landmark's position in R in the reference configuration, m.
pub fn reference_landmark(model: &Model, name: &str) -> Option<Vector3<f64>> {
    let l = model.landmark(name)?;
    let origins = model.reference_origins();
    origins.get(l.body.checked_sub(1)?).map(|o| o + l.p_OkP_K)
}

/// The height of the sole (the lower heel landmark) in R, reference configuration, m.
pub fn sole_height(model: &Model) -> Result<f64, ScaleError> {
    let heels: Vec<f64> = HEELS
        .iter()
        .filter_map(|h| reference_landmark(model, h).map(|p| p.z))
        .collect();
    heels
        .into_iter()
        .reduce(f64::min)
        .ok_or_else(|| ScaleError::NoLandmark {
            model: model.name().to_string(),
            landmark: HEELS[0],
        })
}

/// The model's stature: the height of `head_top` above the sole in the standing reference
/// configuration, m (1.846 m for `huston-male-50`).
pub fn reference_stature(model: &Model) -> Result<f64, ScaleError> {
    let top = reference_landmark(model, HEAD_TOP).ok_or_else(|| ScaleError::NoLandmark {
        model: model.name().to_string(),
        landmark: HEAD_TOP,
    })?;
    let h = top.z - sole_height(model)?;
    if h > 0.0 && h.is_finite() {
        Ok(h)
    } else {
        Err(ScaleError::NoStature {
            model: model.name().to_string(),
            stature: h,
        })
    }
}

/// A scaled model, with the inertia tolerance it inherits (scaled), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct Scaled {
    /// The model.
    pub model: Model,
    /// Stature ratio λ = H / H_ref.
    pub length_ratio: f64,
    /// Mass ratio μ = M / M_ref.
    pub mass_ratio: f64,
    /// The reference stature H_ref, m.
    pub reference_stature: f64,
    /// The source's inertia rounding, scaled by μ λ² (kg m^2), to be kept with the model.
    pub tolerance: Option<Tolerance>,
}

/// Scale `model` to `subject`: lengths by λ = H / H_ref, masses by μ = M / M_ref, inertias by
/// μ λ² (see the module documentation). `tolerance` is the source model's inertia rounding, if
/// it has one (the built-ins' is given by their files); it is scaled with the inertias. The
/// result's name is `name`, and its provenance says what it was scaled from and by how much.
pub fn scale_model(
    model: &Model,
    subject: Subject,
    name: &str,
    tolerance: Option<Tolerance>,
) -> Result<Scaled, ScaleError> {
    subject.validate()?;
    let h_ref = reference_stature(model)?;
    let m_ref = model.total_mass();
    let lambda = subject.stature / h_ref;
    let mu = subject.mass / m_ref;
    let k_inertia = mu * lambda * lambda;
    let bodies = model
        .bodies()
        .iter()
        .map(|b| {
            let mut s = b.clone();
            s.p_OjOk_J *= lambda;
            s.p_OkGk_K *= lambda;
            s.mass *= mu;
            s.I_Gk_K = Inertia::from_matrix(b.I_Gk_K.matrix * k_inertia);
            s.source = Some(format!(
                "{}, body {}{}, scaled",
                model.name(),
                b.number,
                b.source
                    .as_deref()
                    .map(|x| format!(" ({x})"))
                    .unwrap_or_default()
            ));
            // Printed values are those of the source, not of this body.
            s.printed.clear();
            s
        })
        .collect();
    let how = format!(
        "scaled from {} by stature {:.4} m / {:.4} m = {:.5} (lengths), mass {:.3} kg / {:.3} kg = {:.5} (masses), inertias by mass ratio x length ratio^2 = {:.5}",
        model.name(),
        subject.stature,
        h_ref,
        lambda,
        subject.mass,
        m_ref,
        mu,
        k_inertia
    );
    let p = model.provenance();
    let notes = format!(
        "{how}. Reference stature: head_top above the sole (lower heel landmark) in the standing reference configuration. The source's errata and printed values apply to {} and are not repeated here. Source notes: {}",
        model.name(),
        p.notes.as_deref().unwrap_or("none")
    );
    let tolerance = tolerance.map(|t| Tolerance {
        rounding: t.rounding * k_inertia,
    });
    let info = ModelInfo {
        name: name.to_string(),
        description: format!(
            "{}, {how}",
            if model.description().is_empty() {
                model.name()
            } else {
                model.description()
            }
        ),
        provenance: Provenance {
            source: p.source.clone(),
            tables: p.tables.clone(),
            pages: p.pages.clone(),
            notes: Some(notes),
        },
        errata: vec![],
        tolerance,
        landmarks: model
            .landmarks()
            .iter()
            .map(|l| Landmark {
                p_OkP_K: l.p_OkP_K * lambda,
                ..l.clone()
            })
            .collect(),
        root: model.root(),
    };
    Ok(Scaled {
        model: Model::new(info, bodies)?,
        length_ratio: lambda,
        mass_ratio: mu,
        reference_stature: h_ref,
        tolerance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::units::FOOT;
    use crate::whole_body::WholeBody;

    fn male() -> Model {
        load_builtin("huston-male-50").unwrap()
    }

    #[test]
    fn huston_male_stature_is_six_feet_and_a_bit() {
        let h = reference_stature(&male()).unwrap();
        // head top 2.7285 ft above O1; left heel 3.329 ft below (right heel 3.309 ft).
        assert!((h - 6.0575 * FOOT).abs() < 1e-12, "{h}");
        assert!((h - 1.846).abs() < 0.001);
        let f = load_builtin("huston-female-50").unwrap();
        let hf = reference_stature(&f).unwrap();
        assert!(hf > 1.4 && hf < h, "{hf}");
    }

    #[test]
    fn scaling_laws() {
        let m = male();
        let s = scale_model(
            &m,
            Subject {
                stature: 1.70,
                mass: 65.0,
            },
            "small",
            None,
        )
        .unwrap();
        let lam = 1.70 / reference_stature(&m).unwrap();
        let mu = 65.0 / 80.42;
        assert!((s.model.total_mass() - 65.0).abs() < 1e-9);
        assert!((reference_stature(&s.model).unwrap() - 1.70).abs() < 1e-12);
        for (a, b) in m.bodies().iter().zip(s.model.bodies()) {
            assert!((b.p_OjOk_J - a.p_OjOk_J * lam).norm() < 1e-12);
            assert!((b.p_OkGk_K - a.p_OkGk_K * lam).norm() < 1e-12);
            assert!((b.mass - a.mass * mu).abs() < 1e-12);
            let d = b.I_Gk_K.matrix - a.I_Gk_K.matrix * (mu * lam * lam);
            assert!(d.abs().max() < 1e-15);
            assert!(b.printed.is_empty());
        }
        // Whole-body: mass centre height scales by λ, inertia by μ λ².
        let w0 = WholeBody::reference(&m).unwrap();
        let w1 = WholeBody::reference(&s.model).unwrap();
        assert!((w1.properties.mass_center - w0.properties.mass_center * lam).norm() < 1e-12);
        let d = w1.properties.inertia_about_mass_center.matrix
            - w0.properties.inertia_about_mass_center.matrix * (mu * lam * lam);
        assert!(d.abs().max() < 1e-12);
        let notes = s.model.provenance().notes.clone().unwrap();
        assert!(
            notes.starts_with("scaled from huston-male-50 by stature 1.7000 m"),
            "{notes}"
        );
    }

    #[test]
    fn impossible_subjects() {
        let m = male();
        let e = |stature, mass| {
            scale_model(&m, Subject { stature, mass }, "x", None)
                .unwrap_err()
                .to_string()
        };
        assert_eq!(
            e(-1.8, 80.0),
            "stature -1.8 is not a positive finite number"
        );
        assert_eq!(e(1.8, f64::NAN), "mass NaN is not a positive finite number");
        assert_eq!(
            e(180.0, 80.0),
            "stature 180 m is not a possible human stature (soma accepts 0.5 to 2.75 m); give it in metres (1.8 m?)"
        );
        assert!(e(1.8, 1000.0).contains("2 to 650 kg"));
    }
}
