//! Per-evaluation storage for the dynamics algorithms, made once per model.

use super::{DynamicsError, ExternalLoad, Forces, LoadFrame};
use crate::kinematics::{check_vector, update_positions_unchecked, Configuration, Data};
use crate::model::Model;
use crate::spatial::{Force, Motion, RigidInertia};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, Vector3, Vector6};

/// 6 x 3 matrix: a spatial inertia times a spherical joint's motion subspace.
pub type Matrix6x3 = SMatrix<f64, 6, 3>;

/// The mass matrix as [`super::mass_matrix_crba`] leaves it, read-only outside this module
/// (it dereferences to a `DMatrix<f64>`). Only the CRBA writes it, so the entries that are zero
/// for every configuration of the tree it was last computed for (speed pairs of two bodies
/// neither of which is on the other's chain to R) stay zero between calls and are not written
/// again.
#[derive(Debug, Clone)]
pub struct MassMatrix {
    pub(crate) matrix: DMatrix<f64>,
    /// The lower body array whose structural zeros are zero in `matrix`.
    pub(crate) tree: Vec<usize>,
}

impl std::ops::Deref for MassMatrix {
    type Target = DMatrix<f64>;
    fn deref(&self) -> &DMatrix<f64> {
        &self.matrix
    }
}

/// Everything the dynamics algorithms compute, preallocated: no algorithm allocates.
#[derive(Debug, Clone)]
pub struct Workspace {
    /// Kinematics (orientations, positions, velocities, accelerations).
    pub kin: Data,
    /// Ok from the reference point of the spatial quantities, R components, m: the point of R
    /// where O1 is at this configuration (so the root's entry is zero). Taking the spatial
    /// quantities about it rather than about O keeps their digits when the body is far from O
    /// (a body 100 m from O has rotational inertias about O of 1e6 kg m^2 in which those of
    /// a hand, 1e-3 kg m^2, would keep only 7 digits).
    pub(crate) p_O1Ok_0: Vec<Vector3<f64>>,
    /// Spatial inertia of each body about O1 in R.
    pub(crate) I: Vec<RigidInertia>,
    /// Spatial velocity, bias acceleration, acceleration and force of each body.
    pub(crate) v: Vec<Motion>,
    pub(crate) c: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    pub(crate) f: Vec<Force>,
    /// External spatial force on each body.
    pub(crate) f_ext: Vec<Force>,
    /// Articulated-body quantities, in R about O1: the articulated inertia Iᴬ and bias force pᴬ
    /// of each body, and for each free joint (index 0 unused) Ũ = Iᴬᵀ S', D⁻¹ and u with the
    /// joint's motion subspace S' = [1; [p×]] in R components (see [`articulate_joint`]).
    pub(crate) IA: Vec<Matrix6<f64>>,
    pub(crate) pA: Vec<Force>,
    pub(crate) U: Vec<Matrix6x3>,
    pub(crate) Dinv: Vec<Matrix3<f64>>,
    pub(crate) u: Vec<Vector3<f64>>,
    /// Composite inertias (CRBA), compact: mass, first moment h = m (G - O1) about O1, and the
    /// rotational inertia about O1, all in R components.
    pub(crate) Ic_m: Vec<f64>,
    pub(crate) Ic_h: Vec<Vector3<f64>>,
    pub(crate) Ic_I: Vec<Matrix3<f64>>,
    /// The mass matrix M (3N+3 square) from the last [`super::mass_matrix_crba`]; read it as
    /// a `DMatrix` (it dereferences to one).
    pub M: MassMatrix,
    /// A vector of generalized forces: the last result of [`super::inverse_dynamics`] or
    /// [`super::nonlinear_effects`].
    pub tau: DVector<f64>,
    /// Generalized accelerations ẏ: the last result of a forward-dynamics call.
    pub ydot: DVector<f64>,
    /// Scratch for the Cholesky factorization.
    pub(crate) L: DMatrix<f64>,
}

impl Workspace {
    /// Storage for this model.
    pub fn new(model: &Model) -> Workspace {
        let n = model.len();
        let dof = 3 * n + 3;
        Workspace {
            kin: Data::new(model),
            p_O1Ok_0: vec![Vector3::zeros(); n],
            I: vec![RigidInertia::new(0.0, &Vector3::zeros(), &Matrix3::zeros()); n],
            v: vec![Motion::zeros(); n],
            c: vec![Motion::zeros(); n],
            a: vec![Motion::zeros(); n],
            f: vec![Force::zeros(); n],
            f_ext: vec![Force::zeros(); n],
            IA: vec![Matrix6::zeros(); n],
            pA: vec![Force::zeros(); n],
            U: vec![Matrix6x3::zeros(); n],
            Dinv: vec![Matrix3::zeros(); n],
            u: vec![Vector3::zeros(); n],
            Ic_m: vec![0.0; n],
            Ic_h: vec![Vector3::zeros(); n],
            Ic_I: vec![Matrix3::zeros(); n],
            M: MassMatrix {
                matrix: DMatrix::zeros(dof, dof),
                tree: model.topology().lower_body_array().to_vec(),
            },
            tau: DVector::zeros(dof),
            ydot: DVector::zeros(dof),
            L: DMatrix::zeros(dof, dof),
        }
    }
}

/// The workspace was made for a model of this size ([`Workspace::new`]).
pub(crate) fn check_workspace(model: &Model, ws: &Workspace) -> Result<(), DynamicsError> {
    let n = model.len();
    if ws.I.len() == n && ws.kin.S_0K.len() == n && ws.M.nrows() == 3 * n + 3 {
        Ok(())
    } else {
        Err(DynamicsError::Workspace {
            workspace: ws.I.len(),
            model: n,
        })
    }
}

/// Check the inputs of an evaluation: the workspace's size, lengths, finiteness, rotations,
/// loads.
pub(crate) fn validate(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &Workspace,
) -> Result<(), DynamicsError> {
    check_workspace(model, ws)?;
    cfg.validate(model)?;
    let names = |i: usize| crate::model::coordinate_names(model)[i].clone();
    check_vector("speeds", y, model.len(), names)?;
    if !forces.tau.is_empty() {
        check_vector("tau", forces.tau, model.len(), names)?;
    }
    if model.root() == crate::model::RootJoint::Pinned && y[..3].iter().any(|v| *v != 0.0) {
        return Err(DynamicsError::PinnedRootMoving([y[0], y[1], y[2]]));
    }
    if forces.gravity.iter().any(|g| !g.is_finite()) {
        return Err(DynamicsError::Gravity);
    }
    validate_loads(model, forces.external)
}

/// Check the external loads: existing bodies, finite values.
pub(crate) fn validate_loads(
    model: &Model,
    external: &[ExternalLoad],
) -> Result<(), DynamicsError> {
    for (index, l) in external.iter().enumerate() {
        let problem = if l.body == 0 || l.body > model.len() {
            Some(format!(
                "body {} does not exist (1..={})",
                l.body,
                model.len()
            ))
        } else if l
            .p_OkP_K
            .iter()
            .chain(l.force.iter())
            .chain(l.moment.iter())
            .any(|x| !x.is_finite())
        {
            Some("a component is not finite".to_string())
        } else {
            None
        };
        if let Some(problem) = problem {
            return Err(DynamicsError::Load { index, problem });
        }
    }
    Ok(())
}

/// Positions, spatial inertias, motion subspaces, spatial velocities and external forces for
/// a configuration and speeds. Allocates nothing.
pub(crate) fn prepare(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    external: &[ExternalLoad],
    ws: &mut Workspace,
) {
    update_positions_unchecked(model, cfg, &mut ws.kin);
    prepare_spatial(model, y, external, ws);
}

/// [`prepare`] after the positions: `ws.kin` already holds the positions of the configuration.
pub(crate) fn prepare_spatial(
    model: &Model,
    y: &[f64],
    external: &[ExternalLoad],
    ws: &mut Workspace,
) {
    let kin = &ws.kin;
    let p_oo1 = kin.p_OOk_0[0];
    let layout = model.layout();
    for (i, b) in model.bodies().iter().enumerate() {
        let i_g = rotate_symmetric(&kin.S_0K[i], &b.I_Gk_K.matrix);
        ws.p_O1Ok_0[i] = kin.p_OOk_0[i] - p_oo1;
        ws.I[i] = RigidInertia::new(b.mass, &(kin.p_OGk_0[i] - p_oo1), &i_g);
        ws.f_ext[i] = Force::zeros();
        let w_hat = Vector3::from_column_slice(&y[layout.joint(b.number)]);
        let p = ws.p_O1Ok_0[i];
        if let Some(j) = b.parent_index() {
            let vj = rotation_about(&p, &(kin.S_0K[j] * w_hat));
            // The axes and Ok are fixed in Bj: Ṡ ŷ = v_j ×m (S ŷ).
            ws.c[i] = ws.v[j].cross(&vj);
            ws.v[i] = ws.v[j] + vj;
        } else {
            // About O1 itself: [ω1; v_O1], and Ṡ_root y = [0; v_O1 × ω1] (the reference
            // point is fixed in R, O1 moves from it).
            let v_o1 = Vector3::from_column_slice(&y[layout.root()]);
            ws.v[i] = Motion::new(&w_hat, &v_o1);
            ws.c[i] = Motion::new(&Vector3::zeros(), &v_o1.cross(&w_hat));
        }
    }
    for l in external {
        let i = l.body - 1;
        let S = ws.kin.S_0K[i];
        let (f, n) = match l.frame {
            super::LoadFrame::Inertial => (l.force, l.moment),
            LoadFrame::Body => (S * l.force, S * l.moment),
        };
        let p = ws.p_O1Ok_0[i] + S * l.p_OkP_K;
        ws.f_ext[i] += Force::at(&p, &f, &n);
    }
}

/// S I Sᵀ for a rotation S and a symmetric I, its upper triangle a copy of the lower one so
/// that the result is exactly symmetric.
fn rotate_symmetric(s: &Matrix3<f64>, i: &Matrix3<f64>) -> Matrix3<f64> {
    let mut out = s * i * s.transpose();
    mirror_lower(&mut out);
    out
}

/// The spatial motion (R, about O1) of a rotation with angular velocity `w` (R components)
/// about the point `p` (from O1, R components, m): `[w; p × w]`. For a spherical joint at p,
/// S ŷ = [w; p × w] with w = S_0J ŷ: the joint's motion subspace in R components is
/// S' = [1; [p×]].
#[inline]
pub(crate) fn rotation_about(p: &Vector3<f64>, w: &Vector3<f64>) -> Motion {
    Motion::new(w, &p.cross(w))
}

/// S'ᵀ f for S' = [1; [p×]]: the moment about the point `p` (from O1, R components, m) of the
/// spatial force f = [n_O1; F] (R, about O1), n_O1 - p × F, N m, R components.
#[inline]
pub(crate) fn moment_about(p: &Vector3<f64>, f: &Force) -> Vector3<f64> {
    f.angular() - p.cross(&f.linear())
}

/// S_root ẏ_root: the spatial motion (R, about O1) of the root's speeds or their rates
/// `yd = [v_O1; ω_1]` (R components): `[ω_1; v_O1]` (the reference point is O1's position).
#[inline]
pub(crate) fn root_motion(yd: &Vector6<f64>) -> Motion {
    Motion(Vector6::new(yd[3], yd[4], yd[5], yd[0], yd[1], yd[2]))
}

/// S_rootᵀ f: the generalized forces of the root's speeds for a spatial force f = [n_O1; F]
/// (R, about O1): `[F; n_O1]` (N, N m, R components).
#[inline]
pub(crate) fn root_force(f: &Force) -> Vector6<f64> {
    Vector6::new(f[3], f[4], f[5], f[0], f[1], f[2])
}

/// The gravity load as a fictitious acceleration of R: `[0; -g]`.
pub(crate) fn gravity_acceleration(g: &Vector3<f64>) -> Motion {
    Motion::new(&Vector3::zeros(), &(-g))
}

/// τ (or zero) for speed index l.
#[inline]
pub(crate) fn tau_at(tau: &[f64], l: usize) -> f64 {
    if tau.is_empty() {
        0.0
    } else {
        tau[l]
    }
}

/// Iᴬ = I (+ h B, the damping of the body's external forces in an implicit step) and
/// pᴬ = v ×f I v - f_ext (+ h B a_g, with a_g the gravitational acceleration) of each body
/// (Featherstone 2008, Section 7.3, the first pass of Table 7.1). `body_damping`: B for each body,
/// or empty. `a_g` is a pure translation ([0; g]): its angular part is not read.
pub(crate) fn init_articulated(
    ws: &mut Workspace,
    body_damping: &[Matrix6<f64>],
    h: f64,
    a_g: &Motion,
) {
    for i in 0..ws.I.len() {
        let inertia = ws.I[i];
        let v = ws.v[i];
        ws.pA[i] = v.cross_force(&(inertia * v)) - ws.f_ext[i];
        inertia.write_matrix(&mut ws.IA[i]);
        if let Some(b) = body_damping.get(i) {
            let ia = &mut ws.IA[i];
            for (x, y) in ia.as_mut_slice().iter_mut().zip(b.as_slice()) {
                *x += y * h;
            }
            // a_g = [0; g]: only B's right half.
            let pa = &mut ws.pA[i];
            for r in 0..6 {
                pa[r] += (b[(r, 3)] * a_g[3] + b[(r, 4)] * a_g[4] + b[(r, 5)] * a_g[5]) * h;
            }
        }
    }
}

/// Ũ = Iᴬᵀ S' = (S'ᵀ Iᴬ)ᵀ for S' = [1; [p×]]: row r is column r of Iᴬ's upper half minus p ×
/// its lower half (the moment about p of column r). Ũ = U when Iᴬ is symmetric.
#[inline]
fn force_rows(ia: &Matrix6<f64>, p: &Vector3<f64>) -> Matrix6x3 {
    let mut ut = Matrix6x3::zeros();
    for r in 0..6 {
        let col = ia.column(r);
        let y =
            Vector3::new(col[0], col[1], col[2]) - p.cross(&Vector3::new(col[3], col[4], col[5]));
        for m in 0..3 {
            ut[(r, m)] = y[m];
        }
    }
    ut
}

/// Whether a square matrix equals its transpose exactly.
#[inline]
pub(crate) fn is_symmetric<const N: usize>(m: &SMatrix<f64, N, N>) -> bool {
    (0..N).all(|c| (c + 1..N).all(|r| m[(r, c)] == m[(c, r)]))
}

/// The lower triangle copied onto the upper one.
#[inline]
pub(crate) fn mirror_lower<const N: usize>(m: &mut SMatrix<f64, N, N>) {
    for c in 0..N {
        for r in c + 1..N {
            m[(c, r)] = m[(r, c)];
        }
    }
}

/// D⁻¹ of a 3x3 D by cofactors; None when det D = 0 or a result is not finite (a singular
/// articulated inertia: massless or inertia-free bodies).
pub(crate) fn inverse_checked(d: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let m = |r: usize, c: usize| d[(r, c)];
    let c00 = m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1);
    let c01 = m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2);
    let c02 = m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0);
    let det = m(0, 0) * c00 + m(0, 1) * c01 + m(0, 2) * c02;
    let minor2 = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    if det == 0.0 {
        return None;
    }
    let k = 1.0 / det;
    let inv = Matrix3::new(
        c00,
        m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2),
        m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1),
        c01,
        m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0),
        m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2),
        c02,
        m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1),
        minor2,
    ) * k;
    inv.iter().all(|x| x.is_finite()).then_some(inv)
}

/// One inward step of the articulated body algorithm at the spherical joint of body index `i`
/// onto its lower body `j` (Featherstone 2008, Eq. 7.38-7.41), in R components: with
/// S' = [1; [p×]] (p = O_i from O1), U = Iᴬ S', D = S'ᵀ U (+ S_0J `damping` S_0Jᵀ, the h C of an
/// implicit step, C in Bj's frame), u = S_0J τ - S'ᵀ pᴬ (`tau` in Bj's frame, N m), then
/// Iᵃ = Iᴬ - U D⁻¹ Ũᵀ and pᵃ = pᴬ + Iᵃ c + U D⁻¹ u added to the lower body's, with
/// Ũᵀ = S'ᵀ Iᴬ. The joint's own S = S' S_0J, so these are the usual quantities with S_0J
/// factored out. Keeps Ũ, D⁻¹ and u for the outward pass ([`joint_acceleration`]).
///
/// Iᴬ is symmetric (then Ũ = U, not computed, and D and Iᵃ get their upper triangles from
/// the lower ones so that they stay exactly symmetric) unless an implicit damping matrix is
/// not: those make D, and then Iᴬ below, unsymmetric, and Ũ is computed.
// The column loops index several arrays by row at once: ranges read better than zips.
#[allow(clippy::needless_range_loop)]
pub(crate) fn articulate_joint(
    ws: &mut Workspace,
    i: usize,
    j: usize,
    tau: Vector3<f64>,
    damping: Option<Matrix3<f64>>,
) -> Result<(), DynamicsError> {
    let p = ws.p_O1Ok_0[i];
    let s_0j = ws.kin.S_0K[j];
    // j < i (a lower body has the smaller index): Iᴬ_i read, Iᴬ_j written, in place.
    let (lower, upper) = ws.IA.split_at_mut(i);
    let ia = &upper[0];
    let symmetric = is_symmetric(ia) && damping.as_ref().is_none_or(is_symmetric);
    // Iᴬ by columns (nalgebra stores a Matrix6 column by column); the column operations
    // below are on 6-vectors, which the compiler keeps in vector registers.
    let a: [[f64; 6]; 6] = ia.data.0;
    // U = Iᴬ S' = Iᴬ [1; [p×]]: column m is Iᴬ's column m plus the m-th component of (row
    // of Iᴬ's right half) × p.
    let mut um = [[0.0; 6]; 3];
    for r in 0..6 {
        um[0][r] = a[0][r] + a[4][r] * p.z - a[5][r] * p.y;
        um[1][r] = a[1][r] + a[5][r] * p.x - a[3][r] * p.z;
        um[2][r] = a[2][r] + a[3][r] * p.y - a[4][r] * p.x;
    }
    // D = S'ᵀ U: the top of each column of U minus p × its bottom.
    let mut d = Matrix3::zeros();
    for (n, col) in um.iter().enumerate() {
        let b = Vector3::new(col[3], col[4], col[5]);
        let top = Vector3::new(col[0], col[1], col[2]) - p.cross(&b);
        d.set_column(n, &top);
    }
    if let Some(c) = damping {
        d += if symmetric {
            rotate_symmetric(&s_0j, &c)
        } else {
            s_0j * c * s_0j.transpose()
        };
    }
    if symmetric {
        mirror_lower(&mut d);
    }
    let dinv = inverse_checked(&d).ok_or(DynamicsError::Singular { body: i + 1 })?;
    let u = s_0j * tau - moment_about(&p, &ws.pA[i]);
    let ut = if symmetric {
        Matrix6x3::from_data(nalgebra::ArrayStorage(um))
    } else {
        force_rows(ia, &p)
    };
    // U D⁻¹ by columns.
    let mut ud = [[0.0; 6]; 3];
    for (m, col) in ud.iter_mut().enumerate() {
        for r in 0..6 {
            col[r] = um[0][r] * dinv[(0, m)] + um[1][r] * dinv[(1, m)] + um[2][r] * dinv[(2, m)];
        }
    }
    // Iᵃ = Iᴬ - U D⁻¹ Ũᵀ by columns (the upper triangle from the lower one when symmetric),
    // added to the lower body's.
    let mut out = Matrix6::zeros();
    for (c, col) in out.data.0.iter_mut().enumerate() {
        let (x0, x1, x2) = (ut[(c, 0)], ut[(c, 1)], ut[(c, 2)]);
        for r in 0..6 {
            col[r] = a[c][r] - (ud[0][r] * x0 + ud[1][r] * x1 + ud[2][r] * x2);
        }
    }
    if symmetric {
        mirror_lower(&mut out);
    }
    for (dst, src) in lower[j].as_mut_slice().iter_mut().zip(out.as_slice()) {
        *dst += src;
    }
    // pᵃ = pᴬ + Iᵃ c + U D⁻¹ u = pᴬ + Iᴬ c + U D⁻¹ (u - Ũᵀ c).
    let c_i = ws.c[i];
    let w = u - ut.tr_mul(&c_i);
    let mut pa = [0.0; 6];
    for r in 0..6 {
        pa[r] = ws.pA[i][r]
            + a[0][r] * c_i[0]
            + a[1][r] * c_i[1]
            + a[2][r] * c_i[2]
            + a[3][r] * c_i[3]
            + a[4][r] * c_i[4]
            + a[5][r] * c_i[5]
            + ud[0][r] * w[0]
            + ud[1][r] * w[1]
            + ud[2][r] * w[2];
    }
    for r in 0..6 {
        ws.pA[j][r] += pa[r];
    }
    ws.U[i] = ut;
    ws.Dinv[i] = dinv;
    ws.u[i] = u;
    Ok(())
}

/// The outward step at the free joint of body index `i` on its lower body `j` (Featherstone
/// 2008, Section 7.3, the third pass of Table 7.1): ÿ' = D⁻¹ (u - Ũᵀ a') with a' = a_j + c_i, a_i = a' + S' ÿ'; returns
/// ÿ = S_0Jᵀ ÿ' (rad/s^2, Bj's frame).
pub(crate) fn joint_acceleration(ws: &mut Workspace, i: usize, j: usize) -> Vector3<f64> {
    let a_in = ws.a[j] + ws.c[i];
    let yd = ws.Dinv[i] * (ws.u[i] - ws.U[i].transpose() * a_in.0);
    ws.a[i] = a_in + rotation_about(&ws.p_O1Ok_0[i], &yd);
    ws.kin.S_0K[j].transpose() * yd
}

/// The root's equations D ẏ_root = rhs (Featherstone 2008, Section 7.3, the root as a
/// 6-degree-of-freedom joint on the fixed base R): D = S_rootᵀ Iᴬ S_root and
/// rhs = -S_rootᵀ (pᴬ + Iᴬ a0) without the root's τ, for the base acceleration `a0` (gravity,
/// and c_1), with S_root = [[0, 1], [1, 0]] (translation of O1 in R, then rotation of B1 about
/// O1, the reference point): D = [[Iᴬ_FF, Iᴬ_Fn], [Iᴬ_nF, Iᴬ_nn]] by blocks of Iᴬ = [[Iᴬ_nn,
/// Iᴬ_nF], [Iᴬ_Fn, Iᴬ_FF]] (moment rows first).
pub(crate) fn root_system(ws: &Workspace, a0: &Motion) -> (Matrix6<f64>, Vector6<f64>) {
    let ia = &ws.IA[0];
    let mut d = Matrix6::zeros();
    for r in 0..6 {
        for c in 0..6 {
            d[(r, c)] = ia[((r + 3) % 6, (c + 3) % 6)];
        }
    }
    let rhs = -root_force(&(ws.pA[0] + Force(ia * a0.0)));
    (d, rhs)
}
