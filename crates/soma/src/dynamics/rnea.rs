//! Inverse dynamics by the recursive Newton-Euler algorithm (Featherstone, Rigid Body Dynamics
//! Algorithms, 2008, Section 5.3), in R about O1, O(N).

use super::workspace::{
    gravity_acceleration, moment_about, prepare, root_force, root_motion, rotation_about, validate,
    Workspace,
};
use super::{DynamicsError, Forces};
use crate::kinematics::{check_vector, Configuration};
use crate::model::coordinate_names;
use crate::model::Model;
use nalgebra::Vector3;

/// The generalized forces τ (length 3N+3, in the order of the speeds) that give the speed
/// rates `ydot` at (q, y) under gravity and the external loads of `forces` (`forces.tau` is
/// ignored): `τ = M(q) ẏ + C(q, y) - F_gravity - F_external`.
///
/// τ[0..3] is the residual force on B1 at O1 and τ[3..6] the residual moment about O1 (both
/// R components), i.e. what the environment would have to supply; τ[3k..3k+3] is the moment
/// that Bj = L(Bk) applies on Bk, components in Bj's frame, N m. The result is in `ws.tau`;
/// the kinematics of the motion (velocities, accelerations) are in `ws.kin`. Allocates nothing.
pub fn inverse_dynamics<'w>(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    ydot: &[f64],
    forces: &Forces,
    ws: &'w mut Workspace,
) -> Result<&'w [f64], DynamicsError> {
    validate(model, cfg, y, forces, ws)?;
    check_vector("speed rates", ydot, model.len(), |i| {
        coordinate_names(model)[i].clone()
    })?;
    prepare(model, cfg, y, forces.external, ws);
    let a0 = gravity_acceleration(&forces.gravity);
    let (n, l) = (model.len(), model.layout());
    // Outward: accelerations and the net forces each body needs.
    for (i, b) in model.bodies().iter().enumerate() {
        if let Some(j) = b.parent_index() {
            let yd = Vector3::from_column_slice(&ydot[l.joint(b.number)]);
            let s_yd = rotation_about(&ws.p_O1Ok_0[i], &(ws.kin.S_0K[j] * yd));
            ws.a[i] = ws.a[j] + s_yd + ws.c[i];
        } else {
            let yd = nalgebra::Vector6::from_column_slice(&ydot[0..6]);
            ws.a[i] = a0 + root_motion(&yd) + ws.c[i];
        }
        let h = ws.I[i] * ws.v[i];
        ws.f[i] = ws.I[i] * ws.a[i] + ws.v[i].cross_force(&h) - ws.f_ext[i];
    }
    // Inward: each joint carries its subtree.
    for i in (0..n).rev() {
        let b = &model.bodies()[i];
        if let Some(j) = b.parent_index() {
            let s_0j = ws.kin.S_0K[j];
            let t = s_0j.transpose() * moment_about(&ws.p_O1Ok_0[i], &ws.f[i]);
            ws.tau.rows_range_mut(l.joint(b.number)).copy_from(&t);
            let fi = ws.f[i];
            ws.f[j] += fi;
        } else {
            let t = root_force(&ws.f[i]);
            ws.tau.rows_mut(0, 6).copy_from(&t);
        }
    }
    // Kinematics of the motion for reports.
    crate::kinematics::update_velocities_unchecked(model, y, &mut ws.kin);
    crate::kinematics::update_accelerations_unchecked(model, y, ydot, &mut ws.kin);
    Ok(ws.tau.as_slice())
}
