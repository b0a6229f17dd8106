//! First and second derivatives of sampled data by three-point differences, on uniform or
//! non-uniform sampling: at an interior sample, the derivatives at t_i of the parabola
//! through samples i−1, i, i+1 (on uniform sampling, the central differences
//! (x_{i+1} − x_{i−1}) / 2h and (x_{i+1} − 2 x_i + x_{i−1}) / h²); at the ends, those of the
//! parabola through the first (last) three samples, at the end sample (one-sided, 2nd-order
//! accurate for the first derivative, 1st-order for the second).

/// The derivatives at `x` of the Lagrange basis of the parabola through `t`: (d/dx, d²/dx²)
/// weights of the three samples.
fn weights(t: [f64; 3], x: f64) -> ([f64; 3], [f64; 3]) {
    let mut d1 = [0.0; 3];
    let mut d2 = [0.0; 3];
    for j in 0..3 {
        let (m, l) = ((j + 1) % 3, (j + 2) % 3);
        let den = (t[j] - t[m]) * (t[j] - t[l]);
        d1[j] = ((x - t[m]) + (x - t[l])) / den;
        d2[j] = 2.0 / den;
    }
    (d1, d2)
}

/// The first and second time derivatives of `x` sampled at strictly increasing times `t`
/// (s), at every sample (unit of x per s and per s²). Needs at least 3 samples; with fewer,
/// both derivatives are zero.
pub fn derivatives(t: &[f64], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = t.len().min(x.len());
    let mut v = vec![0.0; n];
    let mut a = vec![0.0; n];
    if n < 3 {
        return (v, a);
    }
    for i in 0..n {
        let c = i.clamp(1, n - 2);
        let (d1, d2) = weights([t[c - 1], t[c], t[c + 1]], t[i]);
        let s = [x[c - 1], x[c], x[c + 1]];
        v[i] = d1.iter().zip(&s).map(|(w, y)| w * y).sum();
        a[i] = d2.iter().zip(&s).map(|(w, y)| w * y).sum();
    }
    (v, a)
}

/// Remove the jumps of 2π from a sequence of angles (rad), so that each differs from the one
/// before by less than π.
pub fn unwrap_angles(x: &mut [f64]) {
    let tau = std::f64::consts::TAU;
    for i in 1..x.len() {
        let d = x[i] - x[i - 1];
        x[i] -= tau * (d / tau).round();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_on_parabolas_with_any_spacing() {
        let t = [0.0, 0.1, 0.25, 0.3, 0.42, 0.6];
        let x: Vec<f64> = t.iter().map(|s| 2.0 - 3.0 * s + 5.0 * s * s).collect();
        let (v, a) = derivatives(&t, &x);
        for i in 0..t.len() {
            assert!(
                (v[i] - (-3.0 + 10.0 * t[i])).abs() < 1e-12,
                "v[{i}] {}",
                v[i]
            );
            assert!((a[i] - 10.0).abs() < 1e-9, "a[{i}] {}", a[i]);
        }
    }

    #[test]
    fn second_order_on_a_sinusoid() {
        // Halving h quarters the interior error of the first derivative.
        let err = |h: f64| {
            let t: Vec<f64> = (0..=(1.0 / h) as usize).map(|i| i as f64 * h).collect();
            let x: Vec<f64> = t.iter().map(|s| s.sin()).collect();
            let (v, _) = derivatives(&t, &x);
            (1..t.len() - 1)
                .map(|i| (v[i] - t[i].cos()).abs())
                .fold(0.0, f64::max)
        };
        let r = err(0.02) / err(0.01);
        assert!((r - 4.0).abs() < 0.1, "ratio {r}");
    }

    #[test]
    fn unwrapping() {
        let mut x = vec![3.0, -3.1, 3.05, -2.9];
        unwrap_angles(&mut x);
        let tau = std::f64::consts::TAU;
        assert_eq!(x, vec![3.0, -3.1 + tau, 3.05, -2.9 + tau]);
    }
}
