//! Per-evaluation kinematic data, kept apart from the immutable model.

use super::KinematicsError;
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};

/// Everything computed from a configuration and its speeds, for bodies k = 1..=N at index k-1.
/// Made once per model by [`Data::new`]; the update functions overwrite it and allocate nothing.
#[derive(Debug, Clone, PartialEq)]
pub struct Data {
    /// S_0K: Bk's frame to R (K components to R components), Huston (11.36).
    pub S_0K: Vec<Matrix3<f64>>,
    /// p_OOk_0: origin Ok from O, components in R, m.
    pub p_OOk_0: Vec<Vector3<f64>>,
    /// p_OGk_0: mass centre Gk from O, components in R, m (Huston 10.88).
    pub p_OGk_0: Vec<Vector3<f64>>,
    /// w_0K_0: angular velocity of Bk in R, components in R, rad/s (Huston 11.9 to 11.13).
    pub w_0K_0: Vec<Vector3<f64>>,
    /// v_OOk_0: velocity of Ok in R, components in R, m/s.
    pub v_OOk_0: Vec<Vector3<f64>>,
    /// v_OGk_0: velocity of Gk in R, components in R, m/s.
    pub v_OGk_0: Vec<Vector3<f64>>,
    /// alpha_0K_0: angular acceleration of Bk in R, components in R, rad/s^2.
    pub alpha_0K_0: Vec<Vector3<f64>>,
    /// a_OOk_0: acceleration of Ok in R, components in R, m/s^2.
    pub a_OOk_0: Vec<Vector3<f64>>,
    /// a_OGk_0: acceleration of Gk in R, components in R, m/s^2.
    pub a_OGk_0: Vec<Vector3<f64>>,
}

impl Data {
    /// Storage for a model's kinematics, initialised to the reference configuration at rest.
    pub fn new(model: &Model) -> Data {
        let n = model.len();
        let z = vec![Vector3::zeros(); n];
        Data {
            S_0K: vec![Matrix3::identity(); n],
            p_OOk_0: model.reference_origins(),
            p_OGk_0: z.clone(),
            w_0K_0: z.clone(),
            v_OOk_0: z.clone(),
            v_OGk_0: z.clone(),
            alpha_0K_0: z.clone(),
            a_OOk_0: z.clone(),
            a_OGk_0: z,
        }
    }

    /// The data was made for a model of this size ([`Data::new`]): every array has one entry
    /// per body.
    pub(crate) fn check(&self, model: &Model) -> Result<(), KinematicsError> {
        let n = model.len();
        let lens = [
            self.S_0K.len(),
            self.p_OOk_0.len(),
            self.p_OGk_0.len(),
            self.w_0K_0.len(),
            self.v_OOk_0.len(),
            self.v_OGk_0.len(),
            self.alpha_0K_0.len(),
            self.a_OOk_0.len(),
            self.a_OGk_0.len(),
        ];
        match lens.iter().find(|&&l| l != n) {
            None => Ok(()),
            Some(&l) => Err(KinematicsError::WrongData { data: l, model: n }),
        }
    }
}
