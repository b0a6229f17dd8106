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
//! - Range-of-motion limits per angle θi ∈ [lo_i, hi_i] (Bryant angles, or another body-fixed
//!   sequence of the same three axes, [`AngleLimits`]): beyond a limit, by e_i = |θi - limit|,
//!   a stiff one-sided resistive generalized force Q_i = -k_lim (θi - limit) - c_lim s(e_i) θ̇i
//!   (never pulling toward the limit), with θ̇ = W⁻¹ ω̂ (W(α, β) of Huston (11.7) for Bryant
//!   angles: ω̂ = W θ̇). The damping grows in with the penetration, s(e) = 3 x² - 2 x³ for
//!   x = e / [`LIMIT_DAMPING_DEPTH`] < 1 and 1 beyond (as Hunt-Crossley's contact damping grows
//!   with the depth), so that the force is continuous in the state where a limit engages.
//!   The moment is the one whose power is Q · θ̇ for every motion: M · ω̂ = M · W θ̇ = Q · θ̇,
//!   so Wᵀ M = Q and M = W⁻ᵀ Q = Σ Q_i (W⁻¹)_iᵀ (the rows of W⁻¹). The spring part is then
//!   exactly conservative, with potential ½ k_lim e_i² (M = Σ Q_i w_i, with the columns of W,
//!   would put WᵀW Q on the angles and add or take energy at each bounce). Within 1e-6 of the
//!   sequence's singularity, where W cannot be inverted, the limits apply nothing.

use crate::kinematics::Configuration;
use crate::model::Model;
use crate::rotation::{
    axes_and_sign, tait_bryan_angles_unchecked, Sequence, SINGULARITY_TOLERANCE,
};
use nalgebra::{Matrix3, Vector3};

/// The penetration past a range-of-motion limit over which its damping grows in from zero to
/// `damping`, rad (1°): c_lim s(e / LIMIT_DAMPING_DEPTH), s the smoothstep 3 x² - 2 x³ (1 for
/// x ≥ 1). The limit's force is then continuous (and its first derivative too) where it
/// engages, instead of jumping by c_lim θ̇.
pub const LIMIT_DAMPING_DEPTH: f64 = std::f64::consts::PI / 180.0;

/// The fraction of a limit's damping that acts at penetration `e` ≥ 0, rad: the smoothstep
/// s(x) = 3 x² - 2 x³ of x = e / [`LIMIT_DAMPING_DEPTH`], 1 for x ≥ 1.
fn limit_damping_ramp(e: f64) -> f64 {
    let x = e / LIMIT_DAMPING_DEPTH;
    if x >= 1.0 {
        1.0
    } else {
        x * x * (3.0 - 2.0 * x)
    }
}

/// What [`passive`] returns besides the moments: the energies stored and the power dissipated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct PassiveEnergy {
    /// Potential energy of the joint springs, J.
    pub spring: f64,
    /// Potential energy of the range-of-motion limits, Σ ½ k_lim e², J.
    pub limit: f64,
    /// Power dissipated by the joints' damping, friction and the limits' damping, W (≥ 0):
    /// minus the power of the passive moments minus the rate of the energies stored.
    pub dissipation: f64,
}

/// A range-of-motion limit on the three angles of a joint: α, β, γ the rotations about Bj's
/// X, Y and Z axes, taken in the order `sequence` (body-fixed; Huston's Bryant angles are
/// `XYZ`). Any Tait-Bryan sequence is singular where its middle angle is ±90°, where the outer
/// two angles lose their meaning; a joint whose range of motion reaches there (a knee or an
/// elbow flexing past 90° about Y) should put that axis first (`YXZ`: flexion, then
/// ab/adduction, then axial rotation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AngleLimits {
    /// Lower limits of α, β, γ (about X, Y, Z), rad.
    pub lower: [f64; 3],
    /// Upper limits of α, β, γ (about X, Y, Z), rad.
    pub upper: [f64; 3],
    /// Stiffness beyond a limit, N m/rad.
    pub stiffness: f64,
    /// Damping beyond a limit, N m s/rad, in full from [`LIMIT_DAMPING_DEPTH`] past it (it
    /// grows in from zero over that penetration).
    pub damping: f64,
    /// The order of the rotations (a Tait-Bryan sequence; `XYZ`, Huston's, by default).
    pub sequence: Sequence,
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

/// The rotation vector φ (axis times angle, |φ| ≤ π) of a rotation matrix R, accurate to
/// rounding at every angle. With v = ½ (R32 - R23, R13 - R31, R21 - R12) = sin θ a and
/// cos θ = ½ (tr R - 1), θ = atan2(|v|, cos θ) and φ = (θ / sin θ) v; near θ = π, where v
/// vanishes, the axis comes from the symmetric part, R + Rᵀ - 2 cos θ I = 2 (1 - cos θ) a aᵀ,
/// with v's sign. (The angle from acos(½ (tr R - 1)) alone loses half the digits near θ = 0:
/// steps of 1e-8 rad that an adaptive integrator at tight tolerances sees as discontinuities of
/// the springs.)
pub fn rotation_vector(r: &Matrix3<f64>) -> Vector3<f64> {
    let v = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let s = v.norm();
    let c = 0.5 * (r[(0, 0)] + r[(1, 1)] + r[(2, 2)] - 1.0);
    if s == 0.0 && c > 0.0 {
        return Vector3::zeros();
    }
    if c > -0.9 {
        // sin θ is at least 0.43 of θ here (θ < 2.69 rad): θ / sin θ is well conditioned.
        // θ = 2 atan(tan(θ/2)) with tan(θ/2) = sin θ / (1 + cos θ), 1 + cos θ > 0.1: the
        // same digits as atan2(sin θ, cos θ) at half its cost.
        let theta = 2.0 * (s / (1.0 + c)).atan();
        return v * (theta / s);
    }
    let theta = s.atan2(c);
    // Near π: the column of the symmetric part with the largest diagonal gives the axis.
    let sym = (r + r.transpose() - Matrix3::identity() * (2.0 * c)) * (0.5 / (1.0 - c));
    let k = (0..3)
        .max_by(|&a, &b| sym[(a, a)].total_cmp(&sym[(b, b)]))
        .unwrap_or(0);
    let mut axis = sym.column(k).into_owned();
    let n = axis.norm();
    if n == 0.0 {
        return Vector3::zeros();
    }
    axis /= n;
    if axis.dot(&v) < 0.0 {
        axis = -axis;
    }
    axis * theta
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
    passive(model, cfg, y, props, None, tau, None, None).spring
}

/// [`add_passive_moments`], and also each joint's damping matrix C_k = -∂τ_k/∂ŷ_k (3x3, in the
/// lower body's frame, N m s/rad) into `damping[k-1]` (zero for joints without properties):
/// the viscous damping c I; the friction's μ (ψ (I - t tᵀ) + φ' t tᵀ) with t = ω̂/|ω̂|,
/// φ(s) = tanh(s/ω_s), ψ = φ/s (μ/ω_s I at rest); and for each active range-of-motion limit
/// on angle i, c_lim s(e_i) rᵢ rᵢᵀ with rᵢ = (W⁻¹)_iᵀ (the row i of W⁻¹, from θ̇ = W⁻¹ ω̂;
/// symmetric positive semi-definite). The springs' stiffness is not included (it is a
/// derivative in q, not ŷ). For linearly implicit integration.
pub fn add_passive_moments_and_damping(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    tau: &mut [f64],
    damping: &mut [Matrix3<f64>],
) -> f64 {
    passive(model, cfg, y, props, None, tau, Some(damping), None).spring
}

/// [`add_passive_moments_and_damping`], and also each joint's stiffness K_k (3x3, Bj's frame,
/// N m/rad) into `stiffness[k-1]`: the rate of the moments along a relative rotation of the
/// joint is dτ_k/dt = -K_k ŷ_k (+ the damping terms). For each active range-of-motion limit on
/// angle i, k_lim rᵢ rᵢᵀ with rᵢ = (W⁻¹)_iᵀ (the rates of rᵢ itself and of the damping's ramp
/// are left out: exact at rest at the limit); for the spring,
/// S_JN ((k + k3 |φ|²) I + 2 k3 φ φᵀ) S_JNᵀ, which takes φ̇ ≈ S_JNᵀ ŷ (exact at the neutral orientation, and symmetric positive
/// definite). For linearly implicit integration of the stiffness (an approximate K keeps the
/// integrator consistent: it changes only its stability).
pub fn add_passive_moments_and_jacobians(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    tau: &mut [f64],
    damping: &mut [Matrix3<f64>],
    stiffness: &mut [Matrix3<f64>],
) -> f64 {
    passive(
        model,
        cfg,
        y,
        props,
        None,
        tau,
        Some(damping),
        Some(stiffness),
    )
    .spring
}

/// A margin for [`LimitArcs::within_each`]: it answers "within" only that far (in sines, or in
/// cross products of directions of length cos θ2 ≥ 1.4e-3) from every bound, far beyond the
/// rounding of the angles' decomposition, so that it never differs from the decomposed angles'
/// comparison with the limits.
const ARC_MARGIN: f64 = 1e-12;

/// One angle's range as a quick test on the direction (cos θ, sin θ) of that angle, read off
/// S_JK without trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Arc {
    /// Every value is within (a range that covers the angle's whole domain).
    All,
    /// Outer angle in (-π, π]: within when the direction lies strictly inside one of the arcs
    /// from (cos a, sin a) to (cos b, sin b), counterclockwise, each at most π wide.
    Directions { n: usize, ends: [[f64; 4]; 2] },
    /// Middle angle in [-π/2, π/2]: within when sin lo < sin θ < sin hi.
    Sines { lo: f64, hi: f64 },
    /// The range holds no value of the domain: never answered "within".
    Never,
}

impl Arc {
    fn outer(lo: f64, hi: f64) -> Arc {
        use std::f64::consts::PI;
        let (lo, hi) = (lo.max(-PI), hi.min(PI));
        if lo <= -PI && hi >= PI {
            return Arc::All;
        }
        if lo >= hi {
            return Arc::Never;
        }
        let end = |a: f64, b: f64| {
            let (sa, ca) = a.sin_cos();
            let (sb, cb) = b.sin_cos();
            [ca, sa, cb, sb]
        };
        if hi - lo <= PI {
            Arc::Directions {
                n: 1,
                ends: [end(lo, hi), [0.0; 4]],
            }
        } else {
            let mid = 0.5 * (lo + hi);
            Arc::Directions {
                n: 2,
                ends: [end(lo, mid), end(mid, hi)],
            }
        }
    }

    fn middle(lo: f64, hi: f64) -> Arc {
        use std::f64::consts::FRAC_PI_2;
        let (lo, hi) = (lo.max(-FRAC_PI_2), hi.min(FRAC_PI_2));
        if lo <= -FRAC_PI_2 && hi >= FRAC_PI_2 {
            Arc::All
        } else if lo >= hi {
            Arc::Never
        } else {
            Arc::Sines {
                lo: lo.sin(),
                hi: hi.sin(),
            }
        }
    }

    /// Whether the angle of direction (x, y) (for an outer angle) or of sine y (for the middle
    /// one) is certainly within the range.
    fn within(&self, x: f64, y: f64) -> bool {
        match self {
            Arc::All => true,
            Arc::Never => false,
            Arc::Sines { lo, hi } => *lo + ARC_MARGIN < y && y < *hi - ARC_MARGIN,
            Arc::Directions { n, ends } => ends[..*n].iter().any(|[ca, sa, cb, sb]| {
                ca * y - sa * x > ARC_MARGIN && cb * y - sb * x < -ARC_MARGIN
            }),
        }
    }
}

/// A joint's range-of-motion limits prepared for a quick test: whether each angle is within
/// its limits, read off S_JK's entries without the decomposition's arc tangents. Made once
/// per simulation ([`LimitArcs::new`]); [`passive`] skips the angles that pass (their limits
/// apply no moment), and a joint's decomposition when all three pass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LimitArcs {
    /// (i, j, k): the sequence's axes; e = ±1 its handedness.
    axes: [usize; 3],
    e: f64,
    /// The three angles' ranges, in the sequence's order.
    arcs: [Arc; 3],
}

impl LimitArcs {
    pub(crate) fn new(l: &AngleLimits) -> LimitArcs {
        let (i, j, k, e) = axes_and_sign(l.sequence);
        let axes = [i, j, k];
        let range = |a: usize| (l.lower[axes[a]], l.upper[axes[a]]);
        LimitArcs {
            axes,
            e,
            arcs: [
                Arc::outer(range(0).0, range(0).1),
                Arc::middle(range(1).0, range(1).1),
                Arc::outer(range(2).0, range(2).1),
            ],
        }
    }

    /// For each angle of the rotation S_JK (in the sequence's order), whether it is certainly
    /// within its limits. The decomposition's angles are θ1 = atan2(-e S_jk, S_kk),
    /// θ2 = atan2(e S_ik, cos θ2), θ3 = atan2(-e S_ij, S_ii) (see [`limit_angles`]): an outer
    /// angle's direction is read off S_JK times cos θ2 > 0. Near the singularity (|sin θ2|
    /// within 1e-6 of 1) all three answer no.
    pub(crate) fn within_each(&self, s: &Matrix3<f64>) -> [bool; 3] {
        let [i, j, k] = self.axes;
        let e = self.e;
        let s2 = e * s[(i, k)];
        let regular = s2.abs() < 1.0 - 1e-6;
        if !regular {
            return [false; 3];
        }
        [
            self.arcs[0].within(s[(k, k)], -e * s[(j, k)]),
            self.arcs[1].within(0.0, s2),
            self.arcs[2].within(s[(i, i)], -e * s[(i, j)]),
        ]
    }
}

/// The angles of S_JK in the Tait-Bryan `sequence` (in its order; only those that `need`
/// names, the others 0) and W⁻¹ (zero within 1e-6 of the singularity, where W cannot be
/// inverted), W the matrix whose columns are the axes of the three rotations in Bj's frame
/// (ω̂ = W θ̇).
///
/// With (i, j, k) the sequence's axes and e = +1 when they are a cyclic order of (X, Y, Z),
/// -1 otherwise, the rotations' axes are e_i, R_i(θ1) e_j = c1 e_j + e s1 e_k and
/// R_i(θ1) R_j(θ2) e_k = e s2 e_i - e s1 c2 e_j + c1 c2 e_k. In (i, j, k) components W is
/// Huston's (11.7) for (α, β) = (e θ1, e θ2), and its sines and cosines are read off S's
/// entries as the decomposition has them: e s1 = -S_jk / c2, c1 = S_kk / c2, e s2 = S_ik,
/// c2 = hypot(S_ii, S_ij) (θ1 = 0 at the singularity).
fn limit_angles(sequence: Sequence, s: &Matrix3<f64>, need: [bool; 3]) -> ([f64; 3], Matrix3<f64>) {
    let (theta, cb) = tait_bryan_angles_unchecked(sequence, s, need);
    let (i, j, k, _) = axes_and_sign(sequence);
    let ax = [i, j, k];
    let sb = s[(i, k)];
    let (sa, ca) = if cb >= SINGULARITY_TOLERANCE {
        (-s[(j, k)] / cb, s[(k, k)] / cb)
    } else {
        (0.0, 1.0)
    };
    // The inverse of Huston (11.7), W = [[1, 0, s2], [0, c1, -s1 c2], [0, s1, c1 c2]] in
    // (i, j, k) components.
    let mut winv_r = Matrix3::zeros();
    if cb > 1e-6 {
        // θ̇2 = c1 ω_j + e s1 ω_k, θ̇3 = (c1 ω_k - e s1 ω_j) / c2, θ̇1 = ω_i - e s2 θ̇3.
        let winv = [
            [1.0, sb * sa / cb, -sb * ca / cb],
            [0.0, ca, sa],
            [0.0, -sa / cb, ca / cb],
        ];
        for r in 0..3 {
            for c in 0..3 {
                winv_r[(r, ax[c])] = winv[r][c];
            }
        }
    }
    (theta, winv_r)
}

/// The passive moments into `tau`, and C_k and K_k into `damping` and `stiffness` when given
/// (see [`add_passive_moments_and_jacobians`]; zero for joints without properties).
/// `arcs[k-1]` (optional), made by [`LimitArcs::new`] from body k's limits, lets the angles
/// well within their limits skip their arc tangents (and a joint whose angles all are, the
/// decomposition).
/// Returns the springs' and the limits' potential energies and the power dissipated
/// ([`PassiveEnergy`]). Allocates nothing.
#[allow(clippy::too_many_arguments)]
pub(crate) fn passive(
    model: &Model,
    cfg: &Configuration,
    y: &[f64],
    props: &[Option<JointProperties>],
    arcs: Option<&[Option<LimitArcs>]>,
    tau: &mut [f64],
    mut damping: Option<&mut [Matrix3<f64>]>,
    mut stiffness: Option<&mut [Matrix3<f64>]>,
) -> PassiveEnergy {
    // Zero for the joints without properties (the others are written below).
    let used = props.len().min(model.len());
    for m in [damping.as_deref_mut(), stiffness.as_deref_mut()]
        .into_iter()
        .flatten()
    {
        for (i, x) in m.iter_mut().enumerate() {
            if i >= used || props[i].is_none() {
                *x = Matrix3::zeros();
            }
        }
    }
    let mut energy = PassiveEnergy::default();
    for (i, p) in props.iter().enumerate().take(model.len()) {
        let Some(p) = p else { continue };
        let s_jk = cfg.S_JK[i];
        let w = Vector3::new(y[3 * i + 3], y[3 * i + 4], y[3 * i + 5]);
        let mut m = Vector3::zeros();
        let mut kmat = Matrix3::zeros();
        if p.stiffness != 0.0 || p.stiffness_cubic != 0.0 {
            // The reference configuration is the usual neutral: skip the products with it.
            let neutral = (p.neutral != Matrix3::identity()).then_some(&p.neutral);
            let phi = match neutral {
                Some(n) => rotation_vector(&(n.transpose() * s_jk)),
                None => rotation_vector(&s_jk),
            };
            let a2 = phi.norm_squared();
            let k = p.stiffness + p.stiffness_cubic * a2;
            let n_phi = neutral.map_or(phi, |n| n * phi);
            m -= n_phi * k;
            energy.spring += 0.5 * p.stiffness * a2 + 0.25 * p.stiffness_cubic * a2 * a2;
            if stiffness.is_some() {
                // S_JN ((k + k3 |φ|²) I + 2 k3 φ φᵀ) S_JNᵀ = (k + k3 |φ|²) I + 2 k3 (S_JN φ)(S_JN φ)ᵀ.
                kmat = Matrix3::identity() * k;
                if p.stiffness_cubic != 0.0 {
                    kmat += n_phi * n_phi.transpose() * (2.0 * p.stiffness_cubic);
                }
            }
        }
        m -= w * p.damping;
        energy.dissipation += p.damping * w.norm_squared();
        let mut c = Matrix3::identity() * p.damping;
        if p.friction != 0.0 {
            let speed = w.norm();
            let ws = p.friction_speed.max(1e-12);
            let th = crate::fast_math::tanh(speed / ws);
            if speed > 0.0 {
                m -= w / speed * (p.friction * th);
                energy.dissipation += p.friction * th * speed;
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
        // The angles not certainly within their limits (all without the quick test); an
        // angle within applies nothing.
        let need = arcs
            .and_then(|a| a.get(i))
            .and_then(|a| a.as_ref())
            .map_or([true; 3], |a| a.within_each(&s_jk).map(|w| !w));
        if let Some(l) = p.limits.as_ref().filter(|_| need.contains(&true)) {
            // S_JK comes from a configuration, whose matrices are rotations.
            let (theta, winv) = limit_angles(l.sequence, &s_jk, need);
            if theta.iter().all(|t| t.is_finite()) {
                let rates = winv * w;
                let axes = l.sequence.axes();
                for a in (0..3).filter(|&a| need[a]) {
                    // The a-th angle of the sequence is the rotation about axis x; `bound` the
                    // limit it is past, `over` = θ - bound (> 0 above, < 0 below).
                    let x = axes[a].index();
                    let (bound, upper) = if theta[a] > l.upper[x] {
                        (l.upper[x], true)
                    } else if theta[a] < l.lower[x] {
                        (l.lower[x], false)
                    } else {
                        continue;
                    };
                    let over = theta[a] - bound;
                    let c_eff = l.damping * limit_damping_ramp(over.abs());
                    let spring = -l.stiffness * over;
                    let free = spring - c_eff * rates[a];
                    let q = if upper { free.min(0.0) } else { free.max(0.0) };
                    energy.limit += 0.5 * l.stiffness * over * over;
                    // The power of Q on θ̇ is Q θ̇; that of the spring alone -dV/dt.
                    energy.dissipation -= (q - spring) * rates[a];
                    if q != 0.0 {
                        // Huston (11.7): ω̂ = W θ̇; Wᵀ M = Q, so the row a of W⁻¹ carries Q_a.
                        let row = winv.row(a).transpose();
                        m += row * q;
                        // Unclamped: the damping acts; -∂(row q)/∂ŷ = c_eff row rowᵀ, and
                        // along a rotation -d(row q)/dt = k_lim row rowᵀ ŷ + ... (the terms
                        // of the row's and c_eff's own rates are left out).
                        let rr = row * row.transpose();
                        c += rr * c_eff;
                        kmat += rr * l.stiffness;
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
        if let Some(k) = stiffness.as_deref_mut() {
            k[i] = kmat;
        }
    }
    energy
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;
    use nalgebra::Rotation3;

    /// The six Tait-Bryan sequences.
    const TAIT_BRYAN: [Sequence; 6] = [
        Sequence::XYZ,
        Sequence::YXZ,
        Sequence::ZXY,
        Sequence::ZYX,
        Sequence::XZY,
        Sequence::YZX,
    ];

    #[test]
    fn spring_is_conservative() {
        // dV/dt along a motion equals minus the power of the spring moments: V(t+h) - V(t-h)
        // over 2h = -τ · y.
        let m = load_builtin("huston-male-50").unwrap();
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
        let m = load_builtin("huston-male-50").unwrap();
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
                        sequence: if k % 2 == 0 {
                            Sequence::XYZ
                        } else {
                            Sequence::YXZ
                        },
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
        let m = load_builtin("huston-male-50").unwrap();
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
                sequence: Sequence::XYZ,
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

    #[test]
    fn stiffness_matrices_are_the_rates_along_a_rotation() {
        // dτ_k/dε along S_JK(ε) = Rot(ε d) S_JK, at rest, is -K_k d (first order in the small
        // offsets from the neutral orientation and past the limits: the terms K leaves out are
        // the moment times the turning of its axis). Springs about a tilted neutral, with cubic
        // stiffening; then limits alone, each angle 1e-4 rad past its bound.
        let m = load_builtin("huston-male-50").unwrap();
        let neutral = crate::rotation::bryant_matrix(0.3, -0.2, 0.5);
        let mut r = crate::test_util::Lcg(41);
        let springs: Vec<Option<JointProperties>> = (0..17)
            .map(|k| {
                Some(JointProperties {
                    neutral,
                    stiffness: 20.0 + k as f64,
                    stiffness_cubic: 40.0,
                    ..Default::default()
                })
            })
            .collect();
        // Limits 1e-4 rad inside `theta` (in `sequence` order) where `past` (per sequence
        // slot) is negative (a lower bound) or positive (an upper bound).
        let limits = |sequence: Sequence, theta: &[f64; 3], past: [f64; 3]| {
            let mut l = AngleLimits {
                lower: [-3.0; 3],
                upper: [3.0; 3],
                stiffness: 300.0,
                damping: 10.0,
                sequence,
            };
            for (a, axis) in sequence.axes().into_iter().enumerate() {
                if past[a] < 0.0 {
                    l.lower[axis.index()] = theta[a] + 1e-4;
                } else if past[a] > 0.0 {
                    l.upper[axis.index()] = theta[a] - 1e-4;
                }
            }
            l
        };
        for case in 0..2 {
            let mut cfg = Configuration::from_coordinates(&m, &r.vec(54, 0.6)).unwrap();
            let mut props = springs.clone();
            for i in 0..17 {
                if case == 0 {
                    let small = Vector3::new(r.next(), r.next(), r.next()) * 1e-4;
                    cfg.S_JK[i] = neutral * Rotation3::new(small).into_inner();
                } else {
                    let sequence = TAIT_BRYAN[i % 6];
                    let t = crate::rotation::body_fixed_angles_unchecked(sequence, &cfg.S_JK[i]).0;
                    // One or two of the three angles past a bound (with all three, Σ w_a
                    // (W⁻¹)_a = I would hide errors in the single terms).
                    let mut past = [0.0; 3];
                    past[i % 3] = r.next();
                    if i % 2 == 1 {
                        past[(i + 1) % 3] = r.next();
                    }
                    props[i] = Some(JointProperties {
                        limits: Some(limits(sequence, &t, past)),
                        ..Default::default()
                    });
                }
            }
            let y = vec![0.0; 54];
            let mut tau = vec![0.0; 54];
            let (mut c, mut k) = (vec![Matrix3::zeros(); 17], vec![Matrix3::zeros(); 17]);
            add_passive_moments_and_jacobians(&m, &cfg, &y, &props, &mut tau, &mut c, &mut k);
            let eps = 1e-7;
            for i in 0..17 {
                let d = Vector3::new(r.next(), r.next(), r.next());
                let at = |e: f64| {
                    let mut c2 = cfg.clone();
                    c2.S_JK[i] = Rotation3::new(d * e).into_inner() * cfg.S_JK[i];
                    let mut t = vec![0.0; 54];
                    add_passive_moments(&m, &c2, &y, &props, &mut t);
                    Vector3::new(t[3 * i + 3], t[3 * i + 4], t[3 * i + 5])
                };
                let fd = (at(eps) - at(-eps)) / (2.0 * eps);
                let expected = -k[i] * d;
                assert!(
                    (fd - expected).norm() < 2e-3 * expected.norm(),
                    "case {case} body {}: {fd} vs {expected}",
                    i + 1
                );
                assert!(expected.norm() > 1.0, "case {case} body {}", i + 1);
            }
        }
    }

    #[test]
    fn a_knee_flexed_past_ninety_degrees_is_limited_about_its_flexion_axis() {
        // A knee (body 13) flexed 120° about Y, range [0, 140]° in flexion and ±5°, ±10°
        // elsewhere: within its range with limits in Y, X, Z order. In Huston's X, Y, Z order
        // the same rotation reads α = γ = 180°, β = 60°, past the α and γ limits.
        let m = load_builtin("huston-male-50").unwrap();
        let limits = |sequence| AngleLimits {
            lower: [-5f64.to_radians(), 0.0, -10f64.to_radians()],
            upper: [5f64.to_radians(), 140f64.to_radians(), 10f64.to_radians()],
            stiffness: 300.0,
            damping: 0.0,
            sequence,
        };
        let moment = |sequence, flexion: f64| {
            let mut props = vec![None; 17];
            props[12] = Some(JointProperties {
                limits: Some(limits(sequence)),
                ..Default::default()
            });
            let mut cfg = Configuration::from_coordinates(&m, &[0.0; 54]).unwrap();
            cfg.S_JK[12] = crate::rotation::Axis::Y.rotation_matrix(flexion.to_radians());
            let mut tau = vec![0.0; 54];
            add_passive_moments(&m, &cfg, &[0.0; 54], &props, &mut tau);
            Vector3::new(tau[39], tau[40], tau[41])
        };
        assert_eq!(moment(Sequence::YXZ, 120.0), Vector3::zeros());
        assert!(moment(Sequence::XYZ, 120.0).norm() > 100.0);
        // 10° past the flexion limit: 300 N m/rad back about Y.
        let back = moment(Sequence::YXZ, 150.0);
        let expected = Vector3::new(0.0, -300.0 * 10f64.to_radians(), 0.0);
        assert!((back - expected).norm() < 1e-9, "{back}");
    }

    #[test]
    fn the_quick_limit_test_changes_nothing() {
        // With and without the prepared arcs, moments, C and K are identical, bit for bit, on
        // random postures and random limits of every sequence (narrow, wide, one-sided, beyond
        // the angles' domains); and the quick test does answer "within" for all three angles,
        // for none and for some (then only the others are decomposed).
        use std::f64::consts::PI;
        let m = load_builtin("huston-male-50").unwrap();
        let mut r = crate::test_util::Lcg(7);
        let (mut within, mut not_within, mut partly) = (0, 0, 0);
        for trial in 0..400 {
            let props: Vec<Option<JointProperties>> = (0..17)
                .map(|k| {
                    let mut lower = [0.0; 3];
                    let mut upper = [0.0; 3];
                    for a in 0..3 {
                        let c = [0.2, 0.5, 1.2][trial % 3] * PI * r.next();
                        let w = (1.0 + r.next()) * [0.8, 1.5, 3.5][(k + a + trial) % 3];
                        lower[a] = if r.next() > 0.8 {
                            f64::NEG_INFINITY
                        } else {
                            c - w
                        };
                        upper[a] = if r.next() > 0.8 { f64::INFINITY } else { c + w };
                    }
                    Some(JointProperties {
                        damping: 0.5,
                        limits: Some(AngleLimits {
                            lower,
                            upper,
                            stiffness: 300.0,
                            damping: 10.0,
                            sequence: TAIT_BRYAN[(k + trial) % 6],
                        }),
                        ..Default::default()
                    })
                })
                .collect();
            let arcs: Vec<Option<LimitArcs>> = props
                .iter()
                .map(|p| p.and_then(|p| p.limits).map(|l| LimitArcs::new(&l)))
                .collect();
            let scale = [0.3, 1.0, 3.0][trial % 3];
            let cfg = Configuration::from_coordinates(&m, &r.vec(54, scale)).unwrap();
            let y = r.vec(54, 1.0);
            let run = |arcs: Option<&[Option<LimitArcs>]>| {
                let mut tau = vec![0.0; 54];
                let mut c = vec![Matrix3::zeros(); 17];
                let mut k = vec![Matrix3::zeros(); 17];
                passive(
                    &m,
                    &cfg,
                    &y,
                    &props,
                    arcs,
                    &mut tau,
                    Some(&mut c),
                    Some(&mut k),
                );
                (tau, c, k)
            };
            assert_eq!(run(None), run(Some(&arcs)), "trial {trial}");
            for (a, s) in arcs.iter().zip(&cfg.S_JK) {
                match a.unwrap().within_each(s).iter().filter(|&&w| w).count() {
                    3 => within += 1,
                    0 => not_within += 1,
                    _ => partly += 1,
                }
            }
        }
        assert!(
            within > 1000 && not_within > 200 && partly > 1000,
            "{within} {not_within} {partly}"
        );
    }

    #[test]
    fn rotation_vectors_are_accurate_at_every_angle() {
        // φ of Rot(a θ) is a θ to rounding, from 1e-12 rad (where acos of the trace gives 0)
        // through π.
        use std::f64::consts::PI;
        let mut r = crate::test_util::Lcg(3);
        for _ in 0..200 {
            let a = Vector3::new(r.next(), r.next(), r.next()).normalize();
            for theta in [
                1e-12,
                1e-9,
                1e-6,
                1e-3,
                0.5,
                2.0,
                2.7,
                3.0,
                PI - 1e-6,
                PI - 1e-9,
            ] {
                let rot = Rotation3::new(a * theta).into_inner();
                let phi = rotation_vector(&rot);
                let err = (phi - a * theta).norm();
                let bound = if theta > 3.0 {
                    1e-8
                } else {
                    1e-15 * theta.max(1e-3) * 10.0
                };
                assert!(err <= bound, "θ {theta}: error {err:e} (bound {bound:e})");
            }
            assert_eq!(rotation_vector(&Matrix3::identity()), Vector3::zeros());
            let half = rotation_vector(&Rotation3::new(a * PI).into_inner());
            assert!(
                (half.norm() - PI).abs() < 1e-12 && half.normalize().dot(&a).abs() > 1.0 - 1e-12
            );
        }
    }
}
