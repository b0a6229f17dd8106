//! A marker set: named markers fixed in the model's bodies (the model of the markers that
//! inverse kinematics fits to a file's marker trajectories). Read from a file by
//! `crate::io::marker_set` (docs/marker-sets.md).

use crate::markers::{LabAxes, Markers};
use crate::model::Model;
use nalgebra::Vector3;

/// One marker fixed in a body.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerDef {
    /// The name, matched against a marker file's labels (exact, then ignoring ASCII case).
    pub name: String,
    /// Other names the marker may have in a file (`RASI` for `R.ASIS`).
    pub aliases: Vec<String>,
    /// The body k it is fixed in (1..=N).
    pub body: usize,
    /// p_OkM_K: the marker from the body's origin Ok, components in Bk's frame, m.
    pub p_OkM_K: Vector3<f64>,
    /// Its weight in the least-squares fit (≥ 0; 0 leaves it out), dimensionless.
    pub weight: f64,
    /// How the marker was placed (free text), if the file says.
    pub note: Option<String>,
}

/// Named markers on one model's bodies.
#[derive(Debug, Clone, PartialEq)]
pub struct MarkerSet {
    /// The set's name (a built-in's name, or the file name).
    pub name: String,
    /// One line on what the set is.
    pub description: String,
    /// The laboratory axes the set's author expects of its files, if the set says.
    pub lab_axes: Option<LabAxes>,
    /// The markers, in file order, names unique (ASCII case ignored).
    pub markers: Vec<MarkerDef>,
}

impl MarkerDef {
    /// Every name of the marker: its name, then its aliases.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        std::iter::once(self.name.as_str()).chain(self.aliases.iter().map(String::as_str))
    }
}

impl MarkerSet {
    /// The marker named `name` (or with that alias), ASCII case ignored.
    pub fn find(&self, name: &str) -> Option<&MarkerDef> {
        self.markers
            .iter()
            .find(|m| m.names().any(|n| n.eq_ignore_ascii_case(name)))
    }

    /// For each marker of the set, the index of its trajectory in `markers` (by name, then by
    /// alias; a label `Subject:LASI` also matches `LASI`), or `None`.
    pub fn match_labels(&self, markers: &Markers) -> Vec<Option<usize>> {
        self.markers
            .iter()
            .map(|m| {
                m.names().find_map(|n| markers.index_of(n)).or_else(|| {
                    markers.labels.iter().position(|l| {
                        l.rsplit_once(':').is_some_and(|(_, tail)| {
                            m.names().any(|n| n.eq_ignore_ascii_case(tail))
                        })
                    })
                })
            })
            .collect()
    }

    /// The markers' positions in the model's reference configuration (every S_JK = I), in
    /// R, m, in set order.
    pub fn reference_positions(&self, model: &Model) -> Vec<Vector3<f64>> {
        let o = model.reference_origins();
        self.markers
            .iter()
            .map(|m| o[m.body - 1] + m.p_OkM_K)
            .collect()
    }
}

/// A body's characteristic length, m: the largest distance from its origin Ok to a point
/// fixed in it that the model gives (a child's joint centre, its mass centre, a landmark).
/// The ratio of two models' characteristic lengths scales markers placed on one to the other
/// (see `crate::io::marker_set`). 0 for a body with no such point.
pub fn characteristic_length(model: &Model, body: usize) -> f64 {
    let mut l: f64 = 0.0;
    for b in model.bodies() {
        if b.lower == body {
            l = l.max(b.p_OjOk_J.norm());
        }
        if b.number == body {
            l = l.max(b.p_OkGk_K.norm());
        }
    }
    for lm in model.landmarks() {
        if lm.body == body {
            l = l.max(lm.p_OkP_K.norm());
        }
    }
    l
}
