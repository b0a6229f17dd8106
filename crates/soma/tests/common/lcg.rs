//! The test RNG shared by the integration tests (through `common`) and the benchmarks (by
//! `#[path]`); the unit tests have the same generator in `src/test_util.rs`.

/// A seeded linear congruential generator: reproducible random numbers in [-1, 1).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next number, uniform in [-1, 1).
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    }

    /// n numbers, uniform in [-scale, scale).
    pub fn vec(&mut self, n: usize, scale: f64) -> Vec<f64> {
        (0..n).map(|_| scale * self.next()).collect()
    }
}
