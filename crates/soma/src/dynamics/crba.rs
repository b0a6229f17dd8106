//! The mass matrix by the composite rigid body algorithm (Featherstone 2008, Section 6.2), and
//! forward dynamics from it: M ẏ = τ - C by Cholesky factorization.

use super::workspace::{check_workspace, tau_at, validate, Workspace};
use super::{inverse_dynamics, DynamicsError, Forces};
use crate::kinematics::Configuration;
use crate::model::Model;

use crate::kinematics::update_positions_unchecked;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The mass matrix M(q) (3N+3 square, in the order of the speeds), into `ws.M`. Allocates
/// nothing.
///
/// Each joint's speeds are a rotation about Ok with the axes a_m, the columns of A = S_0J (of
/// R for a body attached to R); the root adds the translation of O1. With the composite body
/// Ck (Bk and everything outboard of it) of mass m, first moment h_p = m (G - Ok) and
/// rotational inertia I_p about Ok, a unit rate about a_m gives Ck the momentum
/// (H_p, L) = (I_p a_m, a_m × h_p). Then, in R components:
/// - the diagonal block is Aᵀ I_p A;
/// - the translation rows are the columns L of F = [a_m × h_p];
/// - an inboard joint j (axes A_j, centre Oj) gets the moment about Oj,
///   A_jᵀ (N + (Ok - Oj) × F) with N = I_p A;
/// - the translation block is the total mass times U.
///
/// The composite inertias are accumulated about O1, not O, so that the parallel-axis terms
/// stay the size of the body wherever it is in R.
pub fn mass_matrix_crba<'w>(
    model: &Model,
    cfg: &Configuration,
    ws: &'w mut Workspace,
) -> Result<&'w DMatrix<f64>, DynamicsError> {
    check_workspace(model, ws)?;
    cfg.validate(model)?;
    update_positions_unchecked(model, cfg, &mut ws.kin);
    let Workspace {
        kin,
        Ic_m,
        Ic_h,
        Ic_I,
        M,
        ..
    } = ws;
    let bodies = model.bodies();
    let layout = model.layout();
    let p1 = cfg.p_OO1_0;
    // Each body alone: mass, first moment about O1 and, Huston (10.52) in R, the inertia
    // about O1: I = S_0K I_G Sᵀ_0K - m [c×]², c = G - O1.
    for (i, b) in bodies.iter().enumerate() {
        let c = kin.p_OGk_0[i] - p1;
        Ic_m[i] = b.mass;
        Ic_h[i] = c * b.mass;
        Ic_I[i] = congruence(&kin.S_0K[i], &b.I_Gk_K.matrix) + parallel_axis(b.mass, &c);
    }
    // Only the entries of this tree's ancestor pairs are written below; the others are zero
    // already unless M was last computed for another tree.
    let lower = model.topology().lower_body_array();
    if M.tree != lower {
        M.matrix.fill(0.0);
        M.tree.clear();
        M.tree.extend_from_slice(lower);
    }
    let dof = M.matrix.nrows();
    let m = M.matrix.as_mut_slice();
    let ident = Matrix3::identity();
    let mut total = 0.0;
    for i in (0..bodies.len()).rev() {
        // Ic_*[i] now holds the composite body Ci (all of its outboard bodies were added).
        let (mass, h, I) = (Ic_m[i], Ic_h[i], Ic_I[i]);
        let parent = bodies[i].parent_index();
        if let Some(pj) = parent {
            Ic_m[pj] += mass;
            Ic_h[pj] += h;
            Ic_I[pj] += I;
        } else {
            total += mass;
        }
        let a = parent.map_or(&ident, |pj| &kin.S_0K[pj]);
        let p = kin.p_OOk_0[i] - p1;
        // About Oi: I_p = I - 2 (g·p) U + g pᵀ + p gᵀ with g = h - m p / 2.
        let g = h - p * (0.5 * mass);
        let I_p = I - Matrix3::from_diagonal_element(2.0 * g.dot(&p))
            + g * p.transpose()
            + p * g.transpose();
        let h_p = h - p * mass;
        let N = I_p * a;
        let F = Matrix3::from_columns(&[
            a.column(0).cross(&h_p),
            a.column(1).cross(&h_p),
            a.column(2).cross(&h_p),
        ]);
        let col = layout.joint(bodies[i].number).start;
        // The diagonal block, exactly symmetric: the upper triangle, mirrored.
        let D = |r: usize, c: usize| a.column(r).dot(&N.column(c));
        let (xy, xz, yz) = (D(0, 1), D(0, 2), D(1, 2));
        put_column(m, dof, col, col, [D(0, 0), xy, xz]);
        put_column(m, dof, col, col + 1, [xy, D(1, 1), yz]);
        put_column(m, dof, col, col + 2, [xz, yz, D(2, 2)]);
        put_pair(m, dof, 0, col, &F);
        // Up the chain: each ancestor jj of body i.
        let mut ancestor = parent;
        while let Some(jj) = ancestor {
            let up = bodies[jj].parent_index();
            let d = kin.p_OOk_0[i] - kin.p_OOk_0[jj];
            let X = N + Matrix3::from_columns(&[
                d.cross(&F.column(0)),
                d.cross(&F.column(1)),
                d.cross(&F.column(2)),
            ]);
            let B = match up {
                None => X,
                Some(u) => kin.S_0K[u].tr_mul(&X),
            };
            put_pair(m, dof, layout.joint(bodies[jj].number).start, col, &B);
            ancestor = up;
        }
    }
    put_column(m, dof, 0, 0, [total, 0.0, 0.0]);
    put_column(m, dof, 0, 1, [0.0, total, 0.0]);
    put_column(m, dof, 0, 2, [0.0, 0.0, total]);
    Ok(&ws.M.matrix)
}

/// S I Sᵀ for a symmetric I, exactly symmetric.
fn congruence(S: &Matrix3<f64>, I: &Matrix3<f64>) -> Matrix3<f64> {
    let T = S * I;
    let e = |r: usize, c: usize| T.row(r).dot(&S.row(c));
    let (xy, xz, yz) = (e(0, 1), e(0, 2), e(1, 2));
    Matrix3::new(e(0, 0), xy, xz, xy, e(1, 1), yz, xz, yz, e(2, 2))
}

/// m (|c|² U - c cᵀ) = -m [c×]²: the inertia about a point of a mass m at c from it.
fn parallel_axis(m: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    let mc = c * m;
    Matrix3::from_diagonal_element(mc.dot(c)) - mc * c.transpose()
}

/// Writes `v` into rows `row..row + 3` of column `col` of M (column-major, `dof` rows).
#[inline(always)]
fn put_column(m: &mut [f64], dof: usize, row: usize, col: usize, v: [f64; 3]) {
    let at = col * dof + row;
    m[at..at + 3].copy_from_slice(&v);
}

/// Writes the 3 x 3 block `b` at (`row`, `col`) of M and its transpose at (`col`, `row`).
#[inline(always)]
fn put_pair(m: &mut [f64], dof: usize, row: usize, col: usize, b: &Matrix3<f64>) {
    for c in 0..3 {
        put_column(m, dof, row, col + c, [b[(0, c)], b[(1, c)], b[(2, c)]]);
        put_column(m, dof, col, row + c, [b[(c, 0)], b[(c, 1)], b[(c, 2)]]);
    }
}

/// The nonlinear effects C(q, y) - F_gravity - F_external: inverse dynamics with ẏ = 0, into
/// `ws.tau`.
pub fn nonlinear_effects<'w>(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &'w mut Workspace,
) -> Result<&'w [f64], DynamicsError> {
    let dof = 3 * model.len() + 3;
    const ZEROS: [f64; 3 * 64 + 3] = [0.0; 3 * 64 + 3];
    if dof <= ZEROS.len() {
        inverse_dynamics(model, cfg, y, &ZEROS[..dof], forces, ws)
    } else {
        let zeros = vec![0.0; dof];
        inverse_dynamics(model, cfg, y, &zeros, forces, ws)
    }
}

/// Forward dynamics through the mass matrix: ẏ = M⁻¹ (τ - C), with M from the CRBA and C from
/// the RNEA, solved by Cholesky in place. The result is in `ws.ydot`. Allocates nothing.
pub fn forward_dynamics_crba<'w>(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    forces: &Forces,
    ws: &'w mut Workspace,
) -> Result<&'w [f64], DynamicsError> {
    validate(model, cfg, y, forces, ws)?;
    nonlinear_effects(model, cfg, y, forces, ws)?;
    let dof = 3 * model.len() + 3;
    for l in 0..dof {
        ws.ydot[l] = tau_at(forces.tau, l) - ws.tau[l];
    }
    mass_matrix_crba(model, cfg, ws)?;
    // A pinned root has no translation: solve for the speeds from index 3 on.
    let start = match model.root() {
        crate::model::RootJoint::Free => 0,
        crate::model::RootJoint::Pinned => 3,
    };
    for l in 0..start {
        ws.ydot[l] = 0.0;
    }
    // In-place Cholesky M = L Lᵀ (lower triangle of ws.L).
    ws.L.copy_from(&ws.M.matrix);
    let scale = (0..dof).map(|i| ws.M[(i, i)]).fold(0.0, f64::max);
    for j in start..dof {
        let mut d = ws.L[(j, j)];
        for k in start..j {
            d -= ws.L[(j, k)] * ws.L[(j, k)];
        }
        if d <= 1e-14 * scale || !d.is_finite() {
            return Err(DynamicsError::Singular {
                body: if j < 6 { 1 } else { j / 3 },
            });
        }
        let d = d.sqrt();
        ws.L[(j, j)] = d;
        for i in j + 1..dof {
            let mut s = ws.L[(i, j)];
            for k in start..j {
                s -= ws.L[(i, k)] * ws.L[(j, k)];
            }
            ws.L[(i, j)] = s / d;
        }
    }
    // Solve L z = b, then Lᵀ ẏ = z.
    for i in start..dof {
        let mut s = ws.ydot[i];
        for k in start..i {
            s -= ws.L[(i, k)] * ws.ydot[k];
        }
        ws.ydot[i] = s / ws.L[(i, i)];
    }
    for i in (start..dof).rev() {
        let mut s = ws.ydot[i];
        for k in i + 1..dof {
            s -= ws.L[(k, i)] * ws.ydot[k];
        }
        ws.ydot[i] = s / ws.L[(i, i)];
    }
    crate::kinematics::update_velocities_unchecked(model, y, &mut ws.kin);
    crate::kinematics::update_accelerations_unchecked(model, y, ws.ydot.as_slice(), &mut ws.kin);
    Ok(ws.ydot.as_slice())
}
