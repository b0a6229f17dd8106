//! The adaptive Dormand-Prince 5(4) pair for ẋ = F(t, x), with error control and dense output
//! (Dormand & Prince 1980; Hairer, Nørsett & Wanner, Solving ODEs I, 2nd ed., Section II.5 and
//! II.6).

// Index loops over several arrays at once read closer to the formulas than zipped iterators.
#![allow(clippy::needless_range_loop)]

use super::{Attempt, EmbeddedPair, Tolerances, STAGE_SLOTS};

/// Dormand-Prince 5(4) coefficients.
mod dp {
    pub const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
    pub const A: [[f64; 6]; 7] = [
        [0.0; 6],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    /// Error coefficients: 5th-order weights minus the embedded 4th-order ones.
    pub const E: [f64; 7] = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    /// Dense output (Hairer's CONTD5).
    pub const D: [f64; 7] = [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ];
}

/// The weights b_j of the Dormand-Prince 5(4) solution on k_1..k_7 (k_7, at the step's end,
/// has none).
const B: [f64; 7] = [
    dp::A[6][0],
    dp::A[6][1],
    dp::A[6][2],
    dp::A[6][3],
    dp::A[6][4],
    dp::A[6][5],
    0.0,
];

/// Scratch space of Dormand-Prince 5(4), made once per state length.
pub(crate) struct Dopri5 {
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    /// The state at the end of the last attempted step.
    x_new: Vec<f64>,
    /// Dense-output coefficients of the last accepted step.
    rcont: [Vec<f64>; 5],
}

impl EmbeddedPair for Dopri5 {
    const END_STAGE: usize = 6;

    fn new(n: usize) -> Dopri5 {
        let z = || vec![0.0; n];
        Dopri5 {
            k: [z(), z(), z(), z(), z(), z(), z()],
            tmp: z(),
            x_new: z(),
            rcont: [z(), z(), z(), z(), z()],
        }
    }

    fn k0_mut(&mut self) -> &mut [f64] {
        &mut self.k[0]
    }

    fn x_new(&self) -> &[f64] {
        &self.x_new
    }

    /// On acceptance (error ≤ 1) the new state is in `x_new`, F(t + h, x_new) in `k[6]`
    /// (first-same-as-last), and the dense output is prepared.
    fn attempt<E>(
        &mut self,
        f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        t: f64,
        x: &[f64],
        h: f64,
        tol: &Tolerances,
    ) -> Result<Attempt, E> {
        let s = self;
        let n = x.len();
        for stage in 1..7 {
            for i in 0..n {
                let mut acc = x[i];
                for j in 0..stage {
                    acc += h * dp::A[stage][j] * s.k[j][i];
                }
                if stage == 6 {
                    s.x_new[i] = acc;
                } else {
                    s.tmp[i] = acc;
                }
            }
            let (_, after) = s.k.split_at_mut(stage);
            let input = if stage == 6 { &s.x_new } else { &s.tmp };
            f(t + dp::C[stage] * h, input, &mut after[0])?;
        }
        let err = s.error_norm(x, h, tol);
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        if err <= 1.0 {
            s.dense_coefficients(x, h);
        }
        Ok(Attempt {
            error: err,
            next_h: (h * factor).min(tol.max_step),
        })
    }

    /// Prepared by the step itself.
    fn prepare_dense<E>(
        &mut self,
        _f: &mut impl FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
        _t: f64,
        _x: &[f64],
        _h: f64,
    ) -> Result<(), E> {
        Ok(())
    }

    fn dense(&self, theta: f64, out: &mut [f64]) {
        let s = self;
        let t1 = 1.0 - theta;
        for (i, o) in out.iter_mut().enumerate() {
            *o = s.rcont[0][i]
                + theta
                    * (s.rcont[1][i]
                        + t1 * (s.rcont[2][i] + theta * (s.rcont[3][i] + t1 * s.rcont[4][i])));
        }
    }

    fn fsal(&mut self) {
        let (first, rest) = self.k.split_at_mut(6);
        first[0].copy_from_slice(&rest[0]);
    }

    fn quadrature(&self, p: &[f64; STAGE_SLOTS]) -> f64 {
        B.iter().zip(p).map(|(b, p)| b * p).sum()
    }
}

impl Dopri5 {
    /// The scaled root-mean-square error of the step from x of size h (its stages in `k`, its
    /// end in `x_new`).
    fn error_norm(&self, x: &[f64], h: f64, tol: &Tolerances) -> f64 {
        let s = self;
        let n = x.len();
        let mut err = 0.0;
        for i in 0..n {
            let mut e = 0.0;
            for j in 0..7 {
                e += dp::E[j] * s.k[j][i];
            }
            let sc = tol.atol + tol.rtol * x[i].abs().max(s.x_new[i].abs());
            let r = h * e / sc;
            err += r * r;
        }
        (err / n as f64).sqrt()
    }

    /// The dense output coefficients of the accepted step from x of size h (Hairer's CONTD5).
    fn dense_coefficients(&mut self, x: &[f64], h: f64) {
        let s = self;
        for i in 0..x.len() {
            let y0 = x[i];
            let y1 = s.x_new[i];
            let dy = y1 - y0;
            let bspl = h * s.k[0][i] - dy;
            s.rcont[0][i] = y0;
            s.rcont[1][i] = dy;
            s.rcont[2][i] = bspl;
            s.rcont[3][i] = dy - h * s.k[6][i] - bspl;
            let mut d = 0.0;
            for j in 0..7 {
                d += dp::D[j] * s.k[j][i];
            }
            s.rcont[4][i] = h * d;
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::*;

    type R = Result<(), ()>;

    /// ẋ = A x for a rotation (harmonic oscillator) and a decay.
    pub(in crate::simulate::integrator) fn f(_t: f64, x: &[f64], dx: &mut [f64]) -> R {
        dx[0] = x[1];
        dx[1] = -x[0];
        dx[2] = -0.5 * x[2];
        Ok(())
    }

    /// The solution of [`f`] from (1, 0, 1) at t = 0.
    pub(in crate::simulate::integrator) fn exact(t: f64) -> [f64; 3] {
        [t.cos(), -t.sin(), (-0.5 * t).exp()]
    }

    #[test]
    fn dopri5_meets_tolerance_and_dense_output_is_accurate() {
        let tol = Tolerances {
            rtol: 1e-9,
            atol: 1e-12,
            max_step: 1.0,
            min_step: 1e-12,
        };
        let mut s = Dopri5::new(3);
        let mut x = vec![1.0, 0.0, 1.0];
        let mut t: f64 = 0.0;
        let mut h: f64 = 0.01;
        f(t, &x, s.k0_mut()).unwrap();
        let mut worst_dense: f64 = 0.0;
        let mut out = vec![0.0; 3];
        while t < 5.0 {
            h = h.min(5.0 - t);
            let a = s.attempt(&mut f, t, &x, h, &tol).unwrap();
            if a.error <= 1.0 {
                for th in [0.25, 0.5, 0.75] {
                    s.dense(th, &mut out);
                    let e = exact(t + th * h);
                    for i in 0..3 {
                        worst_dense = worst_dense.max((out[i] - e[i]).abs());
                    }
                }
                t += h;
                x.copy_from_slice(&s.x_new);
                s.fsal();
            }
            h = a.next_h;
        }
        let e = exact(5.0);
        for i in 0..3 {
            assert!((x[i] - e[i]).abs() < 1e-8, "{i}: {} vs {}", x[i], e[i]);
        }
        assert!(worst_dense < 1e-7, "dense output error {worst_dense:e}");
    }
}
