//! Semi-implicit Euler with linearly implicit damping and stiffness, a fixed-step integrator for
//! stiff, dissipative human-motion simulations (the scheme of MuJoCo's implicit integrators:
//! Todorov, Erez and Tassa 2012, and the MuJoCo documentation, "Numerical integration";
//! extended to the stiffness terms as in backward Euler).
//!
//! One step of length h from (q, y):
//! 1. a from M a = f(q, y) - h K y - h (C + h K + Jᵀ (B + h K_c) J) a: the equations of motion
//!    with the damping (C, B) and the stiffness (K of the joint springs and limits, K_c of the
//!    ground contacts) taken at the end of the step, linearized: τ(q⁺, y⁺) ≈ τ - C h a - K h y⁺
//!    with y⁺ = y + h a ([`System::rhs_implicit`], O(N) by the hybrid articulated body
//!    algorithm);
//! 2. y⁺ = y + h a;
//! 3. q⁺ from y⁺ (symplectic Euler): O1 moves by h ẏ-free translation speeds, and each body's
//!    quaternion is turned by the exact exponential, q⁺ = q ⊗ exp(½ h ω_K⁺), with ω_K⁺ the
//!    relative angular velocity in Bk's frame.
//!
//! First order in h. On a linear spring-damper it is backward Euler, stable at any step: the
//! damping terms, whose time constants on the light segments (hands, feet, the shanks' axial
//! rotation) are a few tens of microseconds, and the stiff limits and contacts no longer limit
//! the step's stability; accuracy does (see docs/scenario-format.md).
//!
//! Step control ([`StepControl`], the integrator `semi-implicit-euler-adaptive`): the local
//! error of a step of length h in the speeds is ½ h² d²y/dt² to first order, the difference from a
//! second-order (trapezoidal) update of the speeds; it is estimated from the change of the
//! accelerations over the previous step, e ≈ ½ h² |a - a_prev| / h_prev, per speed, scaled by
//! atol + rtol |y| and taken as the largest over the speeds. The next step is
//! h · min(2, max(0.2, 0.9 / √e)) within [min_step, max_step]. A step is not redone when its
//! estimate exceeds 1 (the scheme is stable at any step; the estimate only chooses the next
//! one), so every step costs one evaluation. The steps shrink where the accelerations change
//! fast (impacts, a limit taking hold) and grow to max_step where they change slowly; the
//! error of the smooth phases is then that of a fixed step of max_step.

use super::Tolerances;
use crate::simulate::{SimError, System};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// The rest of one step of length `h` from (t, x), in place, once `dx` holds the implicit
/// accelerations ([`System::rhs_implicit`] at (t, x) and h): the new speeds, O1 and
/// orientations. Allocates nothing.
pub(crate) fn advance(
    sys: &System,
    t: f64,
    x: &mut [f64],
    h: f64,
    dx: &[f64],
) -> Result<(), SimError> {
    let layout = sys.model.layout();
    let yo = layout.speeds().start;
    // y⁺ = y + h a.
    for l in yo..x.len() {
        x[l] += h * dx[l];
    }
    // O1: p⁺ = p + h v⁺.
    for m in 0..3 {
        x[m] += h * x[yo + m];
    }
    // Orientations: q⁺ = q ⊗ exp(½ h ω_K⁺), ω_K⁺ = S_JKᵀ ω̂⁺ (S_JK at the start of the step).
    for k in 1..=layout.bodies() {
        let o = layout.quaternion(k).start;
        let w = yo + layout.joint(k).start;
        let w_hat = Vector3::new(x[w], x[w + 1], x[w + 2]);
        let w_k: Vector3<f64> = sys.cfg.S_JK[k - 1].transpose() * w_hat;
        let q = UnitQuaternion::new_normalize(Quaternion::new(x[o], x[o + 1], x[o + 2], x[o + 3]));
        let q_new = q * exp_half(&(w_k * h));
        x[o] = q_new.w;
        x[o + 1] = q_new.i;
        x[o + 2] = q_new.j;
        x[o + 3] = q_new.k;
    }
    if x.iter().any(|v| !v.is_finite()) {
        return Err(SimError::Diverged { t: t + h });
    }
    Ok(())
}

/// The step control of the adaptive semi-implicit Euler step (see the module): the last
/// step's accelerations and length, and the proposed next step. Allocated once per run.
pub(crate) struct StepControl {
    tol: Tolerances,
    /// The accelerations ẏ of the last step (from its evaluation), and its length, s (0
    /// before the first step).
    a_prev: Vec<f64>,
    h_prev: f64,
    /// The proposed next step, s.
    pub(crate) h: f64,
}

impl StepControl {
    /// For `speeds` speeds; the first step is min(1 ms, max_step).
    pub(crate) fn new(speeds: usize, tol: Tolerances) -> StepControl {
        StepControl {
            tol,
            a_prev: vec![0.0; speeds],
            h_prev: 0.0,
            h: tol.max_step.min(1e-3).max(tol.min_step),
        }
    }

    /// After a step of length `h` that took the speeds to `y` with the accelerations `a`:
    /// the next proposal, from the step's error estimate (none for the first step, which has
    /// nothing to compare with). `shortened`: the step was cut to end at an output time; then
    /// a growth the estimate allows is not taken from the shortened length.
    pub(crate) fn update(&mut self, a: &[f64], y: &[f64], h: f64, shortened: bool) {
        let mut err: f64 = 0.0;
        if self.h_prev > 0.0 {
            let k = 0.5 * h * h / self.h_prev;
            for ((&al, &pl), &yl) in a.iter().zip(&self.a_prev).zip(y) {
                // The speed before the step is y - h a.
                let scale = self.tol.atol + self.tol.rtol * yl.abs().max((yl - h * al).abs());
                err = err.max(k * (al - pl).abs() / scale);
            }
        }
        self.a_prev.copy_from_slice(a);
        self.h_prev = h;
        let factor = if err > 0.0 {
            (0.9 / err.sqrt()).clamp(0.2, 2.0)
        } else {
            2.0
        };
        if !shortened || factor < 1.0 {
            self.h = (h * factor).clamp(self.tol.min_step, self.tol.max_step);
        }
    }

    /// The step to take from t towards the output time `to`, and whether it ends there: the
    /// proposal, or the rest of the interval when the proposal reaches it, or half the rest
    /// when the proposal is over half of it (no sliver of a step before the output).
    pub(crate) fn next_step(&self, t: f64, to: f64) -> (f64, bool) {
        let rest = to - t;
        if self.h >= rest * (1.0 - 1e-9) {
            (rest, true)
        } else if self.h > 0.5 * rest {
            (0.5 * rest, false)
        } else {
            (self.h, false)
        }
    }
}

/// exp(½ φ) for a rotation vector φ (rad): the unit quaternion (cos(θ/2), sin(θ/2) φ/θ),
/// θ = |φ|. For θ/2 < 0.05 (a human body's steps of 1 ms under 100 rad/s, of 2 ms under
/// 50 rad/s) by the series of cos x and sin x / x to x^8, whose first omitted terms are below
/// 3e-20; sin_cos otherwise.
fn exp_half(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let half = phi * 0.5;
    let x2 = half.norm_squared();
    let (c, sinc) = if x2 < 0.0025 {
        let c = 1.0 - x2 / 2.0 * (1.0 - x2 / 12.0 * (1.0 - x2 / 30.0 * (1.0 - x2 / 56.0)));
        let sinc = 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0)));
        (c, sinc)
    } else {
        let x = x2.sqrt();
        let (s, c) = x.sin_cos();
        (c, s / x)
    };
    let v = half * sinc;
    UnitQuaternion::new_unchecked(Quaternion::new(c, v.x, v.y, v.z))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_half_is_the_quaternion_of_the_rotation_vector() {
        // Both branches and the switch between them (θ/2 = 0.05), against nalgebra's
        // from_scaled_axis (sin_cos of the half angle).
        let mut r = crate::test_util::Lcg(11);
        for _ in 0..100 {
            let axis = Vector3::new(r.next(), r.next(), r.next()).normalize();
            for theta in [
                0.0, 1e-12, 1e-6, 1e-3, 0.02, 0.0999, 0.1, 0.1001, 0.5, 2.0, 3.1,
            ] {
                let got = exp_half(&(axis * theta));
                let want = UnitQuaternion::from_scaled_axis(axis * theta);
                let err = (got.coords - want.coords).norm();
                assert!(err <= 4e-16, "θ {theta}: error {err:e}");
            }
        }
    }
}
