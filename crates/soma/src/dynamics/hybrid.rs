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
    let names = |i: usize| crate::kinematics::coordinate_names(model)[i].clone();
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
    let n = model.len();
    let a_in = gravity_acceleration(&forces.gravity);
    init_articulated(ws, bb, h, &(-a_in));
    let yd_p = |i: usize| {
        Vector3::new(
            ydot_prescribed[3 * i + 3],
            ydot_prescribed[3 * i + 4],
            ydot_prescribed[3 * i + 5],
        )
    };
    // Inward: articulated inertias and bias forces.
    for i in (1..n).rev() {
        let b = &model.bodies()[i];
        if b.lower == 0 {
            continue;
        }
        let j = b.lower - 1;
        if prescribed[i + 1] {
            let ia = ws.IA[i];
            let s_yd = rotation_about(&ws.p_O1Ok_0[i], &(ws.kin.S_0K[j] * yd_p(i)));
            let pa: Vector6<f64> = ws.pA[i] + ia * (ws.c[i] + s_yd);
            ws.IA[j] += ia;
            ws.pA[j] += pa;
            continue;
        }
        let tau = Vector3::new(
            tau_at(forces.tau, 3 * i + 3),
            tau_at(forces.tau, 3 * i + 4),
            tau_at(forces.tau, 3 * i + 5),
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
    for l in 0..6 {
        tau_root[l] = tau_at(forces.tau, l);
    }
    rhs += tau_root;
    let mut yd = Vector6::zeros();
    if t_fixed && model.root() != RootJoint::Pinned {
        yd.fixed_rows_mut::<3>(0).copy_from(&Vector3::new(
            ydot_prescribed[0],
            ydot_prescribed[1],
            ydot_prescribed[2],
        ));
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
    for l in 0..6 {
        let fixed = if l < 3 { t_fixed } else { r_fixed };
        ws.tau[l] = if fixed { total[l] } else { tau_root[l] };
        ws.ydot[l] = yd[l];
    }
    ws.a[0] = a0 + root_motion(&yd);
    // Outward: accelerations, and the forces of the prescribed joints.
    for i in 1..n {
        let j = model.bodies()[i].lower - 1;
        let o = 3 * i + 3;
        if prescribed[i + 1] {
            let ydd = yd_p(i);
            let p = ws.p_O1Ok_0[i];
            let s_0j = ws.kin.S_0K[j];
            ws.a[i] = ws.a[j] + ws.c[i] + rotation_about(&p, &(s_0j * ydd));
            let f: Vector6<f64> = ws.IA[i] * ws.a[i] + ws.pA[i];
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
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use crate::dynamics::{
        forward_dynamics_aba, inverse_dynamics, mass_matrix_crba, nonlinear_effects, ExternalLoad,
        LoadFrame,
    };
    use crate::spatial;
    use crate::test_util::Lcg;

    fn state(model: &Model, r: &mut Lcg) -> (Configuration, Vec<f64>, Vec<f64>) {
        let dof = 3 * model.len() + 3;
        let q = r.vec(dof, 1.0);
        let y = r.vec(dof, 2.0);
        let tau = r.vec(dof, 10.0);
        (Configuration::from_coordinates(model, &q).unwrap(), y, tau)
    }

    fn loads(r: &mut Lcg) -> Vec<ExternalLoad> {
        (1..=3)
            .map(|k| ExternalLoad {
                body: 5 * k,
                p_OkP_K: Vector3::new(r.next(), r.next(), r.next()) * 0.1,
                force: Vector3::new(r.next(), r.next(), r.next()) * 50.0,
                moment: Vector3::new(r.next(), r.next(), r.next()) * 5.0,
                frame: LoadFrame::Inertial,
            })
            .collect()
    }

    #[test]
    fn nothing_prescribed_is_the_aba() {
        let m = load_builtin("huston-male-50").unwrap();
        let mut r = Lcg(7);
        let mut ws = Workspace::new(&m);
        let mut ws2 = Workspace::new(&m);
        for _ in 0..50 {
            let (cfg, y, tau) = state(&m, &mut r);
            let ext = loads(&mut r);
            let f = Forces {
                tau: &tau,
                external: &ext,
                ..Default::default()
            };
            let a = forward_dynamics_aba(&m, &cfg, &y, &f, &mut ws2)
                .unwrap()
                .to_vec();
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &[0.0; 54], None, &mut ws).unwrap();
            for l in 0..54 {
                assert!(
                    (ws.ydot[l] - a[l]).abs() <= 1e-10 * (1.0 + a[l].abs()),
                    "{l}"
                );
                assert_eq!(ws.tau[l], tau[l]);
            }
        }
    }

    #[test]
    fn everything_prescribed_is_the_rnea() {
        let m = load_builtin("huston-female-50").unwrap();
        let mut r = Lcg(11);
        let mut ws = Workspace::new(&m);
        let mut ws2 = Workspace::new(&m);
        for _ in 0..50 {
            let (cfg, y, _) = state(&m, &mut r);
            let yd: Vec<f64> = (0..54).map(|_| 5.0 * r.next()).collect();
            let ext = loads(&mut r);
            let f = Forces {
                external: &ext,
                ..Default::default()
            };
            let tau = inverse_dynamics(&m, &cfg, &y, &yd, &f, &mut ws2)
                .unwrap()
                .to_vec();
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[true; 18], &yd, None, &mut ws).unwrap();
            for l in 0..54 {
                assert_eq!(ws.ydot[l], yd[l]);
                assert!(
                    (ws.tau[l] - tau[l]).abs() <= 1e-9 * (1.0 + tau[l].abs()),
                    "{l}: {} vs {}",
                    ws.tau[l],
                    tau[l]
                );
            }
        }
    }

    /// Mixed forward and inverse dynamics from the mass matrix: M_FF ẏ_F = (τ - C)_F - M_FP ẏ_P
    /// and τ_P = (M ẏ)_P + C_P.
    fn mixed_by_crba(
        m: &Model,
        cfg: &Configuration,
        y: &[f64],
        f: &Forces,
        fixed: &[bool],
        yd_p: &[f64],
    ) -> (Vec<f64>, Vec<f64>) {
        let mut ws = Workspace::new(m);
        let c = nonlinear_effects(m, cfg, y, f, &mut ws).unwrap().to_vec();
        let mm = mass_matrix_crba(m, cfg, &mut ws).unwrap().clone();
        let dof = c.len();
        let is_p = |l: usize| fixed[l / 3] || (l < 3 && m.root() == RootJoint::Pinned);
        let free: Vec<usize> = (0..dof).filter(|&l| !is_p(l)).collect();
        let mut yd = vec![0.0; dof];
        for l in 0..dof {
            if is_p(l) {
                yd[l] = if l < 3 && m.root() == RootJoint::Pinned {
                    0.0
                } else {
                    yd_p[l]
                };
            }
        }
        let nf = free.len();
        let mut a = nalgebra::DMatrix::zeros(nf, nf);
        let mut b = nalgebra::DVector::zeros(nf);
        for (i, &fi) in free.iter().enumerate() {
            let mut s = f.tau[fi] - c[fi];
            for l in 0..dof {
                if is_p(l) {
                    s -= mm[(fi, l)] * yd[l];
                }
            }
            b[i] = s;
            for (j, &fj) in free.iter().enumerate() {
                a[(i, j)] = mm[(fi, fj)];
            }
        }
        let x = a.lu().solve(&b).unwrap();
        for (i, &fi) in free.iter().enumerate() {
            yd[fi] = x[i];
        }
        let mut tau = f.tau.to_vec();
        for l in 0..dof {
            if is_p(l) {
                tau[l] = (0..dof).map(|k| mm[(l, k)] * yd[k]).sum::<f64>() + c[l];
            }
        }
        (yd, tau)
    }

    #[test]
    fn mixed_prescriptions_agree_with_the_mass_matrix() {
        let m = load_builtin("huston-male-50").unwrap();
        let mut r = Lcg(3);
        let mut ws = Workspace::new(&m);
        for trial in 0..200 {
            let (cfg, y, tau) = state(&m, &mut r);
            let yd_p: Vec<f64> = (0..54).map(|_| 5.0 * r.next()).collect();
            let ext = loads(&mut r);
            let f = Forces {
                tau: &tau,
                external: &ext,
                ..Default::default()
            };
            let mut fixed = [false; 18];
            for (k, x) in fixed.iter_mut().enumerate() {
                // Every combination of the root's two blocks, and random joints.
                *x = match k {
                    0 => trial % 2 == 1,
                    1 => (trial / 2) % 2 == 1,
                    _ => r.next() > 0.3,
                };
            }
            let (yd, t) = mixed_by_crba(&m, &cfg, &y, &f, &fixed, &yd_p);
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &fixed, &yd_p, None, &mut ws).unwrap();
            for l in 0..54 {
                assert!(
                    (ws.ydot[l] - yd[l]).abs() <= 1e-9 * (1.0 + yd[l].abs()),
                    "trial {trial} ydot[{l}] {} vs {}",
                    ws.ydot[l],
                    yd[l]
                );
                assert!(
                    (ws.tau[l] - t[l]).abs() <= 1e-9 * (1.0 + t[l].abs()),
                    "trial {trial} tau[{l}] {} vs {}",
                    ws.tau[l],
                    t[l]
                );
            }
        }
    }

    #[test]
    fn pinned_root_prescribes_zero_translation() {
        let text = std::fs::read_to_string(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../examples/models/double-pendulum.toml"
        ))
        .unwrap();
        let m =
            crate::io::model_file::parse_model(&text, crate::io::model_file::Syntax::Toml, None)
                .unwrap();
        let mut r = Lcg(5);
        let mut ws = Workspace::new(&m);
        let dof = 3 * m.len() + 3;
        for _ in 0..20 {
            let q: Vec<f64> = (0..dof).map(|_| r.next()).collect();
            let mut y: Vec<f64> = (0..dof).map(|_| r.next()).collect();
            y[..3].fill(0.0);
            let cfg = Configuration::from_coordinates(&m, &q).unwrap();
            let zeros = vec![0.0; dof];
            let f = Forces {
                tau: &zeros,
                ..Default::default()
            };
            let mut fixed = vec![false; m.len() + 1];
            fixed[2] = r.next() > 0.0;
            let yd_p: Vec<f64> = (0..dof).map(|_| r.next()).collect();
            let (yd, t) = mixed_by_crba(&m, &cfg, &y, &f, &fixed, &yd_p);
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &fixed, &yd_p, None, &mut ws).unwrap();
            for l in 0..dof {
                assert!((ws.ydot[l] - yd[l]).abs() <= 1e-9 * (1.0 + yd[l].abs()));
                let tt = if l < 3 || fixed[l / 3] { t[l] } else { 0.0 };
                assert!((ws.tau[l] - tt).abs() <= 1e-9 * (1.0 + tt.abs()), "{l}");
            }
        }
    }

    #[test]
    fn implicit_damping_solves_the_end_of_step_equations() {
        implicit_fixed_point(19, false);
    }

    #[test]
    fn implicit_damping_with_unsymmetric_matrices() {
        // Joint limits with damping give C = c w_a (W⁻¹)_a, not symmetric; friction models
        // can make a contact's C unsymmetric too.
        implicit_fixed_point(23, true);
    }

    /// The closed form of B = Gᵀ C G equals the product, G = [-[p×], 1], for symmetric and
    /// unsymmetric C, is exactly symmetric for a symmetric C, and adds onto what is there.
    #[test]
    fn point_damping_is_g_transpose_c_g() {
        let mut r = Lcg(71);
        for trial in 0..50 {
            let p = Vector3::new(r.next(), r.next(), r.next()) * 2.0;
            let a = Matrix3::from_fn(|_, _| r.next()) * 1000.0;
            let c = if trial % 2 == 0 { a * a.transpose() } else { a };
            let mut g = SMatrix::<f64, 3, 6>::zeros();
            g.fixed_view_mut::<3, 3>(0, 0)
                .copy_from(&(-p.cross_matrix()));
            g.fixed_view_mut::<3, 3>(0, 3)
                .copy_from(&Matrix3::identity());
            let want = g.transpose() * c * g;
            let got = point_damping(&p, &c);
            let scale = want.amax();
            assert!((got - want).amax() <= 1e-14 * scale, "trial {trial}");
            if trial % 2 == 0 {
                assert_eq!(got, got.transpose(), "trial {trial}");
            }
            let start = Matrix6::from_fn(|_, _| r.next());
            let mut b = start;
            add_point_damping(&mut b, &p, &c);
            assert_eq!(b, start + got);
        }
    }

    /// The implicit step's a is the fixed point of the explicit dynamics with the damping
    /// forces taken at y + h a: τ - h C a on the joints, f - h B a_true on the bodies. With
    /// `unsymmetric`, the damping matrices have an unsymmetric part.
    fn implicit_fixed_point(seed: u64, unsymmetric: bool) {
        let m = load_builtin("huston-male-50").unwrap();
        let mut r = Lcg(seed);
        let skew = |r: &mut Lcg, scale: f64| {
            if unsymmetric {
                Matrix3::from_fn(|_, _| r.next()) * scale
            } else {
                Matrix3::zeros()
            }
        };
        let mut ws = Workspace::new(&m);
        let mut ws2 = Workspace::new(&m);
        let h = 2e-3;
        for trial in 0..30 {
            let (cfg, y, tau) = state(&m, &mut r);
            let joint: Vec<Matrix3<f64>> = (0..17)
                .map(|_| {
                    let a = Matrix3::from_fn(|_, _| r.next());
                    a * a.transpose() * 3.0 + Matrix3::identity() + skew(&mut r, 0.8)
                })
                .collect();
            let f = Forces {
                tau: &tau,
                ..Default::default()
            };
            // Contact-like damping at a point near the origin of some bodies (their positions
            // in this state first).
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &[0.0; 54], None, &mut ws).unwrap();
            let mut body = vec![Matrix6::zeros(); 17];
            for k in [13, 16, 5] {
                let p = ws.kin.p_OOk_0[k] - ws.kin.p_OOk_0[0]
                    + Vector3::new(r.next(), r.next(), r.next()) * 0.1;
                let c = Matrix3::from_diagonal(&Vector3::new(3000.0, 3000.0, 500.0))
                    + skew(&mut r, 400.0);
                body[k] = point_damping(&p, &c);
            }
            let imp = ImplicitDamping {
                h,
                joint: &joint,
                body: &body,
            };
            let mut fixed = [false; 18];
            fixed[4] = trial % 2 == 0;
            let yd_p = vec![1.0; 54];
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &fixed, &yd_p, Some(&imp), &mut ws).unwrap();
            let a = ws.ydot.clone_owned();
            let a_g = -gravity_acceleration(&f.gravity);
            // τ - h C a (free joints), and the body damping as loads at O1.
            let mut tau2 = tau.clone();
            for k in 0..17 {
                if fixed[k + 1] {
                    continue;
                }
                let ak = Vector3::new(a[3 * k + 3], a[3 * k + 4], a[3 * k + 5]);
                let d = joint[k] * ak * h;
                for c in 0..3 {
                    tau2[3 * k + 3 + c] -= d[c];
                }
            }
            let ext: Vec<ExternalLoad> = (0..17)
                .map(|k| {
                    let fk = -(body[k] * (ws.a[k] + a_g)) * h;
                    let s = ws.kin.S_0K[k];
                    ExternalLoad {
                        body: k + 1,
                        p_OkP_K: s.transpose() * (ws.kin.p_OOk_0[0] - ws.kin.p_OOk_0[k]),
                        force: spatial::lin(&fk),
                        moment: spatial::ang(&fk),
                        frame: LoadFrame::Inertial,
                    }
                })
                .collect();
            let f2 = Forces {
                tau: &tau2,
                external: &ext,
                ..Default::default()
            };
            hybrid_dynamics_aba(&m, &cfg, &y, &f2, &fixed, &yd_p, None, &mut ws2).unwrap();
            // The explicit check is conditioned like the mass matrix (light hands and feet):
            // compare against the largest acceleration.
            let scale = a.amax();
            for l in 0..54 {
                assert!(
                    (ws2.ydot[l] - a[l]).abs() <= 1e-11 * scale,
                    "trial {trial} [{l}] {} vs {} (largest {scale})",
                    ws2.ydot[l],
                    a[l]
                );
            }
            // And the damping slows the motion: h = 0 gives the explicit accelerations.
            let zero = ImplicitDamping { h: 0.0, ..imp };
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &fixed, &yd_p, Some(&zero), &mut ws2).unwrap();
            let mut ws3 = Workspace::new(&m);
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &fixed, &yd_p, None, &mut ws3).unwrap();
            assert_eq!(ws2.ydot, ws3.ydot);
        }
    }

    #[test]
    fn bad_input_is_an_error() {
        let m = load_builtin("huston-male-50").unwrap();
        let mut ws = Workspace::new(&m);
        let cfg = Configuration::reference(&m);
        let y = vec![0.0; 54];
        let f = Forces::default();
        assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 17], &y, None, &mut ws).is_err());
        assert!(
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y[..50], None, &mut ws).is_err()
        );
        let mut nan = y.clone();
        nan[7] = f64::NAN;
        assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[true; 18], &nan, None, &mut ws).is_err());
        let bad = ImplicitDamping {
            h: -1.0,
            joint: &[],
            body: &[],
        };
        assert!(
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y, Some(&bad), &mut ws).is_err()
        );
        let short = [Matrix3::identity(); 3];
        let bad = ImplicitDamping {
            h: 1e-3,
            joint: &short,
            body: &[],
        };
        assert!(
            hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y, Some(&bad), &mut ws).is_err()
        );
    }
}
