//! Rotations: Bryant (dextral) angles, the twelve Euler/Bryant angle sequences, and unit
//! quaternions.
//!
//! # Frames and the meaning of a rotation matrix
//!
//! A transformation matrix `S_JK` (Huston's S_JK) maps components in body K's frame to
//! components in body J's frame: `v_J = S_JK * v_K`. Its columns are the unit vectors
//! nk1, nk2, nk3 expressed in J's frame. Equivalently, `S_JK` is the active rotation that carries
//! the axes nj1, nj2, nj3 onto nk1, nk2, nk3, written in J's frame. The elementary rotations are
//! the usual right-handed ones, for example
//!
//! ```text
//! Rx(a) = [1  0   0 ]    Ry(b) = [ cb 0 sb]    Rz(c) = [c  -s  0]
//!         [0  ca -sa]            [ 0  1 0 ]            [s   c  0]
//!         [0  sa  ca]            [-sb 0 cb]            [0   0  1]
//! ```
//!
//! # Bryant (dextral) angles
//!
//! Huston's orientation angles αk, βk, γk of Bk in Bj are successive right-handed rotations
//! about nk1, nk2, nk3: first about the body x axis, then the (new) body y axis, then the (new)
//! body z axis. Hence `S_JK = Rx(α) Ry(β) Rz(γ)` (Huston 11.30, 11.33). This is the sequence
//! [`Sequence::XYZ`] with [`Convention::BodyFixed`]; [`bryant_matrix`] and [`bryant_angles`] are
//! shortcuts for it.
//!
//! # Sequences and conventions
//!
//! A [`Sequence`] names three axes `a1 a2 a3`, with angles `[θ1, θ2, θ3]` in radians.
//!
//! * [`Convention::BodyFixed`] (intrinsic): rotate by θ1 about a1 of the body, then by θ2 about
//!   the body's new a2, then by θ3 about its new a3: `S = R_a1(θ1) R_a2(θ2) R_a3(θ3)`.
//! * [`Convention::SpaceFixed`] (extrinsic): rotate by θ1 about the fixed a1, then by θ2 about
//!   the fixed a2, then by θ3 about the fixed a3: `S = R_a3(θ3) R_a2(θ2) R_a1(θ1)`.
//!
//! So the body-fixed sequence `abc` with angles `[p, q, r]` is the same rotation as the
//! space-fixed sequence `cba` with angles `[r, q, p]`.
//!
//! # Ranges returned by the decompositions
//!
//! * θ1 and θ3 are in [-π, π].
//! * θ2 (the middle angle) is in [-π/2, π/2] for the Tait-Bryan sequences (three different axes)
//!   and in [0, π] for the proper Euler sequences (first and last axis the same).
//!
//! # Singularities (gimbal lock)
//!
//! A decomposition is singular when |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler) is below a
//! tolerance, [`SINGULARITY_TOLERANCE`] by default: there only a combination of θ1 and θ3 is
//! determined by the matrix. [`angles_from_matrix`] then returns [`RotationError::Singular`];
//! [`angles_from_matrix_lenient`] returns one valid decomposition, with the first angle set to 0,
//! and a [`Singularity`] record for reporting. Simulations should integrate rotations
//! (quaternions or matrices) and only report angles.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Default singularity tolerance: a decomposition is reported as singular (gimbal lock) when
/// |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler) is below this value. Dimensionless.
///
/// Near the singularity the first and third angles are ill-conditioned: an error ε in the matrix
/// gives an error of about ε / |cos θ2| (or ε / |sin θ2|) radians in them. With f64 input
/// (ε ≈ 1e-16) and this tolerance, the angles returned are good to about 1e-7 rad at worst.
pub const SINGULARITY_TOLERANCE: f64 = 1e-9;

/// Tolerance used to accept a matrix as a rotation: every entry of `Sᵀ S − I` must be at most
/// this in magnitude, and `det S` must be within this of +1. Dimensionless.
pub const ORTHONORMALITY_TOLERANCE: f64 = 1e-9;

/// Errors from the rotation functions. No function in this module panics; bad input ends here.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum RotationError {
    /// The angles asked for are at or near gimbal lock: the middle angle makes |cos θ2|
    /// (Tait-Bryan) or |sin θ2| (proper Euler) smaller than the tolerance, so the first and
    /// third angles are not separately determined.
    #[error(
        "{sequence} {convention} angles are at or near gimbal lock: middle angle {middle_angle} rad \
         gives |{trig}(middle angle)| = {margin:e}, below the tolerance {tolerance:e}, so the first \
         and third angles are not separately determined; use angles_from_matrix_lenient for one \
         valid decomposition (first angle set to 0), choose a sequence whose singularity is away \
         from this orientation, or keep the orientation as a quaternion or matrix",
        trig = if sequence.is_proper_euler() { "sin" } else { "cos" }
    )]
    Singular {
        /// The angle sequence that was asked for.
        sequence: Sequence,
        /// Body-fixed or space-fixed.
        convention: Convention,
        /// The middle angle θ2 found (radians): near ±π/2 (Tait-Bryan) or 0 or π (proper Euler).
        middle_angle: f64,
        /// |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler), dimensionless.
        margin: f64,
        /// The tolerance `margin` was compared with, dimensionless.
        tolerance: f64,
    },
    /// The input matrix is not a proper rotation (non-finite, not orthonormal, or a reflection).
    #[error(
        "not a rotation matrix: {reason}; a transformation matrix must have finite entries, \
         orthonormal columns (to {ORTHONORMALITY_TOLERANCE:e}) and determinant +1"
    )]
    NotARotation {
        /// What was wrong, with the measured value.
        reason: String,
    },
    /// An input value that must be a finite number was not.
    #[error("{what} must be finite, got {value}")]
    NonFinite {
        /// Which input, by name.
        what: &'static str,
        /// The value given.
        value: f64,
    },
    /// A singularity tolerance was negative or not finite.
    #[error("singularity tolerance must be finite and non-negative, got {tolerance}")]
    InvalidTolerance {
        /// The tolerance given.
        tolerance: f64,
    },
    /// A text did not name one of the twelve sequences.
    #[error(
        "unknown rotation sequence {text:?}: expected three axis letters, one of XYZ XZY YXZ YZX \
         ZXY ZYX (Tait-Bryan) or XYX XZX YXY YZY ZXZ ZYZ (proper Euler), in either case"
    )]
    UnknownSequence {
        /// The text given.
        text: String,
    },
    /// A text did not name a convention.
    #[error(
        "unknown rotation convention {text:?}: expected body-fixed (also: body, intrinsic) or \
         space-fixed (also: space, extrinsic)"
    )]
    UnknownConvention {
        /// The text given.
        text: String,
    },
}

mod axes;
pub use axes::{Axis, Convention, Sequence};

/// A record that a decomposition was made at or near gimbal lock, returned by
/// [`angles_from_matrix_lenient`] for reporting.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Singularity {
    /// The angle sequence decomposed.
    pub sequence: Sequence,
    /// Body-fixed or space-fixed.
    pub convention: Convention,
    /// The middle angle θ2 found, radians.
    pub middle_angle: f64,
    /// |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler), dimensionless.
    pub margin: f64,
    /// The tolerance `margin` fell below, dimensionless.
    pub tolerance: f64,
}

impl From<Singularity> for RotationError {
    fn from(s: Singularity) -> Self {
        RotationError::Singular {
            sequence: s.sequence,
            convention: s.convention,
            middle_angle: s.middle_angle,
            margin: s.margin,
            tolerance: s.tolerance,
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Angles to matrices and quaternions
// ---------------------------------------------------------------------------------------------

/// The transformation matrix `S_JK` (Huston's S_JK) of Huston's dextral (Bryant) angles
/// α, β, γ (radians) of Bk relative to Bj: `S_JK = Rx(α) Ry(β) Rz(γ)`, mapping K-frame
/// components to J-frame components, `v_J = S_JK v_K`.
pub fn bryant_matrix(alpha: f64, beta: f64, gamma: f64) -> Matrix3<f64> {
    // Huston (11.30), (11.33)
    Axis::X.rotation_matrix(alpha) * Axis::Y.rotation_matrix(beta) * Axis::Z.rotation_matrix(gamma)
}

/// Huston's dextral (Bryant) angles `[α, β, γ]` (radians) of a transformation matrix
/// `S_JK = Rx(α) Ry(β) Rz(γ)` (Huston 11.30, 11.33). Same as
/// `angles_from_matrix(Sequence::XYZ, Convention::BodyFixed, s_jk)`: α, γ in [-π, π],
/// β in [-π/2, π/2].
///
/// # Errors
/// [`RotationError::NotARotation`] if `s_jk` is not a rotation; [`RotationError::Singular`] if
/// |cos β| < [`SINGULARITY_TOLERANCE`].
pub fn bryant_angles(s_jk: &Matrix3<f64>) -> Result<[f64; 3], RotationError> {
    angles_from_matrix(Sequence::XYZ, Convention::BodyFixed, s_jk)
}

/// The transformation matrix `S_JK` (K components to J components) of the angles
/// `[θ1, θ2, θ3]` (radians) of `sequence` in `convention`: body-fixed
/// `R_a1(θ1) R_a2(θ2) R_a3(θ3)`, space-fixed `R_a3(θ3) R_a2(θ2) R_a1(θ1)`.
///
/// Non-finite angles give non-finite entries (no panic).
pub fn matrix_from_angles(
    sequence: Sequence,
    convention: Convention,
    angles: [f64; 3],
) -> Matrix3<f64> {
    let [a1, a2, a3] = sequence.axes();
    let r1 = a1.rotation_matrix(angles[0]);
    let r2 = a2.rotation_matrix(angles[1]);
    let r3 = a3.rotation_matrix(angles[2]);
    match convention {
        Convention::BodyFixed => r1 * r2 * r3,
        Convention::SpaceFixed => r3 * r2 * r1,
    }
}

/// The unit quaternion `q_JK` of the angles `[θ1, θ2, θ3]` (radians) of `sequence` in
/// `convention`; `q_JK.to_rotation_matrix()` is [`matrix_from_angles`] of the same arguments,
/// i.e. it rotates K-frame components into J-frame components.
pub fn quaternion_from_angles(
    sequence: Sequence,
    convention: Convention,
    angles: [f64; 3],
) -> UnitQuaternion<f64> {
    let [a1, a2, a3] = sequence.axes();
    let q1 = a1.rotation_quaternion(angles[0]);
    let q2 = a2.rotation_quaternion(angles[1]);
    let q3 = a3.rotation_quaternion(angles[2]);
    match convention {
        Convention::BodyFixed => q1 * q2 * q3,
        Convention::SpaceFixed => q3 * q2 * q1,
    }
}

// ---------------------------------------------------------------------------------------------
// Validation and matrices to angles
// ---------------------------------------------------------------------------------------------

/// Checks that `s` is a proper rotation matrix: finite entries, `|Sᵀ S − I|` at most
/// [`ORTHONORMALITY_TOLERANCE`] entry by entry, and `det S` within that tolerance of +1.
///
/// # Errors
/// [`RotationError::NotARotation`], saying which rule failed and by how much.
pub fn check_rotation_matrix(s: &Matrix3<f64>) -> Result<(), RotationError> {
    // The six distinct entries of SᵀS - I (column norms and dot products), without forming
    // the product: this check runs on every dynamics call.
    let (c0, c1, c2) = (s.column(0), s.column(1), s.column(2));
    let defect = [
        (c0.dot(&c0) - 1.0).abs(),
        (c1.dot(&c1) - 1.0).abs(),
        (c2.dot(&c2) - 1.0).abs(),
        c0.dot(&c1).abs(),
        c0.dot(&c2).abs(),
        c1.dot(&c2).abs(),
    ]
    .into_iter()
    .fold(0.0, f64::max);
    let det = c0.dot(&c1.cross(&c2));
    // A non-finite entry makes det NaN or a column norm infinite, so this one test passes only
    // finite rotations; the reason is worked out after.
    if defect <= ORTHONORMALITY_TOLERANCE && (det - 1.0).abs() <= ORTHONORMALITY_TOLERANCE {
        return Ok(());
    }
    let reason = if let Some(bad) = s.iter().find(|x| !x.is_finite()) {
        format!("it has a non-finite entry ({bad})")
    } else if defect > ORTHONORMALITY_TOLERANCE {
        format!("its columns are not orthonormal (largest entry of SᵀS − I is {defect:e})")
    } else {
        format!("its determinant is {det}, not +1 (a reflection?)")
    };
    Err(RotationError::NotARotation { reason })
}

/// The unit quaternion `q_JK` of a transformation matrix `S_JK` (checked first), such that
/// `q_JK.to_rotation_matrix() == S_JK`. The sign of a quaternion is not unique (`q` and `-q`
/// are the same rotation); nalgebra's choice is returned.
///
/// # Errors
/// [`RotationError::NotARotation`] if `s_jk` is not a rotation.
pub fn quaternion_from_matrix(s_jk: &Matrix3<f64>) -> Result<UnitQuaternion<f64>, RotationError> {
    check_rotation_matrix(s_jk)?;
    Ok(UnitQuaternion::from_rotation_matrix(
        &Rotation3::from_matrix_unchecked(*s_jk),
    ))
}

/// The angles `[θ1, θ2, θ3]` (radians) of `sequence` in `convention` whose matrix is `s`
/// (a transformation matrix `S_JK`), with the default tolerance [`SINGULARITY_TOLERANCE`].
///
/// Ranges: θ1, θ3 in [-π, π]; θ2 in [-π/2, π/2] (Tait-Bryan) or [0, π] (proper Euler). Within
/// those ranges, away from the singularity, the decomposition is unique.
///
/// # Errors
/// [`RotationError::NotARotation`] if `s` is not a rotation; [`RotationError::Singular`] if
/// |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler) is below the tolerance.
pub fn angles_from_matrix(
    sequence: Sequence,
    convention: Convention,
    s: &Matrix3<f64>,
) -> Result<[f64; 3], RotationError> {
    angles_from_matrix_with_tolerance(sequence, convention, s, SINGULARITY_TOLERANCE)
}

/// As [`angles_from_matrix`], with the singularity tolerance given: the decomposition is
/// singular when |cos θ2| (Tait-Bryan) or |sin θ2| (proper Euler) is below `tolerance`
/// (dimensionless, finite, ≥ 0; 0 reports only an exact singularity).
///
/// # Errors
/// [`RotationError::InvalidTolerance`], [`RotationError::NotARotation`] or
/// [`RotationError::Singular`].
pub fn angles_from_matrix_with_tolerance(
    sequence: Sequence,
    convention: Convention,
    s: &Matrix3<f64>,
    tolerance: f64,
) -> Result<[f64; 3], RotationError> {
    let (angles, singularity) =
        angles_from_matrix_lenient_with_tolerance(sequence, convention, s, tolerance)?;
    match singularity {
        Some(record) => Err(record.into()),
        None => Ok(angles),
    }
}

/// The angles `[θ1, θ2, θ3]` (radians) of `sequence` in `convention` whose matrix is `s`, which
/// does not fail at gimbal lock: there (|cos θ2| or |sin θ2| below [`SINGULARITY_TOLERANCE`]) the
/// first angle θ1 is set to 0, θ3 is chosen so the angles reproduce `s`, and a [`Singularity`]
/// record is returned beside them. Elsewhere the result equals [`angles_from_matrix`] and the
/// record is `None`. Ranges as for [`angles_from_matrix`].
///
/// Within the tolerance band but not exactly at the singularity, the matrix of the returned
/// angles differs from `s` by at most about the tolerance.
///
/// # Errors
/// [`RotationError::NotARotation`] if `s` is not a rotation.
pub fn angles_from_matrix_lenient(
    sequence: Sequence,
    convention: Convention,
    s: &Matrix3<f64>,
) -> Result<([f64; 3], Option<Singularity>), RotationError> {
    angles_from_matrix_lenient_with_tolerance(sequence, convention, s, SINGULARITY_TOLERANCE)
}

/// As [`angles_from_matrix_lenient`], with the singularity tolerance given (dimensionless,
/// finite, ≥ 0).
///
/// # Errors
/// [`RotationError::InvalidTolerance`] or [`RotationError::NotARotation`].
pub fn angles_from_matrix_lenient_with_tolerance(
    sequence: Sequence,
    convention: Convention,
    s: &Matrix3<f64>,
    tolerance: f64,
) -> Result<([f64; 3], Option<Singularity>), RotationError> {
    if !(tolerance.is_finite() && tolerance >= 0.0) {
        return Err(RotationError::InvalidTolerance { tolerance });
    }
    check_rotation_matrix(s)?;
    let (angles, margin) = match convention {
        Convention::BodyFixed => decompose_body_fixed(sequence, s, tolerance, FreeAngle::First),
        Convention::SpaceFixed => {
            // Space-fixed a1 a2 a3 with [θ1, θ2, θ3] is body-fixed a3 a2 a1 with [θ3, θ2, θ1].
            // At the singularity, zero the body-fixed third angle, which is our θ1.
            let ([t3, t2, t1], margin) =
                decompose_body_fixed(sequence.reversed(), s, tolerance, FreeAngle::Third);
            ([t1, t2, t3], margin)
        }
    };
    let singularity = (margin < tolerance).then_some(Singularity {
        sequence,
        convention,
        middle_angle: angles[1],
        margin,
        tolerance,
    });
    Ok((angles, singularity))
}

/// The angles `[θ1, θ2, θ3]` (radians) of `sequence` in `convention` of the rotation `q_JK`.
/// Ranges as for [`angles_from_matrix`].
///
/// # Errors
/// As [`angles_from_matrix`]; a quaternion with non-finite parts is [`RotationError::NotARotation`].
pub fn angles_from_quaternion(
    sequence: Sequence,
    convention: Convention,
    q_jk: &UnitQuaternion<f64>,
) -> Result<[f64; 3], RotationError> {
    angles_from_matrix(sequence, convention, q_jk.to_rotation_matrix().matrix())
}

/// Which angle to set to zero at a singularity.
#[derive(Clone, Copy)]
enum FreeAngle {
    First,
    Third,
}

/// The body-fixed `sequence` angles of a matrix known to be a rotation (e.g. one made from a
/// unit quaternion), without checking it: those of [`angles_from_matrix_lenient`] with
/// `Convention::BodyFixed` (the first angle zero within [`SINGULARITY_TOLERANCE`] of the
/// singularity), in the sequence's order, and the margin (|cos| of the middle angle for
/// Tait-Bryan sequences). For hot loops; anything else should use the checked functions.
pub(crate) fn body_fixed_angles_unchecked(sequence: Sequence, s: &Matrix3<f64>) -> ([f64; 3], f64) {
    decompose_body_fixed(sequence, s, SINGULARITY_TOLERANCE, FreeAngle::First)
}

/// [`body_fixed_angles_unchecked`] of a Tait-Bryan `sequence`, computing only the angles that
/// `need` names (the others are 0; the margin always): the same operations, so the same
/// numbers, without the arc tangents of angles nobody looks at.
pub(crate) fn tait_bryan_angles_unchecked(
    sequence: Sequence,
    s: &Matrix3<f64>,
    need: [bool; 3],
) -> ([f64; 3], f64) {
    tait_bryan(sequence, s, SINGULARITY_TOLERANCE, FreeAngle::First, need)
}

/// Decomposes a rotation matrix `m = R_a1(t1) R_a2(t2) R_a3(t3)` (body-fixed `sequence`).
/// Returns the angles and the margin |cos t2| (Tait-Bryan) or |sin t2| (proper Euler). When the
/// margin is below `tolerance`, the angle named by `free` is set to zero and the other outer
/// angle solved from the entries that stay well defined at the singularity.
///
/// The formulas are written once for all sequences with the axis indices i = a1, j = a2, k the
/// remaining axis, and the sign e = +1 when (i, j, k) is a cyclic permutation of (0, 1, 2),
/// otherwise -1. For XYZ (i, j, k = 0, 1, 2, e = +1) they are those read off Huston (11.33):
/// sin β = S13, tan α = -S23 / S33, tan γ = -S12 / S11.
fn decompose_body_fixed(
    sequence: Sequence,
    m: &Matrix3<f64>,
    tolerance: f64,
    free: FreeAngle,
) -> ([f64; 3], f64) {
    if sequence.is_tait_bryan() {
        return tait_bryan(sequence, m, tolerance, free, [true; 3]);
    }
    let (i, j, k, e) = axes_and_sign(sequence);
    let r = |row: usize, col: usize| m[(row, col)];
    // Row i is [c2, s2 s3, e s2 c3] in columns (i, j, k).
    let sin_middle = r(i, j).hypot(r(i, k));
    let t2 = sin_middle.atan2(r(i, i));
    let (t1, t3) = if sin_middle >= tolerance {
        (r(j, i).atan2(-e * r(k, i)), r(i, j).atan2(e * r(i, k)))
    } else {
        match free {
            FreeAngle::First => (0.0, (-e * r(j, k)).atan2(r(j, j))),
            FreeAngle::Third => ((e * r(k, j)).atan2(r(j, j)), 0.0),
        }
    };
    ([t1, t2, t3], sin_middle)
}

/// The axis indices (i, j, k) of a sequence's first two axes and the remaining one, and the
/// sign e = +1 when (i, j, k) is a cyclic permutation of (0, 1, 2), otherwise -1.
pub(crate) fn axes_and_sign(sequence: Sequence) -> (usize, usize, usize, f64) {
    let [first, second, _] = sequence.axes();
    let i = first.index();
    let j = second.index();
    let e = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
    (i, j, 3 - i - j, e)
}

/// The Tait-Bryan case of [`decompose_body_fixed`], computing only the angles that `need`
/// names (the others 0).
fn tait_bryan(
    sequence: Sequence,
    m: &Matrix3<f64>,
    tolerance: f64,
    free: FreeAngle,
    need: [bool; 3],
) -> ([f64; 3], f64) {
    let (i, j, k, e) = axes_and_sign(sequence);
    let r = |row: usize, col: usize| m[(row, col)];
    let angle = |a: usize, y: f64, x: f64| {
        if need[a] {
            crate::fast_math::atan2(y, x)
        } else {
            0.0
        }
    };
    // Row i is [c2 c3, -e c2 s3, e s2] in columns (i, j, k); the entries of a rotation are
    // at most 1, so the square root of the sum of squares neither overflows nor underflows
    // where it matters (hypot's care costs more than the rest of the decomposition).
    let cos_middle = (r(i, i) * r(i, i) + r(i, j) * r(i, j)).sqrt();
    let t2 = angle(1, e * r(i, k), cos_middle);
    let (t1, t3) = if cos_middle >= tolerance {
        (
            angle(0, -e * r(j, k), r(k, k)),
            angle(2, -e * r(i, j), r(i, i)),
        )
    } else {
        match free {
            FreeAngle::First => (0.0, angle(2, e * r(j, i), r(j, j))),
            FreeAngle::Third => (angle(0, e * r(k, j), r(j, j)), 0.0),
        }
    };
    ([t1, t2, t3], cos_middle)
}

// ---------------------------------------------------------------------------------------------
// Kinematic equations for Bryant angles
// ---------------------------------------------------------------------------------------------

/// The matrix `W(α, β)` of Huston (11.7) relating the rates of the dextral angles to the
/// angular velocity ω̂k of Bk relative to Bj, in Bj's frame (`w_JK_J`, rad/s):
/// `ω̂ = W [α̇, β̇, γ̇]ᵀ` with
///
/// ```text
/// W = [1   0    sβ   ]
///     [0   cα  -sα cβ]
///     [0   sα   cα cβ]
/// ```
///
/// `alpha`, `beta` in radians; W is dimensionless. Its determinant is cos β.
pub fn bryant_rate_matrix(alpha: f64, beta: f64) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    // Huston (11.7)
    Matrix3::new(1.0, 0.0, sb, 0.0, ca, -sa * cb, 0.0, sa, ca * cb)
}

/// The time derivative `dW/dt` of [`bryant_rate_matrix`] for angles `alpha`, `beta` (rad) and
/// their rates `alpha_dot`, `beta_dot` (rad/s); units 1/s. With it the relative angular
/// acceleration in Bj's frame is `W θ̈ + (dW/dt) θ̇`.
pub fn bryant_rate_matrix_derivative(
    alpha: f64,
    beta: f64,
    alpha_dot: f64,
    beta_dot: f64,
) -> Matrix3<f64> {
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    // d/dt of Huston (11.7), term by term.
    Matrix3::new(
        0.0,
        0.0,
        cb * beta_dot,
        0.0,
        -sa * alpha_dot,
        -ca * cb * alpha_dot + sa * sb * beta_dot,
        0.0,
        ca * alpha_dot,
        -sa * cb * alpha_dot - ca * sb * beta_dot,
    )
}

/// The angular velocity ω̂k of Bk relative to Bj, in Bj's frame (`w_JK_J`, rad/s), from the
/// dextral angles `alpha`, `beta` (rad) and the angle rates `[α̇, β̇, γ̇]` (rad/s):
/// ω̂1 = α̇ + γ̇ sβ, ω̂2 = β̇ cα − γ̇ sα cβ, ω̂3 = β̇ sα + γ̇ cα cβ (Huston 11.7).
pub fn bryant_rates_to_angular_velocity(
    alpha: f64,
    beta: f64,
    angle_rates: &Vector3<f64>,
) -> Vector3<f64> {
    // Huston (11.4), (11.7)
    bryant_rate_matrix(alpha, beta) * angle_rates
}

/// The dextral angle rates `[α̇, β̇, γ̇]` (rad/s) from the angles `alpha`, `beta` (rad) and the
/// angular velocity ω̂k of Bk relative to Bj in Bj's frame (`w_jk_j`, i.e. `w_JK_J`, rad/s): the
/// inverse of Huston (11.7),
///
/// ```text
/// γ̇ = (−sα ω̂2 + cα ω̂3) / cβ,   β̇ = cα ω̂2 + sα ω̂3,   α̇ = ω̂1 − γ̇ sβ.
/// ```
///
/// # Errors
/// [`RotationError::NonFinite`] for a non-finite input; [`RotationError::Singular`] (sequence
/// XYZ, body-fixed) when |cos β| < [`SINGULARITY_TOLERANCE`], where the rates are not
/// determined by ω̂.
pub fn angular_velocity_to_bryant_rates(
    alpha: f64,
    beta: f64,
    w_jk_j: &Vector3<f64>,
) -> Result<Vector3<f64>, RotationError> {
    let inputs = [
        ("alpha", alpha),
        ("beta", beta),
        ("angular velocity component 1", w_jk_j[0]),
        ("angular velocity component 2", w_jk_j[1]),
        ("angular velocity component 3", w_jk_j[2]),
    ];
    if let Some(&(what, value)) = inputs.iter().find(|(_, v)| !v.is_finite()) {
        return Err(RotationError::NonFinite { what, value });
    }
    let (sa, ca) = alpha.sin_cos();
    let (sb, cb) = beta.sin_cos();
    if cb.abs() < SINGULARITY_TOLERANCE {
        return Err(RotationError::Singular {
            sequence: Sequence::XYZ,
            convention: Convention::BodyFixed,
            middle_angle: beta,
            margin: cb.abs(),
            tolerance: SINGULARITY_TOLERANCE,
        });
    }
    let gamma_dot = (-sa * w_jk_j[1] + ca * w_jk_j[2]) / cb;
    let beta_dot = ca * w_jk_j[1] + sa * w_jk_j[2];
    let alpha_dot = w_jk_j[0] - gamma_dot * sb;
    Ok(Vector3::new(alpha_dot, beta_dot, gamma_dot))
}

#[cfg(test)]
mod tests;
