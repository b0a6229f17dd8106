//! Helpers shared by the unit tests.

/// A seeded linear congruential generator (Knuth's MMIX constants): reproducible random
/// numbers for the tests, uniform in [-1, 1).
pub(crate) struct Lcg(pub u64);

impl Lcg {
    /// The next number, uniform in [-1, 1).
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// n numbers, uniform in [-scale, scale).
    pub(crate) fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}

/// A built-in scenario by name and its initial speeds (zero where the scenario gives none).
pub(crate) fn builtin_scenario(name: &str) -> (crate::io::scenario::Scenario, Vec<f64>) {
    let sc = crate::io::scenario::load_scenario(name).unwrap();
    let y0 = sc
        .initial
        .speeds
        .clone()
        .unwrap_or_else(|| vec![0.0; sc.initial.q.len()]);
    (sc, y0)
}
