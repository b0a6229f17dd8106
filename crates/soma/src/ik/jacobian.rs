//! The marker positions of a posture and their Jacobian with respect to the increments of the
//! coordinates, assembled into the normal equations of the weighted least-squares fit.
//!
//! The increment δ has 3 + 3N entries: δ\[0..3\] moves O1 (components in R, m); δ\[3k..3k+3\]
//! (k = 1..N) is a small rotation vector of body k in its own frame, S_JK ← S_JK exp(\[δ_k\]×),
//! so there is no Bryant singularity. Rotating body j by δ_j turns the subtree of j about Oj by
//! the vector ω = S_0J δ_j in R, so a marker M of a body in that subtree moves by
//! ω × (p_OM − p_OOj): ∂p_OM/∂δ_j = −\[p_OM − p_OOj\]× S_0J (a 3 × 3 block), and ∂p_OM/∂δ_root = I.

#![allow(non_snake_case)]

use super::workspace::{Problem, Workspace};
use crate::kinematics::{update_positions_unchecked, Configuration, Data};
use nalgebra::{Matrix3, Vector3};

/// The position of marker `i` of the problem, in R, m (positions in `data` current).
pub(super) fn marker_position(problem: &Problem, data: &Data, i: usize) -> Vector3<f64> {
    let m = &problem.markers[i];
    let k = m.body - 1;
    data.p_OOk_0[k] + data.S_0K[k] * m.p_OkM_K
}

/// The skew-symmetric matrix \[v\]× (so that \[v\]× u = v × u).
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// The cost of a posture: Σ w_i |p_OMi − x_i|² over the visible markers, plus the prior
/// Σ μ |φ_k|² (φ_k the rotation vector of S_prev,k^T S_JK, body k's turn since the previous
/// frame). Updates the positions in `ws.data`.
pub(super) fn cost(problem: &Problem, cfg: &Configuration, ws: &mut Workspace) -> f64 {
    update_positions_unchecked(problem.model, cfg, &mut ws.data);
    let mut c = 0.0;
    for (i, m) in problem.markers.iter().enumerate() {
        if let Some(x) = ws.targets[i] {
            c += m.weight * (marker_position(problem, &ws.data, i) - x).norm_squared();
        }
    }
    for (k, s) in cfg.S_JK.iter().enumerate() {
        c += problem.prior * rotation_vector(&(ws.previous.S_JK[k].transpose() * s)).norm_squared();
    }
    c
}

/// The rotation vector (axis × angle, rad) of a rotation matrix.
pub(super) fn rotation_vector(s: &Matrix3<f64>) -> Vector3<f64> {
    nalgebra::Rotation3::from_matrix_unchecked(*s).scaled_axis()
}

/// The three rows of J for marker `i` at position `p` (R, m) into `rows` (row-major, 3 × n),
/// and the columns they touch (the root's and those of the bodies of the marker's chain) into
/// `cols`. `rows` must be zero outside those columns (the caller zeroes them after use).
pub(super) fn fill_rows(
    problem: &Problem,
    data: &Data,
    i: usize,
    p: Vector3<f64>,
    n: usize,
    rows: &mut [f64],
    cols: &mut Vec<usize>,
) {
    let chain = &problem.chains[problem.markers[i].body - 1];
    for a in 0..3 {
        rows[a * n + a] = 1.0;
    }
    cols.clear();
    cols.extend(0..3);
    for &j in chain {
        let block = -skew(&(p - data.p_OOk_0[j])) * data.S_0K[j];
        let c0 = 3 + 3 * j;
        for a in 0..3 {
            for b in 0..3 {
                rows[a * n + c0 + b] = block[(a, b)];
            }
        }
        cols.extend(c0..c0 + 3);
    }
}

/// The normal equations at `cfg`: `ws.h` = JᵀWJ + μI (rotation entries) and `ws.g` = JᵀWr + μφ,
/// with r = p_OM − x. Allocates nothing.
pub(super) fn normal_equations(problem: &Problem, cfg: &Configuration, ws: &mut Workspace) {
    let n = ws.n;
    update_positions_unchecked(problem.model, cfg, &mut ws.data);
    ws.h.iter_mut().for_each(|v| *v = 0.0);
    ws.g.iter_mut().for_each(|v| *v = 0.0);
    for (i, m) in problem.markers.iter().enumerate() {
        let Some(x) = ws.targets[i] else { continue };
        let p = marker_position(problem, &ws.data, i);
        let r = p - x;
        fill_rows(problem, &ws.data, i, p, n, &mut ws.rows, &mut ws.cols);
        for a in 0..3 {
            let row = &ws.rows[a * n..(a + 1) * n];
            for &u in &ws.cols {
                let ru = m.weight * row[u];
                if ru == 0.0 {
                    continue;
                }
                ws.g[u] += ru * r[a];
                for &v in &ws.cols {
                    ws.h[u * n + v] += ru * row[v];
                }
            }
        }
        for &u in &ws.cols {
            for a in 0..3 {
                ws.rows[a * n + u] = 0.0;
            }
        }
    }
    for (k, s) in cfg.S_JK.iter().enumerate() {
        let phi = rotation_vector(&(ws.previous.S_JK[k].transpose() * s));
        for a in 0..3 {
            let u = 3 + 3 * k + a;
            ws.h[u * n + u] += problem.prior;
            ws.g[u] += problem.prior * phi[a];
        }
    }
}

/// `out` = `cfg` moved by the increment `delta` (root translation, then each body's rotation
/// vector in its own frame).
pub(super) fn apply_increment(cfg: &Configuration, delta: &[f64], out: &mut Configuration) {
    out.p_OO1_0 = cfg.p_OO1_0 + Vector3::new(delta[0], delta[1], delta[2]);
    for (k, (o, s)) in out.S_JK.iter_mut().zip(&cfg.S_JK).enumerate() {
        let d = Vector3::new(delta[3 + 3 * k], delta[4 + 3 * k], delta[5 + 3 * k]);
        *o = s * nalgebra::Rotation3::from_scaled_axis(d).into_inner();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ik::marker_set::{MarkerDef, MarkerSet};
    use crate::ik::IkOptions;
    use crate::io::model_file::load_builtin;

    /// The analytical Jacobian against central differences of the marker positions, at a
    /// posture with every body turned.
    #[test]
    fn jacobian_matches_central_differences() {
        let model = load_builtin("huston-male-50").unwrap();
        let set = MarkerSet {
            name: "t".into(),
            description: String::new(),
            lab_axes: None,
            markers: (1..=model.len())
                .map(|k| MarkerDef {
                    name: format!("m{k}"),
                    aliases: vec![],
                    body: k,
                    p_OkM_K: Vector3::new(0.05 * k as f64, -0.03, 0.1),
                    weight: 1.0 + k as f64,
                    note: None,
                })
                .collect(),
        };
        let opts = IkOptions {
            prior_weight: 0.0,
            ..IkOptions::default()
        };
        let problem = Problem::new(&model, &set, &opts);
        let mut ws = Workspace::new(&problem);
        let mut cfg = Configuration::reference(&model);
        for (k, s) in cfg.S_JK.iter_mut().enumerate() {
            let v = Vector3::new(0.3 + 0.01 * k as f64, -0.2, 0.1 * (k % 3) as f64);
            *s = nalgebra::Rotation3::from_scaled_axis(v).into_inner();
        }
        ws.previous = cfg.clone();
        // Targets at the posture's markers moved by a known offset: r is that offset.
        update_positions_unchecked(&model, &cfg, &mut ws.data);
        for i in 0..problem.markers.len() {
            ws.targets[i] =
                Some(marker_position(&problem, &ws.data, i) + Vector3::new(0.01, 0.0, -0.02));
        }
        // Each column of J against central differences of every marker's position.
        let n = ws.n;
        let h = 1e-6;
        let mut d = vec![0.0; n];
        let mut t = cfg.clone();
        let mut rows = vec![0.0; 3 * n];
        let mut cols = Vec::new();
        let mut data_p = Data::new(&model);
        let mut data_m = Data::new(&model);
        for i in 0..problem.markers.len() {
            let p = marker_position(&problem, &ws.data, i);
            rows.iter_mut().for_each(|v| *v = 0.0);
            fill_rows(&problem, &ws.data, i, p, n, &mut rows, &mut cols);
            for u in 0..n {
                d[u] = h;
                apply_increment(&cfg, &d, &mut t);
                update_positions_unchecked(&model, &t, &mut data_p);
                d[u] = -h;
                apply_increment(&cfg, &d, &mut t);
                update_positions_unchecked(&model, &t, &mut data_m);
                d[u] = 0.0;
                let num = (marker_position(&problem, &data_p, i)
                    - marker_position(&problem, &data_m, i))
                    / (2.0 * h);
                for a in 0..3 {
                    assert!(
                        (num[a] - rows[a * n + u]).abs() < 1e-8,
                        "marker {i} row {a} col {u}: {} vs {}",
                        num[a],
                        rows[a * n + u]
                    );
                }
            }
        }
        // The gradient g = JᵀWr against the numerical gradient of half the cost.
        normal_equations(&problem, &cfg, &mut ws);
        for u in 0..n {
            d[u] = h;
            apply_increment(&cfg, &d, &mut t);
            let cp = cost(&problem, &t, &mut ws);
            d[u] = -h;
            apply_increment(&cfg, &d, &mut t);
            let cm = cost(&problem, &t, &mut ws);
            d[u] = 0.0;
            let numeric = (cp - cm) / (4.0 * h);
            assert!(
                (numeric - ws.g[u]).abs() < 1e-7,
                "{u}: {numeric} vs {}",
                ws.g[u]
            );
        }
    }
}
