//! Passive joint models: moments that the tissues of a joint apply, from its posture and
//! motion. Each is a moment applied by the lower body Bj on Bk (and its opposite on Bj),
//! components in Bj's frame, added to the generalized forces τ of the joint's speed triplet.
//!
//! - Spring toward a neutral orientation S_JN (fixed in Bj): with φ the rotation vector of
//!   S_JNᵀ S_JK (axis times angle, |φ| ≤ π), the moment is M = -(k + k3 |φ|²) S_JN φ. Since φ is
//!   an eigenvector of its own rotation, d/dt ½|φ|² = φ · ω_rel, so this spring is exactly
//!   conservative, with potential V = ½ k |φ|² + ¼ k3 |φ|⁴ (linear for k3 = 0, stiffening
//!   for k3 > 0).
//! - Viscous damping: M = -c ω̂, ω̂ the relative angular velocity (Bj components).
//! - Smooth (regularized Coulomb) friction: M = -μ tanh(|ω̂| / ω_s) ω̂ / |ω̂|.
//! - Range-of-motion limits per Bryant angle θi ∈ [lo_i, hi_i]: beyond a limit, a stiff
//!   one-sided resistive generalized force Q_i = -k_lim (θi - limit) - c_lim θ̇i (never pulling
//!   toward the limit), applied as a moment about the axis of that angle's rotation: the i-th
//!   column w_i of W(α, β) of Huston (11.7), M = Σ Q_i w_i. θ̇ = W⁻¹ ω̂ (zero damping within
//!   1e-6 of the Bryant singularity, where W cannot be inverted).

use crate::kinematics::Configuration;
use crate::model::Model;
use crate::rotation::{angles_from_matrix_lenient, bryant_rate_matrix, Convention, Sequence};
use nalgebra::{Matrix3, Rotation3, Vector3};

/// A range-of-motion limit on the three Bryant angles of a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleLimits {
    /// Lower limits of α, β, γ, rad.
    pub lower: [f64; 3],
    /// Upper limits of α, β, γ, rad.
    pub upper: [f64; 3],
    /// Stiffness beyond a limit, N m/rad.
    pub stiffness: f64,
    /// Damping beyond a limit, N m s/rad.
    pub damping: f64,
}

/// The passive properties of one joint (all optional: zero means absent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointProperties {
    /// S_JN: the neutral orientation of Bk in Bj (identity: the reference configuration).
    pub neutral: Matrix3<f64>,
    /// Linear rotational stiffness k, N m/rad.
    pub stiffness: f64,
    /// Cubic stiffening k3, N m/rad^3.
    pub stiffness_cubic: f64,
    /// Viscous damping c, N m s/rad.
    pub damping: f64,
    /// Friction moment μ, N m.
    pub friction: f64,
    /// Regularization speed ω_s of the friction, rad/s.
    pub friction_speed: f64,
    /// Range-of-motion limits.
    pub limits: Option<AngleLimits>,
}

impl Default for JointProperties {
    fn default() -> Self {
        JointProperties {
            neutral: Matrix3::identity(),
            stiffness: 0.0,
            stiffness_cubic: 0.0,
            damping: 0.0,
            friction: 0.0,
            friction_speed: 0.1,
            limits: None,
        }
    }
}

/// The rotation vector (axis times angle, |φ| ≤ π) of a rotation matrix.
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    Rotation3::from_matrix_unchecked(*r).scaled_axis()
}

/// Add the passive moments of every joint with properties (`props[k-1]` for body k; body 1's
/// are relative to R) into `tau` (length 3N+3, components in each lower body's frame).
/// Returns the elastic potential energy of the springs, J. Allocates nothing.
pub fn add_passive_moments(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    tau: &mut [f64],
) -> f64 {
    passive(model, cfg, y, props, tau, None)
}

/// [`add_passive_moments`], and also each joint's damping matrix C_k = -∂τ_k/∂ŷ_k (3x3, in the
/// lower body's frame, N m s/rad) into `damping[k-1]` (zero for joints without properties):
/// the viscous damping c I; the friction's μ (ψ (I - t tᵀ) + φ' t tᵀ) with t = ω̂/|ω̂|,
/// φ(s) = tanh(s/ω_s), ψ = φ/s (μ/ω_s I at rest); and for each active range-of-motion limit
/// on angle i, c_lim w_i (W⁻¹)_i (the row i of W⁻¹, from θ̇ = W⁻¹ ω̂). The springs' stiffness
/// is not included (it is a derivative in q, not ŷ). For linearly implicit integration.
pub fn add_passive_moments_and_damping(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    tau: &mut [f64],
    damping: &mut [Matrix3<f64>],
) -> f64 {
    for d in damping.iter_mut() {
        *d = Matrix3::zeros();
    }
    passive(model, cfg, y, props, tau, Some(damping))
}

fn passive(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    tau: &mut [f64],
    mut damping: Option<&mut [Matrix3<f64>]>,
) -> f64 {
    let mut potential = 0.0;
    for (i, p) in props.iter().enumerate().take(model.len()) {
        let Some(p) = p else { continue };
        let s_jk = cfg.S_JK[i];
        let w = Vector3::new(y[3 * i + 3], y[3 * i + 4], y[3 * i + 5]);
        let mut m = Vector3::zeros();
        if p.stiffness != 0.0 || p.stiffness_cubic != 0.0 {
            let phi = rotation_vector(&(p.neutral.transpose() * s_jk));
            let a2 = phi.norm_squared();
            m -= p.neutral * phi * (p.stiffness + p.stiffness_cubic * a2);
            potential += 0.5 * p.stiffness * a2 + 0.25 * p.stiffness_cubic * a2 * a2;
        }
        m -= w * p.damping;
        let mut c = Matrix3::identity() * p.damping;
        if p.friction != 0.0 {
            let speed = w.norm();
            let ws = p.friction_speed.max(1e-12);
            let th = (speed / ws).tanh();
            if speed > 0.0 {
                m -= w / speed * (p.friction * th);
            }
            if speed > 1e-9 * ws {
                let t = w / speed;
                let tt = t * t.transpose();
                c += ((Matrix3::identity() - tt) * (th / speed) + tt * ((1.0 - th * th) / ws))
                    * p.friction;
            } else {
                c += Matrix3::identity() * (p.friction / ws);
            }
        }
        if let Some(l) = &p.limits {
            if let Ok((theta, _)) =
                angles_from_matrix_lenient(Sequence::XYZ, Convention::BodyFixed, &s_jk)
            {
                let wm = bryant_rate_matrix(theta[0], theta[1]);
                let winv = if theta[1].cos().abs() > 1e-6 {
                    wm.try_inverse().unwrap_or_default()
                } else {
                    Matrix3::zeros()
                };
                let rates = winv * w;
                for a in 0..3 {
                    let q = if theta[a] > l.upper[a] {
                        (-l.stiffness * (theta[a] - l.upper[a]) - l.damping * rates[a]).min(0.0)
                    } else if theta[a] < l.lower[a] {
                        (-l.stiffness * (theta[a] - l.lower[a]) - l.damping * rates[a]).max(0.0)
                    } else {
                        0.0
                    };
                    if q != 0.0 {
                        m += wm.column(a) * q;
                        // Unclamped: the damping acts; -∂(w_a q)/∂ŷ = c_lim w_a (W⁻¹)_a.
                        c += wm.column(a) * winv.row(a) * l.damping;
                    }
                }
            }
        }
        for k in 0..3 {
            tau[3 * i + 3 + k] += m[k];
        }
        if let Some(d) = damping.as_deref_mut() {
            d[i] = c;
        }
    }
    potential
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    #[test]
    fn spring_is_conservative() {
        // dV/dt along a motion equals minus the power of the spring moments: V(t+h) - V(t-h)
        // over 2h = -τ · y.
        let m = load_builtin("huston-male-50").unwrap().unwrap();
        let neutral = crate::rotation::bryant_matrix(0.2, -0.1, 0.3);
        let props: Vec<Option<JointProperties>> = (0..17)
            .map(|k| {
                (k > 0).then_some(JointProperties {
                    neutral,
                    stiffness: 30.0 + k as f64,
                    stiffness_cubic: 5.0,
                    ..Default::default()
                })
            })
            .collect();
        let q: Vec<f64> = (0..54).map(|i| 0.7 * ((i as f64) * 1.3).sin()).collect();
        let y: Vec<f64> = (0..54).map(|i| ((i as f64) * 0.7).cos()).collect();
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let mut tau = vec![0.0; 54];
        add_passive_moments(&m, &cfg, &y, &props, &mut tau);
        let power: f64 = tau.iter().zip(&y).map(|(t, s)| t * s).sum();
        let at = |h: f64| {
            let mut c = cfg.clone();
            for (i, s) in c.S_JK.iter_mut().enumerate() {
                let w = Vector3::new(y[3 * i + 3], y[3 * i + 4], y[3 * i + 5]);
                *s = Rotation3::new(w * h).into_inner() * *s;
            }
            let mut t = vec![0.0; 54];
            add_passive_moments(&m, &c, &y, &props, &mut t)
        };
        let h = 1e-6;
        let dv = (at(h) - at(-h)) / (2.0 * h);
        assert!(
            (dv + power).abs() < 1e-6 * power.abs().max(1.0),
            "{dv} vs {}",
            -power
        );
    }

    #[test]
    fn damping_matrices_are_the_speed_derivatives() {
        // C_k = -∂τ_k/∂ŷ_k by central differences, with damping, friction and limits active
        // (angles 0.3 rad past limits of ±0.1, at rest and moving).
        let m = load_builtin("huston-male-50").unwrap().unwrap();
        let props: Vec<Option<JointProperties>> = (0..17)
            .map(|k| {
                Some(JointProperties {
                    stiffness: 10.0,
                    damping: 0.5 + 0.1 * k as f64,
                    friction: if k % 2 == 0 { 0.4 } else { 0.0 },
                    friction_speed: 0.2,
                    limits: (k % 3 != 1).then_some(AngleLimits {
                        lower: [-0.1; 3],
                        upper: [0.1; 3],
                        stiffness: 300.0,
                        damping: 7.0,
                    }),
                    ..Default::default()
                })
            })
            .collect();
        let mut r = crate::test_util::Lcg(23);
        for trial in 0..20 {
            let q: Vec<f64> = (0..54)
                .map(|i| {
                    let v = r.next();
                    if i < 3 {
                        v
                    } else {
                        0.4 * v.signum() * (0.5 + 0.5 * v.abs())
                    }
                })
                .collect();
            let speed = if trial % 4 == 0 { 0.0 } else { 0.5 };
            let y = r.vec(54, speed);
            let cfg = Configuration::from_coordinates(&m, &q).unwrap();
            let mut tau = vec![0.0; 54];
            let mut c = vec![Matrix3::zeros(); 17];
            add_passive_moments_and_damping(&m, &cfg, &y, &props, &mut tau, &mut c);
            let eps = 1e-6;
            for k in 0..17 {
                for col in 0..3 {
                    let (mut yp, mut ym) = (y.clone(), y.clone());
                    yp[3 * k + 3 + col] += eps;
                    ym[3 * k + 3 + col] -= eps;
                    let (mut tp, mut tm) = (vec![0.0; 54], vec![0.0; 54]);
                    add_passive_moments(&m, &cfg, &yp, &props, &mut tp);
                    add_passive_moments(&m, &cfg, &ym, &props, &mut tm);
                    for row in 0..3 {
                        let fd = -(tp[3 * k + 3 + row] - tm[3 * k + 3 + row]) / (2.0 * eps);
                        assert!(
                            (fd - c[k][(row, col)]).abs() < 1e-5 * (1.0 + fd.abs()),
                            "trial {trial} body {} C[{row}][{col}] {} vs {fd}",
                            k + 1,
                            c[k][(row, col)]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn damping_friction_and_limits_resist() {
        let m = load_builtin("huston-male-50").unwrap().unwrap();
        let mut props = vec![None; 17];
        props[4] = Some(JointProperties {
            damping: 2.0,
            friction: 0.5,
            friction_speed: 0.1,
            limits: Some(AngleLimits {
                lower: [-0.1, -2.5, -0.1],
                upper: [0.1, 0.0, 0.1],
                stiffness: 500.0,
                damping: 5.0,
            }),
            ..Default::default()
        });
        // Elbow (body 5) bent backwards by 0.2 rad past its upper β limit, moving further.
        let mut q = vec![0.0; 54];
        q[16] = 0.2;
        let mut y = vec![0.0; 54];
        y[16] = 1.0;
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let mut tau = vec![0.0; 54];
        add_passive_moments(&m, &cfg, &y, &props, &mut tau);
        // Limit: -500*0.2 - 5*1 about the β axis (= y in J at α = 0); damping -2; friction
        // -0.5 tanh(10).
        let expected = -100.0 - 5.0 - 2.0 - 0.5 * (10.0f64).tanh();
        assert!((tau[16] - expected).abs() < 1e-9, "{}", tau[16]);
        // Inside the range, moving: only damping and friction.
        q[16] = -1.0;
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let mut tau = vec![0.0; 54];
        add_passive_moments(&m, &cfg, &y, &props, &mut tau);
        assert!((tau[16] - (-2.0 - 0.5 * (10.0f64).tanh())).abs() < 1e-9);
        // Past the limit but moving back toward the range fast: the limit never pulls.
        q[16] = 0.01;
        y[16] = -10.0;
        let cfg = Configuration::from_coordinates(&m, &q).unwrap();
        let mut tau = vec![0.0; 54];
        add_passive_moments(&m, &cfg, &y, &props, &mut tau);
        assert!(
            (tau[16] - (20.0 + 0.5 * (100.0f64).tanh())).abs() < 1e-9,
            "{}",
            tau[16]
        );
    }
}
