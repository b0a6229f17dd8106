//! The dynamics algorithms against each other, against physics and against hand solutions.

use super::*;
use crate::anthropometry::load_builtin;
use crate::kinematics::{momenta, Configuration};
use crate::model::Model;
use nalgebra::{DMatrix, DVector, Rotation3, Vector3};

fn male() -> Model {
    load_builtin("huston-male-50").unwrap()
}

struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }
    fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

fn random_state(m: &Model, rng: &mut Lcg) -> (Configuration, Vec<f64>) {
    let q = rng.vec(3 * m.len() + 3, 1.5);
    (
        Configuration::from_coordinates(m, &q).unwrap(),
        rng.vec(3 * m.len() + 3, 2.0),
    )
}

fn rel(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    (a - b).abs().max() / b.abs().max().max(1e-300)
}

#[test]
fn kane_and_crba_mass_matrices_agree_on_1000_states() {
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(2026);
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        let (cfg, y) = random_state(&m, &mut rng);
        let k = kane(&m, &cfg, &y, &Forces::default(), &mut ws).unwrap();
        let crba = mass_matrix_crba(&m, &cfg, &mut ws).unwrap().clone();
        worst = worst.max(rel(&k.M, &crba));
        assert!(rel(&crba, &crba.transpose()) == 0.0, "M is not symmetric");
        let eig = crba.clone().symmetric_eigen();
        assert!(eig.eigenvalues.min() > 0.0, "M is not positive definite");
    }
    assert!(worst <= 1e-12, "worst relative difference {worst:e}");
}

#[test]
fn forward_dynamics_agree_and_invert() {
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(99);
    for _ in 0..200 {
        let (cfg, y) = random_state(&m, &mut rng);
        let tau = rng.vec(54, 20.0);
        let loads = [ExternalLoad {
            body: 14,
            p_OkP_K: Vector3::new(0.1, 0.0, -0.05),
            force: Vector3::new(10.0, -5.0, 300.0),
            moment: Vector3::new(0.0, 1.0, 0.0),
            frame: LoadFrame::Inertial,
        }];
        let forces = Forces {
            gravity: DEFAULT_GRAVITY,
            tau: &tau,
            external: &loads,
        };
        let aba = DVector::from_column_slice(
            forward_dynamics_aba(&m, &cfg, &y, &forces, &mut ws).unwrap(),
        );
        let crba = DVector::from_column_slice(
            forward_dynamics_crba(&m, &cfg, &y, &forces, &mut ws).unwrap(),
        );
        let k = kane(&m, &cfg, &y, &forces, &mut ws).unwrap();
        let kane_ydot = k.M.clone().cholesky().unwrap().solve(&k.f);
        let scale = aba.abs().max();
        assert!((&aba - &crba).abs().max() <= 1e-10 * scale, "ABA vs CRBA");
        assert!(
            (&aba - &kane_ydot).abs().max() <= 1e-10 * scale,
            "ABA vs Kane"
        );
        // Forward then inverse: the joint moments come back.
        let back = DVector::from_column_slice(
            inverse_dynamics(&m, &cfg, &y, aba.as_slice(), &forces, &mut ws).unwrap(),
        );
        let t = DVector::from_column_slice(&tau);
        assert!(
            (&back - &t).abs().max() <= 1e-10 * t.abs().max(),
            "round trip {}",
            (&back - &t).abs().max()
        );
    }
}

#[test]
fn mass_matrix_columns_from_inverse_dynamics() {
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(5);
    let (cfg, _) = random_state(&m, &mut rng);
    let mm = mass_matrix_crba(&m, &cfg, &mut ws).unwrap().clone();
    let zero = vec![0.0; 54];
    let none = Forces {
        gravity: Vector3::zeros(),
        ..Forces::default()
    };
    for l in 0..54 {
        let mut e = vec![0.0; 54];
        e[l] = 1.0;
        let col = DVector::from_column_slice(
            inverse_dynamics(&m, &cfg, &zero, &e, &none, &mut ws).unwrap(),
        );
        assert!(
            (col - mm.column(l)).abs().max() <= 1e-12 * mm.abs().max(),
            "column {l}"
        );
    }
}

#[test]
fn mass_matrix_of_another_tree_with_the_same_body_count() {
    // The CRBA writes only the entries of ancestor pairs and leaves the others zero from the
    // last call. One workspace used on the human tree, then on a chain of the same 17 bodies
    // (every pair an ancestor pair), then on the human tree again: each result is the one
    // from a fresh workspace, and the chain's matches Kane's equations.
    let human = male();
    let bodies: Vec<_> = human
        .bodies()
        .iter()
        .map(|b| crate::model::Body {
            lower: b.number - 1,
            ..b.clone()
        })
        .collect();
    let chain = Model::new(crate::model::ModelInfo::default(), bodies).unwrap();
    let mut rng = Lcg(12);
    let mut ws = Workspace::new(&human);
    for _ in 0..10 {
        for model in [&human, &chain, &human] {
            let (cfg, y) = random_state(model, &mut rng);
            let fresh = mass_matrix_crba(model, &cfg, &mut Workspace::new(model))
                .unwrap()
                .clone();
            let mm = mass_matrix_crba(model, &cfg, &mut ws).unwrap().clone();
            assert_eq!(mm, fresh);
            let k = kane(model, &cfg, &y, &Forces::default(), &mut ws).unwrap();
            assert!(rel(&k.M, &mm) <= 1e-12, "{:e}", rel(&k.M, &mm));
        }
    }
    // Body 6 (the left hand) and body 9 (the upper right arm) share no chain: a zero block.
    let (cfg, _) = random_state(&human, &mut rng);
    let mm = mass_matrix_crba(&human, &cfg, &mut ws).unwrap();
    assert!(mm.view((18, 27), (3, 3)).iter().all(|x| *x == 0.0));
    assert!(mm.view((27, 18), (3, 3)).iter().all(|x| *x == 0.0));
}

#[test]
fn kinetic_energy_from_mass_matrix() {
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(8);
    for _ in 0..50 {
        let (cfg, y) = random_state(&m, &mut rng);
        let mm = mass_matrix_crba(&m, &cfg, &mut ws).unwrap().clone();
        let yv = DVector::from_column_slice(&y);
        let t_m = 0.5 * yv.dot(&(&mm * &yv));
        crate::kinematics::update_velocities_unchecked(&m, &y, &mut ws.kin);
        let e = energy(&m, &DEFAULT_GRAVITY, &ws).unwrap();
        assert!((t_m - e.kinetic).abs() <= 1e-12 * e.kinetic);
    }
}

#[test]
fn single_free_body() {
    // One rigid body: translation obeys F = m a at the mass centre, rotation obeys Euler's
    // equations I ω̇ + ω × I ω = M about the mass centre.
    let text = r#"
name = "brick"
[[body]]
number = 1
name = "brick"
lower_body = 0
mass = 3.0
origin = [0, 0, 0]
mass_center = [0.1, -0.2, 0.05]
inertia = [0.4, 0.3, 0.2]
"#;
    let m = crate::io::model_file::parse_model(text, crate::io::model_file::Syntax::Toml, None)
        .unwrap();
    let mut ws = Workspace::new(&m);
    let cfg = Configuration::from_coordinates(&m, &[0.5, 0.2, 1.0, 0.3, -0.4, 0.7]).unwrap();
    let y = [0.3, -0.2, 0.1, 1.0, 2.0, -0.5];
    let load = [ExternalLoad {
        body: 1,
        p_OkP_K: Vector3::new(0.1, -0.2, 0.05),
        force: Vector3::new(1.0, 2.0, 3.0),
        moment: Vector3::new(0.2, -0.1, 0.3),
        frame: LoadFrame::Inertial,
    }];
    let g = Vector3::new(0.0, 0.0, -9.81);
    let forces = Forces {
        gravity: g,
        tau: &[],
        external: &load,
    };
    forward_dynamics_aba(&m, &cfg, &y, &forces, &mut ws).unwrap();
    let a_g = ws.kin.a_OGk_0[0];
    assert!((a_g - (g + load[0].force / 3.0)).norm() < 1e-12, "{a_g}");
    let S = ws.kin.S_0K[0];
    let i0 = S * m.body(1).unwrap().I_Gk_K.matrix * S.transpose();
    let w = ws.kin.w_0K_0[0];
    let euler = i0 * ws.kin.alpha_0K_0[0] + w.cross(&(i0 * w));
    assert!((euler - load[0].moment).norm() < 1e-12, "{euler}");
}

#[test]
fn static_holding_moments_under_gravity() {
    // Standing at rest with the left arm held out sideways (α4 = 90°): the shoulder must hold
    // the arm's weight times its lever arm; the elbow holds the forearm and hand.
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut q = vec![0.0; 54];
    q[12] = std::f64::consts::FRAC_PI_2;
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let zero = vec![0.0; 54];
    let tau = inverse_dynamics(&m, &cfg, &zero, &zero, &Forces::default(), &mut ws)
        .unwrap()
        .to_vec();
    let g = crate::units::STANDARD_GRAVITY;
    let ft = crate::units::FOOT;
    // Lever arms along +Y from the shoulder: arm com 0.372 ft, forearm 0.975 + 0.483, hand
    // 0.975 + 0.975 + 0.283 ft. The weight pulls down (-Z) at +Y: a moment about -X on the arm
    // is needed to hold it: τ_x = +Σ m g y (holding moment about +X lifts the +Y side).
    let b = |k: usize| m.body(k).unwrap().mass;
    let shoulder =
        g * ft * (b(4) * 0.372 + b(5) * (0.975 + 0.483) + b(6) * (0.975 + 0.975 + 0.283));
    assert!(
        (tau[12] - shoulder).abs() < 1e-9 * shoulder,
        "{} vs {shoulder}",
        tau[12]
    );
    assert!(tau[13].abs() < 1e-9 && tau[14].abs() < 1e-9);
    // The elbow, in the upper arm's frame (rotated 90° about X): the lever arms are along the
    // arm's -Z axis, gravity along its -Y axis... the moment is about the arm's X axis.
    let elbow = g * ft * (b(5) * 0.483 + b(6) * (0.975 + 0.283));
    assert!(
        (tau[15] - elbow).abs() < 1e-9 * elbow,
        "{} vs {elbow}",
        tau[15]
    );
    // The root holds the whole weight: residual force m g up.
    assert!((tau[2] - m.total_mass() * g).abs() < 1e-9 * m.total_mass() * g);
}

/// Exponential-map RK4 step for the free-floating tests (the simulation crate has the real
/// integrators).
fn rk4_step(
    m: &Model,
    cfg: &Configuration,
    y: &[f64],
    h: f64,
    forces: &Forces,
    ws: &mut Workspace,
) -> (Configuration, Vec<f64>) {
    let advance = |c: &Configuration, yy: &[f64], dt: f64| {
        let mut c = c.clone();
        c.p_OO1_0 += Vector3::new(yy[0], yy[1], yy[2]) * dt;
        for (i, s) in c.S_JK.iter_mut().enumerate() {
            let w = Vector3::new(yy[3 * i + 3], yy[3 * i + 4], yy[3 * i + 5]);
            *s = Rotation3::new(w * dt).into_inner() * *s;
        }
        c
    };
    // A Lie-group RK4 (Crouch-Grossman style is overkill here): stages in y, configuration by
    // the exponential map with the stage speeds.
    let f = |c: &Configuration, yy: &[f64], ws: &mut Workspace| {
        forward_dynamics_aba(m, c, yy, forces, ws).unwrap().to_vec()
    };
    let add =
        |a: &[f64], b: &[f64], s: f64| a.iter().zip(b).map(|(x, z)| x + s * z).collect::<Vec<_>>();
    let k1 = f(cfg, y, ws);
    let y2 = add(y, &k1, h / 2.0);
    let c2 = advance(cfg, y, h / 2.0);
    let k2 = f(&c2, &y2, ws);
    let y3 = add(y, &k2, h / 2.0);
    let c3 = advance(cfg, &y2, h / 2.0);
    let k3 = f(&c3, &y3, ws);
    let y4 = add(y, &k3, h);
    let c4 = advance(cfg, &y3, h);
    let k4 = f(&c4, &y4, ws);
    let ynew: Vec<f64> = (0..y.len())
        .map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
        .collect();
    // Configuration with the averaged speeds (second order in the rotation, enough for a
    // conservation check at small h).
    let ymid: Vec<f64> = (0..y.len())
        .map(|i| (y[i] + 2.0 * y2[i] + 2.0 * y3[i] + y4[i]) / 6.0)
        .collect();
    (advance(cfg, &ymid, h), ynew)
}

#[test]
fn free_floating_body_conserves_momentum() {
    // Zero gravity, no forces: linear momentum and angular momentum about the mass centre are
    // constant (up to the integrator's error, which shrinks with the step).
    let m = male();
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(17);
    let (mut cfg, mut y) = random_state(&m, &mut rng);
    let none = Forces {
        gravity: Vector3::zeros(),
        ..Forces::default()
    };
    let measure = |cfg: &Configuration, y: &[f64], ws: &mut Workspace| {
        crate::kinematics::update_positions_unchecked(&m, cfg, &mut ws.kin);
        crate::kinematics::update_velocities_unchecked(&m, y, &mut ws.kin);
        momenta(&m, &ws.kin)
    };
    let start = measure(&cfg, &y, &mut ws);
    for _ in 0..200 {
        let (c, yy) = rk4_step(&m, &cfg, &y, 1e-4, &none, &mut ws);
        cfg = c;
        y = yy;
    }
    let end = measure(&cfg, &y, &mut ws);
    let dl = (end.linear - start.linear).norm() / start.linear.norm();
    let dh = (end.angular_about_mass_center - start.angular_about_mass_center).norm()
        / start.angular_about_mass_center.norm();
    assert!(dl < 1e-9, "linear momentum drift {dl:e}");
    assert!(dh < 1e-6, "angular momentum drift {dh:e}");
    // And the instantaneous rate of change of momentum is zero to rounding: Σ m a_G = 0 and
    // dH/dt = Σ (I α + ω × I ω + p_GGk × m a_Gk) = 0.
    forward_dynamics_aba(&m, &cfg, &y, &none, &mut ws).unwrap();
    let kin = &ws.kin;
    let g = end.p_OG_0;
    let mut dl = Vector3::zeros();
    let mut dh = Vector3::zeros();
    for (i, b) in m.bodies().iter().enumerate() {
        let S = kin.S_0K[i];
        let i0 = S * b.I_Gk_K.matrix * S.transpose();
        let w = kin.w_0K_0[i];
        dl += kin.a_OGk_0[i] * b.mass;
        dh += i0 * kin.alpha_0K_0[i]
            + w.cross(&(i0 * w))
            + (kin.p_OGk_0[i] - g).cross(&(kin.a_OGk_0[i] * b.mass));
    }
    assert!(dl.norm() < 1e-10 * m.total_mass(), "dL/dt = {dl}");
    assert!(dh.norm() < 1e-9, "dH/dt = {dh}");
}

#[test]
fn bad_inputs_are_errors() {
    let m = male();
    let mut ws = Workspace::new(&m);
    let cfg = Configuration::reference(&m);
    let e = forward_dynamics_aba(&m, &cfg, &[0.0; 10], &Forces::default(), &mut ws).unwrap_err();
    assert!(e.to_string().contains("speeds has 10 entries"), "{e}");
    let mut y = vec![0.0; 54];
    y[20] = f64::NAN;
    let e = forward_dynamics_crba(&m, &cfg, &y, &Forces::default(), &mut ws).unwrap_err();
    assert!(e.to_string().contains("not a finite number"), "{e}");
    let load = [ExternalLoad {
        body: 40,
        p_OkP_K: Vector3::zeros(),
        force: Vector3::zeros(),
        moment: Vector3::zeros(),
        frame: LoadFrame::Body,
    }];
    let f = Forces {
        external: &load,
        ..Forces::default()
    };
    let e = inverse_dynamics(&m, &cfg, &vec![0.0; 54], &vec![0.0; 54], &f, &mut ws).unwrap_err();
    assert!(e.to_string().contains("body 40 does not exist"), "{e}");
}

#[test]
fn zero_inertia_chain_is_singular() {
    let text = r#"
name = "ghost"
[[body]]
number = 1
name = "a"
lower_body = 0
mass = 1.0
origin = [0, 0, 0]
mass_center = [0, 0, 0]
inertia = [0.1, 0.1, 0.1]
[[body]]
number = 2
name = "b"
lower_body = 1
mass = 1.0
origin = [0, 0, -1]
mass_center = [0, 0, 0]
inertia = [0, 0, 0]
"#;
    let m = crate::io::model_file::parse_model(text, crate::io::model_file::Syntax::Toml, None)
        .unwrap();
    let mut ws = Workspace::new(&m);
    let cfg = Configuration::reference(&m);
    let y = vec![0.0; 9];
    let e = forward_dynamics_aba(&m, &cfg, &y, &Forces::default(), &mut ws).unwrap_err();
    assert_eq!(e, DynamicsError::Singular { body: 2 });
    let e = forward_dynamics_crba(&m, &cfg, &y, &Forces::default(), &mut ws).unwrap_err();
    assert!(matches!(e, DynamicsError::Singular { .. }));
}

#[test]
fn double_pendulum_matches_lagrange() {
    // Planar motion about X: θ1 (link 1 from the downward vertical) = α1, θ2 (link 2, absolute)
    // = α1 + α2. Lagrange's equations for two bodies of mass m, centre distance c from their
    // joints and central inertia I:
    //   M = [[m1 c1² + I1 + m2 l1², m2 l1 c2 cos(θ1-θ2)], [m2 l1 c2 cos(θ1-θ2), m2 c2² + I2]],
    //   M θ'' + [m2 l1 c2 sin(θ1-θ2) θ2'², -m2 l1 c2 sin(θ1-θ2) θ1'²]
    //         + [(m1 c1 + m2 l1) g sin θ1, m2 c2 g sin θ2] = 0.
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/models/double-pendulum.toml");
    let m = crate::io::model_file::load_model(&path).unwrap();
    assert_eq!(m.root(), crate::model::RootJoint::Pinned);
    let (m1, c1, i1, l1) = (2.0, 1.0, 0.002, 1.0);
    let (m2, c2, i2) = (1.0, 0.8, 0.001);
    let g = 9.80665;
    let mut ws = Workspace::new(&m);
    let mut rng = Lcg(31);
    for _ in 0..20 {
        let (t1, t2) = (2.0 * rng.next(), 2.0 * rng.next());
        let (w1, w2) = (3.0 * rng.next(), 3.0 * rng.next());
        let q = [0.0, 0.0, 0.0, t1, 0.0, 0.0, t2 - t1, 0.0, 0.0];
        let y = [0.0, 0.0, 0.0, w1, 0.0, 0.0, w2 - w1, 0.0, 0.0];
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let d = t1 - t2;
        let mm = nalgebra::Matrix2::new(
            m1 * c1 * c1 + i1 + m2 * l1 * l1,
            m2 * l1 * c2 * d.cos(),
            m2 * l1 * c2 * d.cos(),
            m2 * c2 * c2 + i2,
        );
        let rhs = -nalgebra::Vector2::new(
            m2 * l1 * c2 * d.sin() * w2 * w2 + (m1 * c1 + m2 * l1) * g * t1.sin(),
            -m2 * l1 * c2 * d.sin() * w1 * w1 + m2 * c2 * g * t2.sin(),
        );
        let acc = mm.lu().solve(&rhs).unwrap();
        for which in 0..2 {
            let yd = if which == 0 {
                forward_dynamics_aba(&m, &cfg, &y, &Forces::default(), &mut ws)
                    .unwrap()
                    .to_vec()
            } else {
                forward_dynamics_crba(&m, &cfg, &y, &Forces::default(), &mut ws)
                    .unwrap()
                    .to_vec()
            };
            assert!(
                (yd[3] - acc[0]).abs() < 1e-10 * (1.0 + acc[0].abs()),
                "θ1'' {} vs {}",
                yd[3],
                acc[0]
            );
            assert!(
                (yd[6] - (acc[1] - acc[0])).abs() < 1e-10 * (1.0 + acc[1].abs()),
                "θ2''"
            );
            assert_eq!(&yd[0..3], &[0.0, 0.0, 0.0]);
            for k in [4, 5, 7, 8] {
                assert!(yd[k].abs() < 1e-12, "out-of-plane ẏ{k} = {}", yd[k]);
            }
        }
        // Inverse dynamics: zero joint moments, and the pivot carries the reaction.
        let yd = forward_dynamics_aba(&m, &cfg, &y, &Forces::default(), &mut ws)
            .unwrap()
            .to_vec();
        let tau = inverse_dynamics(&m, &cfg, &y, &yd, &Forces::default(), &mut ws).unwrap();
        assert!(tau[3..].iter().all(|t| t.abs() < 1e-10), "{tau:?}");
    }
    let e = forward_dynamics_aba(
        &m,
        &Configuration::reference(&m),
        &[1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        &Forces::default(),
        &mut ws,
    )
    .unwrap_err();
    assert!(matches!(e, DynamicsError::PinnedRootMoving(_)), "{e}");
}

/// A workspace made for a model of another size is refused by every entry point, both ways
/// round, with an error naming both sizes (it used to index out of bounds).
#[test]
fn a_workspace_of_another_model_is_refused() {
    let human = male();
    let trunk = Model::new(
        crate::model::ModelInfo::default(),
        human.bodies()[..3].to_vec(),
    )
    .unwrap();
    let mut rng = Lcg(5);
    for (model, other) in [(&human, &trunk), (&trunk, &human)] {
        let (cfg, y) = random_state(model, &mut rng);
        let dof = 3 * model.len() + 3;
        let ydot = vec![0.0; dof];
        let f = Forces::default();
        let mut ws = Workspace::new(other);
        let want = (other.len(), model.len());
        let check = |r: Result<(), DynamicsError>, what: &str| match r {
            Err(DynamicsError::Workspace { workspace, model }) => {
                assert_eq!((workspace, model), want, "{what}")
            }
            other => panic!("{what}: {other:?}"),
        };
        check(
            forward_dynamics_aba(model, &cfg, &y, &f, &mut ws).map(|_| ()),
            "aba",
        );
        check(
            inverse_dynamics(model, &cfg, &y, &ydot, &f, &mut ws).map(|_| ()),
            "rnea",
        );
        check(mass_matrix_crba(model, &cfg, &mut ws).map(|_| ()), "crba");
        check(
            nonlinear_effects(model, &cfg, &y, &f, &mut ws).map(|_| ()),
            "nonlinear",
        );
        check(
            forward_dynamics_crba(model, &cfg, &y, &f, &mut ws).map(|_| ()),
            "crba fd",
        );
        check(kane(model, &cfg, &y, &f, &mut ws).map(|_| ()), "kane");
        let fixed = vec![false; model.len() + 1];
        check(
            hybrid_dynamics_aba(model, &cfg, &y, &f, &fixed, &ydot, None, &mut ws).map(|_| ()),
            "hybrid",
        );
        check(energy(model, &DEFAULT_GRAVITY, &ws).map(|_| ()), "energy");
        check(power(model, &y, &f, &ws).map(|_| ()), "power");
        // The message names both sizes.
        let e = energy(model, &DEFAULT_GRAVITY, &ws)
            .unwrap_err()
            .to_string();
        assert!(e.contains(&format!("{} bodies", other.len())), "{e}");
    }
}

/// power() checks its speeds, τ and loads like the dynamics do.
#[test]
fn power_refuses_bad_input() {
    let m = male();
    let mut rng = Lcg(6);
    let (cfg, y) = random_state(&m, &mut rng);
    let mut ws = Workspace::new(&m);
    forward_dynamics_aba(&m, &cfg, &y, &Forces::default(), &mut ws).unwrap();
    let short = vec![0.0; 10];
    assert!(matches!(
        power(&m, &short, &Forces::default(), &ws),
        Err(DynamicsError::Kinematics(_))
    ));
    let tau = vec![0.0; 7];
    let f = Forces {
        tau: &tau,
        ..Default::default()
    };
    assert!(matches!(
        power(&m, &y, &f, &ws),
        Err(DynamicsError::Kinematics(_))
    ));
    let loads = [ExternalLoad {
        body: 18,
        p_OkP_K: Vector3::zeros(),
        force: Vector3::new(0.0, 0.0, 1.0),
        moment: Vector3::zeros(),
        frame: LoadFrame::Inertial,
    }];
    let f = Forces {
        external: &loads,
        ..Default::default()
    };
    assert!(matches!(
        power(&m, &y, &f, &ws),
        Err(DynamicsError::Load { index: 0, .. })
    ));
    assert!(power(&m, &y, &Forces::default(), &ws).is_ok());
}
