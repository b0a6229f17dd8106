//! The classical fixed-step Runge-Kutta method of order 4 for ẋ = F(t, x) (Hairer, Nørsett &
//! Wanner, Solving ODEs I, 2nd ed., Section II.1).

// Index loops over several arrays at once read closer to the formulas than zipped iterators.
#![allow(clippy::needless_range_loop)]

/// Scratch space of RK4 (k₁..k₄ and a stage input), made once per state length.
pub(crate) struct Rk4 {
    k: [Vec<f64>; 4],
    tmp: Vec<f64>,
}

impl Rk4 {
    /// For states of length `n`.
    pub(crate) fn new(n: usize) -> Rk4 {
        Rk4 {
            k: std::array::from_fn(|_| vec![0.0; n]),
            tmp: vec![0.0; n],
        }
    }

    /// One classical RK4 step of size h from (t, x), in place. `f(t, x, dx)`. Allocates
    /// nothing.
    pub(crate) fn step<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &mut [f64],
        h: f64,
    ) -> Result<(), E> {
        let n = x.len();
        let [k1, k2, k3, k4] = &mut self.k;
        let tmp = &mut self.tmp;
        f(t, x, k1)?;
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k1[i];
        }
        f(t + 0.5 * h, tmp, k2)?;
        for i in 0..n {
            tmp[i] = x[i] + 0.5 * h * k2[i];
        }
        f(t + 0.5 * h, tmp, k3)?;
        for i in 0..n {
            tmp[i] = x[i] + h * k3[i];
        }
        f(t + h, tmp, k4)?;
        for i in 0..n {
            x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulate::integrator::dopri5::tests::{exact, f};

    #[test]
    fn rk4_is_fourth_order() {
        let err = |h: f64| {
            let mut x = vec![1.0, 0.0, 1.0];
            let mut s = Rk4::new(3);
            let steps = (2.0 / h).round() as usize;
            for i in 0..steps {
                s.step(&mut f, i as f64 * h, &mut x, h).unwrap();
            }
            let e = exact(2.0);
            (0..3).map(|i| (x[i] - e[i]).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(0.1), err(0.05));
        assert!(
            e1 / e2 > 12.0,
            "halving the step reduced the error {}x",
            e1 / e2
        );
    }
}
