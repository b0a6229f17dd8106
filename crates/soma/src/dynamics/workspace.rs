//! Per-evaluation storage for the dynamics algorithms, made once per model.

use super::{DynamicsError, ExternalLoad, Forces, LoadFrame};
use crate::kinematics::{check_vector, update_positions, Configuration, Data};
use crate::model::Model;
use crate::spatial::{self, join};
use nalgebra::{DMatrix, DVector, Matrix3, Matrix6, SMatrix, Vector3, Vector6};

/// 6 x 3 matrix: a spherical joint's motion subspace.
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
    /// Spatial inertia of each body about O in R.
    pub(crate) I: Vec<Matrix6<f64>>,
    /// Motion subspace of each joint k >= 2 (columns `[a; p_Ok × a]`, a = S_0J e_m); index 0
    /// unused.
    pub(crate) S: Vec<Matrix6x3>,
    /// Motion subspace of the root (translation of O1 in R, then rotation of B1 about O1).
    pub(crate) S_root: Matrix6<f64>,
    /// Spatial velocity, bias acceleration, acceleration and force of each body.
    pub(crate) v: Vec<Vector6<f64>>,
    pub(crate) c: Vec<Vector6<f64>>,
    pub(crate) a: Vec<Vector6<f64>>,
    pub(crate) f: Vec<Vector6<f64>>,
    /// External spatial force on each body.
    pub(crate) f_ext: Vec<Vector6<f64>>,
    /// Articulated-body quantities.
    pub(crate) IA: Vec<Matrix6<f64>>,
    pub(crate) pA: Vec<Vector6<f64>>,
    /// Ũ = Iᴬᵀ S of each free joint (U = Iᴬ S when Iᴬ is symmetric).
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
            I: vec![Matrix6::zeros(); n],
            S: vec![Matrix6x3::zeros(); n],
            S_root: Matrix6::zeros(),
            v: vec![Vector6::zeros(); n],
            c: vec![Vector6::zeros(); n],
            a: vec![Vector6::zeros(); n],
            f: vec![Vector6::zeros(); n],
            f_ext: vec![Vector6::zeros(); n],
            IA: vec![Matrix6::zeros(); n],
            pA: vec![Vector6::zeros(); n],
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

/// Check the inputs of an evaluation: lengths, finiteness, rotations, loads.
pub(crate) fn validate(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
) -> Result<(), DynamicsError> {
    cfg.validate(model)?;
    let names = |i: usize| crate::kinematics::coordinate_names(model)[i].clone();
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
    for (index, l) in forces.external.iter().enumerate() {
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
    update_positions(model, cfg, &mut ws.kin);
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
    for (i, b) in model.bodies().iter().enumerate() {
        let S = kin.S_0K[i];
        let i_g = S * b.I_Gk_K.matrix * S.transpose();
        ws.I[i] = spatial::inertia(b.mass, &kin.p_OGk_0[i], &i_g);
        ws.f_ext[i] = Vector6::zeros();
        let w_hat = Vector3::new(y[3 * i + 3], y[3 * i + 4], y[3 * i + 5]);
        if b.lower == 0 {
            let p = kin.p_OOk_0[i];
            let mut s = Matrix6::zeros();
            for m in 0..3 {
                let mut e = Vector3::zeros();
                e[m] = 1.0;
                s.set_column(m, &join(&Vector3::zeros(), &e));
                s.set_column(3 + m, &join(&e, &p.cross(&e)));
            }
            ws.S_root = s;
            let v_o1 = Vector3::new(y[0], y[1], y[2]);
            // v(O) = v(O1) + ω × (O - O1) = v(O1) + p_O1 × ω.
            ws.v[i] = join(&w_hat, &(v_o1 + p.cross(&w_hat)));
            // Ṡ_root y = [0; v_O1 × ω1].
            ws.c[i] = join(&Vector3::zeros(), &v_o1.cross(&w_hat));
        } else {
            let j = b.lower - 1;
            let sj = kin.S_0K[j];
            let p = kin.p_OOk_0[i];
            let mut s = Matrix6x3::zeros();
            for m in 0..3 {
                let a = sj.column(m).into_owned();
                s.set_column(m, &join(&a, &p.cross(&a)));
            }
            ws.S[i] = s;
            let vj = s * w_hat;
            // The axes and Ok are fixed in Bj: Ṡ ŷ = v_j ×m (S ŷ).
            ws.c[i] = spatial::cross_motion(&ws.v[j], &vj);
            ws.v[i] = ws.v[j] + vj;
        }
    }
    for l in external {
        let i = l.body - 1;
        let S = ws.kin.S_0K[i];
        let (f, n) = match l.frame {
            super::LoadFrame::Inertial => (l.force, l.moment),
            LoadFrame::Body => (S * l.force, S * l.moment),
        };
        let p = ws.kin.p_OOk_0[i] + S * l.p_OkP_K;
        ws.f_ext[i] += spatial::force_at(&p, &f, &n);
    }
}

/// The gravity load as a fictitious acceleration of R: `[0; -g]`.
pub(crate) fn gravity_acceleration(g: &Vector3<f64>) -> Vector6<f64> {
    join(&Vector3::zeros(), &(-g))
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

/// One inward step of the articulated body algorithm at the spherical joint of body index `i`
/// onto its lower body `j` (Featherstone 2008, Eq. 7.38-7.41): U = Iᴬ S, D = Sᵀ U (+ `damping`,
/// the h C of an implicit step), u = τ - Sᵀ pᴬ, then Iᵃ = Iᴬ - U D⁻¹ Ũᵀ and
/// pᵃ = pᴬ + Iᵃ c + U D⁻¹ u added to the lower body's, with Ũᵀ = Sᵀ Iᴬ (= Uᵀ when Iᴬ is
/// symmetric; implicit damping matrices that are not symmetric make D and then Iᴬ
/// unsymmetric). Keeps Ũ, D⁻¹ and u for the outward pass, ÿ = D⁻¹ (u - Ũᵀ a).
pub(crate) fn articulate_joint(
    ws: &mut Workspace,
    i: usize,
    j: usize,
    tau: Vector3<f64>,
    damping: Option<Matrix3<f64>>,
) -> Result<(), DynamicsError> {
    let s = ws.S[i];
    let u_mat = ws.IA[i] * s;
    let mut d = s.transpose() * u_mat;
    if let Some(c) = damping {
        d += c;
    }
    let dinv = d
        .try_inverse()
        .filter(|m| m.iter().all(|x| x.is_finite()))
        .ok_or(DynamicsError::Singular { body: i + 1 })?;
    let u = tau - s.transpose() * ws.pA[i];
    let ut = ws.IA[i].transpose() * s;
    let ud = u_mat * dinv;
    let ia: Matrix6<f64> = ws.IA[i] - ud * ut.transpose();
    let pa: Vector6<f64> = ws.pA[i] + ia * ws.c[i] + ud * u;
    ws.U[i] = ut;
    ws.Dinv[i] = dinv;
    ws.u[i] = u;
    ws.IA[j] += ia;
    ws.pA[j] += pa;
    Ok(())
}
