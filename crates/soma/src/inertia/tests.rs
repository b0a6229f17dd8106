use super::*;
use approx::assert_relative_eq;
use proptest::prelude::*;

/// Huston (10.66): the book's example matrix.
fn book_example() -> Inertia {
    let r6 = 6f64.sqrt();
    Inertia::from_elements(30.0, 41.0, 41.0, -r6, -r6, -15.0)
}

#[test]
fn book_example_invariants() {
    // Huston (10.67): I_I = 112, I_II = 3904, I_III = 43008.
    let [a, b, c] = book_example().invariants();
    assert_relative_eq!(a, 112.0, epsilon = 1e-12);
    assert_relative_eq!(b, 3904.0, epsilon = 1e-9);
    assert_relative_eq!(c, 43008.0, epsilon = 1e-8);
}

#[test]
fn book_example_principal() {
    // Huston (10.69): 24, 32, 56 and (10.75 to 10.77).
    let p = book_example().principal().unwrap();
    assert!((p.moments[0] - 24.0).abs() < 1e-12, "{:?}", p.moments);
    assert!((p.moments[1] - 32.0).abs() < 1e-12, "{:?}", p.moments);
    assert!((p.moments[2] - 56.0).abs() < 1e-12, "{:?}", p.moments);
    let (r2, r3, r6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
    let expected = [
        Vector3::new(0.5, r6 / 4.0, r6 / 4.0),
        Vector3::new(-r3 / 2.0, r2 / 4.0, r2 / 4.0),
        Vector3::new(0.0, -r2 / 2.0, r2 / 2.0),
    ];
    for (i, e) in expected.iter().enumerate() {
        let a = p.axis(i);
        let d = (a - e).norm().min((a + e).norm());
        assert!(d < 1e-12, "axis {i}: {a:?} vs {e:?}");
    }
    assert_relative_eq!(p.axes.determinant(), 1.0, epsilon = 1e-12);
    // Huston (10.80): S^T I S is diagonal.
    let d = book_example().in_basis(&p.axes).matrix;
    assert_relative_eq!(
        d,
        Matrix3::from_diagonal(&Vector3::new(24.0, 32.0, 56.0)),
        epsilon = 1e-12
    );
}

#[test]
fn repeated_and_triple_roots() {
    let sphere = Inertia::from_diagonal(2.0, 2.0, 2.0).principal().unwrap();
    assert_eq!(sphere.multiplicity, 3);
    assert_eq!(sphere.axes, Matrix3::identity());
    // A rod along z: moments 1, 5, 5 -> distinct axis z first.
    let rod = Inertia::from_diagonal(5.0, 5.0, 1.0).principal().unwrap();
    assert_eq!(rod.multiplicity, 2);
    assert_eq!(rod.moments, [1.0, 5.0, 5.0]);
    assert_relative_eq!(rod.axis(0), Vector3::z(), epsilon = 1e-12);
    assert_relative_eq!(rod.axes.determinant(), 1.0, epsilon = 1e-12);
    assert_relative_eq!(
        rod.axes.transpose() * rod.axes,
        Matrix3::identity(),
        epsilon = 1e-12
    );
    // A disc: 1, 1, 2 with the distinct axis last.
    let disc = Inertia::from_diagonal(1.0, 2.0, 1.0).principal().unwrap();
    assert_eq!(disc.multiplicity, 2);
    assert_relative_eq!(disc.axis(2), Vector3::y(), epsilon = 1e-12);
    assert_relative_eq!(disc.axes.determinant(), 1.0, epsilon = 1e-12);
}

#[test]
fn particle_matches_definition() {
    // Huston (10.13): I11 = m(y^2 + z^2), I12 = -m x y.
    let p = Vector3::new(1.0, 2.0, 3.0);
    let i = Inertia::of_particle(2.0, &p);
    assert_relative_eq!(i.matrix[(0, 0)], 2.0 * 13.0);
    assert_relative_eq!(i.matrix[(1, 1)], 2.0 * 10.0);
    assert_relative_eq!(i.matrix[(2, 2)], 2.0 * 5.0);
    assert_relative_eq!(i.matrix[(0, 1)], -4.0);
    assert_relative_eq!(i.matrix[(0, 2)], -6.0);
    assert_relative_eq!(i.matrix[(1, 2)], -12.0);
}

#[test]
fn moments_products_and_radius_of_gyration() {
    let i = book_example();
    let n1 = Vector3::x();
    assert_relative_eq!(i.moment(&n1), 30.0);
    assert_relative_eq!(i.product(&Vector3::y(), &Vector3::z()), -15.0);
    let k = i.radius_of_gyration(2.0, &n1).unwrap();
    assert_relative_eq!(k, 15f64.sqrt());
    assert_eq!(i.radius_of_gyration(0.0, &n1), None);
}

#[test]
fn validity_rules() {
    assert!(Inertia::from_diagonal(1.0, 1.0, 1.5)
        .check(Tolerance::EXACT)
        .unwrap()
        .is_empty());
    // Female hand, Table 10.11: 0.0008 + 0.0008 < 0.0017 within the printed rounding.
    let hand = Inertia::from_diagonal(0.0017, 0.0008, 0.0008);
    let w = hand.check(Tolerance::printed(0.00005)).unwrap();
    assert!(matches!(w[0], InertiaWarning::Triangle { .. }), "{w:?}");
    assert!(matches!(
        hand.check(Tolerance::EXACT),
        Err(InertiaError::Triangle { .. })
    ));
    // Female lumbar as printed: Izz 0.534 is impossible.
    let lumbar = Inertia::from_diagonal(0.0546, 0.0334, 0.534);
    assert!(matches!(
        lumbar.check(Tolerance::printed(0.00005)),
        Err(InertiaError::Triangle { .. })
    ));
    let neg = Inertia::from_diagonal(-1.0, 2.0, 2.0);
    assert!(matches!(
        neg.check(Tolerance::EXACT),
        Err(InertiaError::NotPositive { .. })
    ));
    let mut m = Matrix3::identity();
    m[(0, 1)] = 0.09;
    assert!(matches!(
        Inertia::from_matrix(m).check(Tolerance::printed(0.00005)),
        Err(InertiaError::NotSymmetric { row: 1, col: 2, .. })
    ));
    m[(0, 1)] = f64::NAN;
    assert!(matches!(
        Inertia::from_matrix(m).check(Tolerance::EXACT),
        Err(InertiaError::NotFinite { .. })
    ));
    let rod = Inertia::from_diagonal(1.0, 1.0, 0.0);
    assert!(matches!(
        rod.check(Tolerance::EXACT).unwrap()[0],
        InertiaWarning::Degenerate { .. }
    ));
}

fn rotation(a: f64, b: f64, c: f64) -> Matrix3<f64> {
    nalgebra::Rotation3::from_euler_angles(a, b, c).into_inner()
}

fn arb_inertia() -> impl Strategy<Value = Inertia> {
    (
        0.1f64..10.0,
        0.1f64..10.0,
        0.1f64..10.0,
        -3.0f64..3.0,
        -3.0f64..3.0,
        -3.0f64..3.0,
    )
        .prop_map(|(a, b, c, x, y, z)| {
            let d = Inertia::from_diagonal(b + c, a + c, a + b);
            d.rotated(&rotation(x, y, z))
        })
}

fn arb_vec() -> impl Strategy<Value = Vector3<f64>> {
    (-2.0f64..2.0, -2.0f64..2.0, -2.0f64..2.0).prop_map(|(x, y, z)| Vector3::new(x, y, z))
}

proptest! {
    #[test]
    fn parallel_axis_round_trip(i in arb_inertia(), m in 0.1f64..100.0, p in arb_vec()) {
        let back = i.shift_from_mass_center(m, &p).shift_to_mass_center(m, &p);
        prop_assert!((back.matrix - i.matrix).abs().max() < 1e-10 * (1.0 + m));
    }

    #[test]
    fn eigenvalues_invariant_under_rotation(i in arb_inertia(), x in -3.0f64..3.0, y in -3.0f64..3.0, z in -3.0f64..3.0) {
        let a = i.principal().unwrap();
        let b = i.rotated(&rotation(x, y, z)).principal().unwrap();
        for k in 0..3 {
            prop_assert!((a.moments[k] - b.moments[k]).abs() < 1e-10 * a.moments[2]);
        }
        prop_assert!((a.axes.determinant() - 1.0).abs() < 1e-10);
        prop_assert!((a.axes.transpose() * a.axes - Matrix3::identity()).abs().max() < 1e-10);
        let d = i.in_basis(&a.axes).matrix;
        prop_assert!((d - Matrix3::from_diagonal(&Vector3::from(a.moments))).abs().max() < 1e-9 * a.moments[2]);
    }

    #[test]
    fn composition_of_particle_sets(
        ps in proptest::collection::vec((0.1f64..5.0, arb_vec()), 1..8),
        qs in proptest::collection::vec((0.1f64..5.0, arb_vec()), 1..8),
        o in arb_vec(),
    ) {
        // Inertia of the union about O equals the sum of the parts about O, and equals the
        // composite central inertia shifted to O.
        let all: Vec<_> = ps.iter().chain(qs.iter()).map(|(m, p)| (*m, p - o)).collect();
        let direct = Inertia::of_particles(&all);
        let part = |s: &[(f64, Vector3<f64>)]| {
            let parts: Vec<_> = s.iter().map(|(m, p)| MassProperties::particle(*m, *p)).collect();
            MassProperties::combine(&parts).unwrap()
        };
        let (a, b) = (part(&ps), part(&qs));
        let whole = MassProperties::combine(&[a, b]).unwrap();
        let via = whole.inertia_about(&o);
        prop_assert!((via.matrix - direct.matrix).abs().max() < 1e-9 * (1.0 + direct.matrix.abs().max()));
        let sum = a.inertia_about(&o) + b.inertia_about(&o);
        prop_assert!((sum.matrix - direct.matrix).abs().max() < 1e-9 * (1.0 + direct.matrix.abs().max()));
        prop_assert!(via.check(Tolerance::EXACT).is_ok());
    }
}
