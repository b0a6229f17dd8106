//! One source for the names and offsets of a model's coordinates, speeds and state.
//!
//! A model of N bodies has 3N + 3 generalized coordinates q and as many generalized speeds y
//! (Huston Table 11.2, Table 11.5): indices 0..3 are the root's translation (x, y, z of O1 in
//! R, m; speeds m/s), then body k (1-based, k = 1..=N) owns indices 3k..3k+3 (its joint's
//! Bryant angles α, β, γ in rad; speeds: the components of its relative angular velocity,
//! rad/s). The same ranges index generalized forces τ (N, then N m).
//!
//! The simulation state (see the simulation engine) is the flat vector
//! x = (p_OO1_0 (3), then for each body k the unit quaternion (w, x, y, z) of S_JK (4), then y
//! (3N + 3)), of length 3 + 4N + 3N + 3.
//!
//! Names: `root.x`, `root.y`, `root.z`, then `<joint>.alpha`, `<joint>.beta`, `<joint>.gamma`
//! for each body (e.g. `left_elbow.beta`); results columns add units (`root.vx_mps`,
//! `<joint>.wx_radps`, `root.fx_N`, `<joint>.mx_Nm`), and OpenSim `.mot` names have no dots
//! (`root_tx`, `<joint>_alpha`). OpenSim's axes are Y up: soma's (x, y, z) is OpenSim's
//! (x, −z, y), see [`to_opensim`].

use super::Model;
use nalgebra::Vector3;
use std::ops::Range;
use thiserror::Error;

/// The components of a body's joint coordinates, in order.
pub const ANGLE_NAMES: [&str; 3] = ["alpha", "beta", "gamma"];

/// The offsets of coordinates, speeds and state components of a model of `n` bodies (Copy,
/// allocation free; every method is a few integer operations).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StateLayout {
    n: usize,
}

impl StateLayout {
    /// The layout of a model of `n` bodies.
    pub const fn new(n: usize) -> StateLayout {
        StateLayout { n }
    }

    /// N, the number of bodies.
    pub const fn bodies(&self) -> usize {
        self.n
    }

    /// 3N + 3, the length of q, y and τ.
    pub const fn dof(&self) -> usize {
        3 * self.n + 3
    }

    /// The root's translation in q, y and τ: 0..3.
    pub const fn root(&self) -> Range<usize> {
        0..3
    }

    /// Body k's (1-based) three coordinates in q, speeds in y and moments in τ: 3k..3k+3.
    pub const fn joint(&self, k: usize) -> Range<usize> {
        3 * k..3 * k + 3
    }

    /// 3 + 4N + 3N + 3, the length of the simulation state x.
    pub const fn state_len(&self) -> usize {
        3 + 4 * self.n + self.dof()
    }

    /// The position of O1 in R within x: 0..3 (m).
    pub const fn position(&self) -> Range<usize> {
        0..3
    }

    /// Body k's (1-based) unit quaternion (w, x, y, z) of S_JK within x: 4 entries.
    pub const fn quaternion(&self, k: usize) -> Range<usize> {
        let o = 3 + 4 * (k - 1);
        o..o + 4
    }

    /// The generalized speeds y within x: the last 3N + 3 entries.
    pub const fn speeds(&self) -> Range<usize> {
        3 + 4 * self.n..self.state_len()
    }
}

/// A coordinate or joint name that the model does not have.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum LayoutError {
    /// No coordinate of this name.
    #[error(
        "model '{model}' has no coordinate '{name}' (coordinates are root.x, root.y, root.z and \
         <joint>.alpha|beta|gamma, e.g. {example})"
    )]
    UnknownCoordinate {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: String,
        /// One valid name of this model.
        example: String,
    },
    /// No joint of this name.
    #[error("model '{model}' has no joint '{name}'")]
    UnknownJoint {
        /// The name asked for.
        name: String,
        /// The model's name.
        model: String,
    },
}

impl Model {
    /// The offsets of this model's coordinates, speeds and state.
    pub fn layout(&self) -> StateLayout {
        StateLayout::new(self.len())
    }

    /// The index in q (and y, τ) of a coordinate named `root.x` ... or `<joint>.alpha|beta|gamma`,
    /// e.g. `model.coordinate_index("left_elbow.beta")`.
    pub fn coordinate_index(&self, name: &str) -> Result<usize, LayoutError> {
        let name = name.trim();
        let unknown = || LayoutError::UnknownCoordinate {
            name: name.to_string(),
            model: self.name().to_string(),
            example: self
                .bodies()
                .last()
                .map(|b| format!("{}.beta", b.joint))
                .unwrap_or_else(|| "root.x".into()),
        };
        let (joint, angle) = name.rsplit_once('.').ok_or_else(unknown)?;
        if joint == "root" {
            if let Some(i) = ["x", "y", "z"].iter().position(|a| *a == angle) {
                return Ok(i);
            }
        }
        let a = ANGLE_NAMES
            .iter()
            .position(|a| *a == angle)
            .ok_or_else(unknown)?;
        let body = self.find_joint(joint).ok_or_else(unknown)?;
        Ok(self.layout().joint(body.number).start + a)
    }

    /// The range in q, y and τ of the joint named `joint` (e.g. `left_elbow`).
    pub fn joint_range(&self, joint: &str) -> Result<Range<usize>, LayoutError> {
        let body = self
            .find_joint(joint)
            .ok_or_else(|| LayoutError::UnknownJoint {
                name: joint.trim().to_string(),
                model: self.name().to_string(),
            })?;
        Ok(self.layout().joint(body.number))
    }

    /// The index, in per-body arrays (body k at k − 1), of body k's lower body; `None` for a
    /// body attached to R (lower body 0) or for k outside 1..=N.
    pub fn parent_index(&self, k: usize) -> Option<usize> {
        self.body(k).and_then(super::Body::parent_index)
    }
}

impl super::Body {
    /// The index, in per-body arrays (body k at k − 1), of this body's lower body; `None` when it
    /// is attached to R (lower body 0).
    pub fn parent_index(&self) -> Option<usize> {
        self.lower.checked_sub(1)
    }
}

/// The names of the 3N + 3 generalized coordinates, in order: `root.x`, `root.y`, `root.z`, then
/// `<joint>.alpha`, `<joint>.beta`, `<joint>.gamma` for each body (e.g. `left_elbow.beta`).
/// The same names label the generalized speeds: `root.x` is y1 (velocity of O1 along X), and
/// `<joint>.alpha` is the first component of that joint's relative angular velocity.
pub fn coordinate_names(model: &Model) -> Vec<String> {
    let mut v = vec!["root.x".to_string(), "root.y".into(), "root.z".into()];
    for b in model.bodies() {
        for a in ANGLE_NAMES {
            v.push(format!("{}.{a}", b.joint));
        }
    }
    v
}

/// Column names with units for the root's three entries and each joint's three, e.g.
/// `unit_columns(joints, ["vx", "vy", "vz"], "mps", ["wx", "wy", "wz"], "radps")`.
fn unit_columns(
    joints: &[String],
    root: [&str; 3],
    root_unit: &str,
    joint: [&str; 3],
    joint_unit: &str,
) -> Vec<String> {
    let mut v: Vec<String> = root
        .iter()
        .map(|c| format!("root.{c}_{root_unit}"))
        .collect();
    for j in joints {
        for c in joint {
            v.push(format!("{j}.{c}_{joint_unit}"));
        }
    }
    v
}

/// The results column names of the generalized speeds y, given the joint names in body order:
/// `root.vx_mps`, `root.vy_mps`, `root.vz_mps`, then `<joint>.wx_radps`, `.wy_radps`, `.wz_radps`.
pub fn speed_names(joints: &[String]) -> Vec<String> {
    unit_columns(
        joints,
        ["vx", "vy", "vz"],
        "mps",
        ["wx", "wy", "wz"],
        "radps",
    )
}

/// The results column names of the generalized forces τ, given the joint names in body order:
/// `root.fx_N`, `root.fy_N`, `root.fz_N`, then `<joint>.mx_Nm`, `.my_Nm`, `.mz_Nm`.
pub fn moment_names(joints: &[String]) -> Vec<String> {
    unit_columns(joints, ["fx", "fy", "fz"], "N", ["mx", "my", "mz"], "Nm")
}

/// The OpenSim `.mot` column names of q, given soma's [`coordinate_names`]: `root_tx`,
/// `root_ty`, `root_tz` (the root's position in OpenSim's axes, [`to_opensim`]), then
/// `<joint>_alpha`, ... (OpenSim names have no dots).
pub fn mot_names(coords: &[String]) -> Vec<String> {
    let mut v: Vec<String> = ["root_tx", "root_ty", "root_tz"].map(String::from).to_vec();
    v.extend(coords.iter().skip(3).map(|c| c.replace('.', "_")));
    v
}

/// A vector in soma's axes (Z up) expressed in OpenSim's (Y up): (x, z, −y).
pub fn to_opensim(p: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p.x, p.z, -p.y)
}

/// A vector in OpenSim's axes (Y up) expressed in soma's (Z up): (x, −z, y); the inverse of
/// [`to_opensim`].
pub fn from_opensim(p: Vector3<f64>) -> Vector3<f64> {
    Vector3::new(p.x, -p.z, p.y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    #[test]
    fn layout_offsets_match_the_state_vector() {
        let l = StateLayout::new(17);
        assert_eq!(l.dof(), 54);
        assert_eq!(l.joint(1), 3..6);
        assert_eq!(l.joint(17), 51..54);
        assert_eq!(l.state_len(), 3 + 68 + 54);
        assert_eq!(l.quaternion(1), 3..7);
        assert_eq!(l.quaternion(17), 67..71);
        assert_eq!(l.speeds(), 71..125);
    }

    #[test]
    fn coordinate_index_agrees_with_coordinate_names() {
        let m = load_builtin("huston-male-50").unwrap();
        for (i, n) in coordinate_names(&m).iter().enumerate() {
            assert_eq!(m.coordinate_index(n), Ok(i), "{n}");
        }
        let b = m.find_joint("left_elbow").unwrap();
        assert_eq!(m.coordinate_index("left_elbow.beta"), Ok(3 * b.number + 1));
        for bad in ["left_elbow.delta", "nose.beta", "root.w", "root", ""] {
            assert!(
                matches!(
                    m.coordinate_index(bad),
                    Err(LayoutError::UnknownCoordinate { .. })
                ),
                "{bad}"
            );
        }
        assert_eq!(m.joint_range("left_elbow"), Ok(m.layout().joint(b.number)));
        assert!(m.joint_range("tail").is_err());
    }

    #[test]
    fn parent_index_is_the_lower_body_index() {
        let m = load_builtin("huston-male-50").unwrap();
        assert_eq!(m.parent_index(1), None);
        assert_eq!(m.parent_index(0), None);
        assert_eq!(m.parent_index(m.len() + 1), None);
        for b in m.bodies() {
            assert_eq!(b.parent_index(), b.lower.checked_sub(1));
        }
    }

    #[test]
    fn opensim_axes_round_trip() {
        let p = Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(to_opensim(p), Vector3::new(1.0, 3.0, -2.0));
        assert_eq!(from_opensim(to_opensim(p)), p);
    }

    #[test]
    fn column_names_carry_units() {
        let j = vec!["neck".to_string()];
        assert_eq!(
            speed_names(&j),
            [
                "root.vx_mps",
                "root.vy_mps",
                "root.vz_mps",
                "neck.wx_radps",
                "neck.wy_radps",
                "neck.wz_radps"
            ]
        );
        assert_eq!(moment_names(&j)[3], "neck.mx_Nm");
        assert_eq!(moment_names(&j)[0], "root.fx_N");
        let c = vec![
            "root.x".into(),
            "root.y".into(),
            "root.z".into(),
            "neck.alpha".to_string(),
        ];
        assert_eq!(
            mot_names(&c),
            ["root_tx", "root_ty", "root_tz", "neck_alpha"]
        );
    }
}
