//! Forward dynamics by the articulated body algorithm (Featherstone 2008, Section 7.3), in R
//! about O, O(N), with a floating root and spherical joints.

use super::workspace::Matrix6x3;
use super::workspace::{
    articulate_joint, gravity_acceleration, prepare, tau_at, validate, Workspace,
};
use super::{DynamicsError, Forces};
use crate::kinematics::Configuration;
use crate::model::Model;
use crate::model::RootJoint;
use crate::spatial::cross_force;
use nalgebra::{Vector3, Vector6};

/// The generalized accelerations ẏ (length 3N+3) at (q, y) under `forces`, into `ws.ydot`;
/// the body accelerations are in `ws.kin` (`alpha_0K_0`, `a_OGk_0`). Allocates nothing.
pub fn forward_dynamics_aba<'w>(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &'w mut Workspace,
) -> Result<&'w [f64], DynamicsError> {
    validate(model, cfg, y, forces)?;
    prepare(model, cfg, y, forces.external, ws);
    let n = model.len();
    for i in 0..n {
        ws.IA[i] = ws.I[i];
        let h = ws.I[i] * ws.v[i];
        ws.pA[i] = cross_force(&ws.v[i], &h) - ws.f_ext[i];
    }
    // Inward: articulated inertias and bias forces.
    for i in (1..n).rev() {
        let b = &model.bodies()[i];
        if b.lower == 0 {
            continue;
        }
        let tau = Vector3::new(
            tau_at(forces.tau, 3 * i + 3),
            tau_at(forces.tau, 3 * i + 4),
            tau_at(forces.tau, 3 * i + 5),
        );
        articulate_joint(ws, i, b.lower - 1, tau, None)?;
    }
    // The root: a 6-degree-of-freedom joint with R, or (pinned) a spherical joint at O1.
    let s = ws.S_root;
    let a_in = gravity_acceleration(&forces.gravity) + ws.c[0];
    if model.root() == RootJoint::Pinned {
        let s3: Matrix6x3 = s.fixed_columns::<3>(3).into_owned();
        let u_root = ws.IA[0] * s3;
        let d = s3.transpose() * u_root;
        let dinv = d.try_inverse().ok_or(DynamicsError::Singular { body: 1 })?;
        let tau = Vector3::new(
            tau_at(forces.tau, 3),
            tau_at(forces.tau, 4),
            tau_at(forces.tau, 5),
        );
        let yd = dinv * (tau - s3.transpose() * ws.pA[0] - u_root.transpose() * a_in);
        if yd.iter().any(|x| !x.is_finite()) {
            return Err(DynamicsError::Singular { body: 1 });
        }
        ws.a[0] = a_in + s3 * yd;
        ws.ydot.rows_mut(0, 3).fill(0.0);
        ws.ydot.rows_mut(3, 3).copy_from(&yd);
    } else {
        let u_root = ws.IA[0] * s;
        let d_root = s.transpose() * u_root;
        let chol = d_root
            .cholesky()
            .ok_or(DynamicsError::Singular { body: 1 })?;
        let mut tau_root = Vector6::zeros();
        for l in 0..6 {
            tau_root[l] = tau_at(forces.tau, l);
        }
        let rhs = tau_root - s.transpose() * ws.pA[0] - u_root.transpose() * a_in;
        let yd_root = chol.solve(&rhs);
        if yd_root.iter().any(|x| !x.is_finite()) {
            return Err(DynamicsError::Singular { body: 1 });
        }
        ws.a[0] = a_in + s * yd_root;
        ws.ydot.rows_mut(0, 6).copy_from(&yd_root);
    }
    // Outward: accelerations.
    for i in 1..n {
        let j = model.bodies()[i].lower - 1;
        let a_in = ws.a[j] + ws.c[i];
        let yd = ws.Dinv[i] * (ws.u[i] - ws.U[i].transpose() * a_in);
        ws.a[i] = a_in + ws.S[i] * yd;
        ws.ydot.rows_mut(3 * i + 3, 3).copy_from(&yd);
    }
    crate::kinematics::update_velocities(model, y, &mut ws.kin);
    crate::kinematics::update_accelerations(model, y, ws.ydot.as_slice(), &mut ws.kin);
    Ok(ws.ydot.as_slice())
}
