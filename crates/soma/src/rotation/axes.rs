//! Coordinate axes, the twelve angle sequences and the two conventions (body-fixed, space-fixed)
//! of the rotation decompositions (see [`crate::rotation`]).

use super::RotationError;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

// ---------------------------------------------------------------------------------------------
// Axes
// ---------------------------------------------------------------------------------------------

/// A coordinate axis of a frame: X (n·1), Y (n·2) or Z (n·3) in Huston's unit vector notation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    /// The first axis, n·1.
    X,
    /// The second axis, n·2.
    Y,
    /// The third axis, n·3.
    Z,
}

impl Axis {
    /// Index of the axis in a 3-vector: X = 0, Y = 1, Z = 2.
    pub const fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// The unit vector along this axis, in the frame the axis belongs to.
    pub fn unit_vector(self) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        v[self.index()] = 1.0;
        v
    }

    /// The elementary right-handed rotation matrix by `angle` (radians) about this axis, e.g.
    /// `Rx(a) = [[1,0,0],[0,c,-s],[0,s,c]]`. As a transformation matrix it maps components in
    /// the rotated frame to components in the original frame.
    pub fn rotation_matrix(self, angle: f64) -> Matrix3<f64> {
        let (s, c) = angle.sin_cos();
        match self {
            Axis::X => Matrix3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c),
            Axis::Y => Matrix3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c),
            Axis::Z => Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0),
        }
    }

    /// The unit quaternion of the elementary rotation by `angle` (radians) about this axis;
    /// its rotation matrix is [`Axis::rotation_matrix`].
    pub fn rotation_quaternion(self, angle: f64) -> UnitQuaternion<f64> {
        let (s, c) = (0.5 * angle).sin_cos();
        let mut v = Vector3::zeros();
        v[self.index()] = s;
        // A unit quaternion by construction (s² + c² = 1); no renormalisation needed.
        UnitQuaternion::new_unchecked(nalgebra::Quaternion::from_parts(c, v))
    }
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self {
            Axis::X => "X",
            Axis::Y => "Y",
            Axis::Z => "Z",
        };
        f.write_str(name)
    }
}

// ---------------------------------------------------------------------------------------------
// Sequences and conventions
// ---------------------------------------------------------------------------------------------

/// One of the twelve rotation sequences: the three axes about which the three angles
/// `[θ1, θ2, θ3]` (radians) turn, in order.
///
/// Six are Tait-Bryan (Bryant, Cardan) sequences, with three different axes; six are proper Euler
/// sequences, whose first and last axes are the same. Huston's dextral (Bryant) angles are
/// [`Sequence::XYZ`], body-fixed. Displayed and parsed as three letters, e.g. `"XYZ"`; parsing
/// accepts either case.
#[allow(clippy::upper_case_acronyms)] // the axis letters are the clearest names
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Sequence {
    /// Tait-Bryan X, Y, Z (Huston's dextral angles when body-fixed).
    XYZ,
    /// Tait-Bryan X, Z, Y.
    XZY,
    /// Tait-Bryan Y, X, Z.
    YXZ,
    /// Tait-Bryan Y, Z, X.
    YZX,
    /// Tait-Bryan Z, X, Y.
    ZXY,
    /// Tait-Bryan Z, Y, X (yaw, pitch, roll when body-fixed).
    ZYX,
    /// Proper Euler X, Y, X.
    XYX,
    /// Proper Euler X, Z, X.
    XZX,
    /// Proper Euler Y, X, Y.
    YXY,
    /// Proper Euler Y, Z, Y.
    YZY,
    /// Proper Euler Z, X, Z (the classical Euler angles).
    ZXZ,
    /// Proper Euler Z, Y, Z.
    ZYZ,
}

impl Sequence {
    /// All twelve sequences: the six Tait-Bryan ones, then the six proper Euler ones.
    pub const ALL: [Sequence; 12] = [
        Sequence::XYZ,
        Sequence::XZY,
        Sequence::YXZ,
        Sequence::YZX,
        Sequence::ZXY,
        Sequence::ZYX,
        Sequence::XYX,
        Sequence::XZX,
        Sequence::YXY,
        Sequence::YZY,
        Sequence::ZXZ,
        Sequence::ZYZ,
    ];

    /// The three axes, in the order the angles `[θ1, θ2, θ3]` are applied.
    pub const fn axes(self) -> [Axis; 3] {
        use Axis::{X, Y, Z};
        match self {
            Sequence::XYZ => [X, Y, Z],
            Sequence::XZY => [X, Z, Y],
            Sequence::YXZ => [Y, X, Z],
            Sequence::YZX => [Y, Z, X],
            Sequence::ZXY => [Z, X, Y],
            Sequence::ZYX => [Z, Y, X],
            Sequence::XYX => [X, Y, X],
            Sequence::XZX => [X, Z, X],
            Sequence::YXY => [Y, X, Y],
            Sequence::YZY => [Y, Z, Y],
            Sequence::ZXZ => [Z, X, Z],
            Sequence::ZYZ => [Z, Y, Z],
        }
    }

    /// The sequence with the given axes, if they form one of the twelve (two consecutive axes
    /// must differ).
    pub fn from_axes(axes: [Axis; 3]) -> Option<Sequence> {
        Sequence::ALL.into_iter().find(|s| s.axes() == axes)
    }

    /// True for the proper Euler sequences (first axis = last axis), whose middle angle lies in
    /// [0, π] and which are singular at θ2 = 0 or π.
    pub const fn is_proper_euler(self) -> bool {
        let [first, _, last] = self.axes();
        first.index() == last.index()
    }

    /// True for the Tait-Bryan sequences (three different axes), whose middle angle lies in
    /// [-π/2, π/2] and which are singular at θ2 = ±π/2.
    pub const fn is_tait_bryan(self) -> bool {
        !self.is_proper_euler()
    }

    /// The same axes in reverse order (`XYZ` → `ZYX`; proper Euler sequences map to themselves
    /// only when symmetric, e.g. `ZXZ` → `ZXZ`).
    pub fn reversed(self) -> Sequence {
        let [a, b, c] = self.axes();
        // The reverse of a valid sequence is valid, so the lookup cannot fail; fall back to the
        // sequence itself rather than panic.
        Sequence::from_axes([c, b, a]).unwrap_or(self)
    }
}

impl fmt::Display for Sequence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [a, b, c] = self.axes();
        write!(f, "{a}{b}{c}")
    }
}

impl FromStr for Sequence {
    type Err = RotationError;

    /// Parses three axis letters in either case, e.g. `"xyz"`, `"XYZ"`, `"zXz"`; surrounding
    /// white space is ignored.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let unknown = || RotationError::UnknownSequence {
            text: text.to_string(),
        };
        let letters: Vec<char> = text.trim().chars().collect();
        if letters.len() != 3 {
            return Err(unknown());
        }
        let mut axes = [Axis::X; 3];
        for (slot, letter) in axes.iter_mut().zip(letters) {
            *slot = match letter.to_ascii_uppercase() {
                'X' => Axis::X,
                'Y' => Axis::Y,
                'Z' => Axis::Z,
                _ => return Err(unknown()),
            };
        }
        Sequence::from_axes(axes).ok_or_else(unknown)
    }
}

/// Whether the axes of a [`Sequence`] move with the body or stay fixed in the reference frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Convention {
    /// Intrinsic: each rotation is about an axis of the body as already rotated,
    /// `S = R_a1(θ1) R_a2(θ2) R_a3(θ3)`. Huston's dextral angles are body-fixed.
    BodyFixed,
    /// Extrinsic: each rotation is about an axis fixed in the reference (lower) frame,
    /// `S = R_a3(θ3) R_a2(θ2) R_a1(θ1)`.
    SpaceFixed,
}

impl fmt::Display for Convention {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Convention::BodyFixed => "body-fixed",
            Convention::SpaceFixed => "space-fixed",
        })
    }
}

impl FromStr for Convention {
    type Err = RotationError;

    /// Parses `body-fixed`, `body`, `intrinsic`, `space-fixed`, `space` or `extrinsic`, in any
    /// case, with `-`, `_` or a space in the two-word forms.
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let key: String = text
            .trim()
            .to_ascii_lowercase()
            .chars()
            .filter(|c| !matches!(c, '-' | '_' | ' '))
            .collect();
        match key.as_str() {
            "bodyfixed" | "body" | "intrinsic" => Ok(Convention::BodyFixed),
            "spacefixed" | "space" | "extrinsic" => Ok(Convention::SpaceFixed),
            _ => Err(RotationError::UnknownConvention {
                text: text.to_string(),
            }),
        }
    }
}
