//! Forward dynamics by the articulated body algorithm (Featherstone 2008, Section 7.3), in R
//! about O1, O(N), with a floating root and spherical joints.

use super::workspace::{
    articulate_joint, gravity_acceleration, init_articulated, inverse_checked, joint_acceleration,
    prepare, root_motion, root_system, tau_at, validate, Workspace,
};
use super::{DynamicsError, Forces};
use crate::kinematics::Configuration;
use crate::model::Model;
use crate::model::RootJoint;
use crate::spatial::Motion;
use nalgebra::{Matrix3, Vector3, Vector6};

/// The generalized accelerations ẏ (length 3N+3) at (q, y) under `forces`, into `ws.ydot`;
/// the body accelerations are in `ws.kin` (`alpha_0K_0`, `a_OGk_0`). Allocates nothing.
pub fn forward_dynamics_aba<'w>(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &'w mut Workspace,
) -> Result<&'w [f64], DynamicsError> {
    validate(model, cfg, y, forces, ws)?;
    prepare(model, cfg, y, forces.external, ws);
    let (n, l) = (model.len(), model.layout());
    init_articulated(ws, &[], 0.0, &Motion::zeros());
    // Inward: articulated inertias and bias forces.
    for i in (1..n).rev() {
        let b = &model.bodies()[i];
        let Some(j) = b.parent_index() else {
            continue;
        };
        let t = l.joint(b.number).start;
        let tau = Vector3::new(
            tau_at(forces.tau, t),
            tau_at(forces.tau, t + 1),
            tau_at(forces.tau, t + 2),
        );
        articulate_joint(ws, i, j, tau, None)?;
    }
    // The root: a 6-degree-of-freedom joint with R, or (pinned) a spherical joint at O1.
    let a_in = gravity_acceleration(&forces.gravity) + ws.c[0];
    let (d, mut rhs) = root_system(ws, &a_in);
    for c in 0..6 {
        rhs[c] += tau_at(forces.tau, c);
    }
    let singular = || DynamicsError::Singular { body: 1 };
    let yd_root = if model.root() == RootJoint::Pinned {
        let d_rr: Matrix3<f64> = d.fixed_view::<3, 3>(3, 3).into_owned();
        let dinv = inverse_checked(&d_rr).ok_or_else(singular)?;
        let yd = dinv * rhs.fixed_rows::<3>(3);
        Vector6::new(0.0, 0.0, 0.0, yd[0], yd[1], yd[2])
    } else {
        d.cholesky().ok_or_else(singular)?.solve(&rhs)
    };
    if yd_root.iter().any(|x| !x.is_finite()) {
        return Err(singular());
    }
    ws.a[0] = a_in + root_motion(&yd_root);
    ws.ydot.rows_mut(0, 6).copy_from(&yd_root);
    // Outward: accelerations.
    for (i, b) in model.bodies().iter().enumerate().skip(1) {
        let Some(j) = b.parent_index() else {
            continue;
        };
        let yd = joint_acceleration(ws, i, j);
        ws.ydot.rows_range_mut(l.joint(b.number)).copy_from(&yd);
    }
    crate::kinematics::update_velocities_unchecked(model, y, &mut ws.kin);
    crate::kinematics::update_accelerations_unchecked(model, y, ws.ydot.as_slice(), &mut ws.kin);
    Ok(ws.ydot.as_slice())
}
