//! Acceleration kinematics: angular accelerations and the accelerations of origins and mass
//! centres, from the generalized speeds and their derivatives (the derivatives of Huston 11.9
//! and 11.49).

use super::{Data, KinematicsError};
use crate::model::Model;
use nalgebra::Vector3;

/// Fill `data.alpha_0K_0`, `data.a_OOk_0`, `data.a_OGk_0` from the speeds `y` and their time
/// derivatives `ydot` (both length 3N+3). Positions and velocities must be current.
/// Allocates nothing.
///
/// With ω̂k in Bj components, d/dt (S_0J ω̂k) = S_0J dω̂k/dt + ωj × (S_0J ω̂k), so
/// αk = αj + S_0J ẏk + ωj × (S_0J ŷk). The root's ẏ1..3 is the acceleration of O1 in R.
///
/// Errors: `data` made for a model of another size, or `y` or `ydot` of another length.
pub fn update_accelerations(
    model: &Model,
    y: &[f64],
    ydot: &[f64],
    data: &mut Data,
) -> Result<(), KinematicsError> {
    data.check(model)?;
    super::check_length("speeds", y, model.len())?;
    super::check_length("speed rates", ydot, model.len())?;
    update_accelerations_unchecked(model, y, ydot, data);
    Ok(())
}

/// [`update_accelerations`] for a `data` and vectors known to fit the model.
pub(crate) fn update_accelerations_unchecked(
    model: &Model,
    y: &[f64],
    ydot: &[f64],
    data: &mut Data,
) {
    let l = model.layout();
    for (i, b) in model.bodies().iter().enumerate() {
        let w_hat = Vector3::from_column_slice(&y[l.joint(b.number)]);
        let w_hat_dot = Vector3::from_column_slice(&ydot[l.joint(b.number)]);
        if let Some(j) = b.parent_index() {
            let S = data.S_0K[j];
            let wj = data.w_0K_0[j];
            data.alpha_0K_0[i] = data.alpha_0K_0[j] + S * w_hat_dot + wj.cross(&(S * w_hat));
            let xi = data.p_OOk_0[i] - data.p_OOk_0[j];
            data.a_OOk_0[i] =
                data.a_OOk_0[j] + data.alpha_0K_0[j].cross(&xi) + wj.cross(&wj.cross(&xi));
        } else {
            data.alpha_0K_0[i] = w_hat_dot;
            data.a_OOk_0[i] = Vector3::from_column_slice(&ydot[l.root()]);
        }
        let r = data.p_OGk_0[i] - data.p_OOk_0[i];
        let w = data.w_0K_0[i];
        data.a_OGk_0[i] = data.a_OOk_0[i] + data.alpha_0K_0[i].cross(&r) + w.cross(&w.cross(&r));
    }
}
