//! Kane's equations F_l + F*_l = 0 (l = 1..3N+3) with the generalized speeds of Huston Table
//! 11.5: the method Huston's chapters 10 and 11 prepare, completed here.
//!
//! With partial velocities v_Gk,l and partial angular velocities ω_k,l
//! ([`crate::kinematics::partial_velocities`], Table 11.6):
//! - generalized inertia forces F*_l = -Σk [mk a_Gk · v_Gk,l + (I_k αk + ωk × I_k ωk) · ω_k,l];
//! - generalized active forces F_l = Σk [mk g · v_Gk,l] + Σ loads [F · v_P,l + C · ω_k,l] + τ_l.
//!
//! Since a_Gk = Σm v_Gk,m ẏm + a⁰_Gk and αk = Σm ω_k,m ẏm + α⁰k (the terms without ẏ), Kane's
//! equations take the form M ẏ = f with
//! M_lm = Σk [mk v_Gk,l · v_Gk,m + ω_k,l · I_k ω_k,m] and
//! f_l = F_l - Σk [mk a⁰_Gk · v_Gk,l + (I_k α⁰k + ωk × I_k ωk) · ω_k,l].
//!
//! This is the reference formulation, O(N^2) in memory and O(N^3) in time; the recursive
//! algorithms give the same numbers faster.

use super::workspace::{tau_at, validate, Workspace};
use super::{DynamicsError, Forces, LoadFrame};
use crate::kinematics::{
    partial_angular_velocities, partial_velocities, update_accelerations_unchecked,
    update_positions_unchecked, update_velocities_unchecked, Configuration, Data,
};
use crate::model::Model;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

/// Kane's equations at one state: M ẏ = f.
#[derive(Debug, Clone, PartialEq)]
pub struct KaneEquations {
    /// The mass matrix, 3N+3 square, kg / kg m / kg m^2 by block.
    pub M: DMatrix<f64>,
    /// The right-hand side f = F + (the ẏ-free part of F*), in the order of the speeds.
    pub f: DVector<f64>,
    /// The generalized active forces F alone.
    pub f_active: DVector<f64>,
}

/// Partial velocities (3 x 3N+3) of a point P fixed in body k, at `p_OP_0` (from O, in R):
/// identity for the root's translation speeds and -[p_OpP ×] S_0L(p) for the speed triplet
/// of each body p on Bk's chain. Positions in `data` must be current.
pub fn point_partial_velocity(
    model: &Model,
    data: &Data,
    k: usize,
    p_OP_0: &Vector3<f64>,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(3, 3 * model.len() + 3);
    j.view_mut((0, 0), (3, 3)).copy_from(&Matrix3::identity());
    for p in model.topology().chain_to_root(k) {
        let l = model.bodies()[p - 1].lower;
        let s = if l == 0 {
            Matrix3::identity()
        } else {
            data.S_0K[l - 1]
        };
        let d = p_OP_0 - data.p_OOk_0[p - 1];
        j.view_mut((0, 3 * p), (3, 3))
            .copy_from(&(-d.cross_matrix() * s));
    }
    j
}

/// Kane's equations M ẏ = f at (q, y) under `forces`. `ws` provides the kinematics storage.
pub fn kane(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &mut Workspace,
) -> Result<KaneEquations, DynamicsError> {
    validate(model, cfg, y, forces, ws)?;
    let n = model.len();
    let dof = 3 * n + 3;
    let data = &mut ws.kin;
    update_positions_unchecked(model, cfg, data);
    update_velocities_unchecked(model, y, data);
    // The ẏ-free accelerations a⁰ and α⁰.
    let zeros = vec![0.0; dof];
    update_accelerations_unchecked(model, y, &zeros, data);
    let jv = partial_velocities(model, data);
    let jw = partial_angular_velocities(model, data);
    let mut m = DMatrix::zeros(dof, dof);
    let mut f_active = DVector::zeros(dof);
    let mut f_inertia0 = DVector::zeros(dof);
    for (k, b) in model.bodies().iter().enumerate() {
        let jvk = jv.rows(3 * k, 3);
        let jwk = jw.rows(3 * k, 3);
        let S = data.S_0K[k];
        let i0 = S * b.I_Gk_K.matrix * S.transpose();
        m += jvk.transpose() * jvk * b.mass + jwk.transpose() * i0 * jwk;
        let w = data.w_0K_0[k];
        let torque0 = i0 * data.alpha_0K_0[k] + w.cross(&(i0 * w));
        f_inertia0 += jvk.transpose() * (data.a_OGk_0[k] * b.mass) + jwk.transpose() * torque0;
        f_active += jvk.transpose() * (forces.gravity * b.mass);
    }
    for l in forces.external {
        let k = l.body - 1;
        let S = data.S_0K[k];
        let (force, moment) = match l.frame {
            LoadFrame::Inertial => (l.force, l.moment),
            LoadFrame::Body => (S * l.force, S * l.moment),
        };
        let p = data.p_OOk_0[k] + S * l.p_OkP_K;
        let jp = point_partial_velocity(model, data, l.body, &p);
        f_active += jp.transpose() * force + jw.rows(3 * k, 3).transpose() * moment;
    }
    for l in 0..dof {
        f_active[l] += tau_at(forces.tau, l);
    }
    let f = &f_active - f_inertia0;
    Ok(KaneEquations { M: m, f, f_active })
}
