//! Marker trajectories (a C3D or TRC file's points, `crate::io::import`) and the laboratory's
//! axes: the data inverse kinematics (`crate::ik`) fits the model to.

use crate::rotation::Axis;
use nalgebra::{Matrix3, Vector3};

/// Marker trajectories from a C3D or TRC file.
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// The file (as given).
    pub file: String,
    /// The marker names (C3D POINT:LABELS, TRC line 4), trimmed.
    pub labels: Vec<String>,
    /// Frames per second.
    pub rate_hz: f64,
    /// The length unit as written (C3D POINT:UNITS, TRC Units); positions are in m.
    pub units: String,
    /// The first frame's number (C3D frames count from 1).
    pub first_frame: usize,
    /// The first frame's time, s: C3D `(first_frame − 1) / rate_hz`, TRC the first row's
    /// Time (the file's time origin, kept).
    pub start_time_s: f64,
    /// `positions[f][m]`: marker m in frame f, m, in the file's axes; `None` where missing.
    pub positions: Vec<Vec<Option<Vector3<f64>>>>,
}

impl Markers {
    /// The time of frame `f` (0-based index into `positions`), s, on the file's time
    /// origin: `start_time_s + f / rate_hz`.
    pub fn time(&self, f: usize) -> f64 {
        self.start_time_s + f as f64 / self.rate_hz
    }

    /// How many frames each marker is seen in.
    pub fn visible_counts(&self) -> Vec<usize> {
        (0..self.labels.len())
            .map(|m| self.positions.iter().filter(|r| r[m].is_some()).count())
            .collect()
    }

    /// The index of the marker named `label` (exact match first, then ignoring ASCII case).
    pub fn index_of(&self, label: &str) -> Option<usize> {
        self.labels.iter().position(|l| l == label).or_else(|| {
            self.labels
                .iter()
                .position(|l| l.eq_ignore_ascii_case(label))
        })
    }
}

/// One of a file's axes with a sign (`x`, `-z`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabAxis {
    /// The axis.
    pub axis: Axis,
    /// +1 or -1.
    pub sign: f64,
}

impl LabAxis {
    /// From `x`, `y`, `z`, `-x`, `+y`, ... (ASCII case ignored).
    pub fn parse(s: &str) -> Option<LabAxis> {
        let s = s.trim();
        let (sign, rest) = match s.strip_prefix('-') {
            Some(r) => (-1.0, r),
            None => (1.0, s.strip_prefix('+').unwrap_or(s)),
        };
        let axis = match rest.to_ascii_lowercase().as_str() {
            "x" => Axis::X,
            "y" => Axis::Y,
            "z" => Axis::Z,
            _ => return None,
        };
        Some(LabAxis { axis, sign })
    }

    /// The unit vector, in the file's axes.
    pub fn unit_vector(&self) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        v[self.axis.index()] = self.sign;
        v
    }
}

/// The laboratory's axes: which axis of a marker or force-plate file points up and which
/// forward (the direction of walking), so that the file's components are turned into soma's
/// R (X forward, Y left, Z up).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LabAxes {
    /// The file's up axis.
    pub up: LabAxis,
    /// The file's forward axis.
    pub forward: LabAxis,
}

impl LabAxes {
    /// OpenSim's ground (TRC and GRF `.mot` files of OpenSim's pipelines): X forward, Y up.
    pub const OPENSIM: LabAxes = LabAxes {
        up: LabAxis {
            axis: Axis::Y,
            sign: 1.0,
        },
        forward: LabAxis {
            axis: Axis::X,
            sign: 1.0,
        },
    };
    /// Z up, X forward (most C3D laboratories, and soma's own R).
    pub const Z_UP: LabAxes = LabAxes {
        up: LabAxis {
            axis: Axis::Z,
            sign: 1.0,
        },
        forward: LabAxis {
            axis: Axis::X,
            sign: 1.0,
        },
    };

    /// From names such as `y` and `x`, `-z`: `None` unless both parse and differ in axis.
    pub fn parse(up: &str, forward: &str) -> Option<LabAxes> {
        let (up, forward) = (LabAxis::parse(up)?, LabAxis::parse(forward)?);
        (up.axis != forward.axis).then_some(LabAxes { up, forward })
    }

    /// The matrix A that takes file components to soma's R: rows forward, left
    /// (= up × forward), up, each a unit vector in the file's axes.
    pub fn to_soma(&self) -> Matrix3<f64> {
        let f = self.forward.unit_vector();
        let u = self.up.unit_vector();
        let l = u.cross(&f);
        Matrix3::from_rows(&[f.transpose(), l.transpose(), u.transpose()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn opensim_ground_goes_to_soma_axes() {
        // OpenSim: X forward, Y up, Z right; soma: X forward, Y left, Z up.
        let a = LabAxes::OPENSIM.to_soma();
        let v = a * Vector3::new(1.0, 2.0, 3.0);
        assert_eq!(v, Vector3::new(1.0, -3.0, 2.0));
        assert_eq!(LabAxes::Z_UP.to_soma(), Matrix3::identity());
        assert!(a.determinant() > 0.0);
        assert_eq!(LabAxes::parse("y", "x"), Some(LabAxes::OPENSIM));
        assert_eq!(LabAxes::parse("y", "-y"), None);
        assert_eq!(LabAxis::parse("-Z").map(|a| a.sign), Some(-1.0));
        assert_eq!(LabAxis::parse("w"), None);
    }
}
