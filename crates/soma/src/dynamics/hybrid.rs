//! Hybrid dynamics by the articulated body algorithm (Featherstone 2008, Section 9.2), in R
//! about O1, O(N): some joints follow prescribed accelerations, the others move freely under
//! the forces; one pass gives the free accelerations and the generalized forces the prescribed
//! joints take. Optionally with linearly implicit damping for a velocity step of length h
//! (the stiff dissipative forces of joints and contacts, taken at the end of the step).
//!
//! Prescribed motion: a prescribed joint passes its whole articulated inertia to its lower
//! body, with the bias of its known acceleration, p_j += p_i + I_i (c_i + S_i ÿ_i); in the
//! outward pass its force is τ_i = S_iᵀ (I_i a_i + p_i) (Featherstone 2008, Eqs. 9.17-9.19,
//! with the articulated-body equation f = Iᴬ a + pᴬ, Eq. 7.24).
//!
//! Implicit damping: with a the accelerations of a velocity step y⁺ = y + h a, a joint's
//! damping moment at the end of the step is τ(y⁺) ≈ τ(y) - h C_k a_k (C_k = -∂τ_k/∂ŷ_k), and a
//! body's damping force f(v⁺) ≈ f(v) - h B_k a_k,true (B_k = -∂f_k/∂v_k, spatial, in R about O1).
//! Moving the terms in a to the left adds h C_k to the joint's D = SᵀIᴬS and h B_k to the body's
//! inertia: M + h (C + Jᵀ B J) in the equations of motion, in O(N). Since the algorithm
//! carries gravity as a fictitious acceleration of the base, a_int = a_true - a_g, the body
//! term also adds h B_k a_g to the bias.

use super::workspace::{
    articulate_joint, gravity_acceleration, init_articulated, is_symmetric, joint_acceleration,
    moment_about, prepare, prepare_spatial, root_motion, root_system, rotation_about, tau_at,
    validate, Workspace,
};
use super::{DynamicsError, Forces};
use crate::kinematics::Configuration;
use crate::model::{Model, RootJoint};
use crate::spatial::Force;
use nalgebra::{Const, DimMin, Matrix3, Matrix6, SMatrix, SVector, Vector3, Vector6};

/// Linearly implicit damping terms for a velocity step of length `h`.
#[derive(Debug, Clone, Copy)]
pub struct ImplicitDamping<'a> {
    /// The step, s (≥ 0; 0 is the explicit dynamics).
    pub h: f64,
    /// C_k = -∂τ_k/∂ŷ_k for each body k at index k-1: the damping matrix of its joint, in the
    /// lower body's frame like the joint moment, N m s/rad (for body 1, the pelvis rotation).
    /// Empty: none.
    pub joint: &'a [Matrix3<f64>],
    /// B_k = -∂f_k/∂v_k for each body at index k-1: the damping of the external forces on the
    /// body with respect to its spatial velocity (ω, v_O1), spatial, in R about O1 (the point
    /// of R where O1 is). Empty: none.
    pub body: &'a [Matrix6<f64>],
}

/// Hybrid dynamics. `prescribed` has N+1 entries: `prescribed[0]` the root's translation
/// (y1..y3), `prescribed[k]` the joint of body k (its speed triplet; k = 1 is the pelvis
/// rotation). `ydot_prescribed` (length 3N+3) gives the accelerations of the prescribed
/// coordinates (the other entries are not read). A pinned root's translation is always
/// prescribed with zero acceleration.
///
/// Results: `ws.ydot` all accelerations ẏ (m/s^2, rad/s^2); `ws.tau` for each prescribed
/// coordinate the generalized force its joint takes (N or N m, everything included: the
/// applied and passive τ are part of it), and for each free coordinate the applied τ; the body
/// accelerations in `ws.kin`. With `implicit`, ẏ is the acceleration of the implicit step.
/// Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub fn hybrid_dynamics_aba(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    prescribed: &[bool],
    ydot_prescribed: &[f64],
    implicit: Option<&ImplicitDamping>,
    ws: &mut Workspace,
) -> Result<(), DynamicsError> {
    validate(model, cfg, y, forces, ws)?;
    let n = model.len();
    let names = |i: usize| crate::model::coordinate_names(model)[i].clone();
    crate::kinematics::check_vector("prescribed accelerations", ydot_prescribed, n, names)?;
    if prescribed.len() != n + 1 {
        return Err(DynamicsError::Kinematics(
            crate::kinematics::KinematicsError::WrongLength {
                what: "prescribed joints",
                expected: n + 1,
                found: prescribed.len(),
                bodies: n,
            },
        ));
    }
    let (h, cj, bb) = match implicit {
        Some(d) => {
            if !d.h.is_finite() || d.h < 0.0 {
                return Err(DynamicsError::Implicit(
                    "the step h is not a finite number >= 0",
                ));
            }
            if (!d.joint.is_empty() && d.joint.len() != n)
                || (!d.body.is_empty() && d.body.len() != n)
            {
                return Err(DynamicsError::Implicit(
                    "the damping matrices are not one per body",
                ));
            }
            if d.joint.iter().any(|m| m.iter().any(|x| !x.is_finite()))
                || d.body.iter().any(|m| m.iter().any(|x| !x.is_finite()))
            {
                return Err(DynamicsError::Implicit(
                    "a damping matrix has an entry that is not finite",
                ));
            }
            (d.h, d.joint, d.body)
        }
        None => (0.0, &[][..], &[][..]),
    };
    prepare(model, cfg, y, forces.external, ws);
    hybrid_core(model, forces, prescribed, ydot_prescribed, h, cj, bb, ws)?;
    crate::kinematics::update_velocities_unchecked(model, y, &mut ws.kin);
    crate::kinematics::update_accelerations_unchecked(model, y, ws.ydot.as_slice(), &mut ws.kin);
    Ok(())
}

/// [`hybrid_dynamics_aba`] for the simulation's inner loop: no checks of the inputs (the
/// caller guarantees a valid configuration, finite speeds, forces and damping of the right
/// lengths), the positions already in `ws.kin` (from `update_positions` of this
/// configuration), and no body velocities or accelerations in `ws.kin` afterwards (only
/// `ws.ydot`, `ws.tau` and the spatial accelerations). Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub(crate) fn hybrid_dynamics_aba_unchecked(
    model: &Model,
    y: &[f64],
    forces: &Forces,
    prescribed: &[bool],
    ydot_prescribed: &[f64],
    implicit: Option<&ImplicitDamping>,
    ws: &mut Workspace,
) -> Result<(), DynamicsError> {
    let (h, cj, bb) = match implicit {
        Some(d) => (d.h, d.joint, d.body),
        None => (0.0, &[][..], &[][..]),
    };
    prepare_spatial(model, y, forces.external, ws);
    hybrid_core(model, forces, prescribed, ydot_prescribed, h, cj, bb, ws)
}

#[allow(clippy::too_many_arguments)]
fn hybrid_core(
    model: &Model,
    forces: &Forces,
    prescribed: &[bool],
    ydot_prescribed: &[f64],
    h: f64,
    cj: &[Matrix3<f64>],
    bb: &[Matrix6<f64>],
    ws: &mut Workspace,
) -> Result<(), DynamicsError> {
    let (n, l) = (model.len(), model.layout());
    let a_in = gravity_acceleration(&forces.gravity);
    init_articulated(ws, bb, h, &(-a_in));
    // The prescribed speed rates of body i + 1's joint.
    let yd_p = |i: usize| Vector3::from_column_slice(&ydot_prescribed[l.joint(i + 1)]);
    // Inward: articulated inertias and bias forces.
    for i in (1..n).rev() {
        let b = &model.bodies()[i];
        let Some(j) = b.parent_index() else {
            continue;
        };
        if prescribed[i + 1] {
            let ia = ws.IA[i];
            let s_yd = rotation_about(&ws.p_O1Ok_0[i], &(ws.kin.S_0K[j] * yd_p(i)));
            let pa: Force = ws.pA[i] + ia * (ws.c[i] + s_yd);
            ws.IA[j] += ia;
            ws.pA[j] += pa;
            continue;
        }
        let t = l.joint(b.number).start;
        let tau = Vector3::new(
            tau_at(forces.tau, t),
            tau_at(forces.tau, t + 1),
            tau_at(forces.tau, t + 2),
        );
        articulate_joint(ws, i, j, tau, cj.get(i).map(|c| c * h))?;
    }
    // The root: D ẏ_root = rhs with D = Sᵀ Iᴬ S (+ h C_1 on the rotation) and
    // rhs = τ_root - Sᵀ (pᴬ + Iᴬ a0), split into translation (T) and rotation (R) blocks.
    let a0 = a_in + ws.c[0];
    let (mut d, mut rhs) = root_system(ws, &a0);
    let t_fixed = prescribed[0] || model.root() == RootJoint::Pinned;
    let r_fixed = prescribed[1];
    if !r_fixed {
        if let Some(c) = cj.first() {
            let mut blk = d.fixed_view_mut::<3, 3>(3, 3);
            blk += c * h;
        }
    }
    let mut tau_root = Vector6::zeros();
    for c in 0..6 {
        tau_root[c] = tau_at(forces.tau, c);
    }
    rhs += tau_root;
    let mut yd = Vector6::zeros();
    if t_fixed && model.root() != RootJoint::Pinned {
        yd.fixed_rows_mut::<3>(0)
            .copy_from(&Vector3::from_column_slice(&ydot_prescribed[l.root()]));
    }
    if r_fixed {
        yd.fixed_rows_mut::<3>(3).copy_from(&yd_p(0));
    }
    let singular = || DynamicsError::Singular { body: 1 };
    match (t_fixed, r_fixed) {
        (false, false) => {
            yd = solve_checked(&d, &rhs).ok_or_else(singular)?;
        }
        (true, false) => {
            let dtr: Matrix3<f64> = d.fixed_view::<3, 3>(3, 0).into_owned();
            let drr: Matrix3<f64> = d.fixed_view::<3, 3>(3, 3).into_owned();
            let r: Vector3<f64> = rhs.fixed_rows::<3>(3) - dtr * yd.fixed_rows::<3>(0);
            let x = solve_checked(&drr, &r).ok_or_else(singular)?;
            yd.fixed_rows_mut::<3>(3).copy_from(&x);
        }
        (false, true) => {
            let dtt: Matrix3<f64> = d.fixed_view::<3, 3>(0, 0).into_owned();
            let dtr: Matrix3<f64> = d.fixed_view::<3, 3>(0, 3).into_owned();
            let r: Vector3<f64> = rhs.fixed_rows::<3>(0) - dtr * yd.fixed_rows::<3>(3);
            let x = solve_checked(&dtt, &r).ok_or_else(singular)?;
            yd.fixed_rows_mut::<3>(0).copy_from(&x);
        }
        (true, true) => {}
    }
    if yd.iter().any(|x| !x.is_finite()) {
        return Err(singular());
    }
    // The generalized forces of the prescribed root blocks: τ = D ẏ - rhs + τ_applied.
    let total = d * yd - rhs + tau_root;
    for c in 0..6 {
        let fixed = if c < 3 { t_fixed } else { r_fixed };
        ws.tau[c] = if fixed { total[c] } else { tau_root[c] };
        ws.ydot[c] = yd[c];
    }
    ws.a[0] = a0 + root_motion(&yd);
    // Outward: accelerations, and the forces of the prescribed joints.
    for (i, b) in model.bodies().iter().enumerate().skip(1) {
        let Some(j) = b.parent_index() else {
            continue;
        };
        let o = l.joint(b.number).start;
        if prescribed[i + 1] {
            let ydd = yd_p(i);
            let p = ws.p_O1Ok_0[i];
            let s_0j = ws.kin.S_0K[j];
            ws.a[i] = ws.a[j] + ws.c[i] + rotation_about(&p, &(s_0j * ydd));
            let f: Force = ws.IA[i] * ws.a[i] + ws.pA[i];
            let t = s_0j.transpose() * moment_about(&p, &f);
            for m in 0..3 {
                ws.ydot[o + m] = ydd[m];
                ws.tau[o + m] = t[m];
            }
        } else {
            let ydd = joint_acceleration(ws, i, j);
            for m in 0..3 {
                ws.ydot[o + m] = ydd[m];
                ws.tau[o + m] = tau_at(forces.tau, o + m);
            }
        }
    }
    Ok(())
}

/// Solve a x = b (a square, 3x3 or 6x6) by LU with partial pivoting, or None when a pivot is
/// under 1e-12 of the largest diagonal entry (a singular articulated inertia: massless or
/// inertia-free bodies).
fn solve_checked<const N: usize>(
    a: &SMatrix<f64, N, N>,
    b: &SVector<f64, N>,
) -> Option<SVector<f64, N>>
where
    Const<N>: DimMin<Const<N>, Output = Const<N>>,
{
    let lu = a.lu();
    let tol = 1e-12 * a.diagonal().amax();
    let u = lu.u();
    if tol.is_nan() || tol <= 0.0 || (0..N).any(|i| u[(i, i)].abs() <= tol) {
        return None;
    }
    lu.solve(b)
}

/// The spatial damping B = Gᵀ C G (in R about O1, the point of R where the root's origin is)
/// of a force F(v_P) at a point P (`p_O1P`, from O1, R components, m) with C = -∂F/∂v_P (3x3,
/// N s/m), where v_P = G (ω, v_O1) = v_O1 + ω × p_O1P. Exactly symmetric when C is.
pub fn point_damping(p_O1P: &Vector3<f64>, c: &Matrix3<f64>) -> Matrix6<f64> {
    let mut b = Matrix6::zeros();
    add_point_damping(&mut b, p_O1P, c);
    b
}

/// `b += ` [`point_damping`]`(p_O1P, c)`, in closed form: with G = [-[p×], 1],
/// B = [[[p×] C' , [p×] C], [C', C]] where C' = -C [p×] (row r of C' is p × row r of C).
pub(crate) fn add_point_damping(b: &mut Matrix6<f64>, p_O1P: &Vector3<f64>, c: &Matrix3<f64>) {
    let p = p_O1P;
    let cross = |x: [f64; 3]| {
        [
            p.y * x[2] - p.z * x[1],
            p.z * x[0] - p.x * x[2],
            p.x * x[1] - p.y * x[0],
        ]
    };
    // C' = -C [p×], row by row.
    let mut cp = [[0.0; 3]; 3];
    for (r, row) in cp.iter_mut().enumerate() {
        *row = cross([c[(r, 0)], c[(r, 1)], c[(r, 2)]]);
    }
    // [p×] C' and [p×] C, column by column; [p×] C' gets its upper triangle from the lower
    // one when C is symmetric (the blocks [p×] C and C' are then each other's transposes
    // exactly: they are the same cross products).
    let mut ww = [[0.0; 3]; 3];
    for k in 0..3 {
        ww[k] = cross([cp[0][k], cp[1][k], cp[2][k]]);
    }
    if is_symmetric(c) {
        // ww[k][r] is entry (r, k): the entries above the diagonal from those below.
        ww[1][0] = ww[0][1];
        ww[2][0] = ww[0][2];
        ww[2][1] = ww[1][2];
    }
    for k in 0..3 {
        let wv = cross([c[(0, k)], c[(1, k)], c[(2, k)]]);
        for r in 0..3 {
            b[(r, k)] += ww[k][r];
            b[(r, k + 3)] += wv[r];
            b[(r + 3, k)] += cp[r][k];
            b[(r + 3, k + 3)] += c[(r, k)];
        }
    }
}

#[cfg(test)]
mod tests;
