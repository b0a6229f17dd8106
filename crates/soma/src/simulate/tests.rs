//! Simulation tests: free fall, zero-gravity self-rotation, energy conservation, quiet
//! standing on the ground, and the integrators' order.

use super::contact::{default_spheres, Ground};
use super::functions::TimeFunction;
use super::Tolerances;
use super::*;
use crate::anthropometry::load_builtin;
use crate::dynamics::JointProperties;
use crate::io::scenario::load_scenario;
use crate::kinematics::Configuration;
use crate::model::Model;
use nalgebra::Vector3;
use std::sync::atomic::AtomicBool;

fn male() -> Model {
    load_builtin("huston-male-50").unwrap()
}

fn setup(model: &Model) -> Setup {
    Setup {
        gravity: crate::dynamics::DEFAULT_GRAVITY,
        joints: vec![None; model.len()],
        drivers: vec![],
        contacts: vec![],
        ground: Ground::default(),
        loads: vec![],
    }
}

fn tight() -> Method {
    Method::Dopri5(Tolerances {
        rtol: 1e-11,
        atol: 1e-12,
        max_step: 0.01,
        min_step: 1e-10,
    })
}

thread_local! {
    static ZERO_MOMENTUM: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

fn zero_momentum() -> bool {
    ZERO_MOMENTUM.with(|z| z.get())
}

fn simulate(
    model: &Model,
    s: &Setup,
    cfg: &Configuration,
    y: &[f64],
    duration: f64,
    rate: f64,
    method: Method,
) -> (Memory, Outcome) {
    let mut mem = Memory::default();
    let stop = AtomicBool::new(false);
    let settings = RunSettings {
        duration,
        output_rate: rate,
        method,
        zero_initial_momentum: zero_momentum(),
    };
    let out = run(model, s, cfg, y, &settings, &mut mem, &stop, &mut |_| {}).unwrap();
    (mem, out)
}

/// The default contact set and the body lying flat (face up, turned -90° about Y, 1 mrad
/// short of it), O1 `height` m up, at rest.
fn lying_flat(m: &Model, height: f64) -> (Setup, Configuration) {
    let mut s = setup(m);
    s.contacts = default_spheres(m);
    let mut q = vec![0.0; m.layout().dof()];
    q[m.coordinate_index("root.z").unwrap()] = height;
    q[m.coordinate_index("pelvis.beta").unwrap()] = -std::f64::consts::FRAC_PI_2 + 1e-3;
    (s, Configuration::from_coordinates(m, &q).unwrap())
}

#[test]
fn drop_follows_free_fall_until_contact() {
    let m = male();
    let (s, cfg) = lying_flat(&m, 1.0);
    let (mem, out) = simulate(&m, &s, &cfg, &vec![0.0; 54], 0.6, 200.0, tight());
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    let z0 = mem.mass_center[0].z;
    let g = 9.80665;
    let mut checked = 0;
    for (i, t) in mem.t.iter().enumerate() {
        let touching = mem.contacts[i].iter().any(|c| c.depth > 0.0);
        if touching {
            break;
        }
        let expected = z0 - 0.5 * g * t * t;
        assert!(
            (mem.mass_center[i].z - expected).abs() < 1e-9,
            "t = {t}: {} vs {expected}",
            mem.mass_center[i].z
        );
        checked += 1;
    }
    assert!(checked > 50, "only {checked} samples before contact");
    // And it landed: some contact carried load later.
    assert!(mem.contacts.iter().flatten().any(|c| c.force.z > 100.0));
}

#[test]
fn self_rotation_keeps_zero_angular_momentum_and_turns() {
    // Zero gravity, at rest, both arms driven around cones (a loop in shape space): the body
    // turns while its angular momentum stays zero.
    let m = male();
    let mut s = setup(&m);
    s.gravity = Vector3::zeros();
    let cone = |sign: f64| -> [TimeFunction; 3] {
        [
            TimeFunction::Sinusoid {
                amplitude: sign * 0.8,
                frequency: 0.5,
                phase: 0.0,
                offset: sign * 0.9,
            },
            TimeFunction::Sinusoid {
                amplitude: 0.8,
                frequency: 0.5,
                phase: std::f64::consts::FRAC_PI_2,
                offset: -0.8,
            },
            TimeFunction::Constant(0.0),
        ]
    };
    s.drivers = vec![
        Driver {
            body: 4,
            functions: cone(1.0),
        },
        Driver {
            body: 9,
            functions: cone(-1.0),
        },
    ];
    let cfg0 = Configuration::reference(&m);
    ZERO_MOMENTUM.with(|z| z.set(true));
    let (mem, out) = simulate(&m, &s, &cfg0, &vec![0.0; 54], 4.0, 50.0, tight());
    ZERO_MOMENTUM.with(|z| z.set(false));
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    check_self_rotation(&m, &mem);
}

#[test]
fn builtin_self_rotation_keeps_zero_angular_momentum_with_its_integrator() {
    // The built-in scenario as it is written (its integrator and tolerances), under the same
    // check as above.
    let sc = load_scenario("self-rotation").unwrap();
    let mut mem = Memory::default();
    let stop = AtomicBool::new(false);
    let y0 = sc.initial.speeds.clone().unwrap_or(vec![0.0; 54]);
    let out = run(
        &sc.model,
        &sc.setup,
        &sc.initial.configuration,
        &y0,
        &sc.settings,
        &mut mem,
        &stop,
        &mut |_| {},
    )
    .unwrap();
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    assert!(sc.settings.zero_initial_momentum && sc.setup.gravity == Vector3::zeros());
    check_self_rotation(&sc.model, &mem);
}

/// Whole-body angular momentum about the mass centre stays within 1e-9 of its scale, and the
/// body turned.
fn check_self_rotation(m: &Model, mem: &Memory) {
    // Reference value: the largest sum over segments of the magnitudes of their contributions
    // to H (each segment's own spin plus its mass centre's moment of momentum about G).
    let h_max = mem
        .angular_momentum
        .iter()
        .map(|h| h.norm())
        .fold(0.0, f64::max);
    let mut reference: f64 = 0.0;
    let mut data = crate::kinematics::Data::new(m);
    for i in 0..mem.t.len() {
        let c = Configuration::from_coordinates(m, &mem.q[i]).unwrap();
        crate::kinematics::update_positions_unchecked(m, &c, &mut data);
        crate::kinematics::update_velocities_unchecked(m, &mem.y[i], &mut data);
        let g = mem.mass_center[i];
        let mut sum = 0.0;
        for (k, b) in m.bodies().iter().enumerate() {
            let s0 = data.S_0K[k];
            let h = s0 * b.I_Gk_K.matrix * s0.transpose() * data.w_0K_0[k]
                + (data.p_OGk_0[k] - g).cross(&data.v_OGk_0[k]) * b.mass;
            sum += h.norm();
        }
        reference = reference.max(sum);
    }
    assert!(
        reference > 0.5,
        "the arms moved (reference {reference} kg m^2/s)"
    );
    eprintln!("self-rotation: max |H| {h_max:e}, reference {reference} kg m^2/s");
    assert!(
        h_max <= 1e-9 * reference,
        "|H| reached {h_max:e} vs reference {reference}"
    );
    // The pelvis turned: the angle of S_01(end) relative to S_01(start).
    let q_end = mem.q.last().unwrap();
    let s_end = crate::rotation::bryant_matrix(q_end[3], q_end[4], q_end[5]);
    let angle = crate::dynamics::rotation_vector(&s_end).norm();
    assert!(angle > 0.05, "the trunk turned only {angle} rad");
}

/// A body with undamped nonlinear springs in every joint, in a random posture and with random
/// speeds, under gravity, with nothing else acting.
fn springy_free_body(m: &Model) -> (Setup, Configuration, Vec<f64>) {
    let mut s = setup(m);
    s.joints = (0..17)
        .map(|k| {
            (k > 0).then_some(JointProperties {
                stiffness: 40.0,
                stiffness_cubic: 10.0,
                ..Default::default()
            })
        })
        .collect();
    let q: Vec<f64> = (0..54)
        .map(|i| {
            if i < 3 {
                0.0
            } else {
                0.3 * ((i as f64) * 1.1).sin()
            }
        })
        .collect();
    let cfg = Configuration::from_coordinates(m, &q).unwrap();
    let y: Vec<f64> = (0..54).map(|i| 0.5 * ((i as f64) * 0.6).cos()).collect();
    (s, cfg, y)
}

#[test]
fn energy_is_conserved_without_damping_or_contact() {
    let m = male();
    let (s, cfg, y) = springy_free_body(&m);
    let (mem, out) = simulate(&m, &s, &cfg, &y, 10.0, 20.0, tight());
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    let e0 = mem.energy[0].total;
    let scale = mem
        .energy
        .iter()
        .map(|e| e.kinetic.abs() + e.elastic.abs())
        .fold(0.0, f64::max);
    let drift = mem
        .energy
        .iter()
        .map(|e| (e.total - e0).abs())
        .fold(0.0, f64::max)
        / scale;
    assert!(drift <= 1e-8, "relative energy drift {drift:e}");
}

#[test]
fn quiet_standing_carries_the_weight() {
    quiet_standing(Method::Dopri5(Tolerances {
        rtol: 1e-6,
        atol: 1e-8,
        max_step: 0.005,
        min_step: 1e-9,
    }));
}

#[test]
fn quiet_standing_carries_the_weight_semi_implicit() {
    quiet_standing(Method::SemiImplicitEuler { step: 1e-3 });
}

fn quiet_standing(method: Method) {
    // The female model: the male's printed leg lengths differ by 2 cm (Table 10.5, body 16
    // origin z -1.55 ft vs -1.53 ft; see `soma check`), and standing on two feet with stiff
    // joints he leans and topples sideways.
    let m = load_builtin("huston-female-50").unwrap();
    // Standing still needs the centre of pressure under the mass centre. In the reference
    // posture the mass centre is over the ankles, 5 cm in front of the heels; leaning 4.5
    // degrees forward at the ankles puts it over the middle of the feet. The joints are stiff
    // spring-dampers whose neutral posture is this one (the feet flat, the body leaning), and
    // the soles start pressed 8 mm into the ground (about the static depth).
    let lean = 4.5f64.to_radians();
    let mut q = vec![0.0; m.layout().dof()];
    q[m.coordinate_index("pelvis.beta").unwrap()] = lean;
    q[m.coordinate_index("right_ankle.beta").unwrap()] = -lean;
    q[m.coordinate_index("left_ankle.beta").unwrap()] = -lean;
    let mut s = setup(&m);
    s.contacts = default_spheres(&m);
    let ankle = crate::rotation::bryant_matrix(0.0, -lean, 0.0);
    s.joints = (0..17)
        .map(|k| {
            (k > 0).then_some(JointProperties {
                stiffness: 3000.0,
                damping: 60.0,
                neutral: if k == 13 || k == 16 {
                    ankle
                } else {
                    nalgebra::Matrix3::identity()
                },
                ..Default::default()
            })
        })
        .collect();
    let mut cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut data = crate::kinematics::Data::new(&m);
    crate::kinematics::update_positions_unchecked(&m, &cfg, &mut data);
    let z = ["right_heel", "left_heel", "right_toe", "left_toe"]
        .iter()
        .map(|n| {
            let l = m.landmark(n).unwrap();
            data.p_OOk_0[l.body - 1].z + (data.S_0K[l.body - 1] * l.p_OkP_K).z
        })
        .fold(f64::INFINITY, f64::min);
    cfg.p_OO1_0.z = -z - 0.008;
    let (mem, out) = simulate(&m, &s, &cfg, &vec![0.0; 54], 3.0, 100.0, method);
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    let w = m.total_mass() * 9.80665;
    let fz: f64 = mem.contacts.last().unwrap().iter().map(|c| c.force.z).sum();
    assert!(
        (fz - w).abs() <= 0.005 * w,
        "ground force {fz} N vs weight {w} N"
    );
    // Still standing: the mass centre has not dropped.
    assert!(mem.mass_center.last().unwrap().z > 0.9 * mem.mass_center[0].z);
}

#[test]
fn rk4_is_fourth_order_on_the_body() {
    // A swinging, springy body in gravity without contact: compare RK4 at h and h/2 with a
    // tight adaptive reference.
    let m = male();
    let mut s = setup(&m);
    s.joints = (0..17)
        .map(|k| {
            (k > 0).then_some(JointProperties {
                stiffness: 20.0,
                ..Default::default()
            })
        })
        .collect();
    let q: Vec<f64> = (0..54)
        .map(|i| {
            if i < 3 {
                0.0
            } else {
                0.2 * ((i as f64) * 0.9).cos()
            }
        })
        .collect();
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let y = vec![0.0; 54];
    let end = |method| {
        let (mem, _) = simulate(&m, &s, &cfg, &y, 0.5, 2.0, method);
        mem.q.last().unwrap().clone()
    };
    let reference = end(tight());
    let err = |h: f64| {
        let q = end(Method::Rk4 { step: h });
        q.iter()
            .zip(&reference)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(0.002), err(0.001));
    assert!(
        e1 / e2 >= 12.0,
        "halving the step reduced the error {}x ({e1:e} -> {e2:e})",
        e1 / e2
    );
}

#[test]
fn somersault_720_with_twist_passes_the_bryant_singularity() {
    // A free-floating body in zero gravity, somersaulting twice (720 degrees about Y in 1 s)
    // with a twist about its long axis. The pelvis's Bryant angles relative to R pass their
    // singularity (β = ±90°) every half turn; the simulation, on quaternions, does not notice:
    // it completes and conserves momentum and energy.
    let m = male();
    let mut s = setup(&m);
    s.gravity = Vector3::zeros();
    let mut y = vec![0.0; 54];
    y[4] = 4.0 * std::f64::consts::PI;
    y[5] = 3.0;
    let cfg = Configuration::reference(&m);
    let (mem, out) = simulate(&m, &s, &cfg, &y, 1.0, 200.0, tight());
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    let h0 = mem.angular_momentum[0].norm();
    for h in &mem.angular_momentum {
        assert!((h - mem.angular_momentum[0]).norm() < 1e-8 * h0);
    }
    let e0 = mem.energy[0].total;
    assert!(mem.energy.iter().all(|e| (e.total - e0).abs() < 1e-8 * e0));
    // The long axis turned over: the Z component of the pelvis's Z axis changed sign at least
    // three times (twice per full somersault, the start excluded).
    let zz: Vec<f64> = mem
        .q
        .iter()
        .map(|q| crate::rotation::bryant_matrix(q[3], q[4], q[5])[(2, 2)])
        .collect();
    let flips = zz
        .windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count();
    assert!(flips >= 3, "the body turned over {flips} times");
    // And the reported angles met the singularity on the way.
    let near = mem
        .q
        .iter()
        .filter(|q| q[4].abs() > 80f64.to_radians())
        .count();
    assert!(near > 0, "β of the pelvis never came near ±90°");
}

/// Joint spring-dampers on every joint, gravity, no contact: a smooth motion from a bent
/// posture, for the order of the fixed-step methods.
fn damped_swing(m: &Model) -> (Setup, Configuration) {
    let mut s = setup(m);
    s.joints = (0..17)
        .map(|k| {
            (k > 0).then_some(JointProperties {
                stiffness: 40.0,
                damping: 0.5,
                ..Default::default()
            })
        })
        .collect();
    let q: Vec<f64> = (0..54)
        .map(|i| {
            if i < 3 {
                0.0
            } else {
                0.4 * ((i as f64) * 0.9).sin()
            }
        })
        .collect();
    (s, Configuration::from_coordinates(m, &q).unwrap())
}

#[test]
fn semi_implicit_euler_is_first_order() {
    // Against a tight Dormand-Prince solution: halving the step halves the error.
    let m = male();
    let (s, cfg) = damped_swing(&m);
    let (reference, _) = simulate(&m, &s, &cfg, &vec![0.0; 54], 0.2, 10.0, tight());
    let end = reference.q.last().unwrap().clone();
    let error = |h: f64| {
        let (mem, out) = simulate(
            &m,
            &s,
            &cfg,
            &vec![0.0; 54],
            0.2,
            10.0,
            Method::SemiImplicitEuler { step: h },
        );
        assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
        let q = mem.q.last().unwrap();
        q.iter()
            .zip(&end)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
    };
    let (e1, e2, e3) = (error(2e-3), error(1e-3), error(5e-4));
    for (a, b) in [(e1, e2), (e2, e3)] {
        let ratio = a / b;
        assert!(
            (1.6..2.5).contains(&ratio),
            "errors {e1:e}, {e2:e}, {e3:e}: ratio {ratio}"
        );
    }
}

#[test]
fn semi_implicit_euler_damps_and_matches_dopri5_before_impact() {
    // The built-in fall: passive joints with damping and limits, ground contact. Before the
    // body reaches the ground (the first 0.4 s, standing and tipping on its feet) the
    // semi-implicit Euler at 1 ms follows Dormand-Prince; after it, the body lies at rest
    // with the same mass-centre height, and the run took 1 evaluation per millisecond.
    let sc = load_scenario("fall").unwrap();
    let y0 = vec![0.0; 54];
    let run_with = |method: Method, duration: f64| {
        simulate(
            &sc.model,
            &sc.setup,
            &sc.initial.configuration,
            &y0,
            duration,
            100.0,
            method,
        )
    };
    let dp5 = Method::Dopri5(Tolerances {
        rtol: 1e-6,
        atol: 1e-8,
        max_step: 0.005,
        min_step: 1e-10,
    });
    let (a, _) = run_with(dp5, 0.4);
    let (b, out) = run_with(Method::SemiImplicitEuler { step: 1e-3 }, 3.0);
    assert_eq!(
        out,
        Outcome::Completed {
            evaluations: 3000,
            steps: 3000
        }
    );
    for i in 0..a.t.len() {
        let d = (a.mass_center[i] - b.mass_center[i]).norm();
        assert!(d < 2e-3, "t = {}: mass centres {d} m apart", a.t[i]);
    }
    // At the end: lying on the ground, nearly at rest.
    let g_end = b.mass_center.last().unwrap();
    assert!(g_end.z < 0.2, "mass centre at {} m", g_end.z);
    let ke = b.energy.last().unwrap().kinetic;
    assert!(ke < 5.0, "still moving: {ke} J");
    // No energy from the integrator: the total never rises above its start by more than
    // Dormand-Prince's own excursion in the first settling on the feet (0.20 J of 841 J; the
    // total has no term for the contacts' elastic energy), here bounded by 0.5 J.
    let e0 = b.energy[0].total;
    let rise = b.energy.iter().map(|e| e.total - e0).fold(0.0, f64::max);
    let rise_dp5 = a.energy.iter().map(|e| e.total - e0).fold(0.0, f64::max);
    assert!(
        rise <= 0.5 && rise_dp5 <= 0.5,
        "rise {rise} J (dopri5 {rise_dp5} J)"
    );
}

/// Far from O the dynamics keep their digits: the springy body of the energy test, falling
/// freely for 6 s (176 m below O at the end), needs the steps it needs in zero gravity, where
/// it stays near O; the motion relative to the mass centre is the same (Galilean invariance).
/// With the spatial quantities taken about O, the rotational inertias of the hands about O grew
/// to 1e4 times their own and the step control, at rtol 1e-11, saw their rounding as error: the
/// steps collapsed after 5 s (1,525,944 steps against 7,337).
#[test]
fn free_fall_far_from_the_origin_steps_like_zero_gravity() {
    let m = male();
    let (mut s, cfg, y) = springy_free_body(&m);
    let method = Method::Dop853(Tolerances {
        rtol: 1e-11,
        atol: 1e-12,
        max_step: 0.01,
        min_step: 1e-10,
    });
    let mut steps = [0usize; 2];
    for (k, g) in [0.0, 9.81].into_iter().enumerate() {
        s.gravity = Vector3::new(0.0, 0.0, -g);
        let (mem, out) = simulate(&m, &s, &cfg, &y, 6.0, 20.0, method);
        let Outcome::Completed { steps: n, .. } = out else {
            panic!("g = {g}: {out:?}");
        };
        steps[k] = n;
        let drop = mem.mass_center[0].z - mem.mass_center.last().unwrap().z;
        if g > 0.0 {
            assert!(drop > 170.0, "fell only {drop} m");
        }
    }
    assert!(
        steps[1] as f64 <= 1.1 * steps[0] as f64,
        "{} steps in free fall against {} in zero gravity",
        steps[1],
        steps[0]
    );
}

/// A recorder that asks for ẏ gets it at every sample, with the same moments and contacts as
/// one that does not (which, with nothing driven, gets an empty ẏ and skips the dynamics).
#[test]
fn samples_carry_rates_only_when_asked() {
    struct WithYdot(Memory, Vec<Vec<f64>>);
    impl Recorder for WithYdot {
        type Error = std::convert::Infallible;
        fn record(&mut self, s: &Sample) -> Result<(), Self::Error> {
            self.1.push(s.ydot.to_vec());
            self.0.record(s)
        }
    }
    struct Lengths(Memory, Vec<usize>);
    impl Recorder for Lengths {
        type Error = std::convert::Infallible;
        fn record(&mut self, s: &Sample) -> Result<(), Self::Error> {
            self.1.push(s.ydot.len());
            self.0.record(s)
        }
        fn needs_rates(&self) -> bool {
            false
        }
    }
    let m = male();
    let (s, cfg) = lying_flat(&m, 0.2);
    let settings = RunSettings {
        duration: 0.1,
        output_rate: 100.0,
        method: Method::SemiImplicitEuler { step: 1e-3 },
        zero_initial_momentum: false,
    };
    let stop = AtomicBool::new(false);
    let y = vec![0.0; 54];
    let mut with = WithYdot(Memory::default(), vec![]);
    run(&m, &s, &cfg, &y, &settings, &mut with, &stop, &mut |_| {}).unwrap();
    let mut without = Lengths(Memory::default(), vec![]);
    run(
        &m,
        &s,
        &cfg,
        &y,
        &settings,
        &mut without,
        &stop,
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(with.1.len(), 11);
    assert!(with
        .1
        .iter()
        .all(|a| a.len() == 54 && a.iter().all(|x| x.is_finite())));
    // Falling at first: ẏ carries gravity.
    assert!((with.1[0][2] + 9.80665).abs() < 1e-9, "{}", with.1[0][2]);
    assert!(without.1.iter().all(|&l| l == 0));
    assert_eq!(with.0.joint_moments, without.0.joint_moments);
    assert_eq!(with.0.contacts, without.0.contacts);
    assert_eq!(with.0.energy, without.0.energy);
    assert!(with.0.contacts.iter().flatten().any(|c| c.depth > 0.0));
}

/// The step control of the adaptive semi-implicit Euler at (rtol = atol = `tol`).
fn adaptive(tol: f64, max_step: f64) -> Method {
    Method::SemiImplicitEulerAdaptive(Tolerances {
        rtol: tol,
        atol: tol,
        max_step,
        min_step: 1e-5,
    })
}

#[test]
fn quiet_standing_carries_the_weight_semi_implicit_adaptive() {
    quiet_standing(adaptive(3e-2, 2e-3));
}

#[test]
fn adaptive_semi_implicit_euler_converges_as_the_tolerance_tightens() {
    // The built-in fall through its landing (1.3 s), against semi-implicit Euler at a fixed
    // 0.125 ms: tightening the tolerance and max_step together takes more steps and comes
    // closer, and every step is one evaluation. (The estimate is of the speeds' local error,
    // which the impacts make; in the smooth phases the steps sit at max_step, whose
    // first-order error in the positions the tolerance does not see.)
    let sc = load_scenario("fall").unwrap();
    let y0 = vec![0.0; 54];
    let run_with = |method: Method| {
        simulate(
            &sc.model,
            &sc.setup,
            &sc.initial.configuration,
            &y0,
            1.3,
            100.0,
            method,
        )
    };
    let (reference, _) = run_with(Method::SemiImplicitEuler { step: 1.25e-4 });
    let error = |mem: &Memory| {
        (0..reference.t.len())
            .map(|i| (mem.mass_center[i] - reference.mass_center[i]).norm())
            .fold(0.0, f64::max)
    };
    let mut last = (f64::INFINITY, 0usize);
    for (tol, max_step) in [(1e-1, 2e-3), (1e-2, 1e-3), (1e-3, 5e-4)] {
        let (mem, out) = run_with(adaptive(tol, max_step));
        let Outcome::Completed { evaluations, steps } = out else {
            panic!("{out:?}")
        };
        assert_eq!(evaluations, steps);
        let e = error(&mem);
        assert!(
            e < last.0 && steps > last.1,
            "tolerance {tol}: {steps} steps, mass centre {e} m from the reference (before: {last:?})"
        );
        last = (e, steps);
    }
    // Measured: 17.1, 14.4 and 5.1 mm in 727, 1629 and 4032 steps; fixed steps of 2, 1 and
    // 0.5 ms give 16.2, 13.1 and 4.0 mm (the landing at 0.9 s makes the mass centre's path
    // sensitive: these are mostly its last 0.4 s).
    assert!(last.0 < 6e-3, "{last:?}");
}

#[test]
fn adaptive_semi_implicit_euler_keeps_its_step_bounds_and_output_times() {
    // A free fall in zero gravity changes no acceleration: every step grows to max_step.
    // The outputs still fall on the output times, and a short max_step takes as many steps
    // as a fixed step of its length.
    let m = male();
    let mut s = setup(&m);
    s.gravity = Vector3::zeros();
    let cfg = Configuration::reference(&m);
    let (mem, out) = simulate(
        &m,
        &s,
        &cfg,
        &vec![0.0; 54],
        0.5,
        100.0,
        adaptive(1e-2, 2e-3),
    );
    // 1 ms, then 2 ms steps: 5 per output interval after the first.
    let Outcome::Completed { steps, .. } = out else {
        panic!("{out:?}")
    };
    assert_eq!(steps, 6 + 49 * 5, "{steps}");
    for (i, t) in mem.t.iter().enumerate() {
        assert!((t - i as f64 * 0.01).abs() < 1e-12, "sample {i} at {t}");
    }
}

fn dop853(rtol: f64) -> Method {
    Method::Dop853(Tolerances {
        rtol,
        atol: rtol * 1e-1,
        max_step: 0.01,
        min_step: 1e-12,
    })
}

/// The energy stored at a sample: kinetic, potential, springs, contacts and limits, J.
fn stored(e: &EnergySample) -> f64 {
    e.total + e.contact + e.limit
}

#[test]
fn limit_bounces_conserve_energy_at_nonzero_beta_for_every_sequence() {
    // Issue 14: no gravity, no damping; the left wrist at β = 40° moving at (6, 0, 4) rad/s
    // bounces off an α limit of ±30° (stiffness 300, damping 0). With M = Σ Q_i w_i the
    // kinetic energy between bounces went 0.05710 → 0.02324 → 0.05717 J; with Wᵀ M = Q it
    // stays, for every sequence of the angles.
    use crate::dynamics::AngleLimits;
    use crate::rotation::Sequence;
    let m = male();
    let body = m.find_joint("left_wrist").unwrap().number;
    let wrist = m.layout().joint(body).start;
    let mut q = vec![0.0; m.layout().dof()];
    q[wrist + 1] = 40f64.to_radians();
    let cfg = Configuration::from_coordinates(&m, &q).unwrap();
    let mut y = vec![0.0; m.layout().dof()];
    y[wrist] = 6.0;
    y[wrist + 2] = 4.0;
    // The six Tait-Bryan sequences.
    for sequence in Sequence::ALL[..6].iter().copied() {
        let mut s = setup(&m);
        s.gravity = Vector3::zeros();
        s.joints[body - 1] = Some(JointProperties {
            limits: Some(AngleLimits {
                lower: [-30f64.to_radians(), -3.0, -3.0],
                upper: [30f64.to_radians(), 3.0, 3.0],
                stiffness: 300.0,
                damping: 0.0,
                sequence,
            }),
            ..Default::default()
        });
        let (mem, out) = simulate(&m, &s, &cfg, &y, 1.5, 400.0, dop853(1e-11));
        assert!(
            matches!(out, Outcome::Completed { .. }),
            "{sequence:?}: {out:?}"
        );
        let e0 = stored(&mem.energy[0]);
        let mut bounces = 0;
        let mut worst: f64 = 0.0;
        for w in mem.energy.windows(2) {
            if w[0].limit == 0.0 && w[1].limit > 0.0 {
                bounces += 1;
            }
            worst = worst.max((stored(&w[1]) - e0).abs() / e0);
            assert_eq!(w[1].dissipated, 0.0, "{sequence:?}: nothing dissipates");
        }
        assert!(bounces >= 3, "{sequence:?}: {bounces} bounces");
        // The old law changed it by 60 %; what remains is dop853's error where a limit
        // engages (the force's derivative jumps there).
        assert!(
            worst <= 1e-6,
            "{sequence:?}: energy changed by {worst:e} of {e0} J"
        );
    }
}

#[test]
fn free_flight_conserves_energy_and_angular_momentum_to_1e_10() {
    // No gravity, no contact, no joint properties, every joint moving: over 2 s at dop853
    // rtol 1e-12, the energy and the angular momentum about the mass centre stay within 1e-10
    // of their initial values (relative).
    let m = male();
    let (mut s, cfg, _) = springy_free_body(&m);
    s.gravity = Vector3::zeros();
    s.joints = vec![None; m.len()];
    let y: Vec<f64> = (0..54)
        .map(|i| 0.5 + 0.4 * ((i as f64) * 0.6).cos())
        .collect();
    assert!(y.iter().all(|v| v.abs() > 0.05));
    let (mem, out) = simulate(&m, &s, &cfg, &y, 2.0, 50.0, dop853(1e-12));
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    let e0 = mem.energy[0].total;
    let h0 = mem.angular_momentum[0];
    assert!(e0 > 1.0 && h0.norm() > 1.0, "{e0} {h0}");
    for (e, h) in mem.energy.iter().zip(&mem.angular_momentum) {
        let de = (e.total - e0).abs() / e0;
        let dh = (h - h0).norm() / h0.norm();
        assert!(
            de <= 1e-10 && dh <= 1e-10,
            "energy {de:e}, angular momentum {dh:e}"
        );
        assert!(e.balance.abs() <= 1e-10, "balance {:e}", e.balance);
    }
}

#[test]
fn fall_starts_with_no_sphere_deeper_than_1_mm() {
    // Issue 14: `fall` started with the toes 12 mm (right) and 18 mm (left) into the ground,
    // 744 N and 4.7 J already stored.
    let (mem, _) = run_fall(None, Some(0.01));
    for c in &mem.contacts[0] {
        assert!(c.depth <= 1e-3, "{} is {} m deep", c.name, c.depth);
    }
    // The soles are on the ground: the heels and toes within 1 mm above it.
    for c in mem.contacts[0]
        .iter()
        .filter(|c| c.name.contains("heel") || c.name.contains("toe"))
    {
        assert!(c.point.z <= 1e-3, "{} is {} m above", c.name, c.point.z);
    }
    assert!(
        mem.energy[0].contact <= 1e-3,
        "{} J stored",
        mem.energy[0].contact
    );
}

/// The built-in `fall`, with another method or duration.
fn run_fall(method: Option<Method>, duration: Option<f64>) -> (Memory, Outcome) {
    let (sc, y0) = crate::test_util::builtin_scenario("fall");
    let settings = RunSettings {
        method: method.unwrap_or(sc.settings.method),
        duration: duration.unwrap_or(sc.settings.duration),
        ..sc.settings
    };
    let mut mem = Memory::default();
    let stop = AtomicBool::new(false);
    let cfg = &sc.initial.configuration;
    let out = run(
        &sc.model,
        &sc.setup,
        cfg,
        &y0,
        &settings,
        &mut mem,
        &stop,
        &mut |_| {},
    );
    (mem, out.unwrap())
}

/// The energies of the built-in `fall` run with `method` (its own when None): the largest
/// |balance_rel|, after checking that the run completes and the dissipated work is ≥ 0 and
/// never decreases.
fn fall_balance(method: Option<Method>) -> f64 {
    let (mem, out) = run_fall(method, None);
    assert!(matches!(out, Outcome::Completed { .. }), "{out:?}");
    assert_eq!(mem.t.last().copied(), Some(3.0));
    assert!(mem.energy[0].dissipated == 0.0);
    for w in mem.energy.windows(2) {
        assert!(w[1].dissipated >= w[0].dissipated, "{:?}", w);
    }
    // Most of the energy goes: the body lands and lies still.
    let last = mem.energy.last().unwrap();
    assert!(last.dissipated > 0.5 * stored(&mem.energy[0]), "{last:?}");
    mem.energy
        .iter()
        .map(|e| e.balance.abs())
        .fold(0.0, f64::max)
}

#[test]
fn energy_csv_balances_the_default_fall_to_1e_2() {
    let worst = fall_balance(None);
    assert!(worst <= 1e-2, "|balance_rel| reached {worst:e}");
}

#[test]
fn limit_damping_without_a_jump_lets_fall_run_at_rtol_1e_9() {
    // Issue 14: with dopri5 at rtol 1e-9, atol 1e-11 (max_step 1 ms), `fall` stopped at
    // t = 0.688 s ("step below the minimum") where the right ankle's β limit engaged and its
    // damping force -c θ̇ jumped. With the damping grown in over the penetration it completes,
    // and its energy balances to 1e-5.
    let worst = fall_balance(Some(Method::Dopri5(Tolerances {
        rtol: 1e-9,
        atol: 1e-11,
        max_step: 1e-3,
        min_step: 1e-10,
    })));
    assert!(worst <= 1e-5, "|balance_rel| reached {worst:e}");
}
