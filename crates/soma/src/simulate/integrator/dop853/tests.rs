//! Tests of DOP853: its coefficients against the order conditions, its order, its error
//! control and dense output.

use super::*;

/// The tableau as a dense matrix (rows 0..16).
fn a_dense() -> [[f64; EXTENDED]; EXTENDED] {
    let mut a = [[0.0; EXTENDED]; EXTENDED];
    for (i, row) in A.iter().enumerate() {
        for &(j, v) in *row {
            assert!(j < i, "row {i} uses stage {j}: not explicit");
            a[i][j] = v;
        }
    }
    a
}

fn b_dense() -> [f64; STAGES] {
    let mut b = [0.0; STAGES];
    for &(j, v) in B {
        b[j] = v;
    }
    b
}

/// (A v)_i over the 12 stages of the step.
fn a_times(a: &[[f64; EXTENDED]; EXTENDED], v: &[f64; STAGES]) -> [f64; STAGES] {
    std::array::from_fn(|i| (0..STAGES).map(|j| a[i][j] * v[j]).sum())
}

fn dot(u: &[f64; STAGES], v: &[f64; STAGES]) -> f64 {
    u.iter().zip(v).map(|(a, b)| a * b).sum()
}

fn pow(c: &[f64; STAGES], k: i32) -> [f64; STAGES] {
    std::array::from_fn(|i| c[i].powi(k))
}

fn times(u: &[f64; STAGES], v: &[f64; STAGES]) -> [f64; STAGES] {
    std::array::from_fn(|i| u[i] * v[i])
}

#[test]
fn rows_sum_to_the_nodes() {
    let a = a_dense();
    for i in 0..EXTENDED {
        let s: f64 = a[i].iter().sum();
        assert!((s - C[i]).abs() < 1e-14, "row {i}: Σa = {s}, c = {}", C[i]);
    }
}

#[test]
fn weights_satisfy_order_conditions_to_order_8() {
    // Order conditions Σ b Φ(τ) = 1/γ(τ) (HNW II.2, Theorem 2.13) for trees up to order 8:
    // the bushy trees Σ b c^k = 1/(k+1); the trees [τ^p, [τ^q]]: Σ b c^p (A c^q) =
    // 1/((q+1)(p+q+2)); the chains Σ b A^m c^q; and [[τ^p],[τ^q]] of order p + q + 3.
    let a = a_dense();
    let b = b_dense();
    let c: [f64; STAGES] = std::array::from_fn(|i| C[i]);
    let mut checked = 0;
    let mut check = |what: String, lhs: f64, rhs: f64| {
        assert!(
            (lhs - rhs).abs() < 1e-13,
            "{what}: {lhs} vs {rhs} (off by {:e})",
            lhs - rhs
        );
        checked += 1;
    };
    for k in 0..8 {
        check(
            format!("Σ b c^{k}"),
            dot(&b, &pow(&c, k)),
            1.0 / (k + 1) as f64,
        );
    }
    for q in 1..7 {
        let acq = a_times(&a, &pow(&c, q));
        for p in 0..(7 - q) {
            let order = p + q + 2;
            check(
                format!("Σ b c^{p} A c^{q}"),
                dot(&b, &times(&pow(&c, p), &acq)),
                1.0 / ((q + 1) * order) as f64,
            );
        }
    }
    // Chains: b A A ... A c^q, γ = (q+1)(q+2)...(q+m+1).
    for q in 0..4 {
        let mut v = pow(&c, q);
        let mut gamma = (q + 1) as f64;
        for m in 1..(8 - q) {
            v = a_times(&a, &v);
            gamma *= (q + m + 1) as f64;
            check(format!("Σ b A^{m} c^{q}"), dot(&b, &v), 1.0 / gamma);
        }
    }
    // Two subtrees at the root: Σ b (A c^p)(A c^q), order p + q + 3,
    // γ = (p + q + 3)(p + 1)(q + 1).
    for p in 1..4 {
        for q in p..(6 - p) {
            let lhs = dot(
                &b,
                &times(&a_times(&a, &pow(&c, p)), &a_times(&a, &pow(&c, q))),
            );
            let gamma = ((p + q + 3) * (p + 1) * (q + 1)) as f64;
            check(format!("Σ b (A c^{p})(A c^{q})"), lhs, 1.0 / gamma);
        }
    }
    // The embedded weights: b - E5 is of order 5, BHH of order 3 (Σ b̂ c^k = 1/(k+1)).
    let mut b5 = b;
    for &(j, e) in E5 {
        b5[j] -= e;
    }
    for k in 0..5 {
        check(
            format!("Σ b5 c^{k}"),
            dot(&b5, &pow(&c, k)),
            1.0 / (k + 1) as f64,
        );
    }
    let mut b3 = [0.0; STAGES];
    for &(j, v) in &BHH {
        b3[j] = v;
    }
    for k in 0..3 {
        check(
            format!("Σ b3 c^{k}"),
            dot(&b3, &pow(&c, k)),
            1.0 / (k + 1) as f64,
        );
    }
    check("Σ b3 A c".into(), dot(&b3, &a_times(&a, &c)), 1.0 / 6.0);
    assert!(checked > 40, "{checked} conditions");
}

type R = Result<(), ()>;

/// A Kepler orbit (q'' = -q/|q|³, period 2π; the eccentricity is in the initial state) and
/// y' = -2 t y² (y = 1/(1 + t²)): nonlinear, one of them non-autonomous.
fn f(t: f64, x: &[f64], dx: &mut [f64]) -> R {
    let r3 = (x[0] * x[0] + x[1] * x[1]).powf(1.5);
    dx[0] = x[2];
    dx[1] = x[3];
    dx[2] = -x[0] / r3;
    dx[3] = -x[1] / r3;
    dx[4] = -2.0 * t * x[4] * x[4];
    Ok(())
}

/// The solution on the orbit of eccentricity `ecc` starting at its pericentre.
fn exact(t: f64, ecc: f64) -> [f64; 5] {
    // Kepler's equation E - e sin E = t by Newton's method.
    let mut e = t;
    for _ in 0..50 {
        e -= (e - ecc * e.sin() - t) / (1.0 - ecc * e.cos());
    }
    let w = (1.0 - ecc * ecc).sqrt();
    let d = 1.0 - ecc * e.cos();
    [
        e.cos() - ecc,
        w * e.sin(),
        -e.sin() / d,
        w * e.cos() / d,
        1.0 / (1.0 + t * t),
    ]
}

fn max_error(x: &[f64], t: f64, ecc: f64) -> f64 {
    let e = exact(t, ecc);
    (0..5).map(|i| (x[i] - e[i]).abs()).fold(0.0, f64::max)
}

/// The error after fixed steps of size `end / steps` (the tolerances accept every step)
/// on the orbit of eccentricity 0.1.
fn fixed(steps: usize, end: f64) -> f64 {
    let ecc = 0.1;
    let loose = Tolerances {
        rtol: 1e6,
        atol: 1e6,
        max_step: 1e3,
        min_step: 0.0,
    };
    let h = end / steps as f64;
    let mut s = Dop853::new(5);
    let mut x = exact(0.0, ecc).to_vec();
    f(0.0, &x, s.k0_mut()).unwrap();
    for i in 0..steps {
        let a = s.attempt(&mut f, i as f64 * h, &x, h, &loose).unwrap();
        assert!(a.error <= 1.0);
        x.copy_from_slice(&s.x_new);
        s.fsal();
    }
    max_error(&x, end, ecc)
}

#[test]
fn fixed_step_error_is_eighth_order() {
    let end = 2.0 * std::f64::consts::PI;
    // 32 steps per orbit: an error of about 4e-10, well above the rounding errors (1e-14).
    let (e1, e2) = (fixed(32, end), fixed(64, end));
    let ratio = e1 / e2;
    // 2^8 = 256 for an 8th-order method (2^7 = 128 would be 7th order, 2^5 = 32 5th).
    assert!(
        ratio > 200.0,
        "errors {e1:e}, {e2:e}: halving the step reduced it {ratio}x"
    );
}

/// An adaptive run over one period of the orbit of eccentricity 0.5 (speeds 0.58 to 1.73,
/// the fastest at t = 0); returns (end error, worst dense-output error at
/// θ = 0.1, 0.2, ..., 0.9, accepted steps, evaluations).
fn adaptive(rtol: f64) -> (f64, f64, usize, usize) {
    let tol = Tolerances {
        rtol,
        atol: rtol * 1e-2,
        max_step: 1.0,
        min_step: 1e-12,
    };
    let end = 2.0 * std::f64::consts::PI;
    let mut evals = 0;
    let mut g = |t: f64, x: &[f64], dx: &mut [f64]| {
        evals += 1;
        f(t, x, dx)
    };
    let mut s = Dop853::new(5);
    let ecc = 0.5;
    let mut x = exact(0.0, ecc).to_vec();
    let (mut t, mut h, mut steps) = (0.0, 0.01, 0);
    let mut worst_dense: f64 = 0.0;
    let mut out = [0.0; 5];
    g(t, &x, s.k0_mut()).unwrap();
    while t < end {
        h = f64::min(h, end - t);
        let a = s.attempt(&mut g, t, &x, h, &tol).unwrap();
        if a.error <= 1.0 {
            s.prepare_dense(&mut g, t, &x, h).unwrap();
            // The interpolant passes through both ends.
            s.dense(0.0, &mut out);
            assert_eq!(out.to_vec(), x);
            s.dense(1.0, &mut out);
            for l in 0..5 {
                assert!((out[l] - s.x_new[l]).abs() <= 1e-15 * s.x_new[l].abs().max(1.0));
            }
            for m in 1..10 {
                let th = m as f64 / 10.0;
                s.dense(th, &mut out);
                worst_dense = worst_dense.max(max_error(&out, t + th * h, ecc));
            }
            t += h;
            x.copy_from_slice(&s.x_new);
            s.fsal();
            steps += 1;
        }
        h = a.next_h;
    }
    (max_error(&x, end, ecc), worst_dense, steps, evals)
}

#[test]
fn energy_of_an_orbit_is_conserved_over_10_s() {
    // Kepler's problem has no damping: its energy p²/2 - 1/|q| (-1/2 for the orbit of
    // semi-major axis 1) changes only by the integration error.
    let tol = Tolerances {
        rtol: 1e-11,
        atol: 1e-12,
        max_step: 0.01,
        min_step: 1e-12,
    };
    let energy =
        |x: &[f64]| 0.5 * (x[2] * x[2] + x[3] * x[3]) - 1.0 / (x[0] * x[0] + x[1] * x[1]).sqrt();
    let mut s = Dop853::new(5);
    let mut x = exact(0.0, 0.5).to_vec();
    let e0 = energy(&x);
    assert!((e0 + 0.5).abs() < 1e-14, "energy {e0}");
    let (mut t, mut h, mut drift) = (0.0, 1e-3, 0.0f64);
    f(t, &x, s.k0_mut()).unwrap();
    while t < 10.0 {
        h = f64::min(h, 10.0 - t);
        let a = s.attempt(&mut f, t, &x, h, &tol).unwrap();
        if a.error <= 1.0 {
            t += h;
            x.copy_from_slice(&s.x_new);
            s.fsal();
            drift = drift.max((energy(&x) - e0).abs() / e0.abs());
        }
        h = a.next_h;
    }
    assert!(drift <= 1e-8, "relative energy drift {drift:e}");
    assert!(max_error(&x, 10.0, 0.5) < 1e-8);
}

#[test]
fn adaptive_steps_meet_the_tolerance_and_dense_output_is_accurate() {
    for rtol in [1e-7, 1e-10, 1e-12] {
        let (end, worst_dense, steps, evals) = adaptive(rtol);
        // The global error over one orbit stays within a small multiple of the tolerance
        // asked for per step.
        assert!(
            end < 100.0 * rtol,
            "rtol {rtol:e}: error {end:e} at the end"
        );
        // The dense output (order 7) is as accurate between the steps as at them.
        assert!(
            worst_dense < 100.0 * rtol,
            "rtol {rtol:e}: dense output error {worst_dense:e}"
        );
        assert!(steps > 5, "{steps} steps, {evals} evaluations");
    }
    // Eighth order: 1000x tighter tolerance costs about 1000^(1/8) = 2.4x the steps
    // (a 5th-order method: 4x).
    let (_, _, s7, _) = adaptive(1e-7);
    let (_, _, s10, _) = adaptive(1e-10);
    let growth = s10 as f64 / s7 as f64;
    assert!(growth < 3.2, "steps {s7} -> {s10}: {growth}x");
}
