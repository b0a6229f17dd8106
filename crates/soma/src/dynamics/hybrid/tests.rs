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
    let m = crate::io::model_file::parse_model(&text, crate::io::model_file::Syntax::Toml, None)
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
            let c =
                Matrix3::from_diagonal(&Vector3::new(3000.0, 3000.0, 500.0)) + skew(&mut r, 400.0);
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
    assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y[..50], None, &mut ws).is_err());
    let mut nan = y.clone();
    nan[7] = f64::NAN;
    assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[true; 18], &nan, None, &mut ws).is_err());
    let bad = ImplicitDamping {
        h: -1.0,
        joint: &[],
        body: &[],
    };
    assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y, Some(&bad), &mut ws).is_err());
    let short = [Matrix3::identity(); 3];
    let bad = ImplicitDamping {
        h: 1e-3,
        joint: &short,
        body: &[],
    };
    assert!(hybrid_dynamics_aba(&m, &cfg, &y, &f, &[false; 18], &y, Some(&bad), &mut ws).is_err());
}
