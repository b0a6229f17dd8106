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
    /// Damping beyond a limit, N m s/rad, in full from `LIMIT_DAMPING_DEPTH` past it (it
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
        let joint = model.layout().joint(i + 1);
        let w = Vector3::from_column_slice(&y[joint.clone()]);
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
        for (t, mk) in tau[joint].iter_mut().zip(m.iter()) {
            *t += mk;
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
mod tests;
