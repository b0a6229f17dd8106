//! The first frame's start: the pelvis (or, with fewer than three pelvis markers seen, the
//! whole body in its reference posture) placed on the seen markers by the rigid motion that
//! fits them best in least squares (Kabsch 1976; the determinant sign corrected so that the
//! result is a rotation, Umeyama 1991).

#![allow(non_snake_case)]

use super::workspace::{Problem, Workspace};
use crate::kinematics::Configuration;
use nalgebra::{Matrix3, Vector3};

/// The rotation R and translation t minimising Σ |R p_i + t − x_i|² over the pairs, or `None`
/// for fewer than three pairs or points (nearly) on a line.
pub(super) fn rigid_fit(
    pairs: &[(Vector3<f64>, Vector3<f64>)],
) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    if pairs.len() < 3 {
        return None;
    }
    let n = pairs.len() as f64;
    let pc = pairs.iter().map(|(p, _)| p).sum::<Vector3<f64>>() / n;
    let xc = pairs.iter().map(|(_, x)| x).sum::<Vector3<f64>>() / n;
    let mut h = Matrix3::zeros();
    for (p, x) in pairs {
        h += (p - pc) * (x - xc).transpose();
    }
    let svd = h.svd(true, true);
    let (u, v_t) = (svd.u?, svd.v_t?);
    let mut s = svd.singular_values;
    s.as_mut_slice().sort_by(|a, b| b.total_cmp(a));
    // Points on a line leave the rotation about it undetermined.
    if s[1].is_nan() || s[1] <= 1e-9 * s[0].max(1e-300) {
        return None;
    }
    let v = v_t.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    Some((r, xc - r * pc))
}

/// Place `cfg` (every S_JK = I but the pelvis's) on the targets in `ws`: by the pelvis markers
/// when three or more are seen, else by all seen markers in the reference posture, else (one
/// or two markers) by translation only.
pub(super) fn initial_guess(problem: &Problem, ws: &Workspace, cfg: &mut Configuration) {
    let model = problem.model;
    *cfg = Configuration::reference(model);
    let origins = model.reference_origins();
    let o1 = origins[0];
    let seen = |pelvis_only: bool| -> Vec<(Vector3<f64>, Vector3<f64>)> {
        problem
            .markers
            .iter()
            .zip(&ws.targets)
            .filter(|(m, _)| !pelvis_only || m.body == 1)
            .filter_map(|(m, x)| x.map(|x| (origins[m.body - 1] + m.p_OkM_K - o1, x)))
            .collect()
    };
    let fit = rigid_fit(&seen(true)).or_else(|| rigid_fit(&seen(false)));
    match fit {
        Some((r, t)) => {
            cfg.S_JK[0] = r;
            cfg.p_OO1_0 = t;
        }
        None => {
            let all = seen(false);
            if !all.is_empty() {
                let n = all.len() as f64;
                let pc = all.iter().map(|(p, _)| p).sum::<Vector3<f64>>() / n;
                let xc = all.iter().map(|(_, x)| x).sum::<Vector3<f64>>() / n;
                cfg.p_OO1_0 = xc - pc;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_fit_recovers_a_rotation_and_translation() {
        let r = nalgebra::Rotation3::from_scaled_axis(Vector3::new(0.3, -1.1, 2.0)).into_inner();
        let t = Vector3::new(1.0, -2.0, 0.5);
        let ps = [
            Vector3::new(0.1, 0.0, 0.0),
            Vector3::new(0.0, 0.2, 0.0),
            Vector3::new(0.0, 0.0, 0.3),
            Vector3::new(-0.1, 0.1, 0.05),
        ];
        let pairs: Vec<_> = ps.iter().map(|p| (*p, r * p + t)).collect();
        let (rr, tt) = rigid_fit(&pairs).unwrap();
        assert!((rr - r).norm() < 1e-12 && (tt - t).norm() < 1e-12);
        let line: Vec<_> = (0..4)
            .map(|i| {
                let p = Vector3::new(i as f64, 0.0, 0.0);
                (p, p)
            })
            .collect();
        assert!(rigid_fit(&line).is_none());
        assert!(rigid_fit(&pairs[..2]).is_none());
    }
}
