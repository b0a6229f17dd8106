use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

const CONVENTIONS: [Convention; 2] = [Convention::BodyFixed, Convention::SpaceFixed];

/// An angle difference wrapped to (-π, π].
fn wrapped(difference: f64) -> f64 {
    let w = difference.rem_euclid(2.0 * PI);
    if w > PI {
        w - 2.0 * PI
    } else {
        w
    }
}

fn max_abs_difference(a: &Matrix3<f64>, b: &Matrix3<f64>) -> f64 {
    (a - b).abs().max()
}

/// The middle angle for a sequence from a number u in [0, 1], kept `margin` rad away from
/// the singularity.
fn middle_angle(sequence: Sequence, u: f64, margin: f64) -> f64 {
    if sequence.is_tait_bryan() {
        (2.0 * u - 1.0) * (FRAC_PI_2 - margin)
    } else {
        margin + u * (PI - 2.0 * margin)
    }
}

/// The axial vector w of a (nearly) skew matrix, skew(w) = [[0,-w3,w2],[w3,0,-w1],[-w2,w1,0]].
fn axial(m: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    )
}

fn unit_quaternion() -> impl Strategy<Value = UnitQuaternion<f64>> {
    (-1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64, -1.0..1.0f64)
        .prop_filter("not too short to normalise", |(w, x, y, z)| {
            w * w + x * x + y * y + z * z > 0.01
        })
        .prop_map(|(w, x, y, z)| {
            UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z))
        })
}

// (a) Bryant matrix: by hand, from Huston (11.33), and as XYZ body-fixed.
#[test]
fn bryant_matrix_is_rx_ry_rz() {
    let (a, b, c): (f64, f64, f64) = (0.3, -0.7, 1.9);
    let (sa, ca) = (a.sin(), a.cos());
    let (sb, cb) = (b.sin(), b.cos());
    let (sc, cc) = (c.sin(), c.cos());
    let rx = Matrix3::new(1.0, 0.0, 0.0, 0.0, ca, -sa, 0.0, sa, ca);
    let ry = Matrix3::new(cb, 0.0, sb, 0.0, 1.0, 0.0, -sb, 0.0, cb);
    let rz = Matrix3::new(cc, -sc, 0.0, sc, cc, 0.0, 0.0, 0.0, 1.0);
    let s = bryant_matrix(a, b, c);
    assert_relative_eq!(s, rx * ry * rz, epsilon = 1e-15);
    assert_relative_eq!(
        s,
        matrix_from_angles(Sequence::XYZ, Convention::BodyFixed, [a, b, c]),
        epsilon = 1e-15
    );
    // Huston (11.33), entry by entry.
    let huston = Matrix3::new(
        cb * cc,
        -cb * sc,
        sb,
        ca * sc + sa * sb * cc,
        ca * cc - sa * sb * sc,
        -sa * cb,
        sa * sc - ca * sb * cc,
        sa * cc + ca * sb * sc,
        ca * cb,
    );
    assert_relative_eq!(s, huston, epsilon = 1e-15);
    let angles = bryant_angles(&s).unwrap();
    assert_relative_eq!(angles[0], a, epsilon = 1e-14);
    assert_relative_eq!(angles[1], b, epsilon = 1e-14);
    assert_relative_eq!(angles[2], c, epsilon = 1e-14);
}

#[test]
fn space_fixed_xyz_matches_nalgebra_roll_pitch_yaw() {
    let (roll, pitch, yaw) = (0.4, -0.2, 2.5);
    let peer = Rotation3::from_euler_angles(roll, pitch, yaw);
    let ours = matrix_from_angles(Sequence::XYZ, Convention::SpaceFixed, [roll, pitch, yaw]);
    assert_relative_eq!(ours, *peer.matrix(), epsilon = 1e-15);
    let [r, p, y] = angles_from_matrix(Sequence::XYZ, Convention::SpaceFixed, &ours).unwrap();
    let (pr, pp, py) = peer.euler_angles();
    assert_relative_eq!(r, pr, epsilon = 1e-14);
    assert_relative_eq!(p, pp, epsilon = 1e-14);
    assert_relative_eq!(y, py, epsilon = 1e-14);
}

#[test]
fn elementary_quaternions_match_elementary_matrices() {
    for axis in [Axis::X, Axis::Y, Axis::Z] {
        for angle in [-2.0, 0.0, 0.5, 3.0] {
            let q = axis.rotation_quaternion(angle);
            assert_relative_eq!(
                *q.to_rotation_matrix().matrix(),
                axis.rotation_matrix(angle),
                epsilon = 1e-15
            );
            assert_relative_eq!(
                axis.rotation_matrix(angle) * axis.unit_vector(),
                axis.unit_vector(),
                epsilon = 1e-15
            );
        }
    }
}

#[test]
fn sequences_display_parse_and_classify() {
    assert_eq!(Sequence::ALL.len(), 12);
    for sequence in Sequence::ALL {
        let text = sequence.to_string();
        assert_eq!(text.parse::<Sequence>().unwrap(), sequence);
        assert_eq!(text.to_lowercase().parse::<Sequence>().unwrap(), sequence);
        assert_eq!(sequence.reversed().reversed(), sequence);
        assert_ne!(sequence.is_proper_euler(), sequence.is_tait_bryan());
    }
    assert_eq!("xyz".parse::<Sequence>().unwrap(), Sequence::XYZ);
    assert_eq!(" zXz ".parse::<Sequence>().unwrap(), Sequence::ZXZ);
    assert_eq!(Sequence::XYZ.reversed(), Sequence::ZYX);
    assert_eq!(Sequence::ZXZ.reversed(), Sequence::ZXZ);
    assert_eq!(
        Sequence::ALL.iter().filter(|s| s.is_tait_bryan()).count(),
        6
    );
    for bad in ["", "xy", "xyzx", "xxy", "abc", "XYY", "ΧYZ"] {
        let err = bad.parse::<Sequence>().unwrap_err();
        assert!(
            matches!(err, RotationError::UnknownSequence { .. }),
            "{bad}"
        );
        assert!(err.to_string().contains("XYZ"));
    }
    assert_eq!(
        "Body-Fixed".parse::<Convention>().unwrap(),
        Convention::BodyFixed
    );
    assert_eq!(
        "extrinsic".parse::<Convention>().unwrap(),
        Convention::SpaceFixed
    );
    assert_eq!(
        "space_fixed".parse::<Convention>().unwrap(),
        Convention::SpaceFixed
    );
    assert!("sideways".parse::<Convention>().is_err());
    for convention in CONVENTIONS {
        assert_eq!(
            convention.to_string().parse::<Convention>().unwrap(),
            convention
        );
    }
}

#[test]
fn non_rotations_are_rejected() {
    let good = bryant_matrix(0.1, 0.2, 0.3);
    let mut with_nan = good;
    with_nan[(1, 2)] = f64::NAN;
    let mut with_inf = good;
    with_inf[(0, 0)] = f64::INFINITY;
    let mut nudged = good;
    nudged[(2, 1)] += 1e-6;
    let reflection = good * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
    let cases = [
        with_nan,
        with_inf,
        nudged,
        2.0 * good,
        Matrix3::zeros(),
        -Matrix3::identity(),
        reflection,
    ];
    for m in cases {
        for sequence in Sequence::ALL {
            for convention in CONVENTIONS {
                let err = angles_from_matrix(sequence, convention, &m).unwrap_err();
                assert!(matches!(err, RotationError::NotARotation { .. }), "{m}");
                assert!(
                    angles_from_matrix_lenient(sequence, convention, &m).is_err(),
                    "{m}"
                );
            }
        }
        assert!(quaternion_from_matrix(&m).is_err());
    }
    let message = angles_from_matrix(Sequence::XYZ, Convention::BodyFixed, &reflection)
        .unwrap_err()
        .to_string();
    assert!(message.contains("determinant"), "{message}");
    // A tiny round-off defect is accepted.
    let mut almost = good;
    almost[(0, 1)] += 1e-12;
    assert!(check_rotation_matrix(&almost).is_ok());
}

#[test]
fn invalid_tolerances_are_rejected() {
    let m = Matrix3::identity();
    for tolerance in [-1e-9, f64::NAN, f64::INFINITY] {
        let err =
            angles_from_matrix_with_tolerance(Sequence::XYZ, Convention::BodyFixed, &m, tolerance)
                .unwrap_err();
        assert!(matches!(err, RotationError::InvalidTolerance { .. }));
    }
}

// (d) at the singularity: strict reports, lenient reproduces.
#[test]
fn gimbal_lock_is_reported_and_lenient_reproduces_matrix() {
    for sequence in Sequence::ALL {
        let singular_middles: &[f64] = if sequence.is_tait_bryan() {
            &[FRAC_PI_2, -FRAC_PI_2]
        } else {
            &[0.0, PI]
        };
        for convention in CONVENTIONS {
            for &middle in singular_middles {
                for (t1, t3) in [(0.0, 0.0), (0.7, -1.3), (-2.9, 2.2), (3.0, 3.1)] {
                    let m = matrix_from_angles(sequence, convention, [t1, middle, t3]);
                    let err = angles_from_matrix(sequence, convention, &m).unwrap_err();
                    match &err {
                        RotationError::Singular {
                            sequence: s,
                            convention: c,
                            middle_angle,
                            margin,
                            tolerance,
                        } => {
                            assert_eq!(*s, sequence);
                            assert_eq!(*c, convention);
                            assert!(wrapped(middle_angle - middle).abs() < 1e-7);
                            assert!(*margin < *tolerance);
                        }
                        other => panic!("{sequence} {convention}: {other:?}"),
                    }
                    assert!(err.to_string().contains("gimbal lock"));
                    assert!(err.to_string().contains("angles_from_matrix_lenient"));

                    let (angles, record) =
                        angles_from_matrix_lenient(sequence, convention, &m).unwrap();
                    let record = record.expect("singularity flagged");
                    assert_eq!(record.sequence, sequence);
                    assert_eq!(record.convention, convention);
                    assert_eq!(angles[0], 0.0);
                    assert_relative_eq!(record.middle_angle, angles[1]);
                    let back = matrix_from_angles(sequence, convention, angles);
                    assert!(
                        max_abs_difference(&back, &m) < 1e-12,
                        "{sequence} {convention} {angles:?}"
                    );
                    // Quaternion input reports the same way.
                    let q = quaternion_from_angles(sequence, convention, [t1, middle, t3]);
                    assert!(matches!(
                        angles_from_quaternion(sequence, convention, &q),
                        Err(RotationError::Singular { .. })
                    ));
                }
            }
        }
    }
}

#[test]
fn tolerance_band_near_singularity() {
    // cos β = 1e-6: singular with tolerance 1e-5, regular with the default.
    let beta = FRAC_PI_2 - 1e-6;
    let m = bryant_matrix(0.4, beta, -0.8);
    assert!(matches!(
        angles_from_matrix_with_tolerance(Sequence::XYZ, Convention::BodyFixed, &m, 1e-5),
        Err(RotationError::Singular { .. })
    ));
    let angles = bryant_angles(&m).unwrap();
    let back = bryant_matrix(angles[0], angles[1], angles[2]);
    assert!(max_abs_difference(&back, &m) < 1e-12);
    // Inside the band the lenient result reproduces the matrix to about the band width.
    let (angles, record) =
        angles_from_matrix_lenient_with_tolerance(Sequence::XYZ, Convention::BodyFixed, &m, 1e-5)
            .unwrap();
    assert!(record.is_some());
    let back = bryant_matrix(angles[0], angles[1], angles[2]);
    assert!(max_abs_difference(&back, &m) < 1e-5);
    // Away from the singularity the lenient result carries no record.
    let (_, record) = angles_from_matrix_lenient(Sequence::XYZ, Convention::BodyFixed, &m).unwrap();
    assert!(record.is_none());
}

#[test]
fn some_tait_bryan_angles_are_those_of_the_full_decomposition() {
    // Each needed angle equals the full decomposition's, bit for bit, the others are 0,
    // the margin is the same: on random rotations, at the singularity (cos θ2 = 0 and
    // 1e-12, where the first angle is set to 0) and near it.
    let sequences = Sequence::ALL.iter().filter(|s| s.is_tait_bryan());
    for (n, &sequence) in sequences.enumerate() {
        let [a1, a2, a3] = sequence.axes();
        let mut u = 0.37 + n as f64;
        let mut matrices = Vec::new();
        for trial in 0..200 {
            u = (u * 7.31).fract();
            let t2 = match trial % 4 {
                0 => FRAC_PI_2,
                1 => -FRAC_PI_2 + 1e-12,
                _ => middle_angle(sequence, u, 0.0),
            };
            matrices.push(
                a1.rotation_matrix(6.0 * u - 3.0)
                    * a2.rotation_matrix(t2)
                    * a3.rotation_matrix(3.0 - 5.0 * u),
            );
        }
        let mut singular = 0;
        for m in &matrices {
            let (full, margin) = body_fixed_angles_unchecked(sequence, m);
            singular += usize::from(margin < SINGULARITY_TOLERANCE);
            for bits in 0..8 {
                let need = [bits & 1 != 0, bits & 2 != 0, bits & 4 != 0];
                let (some, margin_some) = tait_bryan_angles_unchecked(sequence, m, need);
                assert_eq!(margin_some.to_bits(), margin.to_bits());
                for a in 0..3 {
                    let expected = if need[a] { full[a] } else { 0.0 };
                    assert_eq!(some[a].to_bits(), expected.to_bits(), "{sequence} {need:?}");
                }
            }
        }
        assert!(singular >= 50, "{sequence}: {singular}");
    }
}

// (g) the inverse rate map at cos β = 0.
#[test]
fn inverse_rate_map_errors_at_gimbal_lock() {
    let w = Vector3::new(0.1, 0.2, 0.3);
    for beta in [FRAC_PI_2, -FRAC_PI_2, 3.0 * FRAC_PI_2] {
        let err = angular_velocity_to_bryant_rates(0.3, beta, &w).unwrap_err();
        assert!(matches!(err, RotationError::Singular { .. }), "{err:?}");
    }
    assert!(matches!(
        angular_velocity_to_bryant_rates(f64::NAN, 0.0, &w),
        Err(RotationError::NonFinite { what: "alpha", .. })
    ));
    assert!(matches!(
        angular_velocity_to_bryant_rates(0.0, 0.0, &Vector3::new(0.0, f64::INFINITY, 0.0)),
        Err(RotationError::NonFinite { .. })
    ));
    // det W = cos β.
    assert_relative_eq!(
        bryant_rate_matrix(0.7, 0.4).determinant(),
        0.4f64.cos(),
        epsilon = 1e-15
    );
}

proptest! {
    // (b) body-fixed abc = space-fixed cba with reversed angles.
    #[test]
    fn body_fixed_is_reversed_space_fixed(
        a in -PI..PI, b in -PI..PI, c in -PI..PI
    ) {
        for sequence in Sequence::ALL {
            let body = matrix_from_angles(sequence, Convention::BodyFixed, [a, b, c]);
            let space = matrix_from_angles(sequence.reversed(), Convention::SpaceFixed, [c, b, a]);
            prop_assert!(max_abs_difference(&body, &space) < 1e-15);
        }
    }

    // (c) angles → matrix → angles for all 24 pairs.
    #[test]
    fn angles_round_trip(
        t1 in -PI..PI, u in 0.0..1.0f64, t3 in -PI..PI
    ) {
        for sequence in Sequence::ALL {
            let t2 = middle_angle(sequence, u, 0.05);
            for convention in CONVENTIONS {
                let m = matrix_from_angles(sequence, convention, [t1, t2, t3]);
                let found = angles_from_matrix(sequence, convention, &m).unwrap();
                for (x, y) in found.iter().zip([t1, t2, t3]) {
                    prop_assert!(
                        wrapped(x - y).abs() < 1e-12,
                        "{} {}: {:?} vs {:?}", sequence, convention, found, [t1, t2, t3]
                    );
                }
                // Ranges as documented.
                prop_assert!(found[0].abs() <= PI && found[2].abs() <= PI);
                if sequence.is_tait_bryan() {
                    prop_assert!(found[1].abs() <= FRAC_PI_2);
                } else {
                    prop_assert!((0.0..=PI).contains(&found[1]));
                }
            }
        }
    }

    // (c) matrix → angles → matrix on random rotations, all 24 pairs.
    #[test]
    fn matrix_round_trip(q in unit_quaternion()) {
        let m = *q.to_rotation_matrix().matrix();
        for sequence in Sequence::ALL {
            for convention in CONVENTIONS {
                match angles_from_matrix(sequence, convention, &m) {
                    Ok(angles) => {
                        let back = matrix_from_angles(sequence, convention, angles);
                        prop_assert!(max_abs_difference(&back, &m) < 1e-12);
                    }
                    Err(RotationError::Singular { .. }) => {
                        // Measure zero for random input; the lenient path must still work.
                        let (angles, record) =
                            angles_from_matrix_lenient(sequence, convention, &m).unwrap();
                        prop_assert!(record.is_some());
                        let back = matrix_from_angles(sequence, convention, angles);
                        prop_assert!(max_abs_difference(&back, &m) < 1e-8);
                    }
                    Err(other) => prop_assert!(false, "{}", other),
                }
            }
        }
    }

    // (d) lenient decomposition at exact singularities with random outer angles.
    #[test]
    fn lenient_at_singularity(t1 in -PI..PI, t3 in -PI..PI, pick in 0usize..2) {
        for sequence in Sequence::ALL {
            let middle = match (sequence.is_tait_bryan(), pick) {
                (true, 0) => FRAC_PI_2,
                (true, _) => -FRAC_PI_2,
                (false, 0) => 0.0,
                (false, _) => PI,
            };
            for convention in CONVENTIONS {
                let m = matrix_from_angles(sequence, convention, [t1, middle, t3]);
                let is_singular = matches!(
                    angles_from_matrix(sequence, convention, &m),
                    Err(RotationError::Singular { .. })
                );
                prop_assert!(is_singular);
                let (angles, record) =
                    angles_from_matrix_lenient(sequence, convention, &m).unwrap();
                prop_assert!(record.is_some());
                prop_assert_eq!(angles[0], 0.0);
                let back = matrix_from_angles(sequence, convention, angles);
                prop_assert!(max_abs_difference(&back, &m) < 1e-12);
            }
        }
    }

    // (e) quaternion round trips.
    #[test]
    fn quaternion_round_trips(
        t1 in -PI..PI, u in 0.0..1.0f64, t3 in -PI..PI, q in unit_quaternion()
    ) {
        for sequence in Sequence::ALL {
            let t2 = middle_angle(sequence, u, 0.05);
            for convention in CONVENTIONS {
                let from_angles = quaternion_from_angles(sequence, convention, [t1, t2, t3]);
                let m = matrix_from_angles(sequence, convention, [t1, t2, t3]);
                prop_assert!(
                    max_abs_difference(from_angles.to_rotation_matrix().matrix(), &m) < 1e-14
                );
                let found = angles_from_quaternion(sequence, convention, &from_angles).unwrap();
                for (x, y) in found.iter().zip([t1, t2, t3]) {
                    prop_assert!(wrapped(x - y).abs() < 1e-12);
                }
                if let Ok(angles) = angles_from_quaternion(sequence, convention, &q) {
                    let back = quaternion_from_angles(sequence, convention, angles);
                    // q and -q are the same rotation.
                    prop_assert!(back.angle_to(&q) < 1e-7);
                    prop_assert!(
                        max_abs_difference(
                            back.to_rotation_matrix().matrix(),
                            q.to_rotation_matrix().matrix()
                        ) < 1e-12
                    );
                }
            }
        }
        let m = *q.to_rotation_matrix().matrix();
        let back = quaternion_from_matrix(&m).unwrap();
        prop_assert!(back.coords.dot(&q.coords).abs() > 1.0 - 1e-12);
    }

    // (f) W against numerical differentiation of S_JK(t).
    #[test]
    fn rate_matrix_matches_numerical_derivative(
        a in -PI..PI, b in -1.4..1.4f64, c in -PI..PI,
        da in -3.0..3.0f64, db in -3.0..3.0f64, dc in -3.0..3.0f64
    ) {
        let h = 1e-5;
        let s_at = |t: f64| bryant_matrix(a + da * t, b + db * t, c + dc * t);
        let s = s_at(0.0);
        let s_dot = (s_at(h) - s_at(-h)) / (2.0 * h);
        let rates = Vector3::new(da, db, dc);
        let w_jk_j = bryant_rates_to_angular_velocity(a, b, &rates);
        // dS_JK/dt S_JKᵀ = skew(ω̂ in J).
        let numeric_j = axial(&(s_dot * s.transpose()));
        prop_assert!((numeric_j - w_jk_j).amax() < 1e-7, "{} vs {}", numeric_j, w_jk_j);
        // S_JKᵀ dS_JK/dt = skew(ω̂ in K) = skew(S_JKᵀ ω̂_J).
        let numeric_k = axial(&(s.transpose() * s_dot));
        prop_assert!((numeric_k - s.transpose() * w_jk_j).amax() < 1e-7);
        // Both products are skew.
        let omega = s_dot * s.transpose();
        prop_assert!((omega + omega.transpose()).amax() < 1e-7);

        // The inverse map recovers the rates.
        let back = angular_velocity_to_bryant_rates(a, b, &w_jk_j).unwrap();
        prop_assert!((back - rates).amax() < 1e-10);

        // dW/dt by central differences.
        let w_at = |t: f64| bryant_rate_matrix(a + da * t, b + db * t);
        let w_dot = (w_at(h) - w_at(-h)) / (2.0 * h);
        let analytic = bryant_rate_matrix_derivative(a, b, da, db);
        prop_assert!((w_dot - analytic).amax() < 1e-7);
    }
}
