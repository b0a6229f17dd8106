use super::*;
use crate::anthropometry::load_builtin;
use nalgebra::Rotation3;

/// The six Tait-Bryan sequences.
const TAIT_BRYAN: [Sequence; 6] = [
    Sequence::XYZ,
    Sequence::YXZ,
    Sequence::ZXY,
    Sequence::ZYX,
    Sequence::XZY,
    Sequence::YZX,
];

#[test]
fn spring_is_conservative() {
    // dV/dt along a motion equals minus the power of the spring moments: V(t+h) - V(t-h)
    // over 2h = -τ · y.
    let m = load_builtin("huston-male-50").unwrap();
    let neutral = crate::rotation::bryant_matrix(0.2, -0.1, 0.3);
    let props: Vec<Option<JointProperties>> = (0..17)
        .map(|k| {
            (k > 0).then_some(JointProperties {
                neutral,
                stiffness: 30.0 + k as f64,
                stiffness_cubic: 5.0,
                ..Default::default()
            })
        })
        .collect();
    let q: Vec<f64> = (0..54).map(|i| 0.7 * ((i as f64) * 1.3).sin()).collect();
    let y: Vec<f64> = (0..54).map(|i| ((i as f64) * 0.7).cos()).collect();
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut tau = vec![0.0; 54];
    add_passive_moments(&m, &cfg, &y, &props, &mut tau);
    let power: f64 = tau.iter().zip(&y).map(|(t, s)| t * s).sum();
    let at = |h: f64| {
        let mut c = cfg.clone();
        for (i, s) in c.S_JK.iter_mut().enumerate() {
            let w = Vector3::new(y[3 * i + 3], y[3 * i + 4], y[3 * i + 5]);
            *s = Rotation3::new(w * h).into_inner() * *s;
        }
        let mut t = vec![0.0; 54];
        add_passive_moments(&m, &c, &y, &props, &mut t)
    };
    let h = 1e-6;
    let dv = (at(h) - at(-h)) / (2.0 * h);
    assert!(
        (dv + power).abs() < 1e-6 * power.abs().max(1.0),
        "{dv} vs {}",
        -power
    );
}

#[test]
fn damping_matrices_are_the_speed_derivatives() {
    // C_k = -∂τ_k/∂ŷ_k by central differences, with damping, friction and limits active
    // (angles 0.3 rad past limits of ±0.1, at rest and moving).
    let m = load_builtin("huston-male-50").unwrap();
    let props: Vec<Option<JointProperties>> = (0..17)
        .map(|k| {
            Some(JointProperties {
                stiffness: 10.0,
                damping: 0.5 + 0.1 * k as f64,
                friction: if k % 2 == 0 { 0.4 } else { 0.0 },
                friction_speed: 0.2,
                limits: (k % 3 != 1).then_some(AngleLimits {
                    lower: [-0.1; 3],
                    upper: [0.1; 3],
                    stiffness: 300.0,
                    damping: 7.0,
                    sequence: if k % 2 == 0 {
                        Sequence::XYZ
                    } else {
                        Sequence::YXZ
                    },
                }),
                ..Default::default()
            })
        })
        .collect();
    let mut r = crate::test_util::Lcg(23);
    for trial in 0..20 {
        let q: Vec<f64> = (0..54)
            .map(|i| {
                let v = r.next();
                if i < 3 {
                    v
                } else {
                    0.4 * v.signum() * (0.5 + 0.5 * v.abs())
                }
            })
            .collect();
        let speed = if trial % 4 == 0 { 0.0 } else { 0.5 };
        let y = r.vec(54, speed);
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let mut tau = vec![0.0; 54];
        let mut c = vec![Matrix3::zeros(); 17];
        add_passive_moments_and_damping(&m, &cfg, &y, &props, &mut tau, &mut c);
        let eps = 1e-6;
        for k in 0..17 {
            for col in 0..3 {
                let (mut yp, mut ym) = (y.clone(), y.clone());
                yp[3 * k + 3 + col] += eps;
                ym[3 * k + 3 + col] -= eps;
                let (mut tp, mut tm) = (vec![0.0; 54], vec![0.0; 54]);
                add_passive_moments(&m, &cfg, &yp, &props, &mut tp);
                add_passive_moments(&m, &cfg, &ym, &props, &mut tm);
                for row in 0..3 {
                    let fd = -(tp[3 * k + 3 + row] - tm[3 * k + 3 + row]) / (2.0 * eps);
                    assert!(
                        (fd - c[k][(row, col)]).abs() < 1e-5 * (1.0 + fd.abs()),
                        "trial {trial} body {} C[{row}][{col}] {} vs {fd}",
                        k + 1,
                        c[k][(row, col)]
                    );
                }
            }
        }
    }
}

#[test]
fn damping_friction_and_limits_resist() {
    let m = load_builtin("huston-male-50").unwrap();
    let mut props = vec![None; 17];
    props[4] = Some(JointProperties {
        damping: 2.0,
        friction: 0.5,
        friction_speed: 0.1,
        limits: Some(AngleLimits {
            lower: [-0.1, -2.5, -0.1],
            upper: [0.1, 0.0, 0.1],
            stiffness: 500.0,
            damping: 5.0,
            sequence: Sequence::XYZ,
        }),
        ..Default::default()
    });
    // Elbow (body 5) bent backwards by 0.2 rad past its upper β limit, moving further.
    let mut q = vec![0.0; 54];
    q[16] = 0.2;
    let mut y = vec![0.0; 54];
    y[16] = 1.0;
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut tau = vec![0.0; 54];
    add_passive_moments(&m, &cfg, &y, &props, &mut tau);
    // Limit: -500*0.2 - 5*1 about the β axis (= y in J at α = 0); damping -2; friction
    // -0.5 tanh(10).
    let expected = -100.0 - 5.0 - 2.0 - 0.5 * (10.0f64).tanh();
    assert!((tau[16] - expected).abs() < 1e-9, "{}", tau[16]);
    // Inside the range, moving: only damping and friction.
    q[16] = -1.0;
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut tau = vec![0.0; 54];
    add_passive_moments(&m, &cfg, &y, &props, &mut tau);
    assert!((tau[16] - (-2.0 - 0.5 * (10.0f64).tanh())).abs() < 1e-9);
    // Past the limit but moving back toward the range fast: the limit never pulls.
    q[16] = 0.01;
    y[16] = -10.0;
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut tau = vec![0.0; 54];
    add_passive_moments(&m, &cfg, &y, &props, &mut tau);
    assert!(
        (tau[16] - (20.0 + 0.5 * (100.0f64).tanh())).abs() < 1e-9,
        "{}",
        tau[16]
    );
}

#[test]
fn stiffness_matrices_are_the_rates_along_a_rotation() {
    // dτ_k/dε along S_JK(ε) = Rot(ε d) S_JK, at rest, is -K_k d (first order in the small
    // offsets from the neutral orientation and past the limits: the terms K leaves out are
    // the moment times the turning of its axis). Springs about a tilted neutral, with cubic
    // stiffening; then limits alone, each angle 1e-4 rad past its bound.
    let m = load_builtin("huston-male-50").unwrap();
    let neutral = crate::rotation::bryant_matrix(0.3, -0.2, 0.5);
    let mut r = crate::test_util::Lcg(41);
    let springs: Vec<Option<JointProperties>> = (0..17)
        .map(|k| {
            Some(JointProperties {
                neutral,
                stiffness: 20.0 + k as f64,
                stiffness_cubic: 40.0,
                ..Default::default()
            })
        })
        .collect();
    // Limits 1e-4 rad inside `theta` (in `sequence` order) where `past` (per sequence
    // slot) is negative (a lower bound) or positive (an upper bound).
    let limits = |sequence: Sequence, theta: &[f64; 3], past: [f64; 3]| {
        let mut l = AngleLimits {
            lower: [-3.0; 3],
            upper: [3.0; 3],
            stiffness: 300.0,
            damping: 10.0,
            sequence,
        };
        for (a, axis) in sequence.axes().into_iter().enumerate() {
            if past[a] < 0.0 {
                l.lower[axis.index()] = theta[a] + 1e-4;
            } else if past[a] > 0.0 {
                l.upper[axis.index()] = theta[a] - 1e-4;
            }
        }
        l
    };
    for case in 0..2 {
        let mut cfg = Configuration::from_coordinates(&m, &r.vec(54, 0.6)).unwrap();
        let mut props = springs.clone();
        for i in 0..17 {
            if case == 0 {
                let small = Vector3::new(r.next(), r.next(), r.next()) * 1e-4;
                cfg.S_JK[i] = neutral * Rotation3::new(small).into_inner();
            } else {
                let sequence = TAIT_BRYAN[i % 6];
                let t = crate::rotation::body_fixed_angles_unchecked(sequence, &cfg.S_JK[i]).0;
                // One or two of the three angles past a bound (with all three, Σ w_a
                // (W⁻¹)_a = I would hide errors in the single terms).
                let mut past = [0.0; 3];
                past[i % 3] = r.next();
                if i % 2 == 1 {
                    past[(i + 1) % 3] = r.next();
                }
                props[i] = Some(JointProperties {
                    limits: Some(limits(sequence, &t, past)),
                    ..Default::default()
                });
            }
        }
        let y = vec![0.0; 54];
        let mut tau = vec![0.0; 54];
        let (mut c, mut k) = (vec![Matrix3::zeros(); 17], vec![Matrix3::zeros(); 17]);
        add_passive_moments_and_jacobians(&m, &cfg, &y, &props, &mut tau, &mut c, &mut k);
        let eps = 1e-7;
        for i in 0..17 {
            let d = Vector3::new(r.next(), r.next(), r.next());
            let at = |e: f64| {
                let mut c2 = cfg.clone();
                c2.S_JK[i] = Rotation3::new(d * e).into_inner() * cfg.S_JK[i];
                let mut t = vec![0.0; 54];
                add_passive_moments(&m, &c2, &y, &props, &mut t);
                Vector3::new(t[3 * i + 3], t[3 * i + 4], t[3 * i + 5])
            };
            let fd = (at(eps) - at(-eps)) / (2.0 * eps);
            let expected = -k[i] * d;
            assert!(
                (fd - expected).norm() < 2e-3 * expected.norm(),
                "case {case} body {}: {fd} vs {expected}",
                i + 1
            );
            assert!(expected.norm() > 1.0, "case {case} body {}", i + 1);
        }
    }
}

#[test]
fn a_knee_flexed_past_ninety_degrees_is_limited_about_its_flexion_axis() {
    // A knee (body 13) flexed 120° about Y, range [0, 140]° in flexion and ±5°, ±10°
    // elsewhere: within its range with limits in Y, X, Z order. In Huston's X, Y, Z order
    // the same rotation reads α = γ = 180°, β = 60°, past the α and γ limits.
    let m = load_builtin("huston-male-50").unwrap();
    let limits = |sequence| AngleLimits {
        lower: [-5f64.to_radians(), 0.0, -10f64.to_radians()],
        upper: [5f64.to_radians(), 140f64.to_radians(), 10f64.to_radians()],
        stiffness: 300.0,
        damping: 0.0,
        sequence,
    };
    let moment = |sequence, flexion: f64| {
        let mut props = vec![None; 17];
        props[12] = Some(JointProperties {
            limits: Some(limits(sequence)),
            ..Default::default()
        });
        let mut cfg = Configuration::from_coordinates(&m, &[0.0; 54]).unwrap();
        cfg.S_JK[12] = crate::rotation::Axis::Y.rotation_matrix(flexion.to_radians());
        let mut tau = vec![0.0; 54];
        add_passive_moments(&m, &cfg, &[0.0; 54], &props, &mut tau);
        Vector3::new(tau[39], tau[40], tau[41])
    };
    assert_eq!(moment(Sequence::YXZ, 120.0), Vector3::zeros());
    assert!(moment(Sequence::XYZ, 120.0).norm() > 100.0);
    // 10° past the flexion limit: 300 N m/rad back about Y.
    let back = moment(Sequence::YXZ, 150.0);
    let expected = Vector3::new(0.0, -300.0 * 10f64.to_radians(), 0.0);
    assert!((back - expected).norm() < 1e-9, "{back}");
}

#[test]
fn the_quick_limit_test_changes_nothing() {
    // With and without the prepared arcs, moments, C and K are identical, bit for bit, on
    // random postures and random limits of every sequence (narrow, wide, one-sided, beyond
    // the angles' domains); and the quick test does answer "within" for all three angles,
    // for none and for some (then only the others are decomposed).
    use std::f64::consts::PI;
    let m = load_builtin("huston-male-50").unwrap();
    let mut r = crate::test_util::Lcg(7);
    let (mut within, mut not_within, mut partly) = (0, 0, 0);
    for trial in 0..400 {
        let props: Vec<Option<JointProperties>> = (0..17)
            .map(|k| {
                let mut lower = [0.0; 3];
                let mut upper = [0.0; 3];
                for a in 0..3 {
                    let c = [0.2, 0.5, 1.2][trial % 3] * PI * r.next();
                    let w = (1.0 + r.next()) * [0.8, 1.5, 3.5][(k + a + trial) % 3];
                    lower[a] = if r.next() > 0.8 {
                        f64::NEG_INFINITY
                    } else {
                        c - w
                    };
                    upper[a] = if r.next() > 0.8 { f64::INFINITY } else { c + w };
                }
                Some(JointProperties {
                    damping: 0.5,
                    limits: Some(AngleLimits {
                        lower,
                        upper,
                        stiffness: 300.0,
                        damping: 10.0,
                        sequence: TAIT_BRYAN[(k + trial) % 6],
                    }),
                    ..Default::default()
                })
            })
            .collect();
        let arcs: Vec<Option<LimitArcs>> = props
            .iter()
            .map(|p| p.and_then(|p| p.limits).map(|l| LimitArcs::new(&l)))
            .collect();
        let scale = [0.3, 1.0, 3.0][trial % 3];
        let cfg = Configuration::from_coordinates(&m, &r.vec(54, scale)).unwrap();
        let y = r.vec(54, 1.0);
        let run = |arcs: Option<&[Option<LimitArcs>]>| {
            let mut tau = vec![0.0; 54];
            let mut c = vec![Matrix3::zeros(); 17];
            let mut k = vec![Matrix3::zeros(); 17];
            passive(
                &m,
                &cfg,
                &y,
                &props,
                arcs,
                &mut tau,
                Some(&mut c),
                Some(&mut k),
            );
            (tau, c, k)
        };
        assert_eq!(run(None), run(Some(&arcs)), "trial {trial}");
        for (a, s) in arcs.iter().zip(&cfg.S_JK) {
            match a.unwrap().within_each(s).iter().filter(|&&w| w).count() {
                3 => within += 1,
                0 => not_within += 1,
                _ => partly += 1,
            }
        }
    }
    assert!(
        within > 1000 && not_within > 200 && partly > 1000,
        "{within} {not_within} {partly}"
    );
}

#[test]
fn rotation_vectors_are_accurate_at_every_angle() {
    // φ of Rot(a θ) is a θ to rounding, from 1e-12 rad (where acos of the trace gives 0)
    // through π.
    use std::f64::consts::PI;
    let mut r = crate::test_util::Lcg(3);
    for _ in 0..200 {
        let a = Vector3::new(r.next(), r.next(), r.next()).normalize();
        for theta in [
            1e-12,
            1e-9,
            1e-6,
            1e-3,
            0.5,
            2.0,
            2.7,
            3.0,
            PI - 1e-6,
            PI - 1e-9,
        ] {
            let rot = Rotation3::new(a * theta).into_inner();
            let phi = rotation_vector(&rot);
            let err = (phi - a * theta).norm();
            let bound = if theta > 3.0 {
                1e-8
            } else {
                1e-15 * theta.max(1e-3) * 10.0
            };
            assert!(err <= bound, "θ {theta}: error {err:e} (bound {bound:e})");
        }
        assert_eq!(rotation_vector(&Matrix3::identity()), Vector3::zeros());
        let half = rotation_vector(&Rotation3::new(a * PI).into_inner());
        assert!((half.norm() - PI).abs() < 1e-12 && half.normalize().dot(&a).abs() > 1.0 - 1e-12);
    }
}
