//! Export a [`Model`] to the file formats of other tools: URDF, MJCF (MuJoCo), OpenSim 4.x
//! `.osim` and biorbd `.bioMod` (docs/export.md).
//!
//! Every exporter writes the same mechanism: an open tree of rigid bodies, the root (body 1) free
//! in space, every other body joined to its lower body L(k) by a spherical joint at Ok, with
//! each body's mass mk, mass centre rk (from Ok, in Bk's frame) and central inertia I(Bk/Gk) (the
//! full tensor, in Bk's frame). The joint centre ξk is the translation of the joint in the lower
//! body's frame; in the reference (standing) configuration every body frame is aligned with R.
//!
//! What differs between the formats, each file's header comment says and docs/export.md
//! tabulates:
//!
//! | format | up axis | spherical joint | root |
//! |---|---|---|---|
//! | URDF | Z (as soma) | three revolute joints x, y, z with two massless links | added by the loader (e.g. Pinocchio `JointModelFreeFlyer`) |
//! | MJCF | Z (as soma) | `ball` | `freejoint` |
//! | OpenSim | Y: soma's (X, Y, Z) become (X, -Z, Y) | `BallJoint` | `FreeJoint` |
//! | biorbd | Z (as soma) | `rotations xyz` | `translations xyz` + `rotations xyz` |
//!
//! Numbers are written with Rust's shortest round-trip representation of an `f64`, so a reader
//! that parses double precision gets back exactly the model's numbers (in SI units: m, kg,
//! kg m^2). Names are sanitized to what each format accepts as an identifier, and made unique.
//!
//! The exporters never fail: a [`Model`] is already validated (finite numbers, positive masses,
//! unique names).

#![allow(non_snake_case)]

mod biomod;
mod mjcf;
mod osim;
mod urdf;

use crate::model::Model;
use nalgebra::{Matrix3, Vector3};
use std::collections::HashSet;
use std::fmt;
use std::str::FromStr;

/// A file format to export to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// URDF (ROS, Pinocchio, Drake, ...): Z up.
    Urdf,
    /// MJCF, MuJoCo's XML model format: Z up.
    Mjcf,
    /// OpenSim 4.x model (`.osim`): Y up.
    Osim,
    /// biorbd model (`.bioMod`, version 4): Z up.
    Biomod,
}

impl Format {
    /// Every format, in the order the CLI lists them.
    pub const ALL: [Format; 4] = [Format::Urdf, Format::Mjcf, Format::Osim, Format::Biomod];

    /// The name a user types: `urdf`, `mjcf`, `osim`, `biomod`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "mjcf",
            Format::Osim => "osim",
            Format::Biomod => "biomod",
        }
    }

    /// The usual file name extension, without the dot: `urdf`, `xml`, `osim`, `bioMod`.
    pub fn extension(self) -> &'static str {
        match self {
            Format::Urdf => "urdf",
            Format::Mjcf => "xml",
            Format::Osim => "osim",
            Format::Biomod => "bioMod",
        }
    }

    /// The rotation `C` from soma's axes (X forward, Y left, Z up) to the format's axes:
    /// `v_format = C v_soma` for every vector, `I_format = C I Cᵀ` for every inertia. The
    /// identity except for OpenSim (Y up), where `C` maps (X, Y, Z) to (X, -Z, Y): X stays
    /// forward, soma's Z (up) becomes Y, soma's Y (left) becomes -Z (OpenSim's Z points right);
    /// its columns are [`crate::model::to_opensim`] of the unit vectors.
    pub fn axes(self) -> Matrix3<f64> {
        match self {
            // `+ 0.0` makes the −0 entries of the columns +0 (the product's zeros keep their
            // signs as before).
            Format::Osim => Matrix3::from_columns(
                &[Vector3::x(), Vector3::y(), Vector3::z()]
                    .map(|e| crate::model::to_opensim(e).map(|x| x + 0.0)),
            ),
            _ => Matrix3::identity(),
        }
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A format name that is not one of `urdf`, `mjcf`, `osim`, `biomod`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown export format '{0}' (formats: urdf, mjcf, osim, biomod)")]
pub struct UnknownFormat(pub String);

impl FromStr for Format {
    type Err = UnknownFormat;
    fn from_str(s: &str) -> Result<Format, UnknownFormat> {
        let t = s.trim().to_ascii_lowercase();
        Format::ALL
            .into_iter()
            .find(|f| f.name() == t)
            .or(match t.as_str() {
                "mujoco" => Some(Format::Mjcf),
                "opensim" => Some(Format::Osim),
                "biorbd" => Some(Format::Biomod),
                _ => None,
            })
            .ok_or_else(|| UnknownFormat(s.to_string()))
    }
}

/// The model as a file of `format`: the whole file's text, UTF-8.
pub fn export(model: &Model, format: Format) -> String {
    match format {
        Format::Urdf => urdf::write(model),
        Format::Mjcf => mjcf::write(model),
        Format::Osim => osim::write(model),
        Format::Biomod => biomod::write(model),
    }
}

/// The identifiers a body and its joint have in an exported file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportedNames {
    /// Body number k.
    pub body: usize,
    /// The body's identifier: URDF link, MJCF body, OpenSim Body, biorbd segment.
    pub body_id: String,
    /// The joint's identifier: the MJCF joint and the OpenSim joint; URDF's three revolute
    /// joints are `<joint_id>_x`, `_y`, `_z`, OpenSim's coordinates `<joint_id>_rx`, `_ry`,
    /// `_rz` (and `_tx`, `_ty`, `_tz` for a free root).
    pub joint_id: String,
}

/// The identifiers every body (in body order) gets in a file of `format`: the body and joint
/// names sanitized for the format and made unique.
pub fn names(model: &Model, format: Format) -> Vec<ExportedNames> {
    parts(model, format, xml_id)
        .into_iter()
        .map(|p| ExportedNames {
            body: p.number,
            body_id: p.body_id,
            joint_id: p.joint_id,
        })
        .collect()
}

// ---------------------------------------------------------------------------------------------
// Shared by the writers
// ---------------------------------------------------------------------------------------------

/// One body as a writer needs it, in the format's axes.
pub(crate) struct Part {
    /// Body number k.
    pub number: usize,
    /// L(k), 0 for R.
    pub lower: usize,
    /// The index in the parts of L(k) ([`crate::model::Body::parent_index`]), `None` for R.
    pub parent: Option<usize>,
    /// The body's identifier in the file (sanitized, unique).
    pub body_id: String,
    /// The joint's identifier in the file (sanitized, unique).
    pub joint_id: String,
    /// The body's name as in the model (for comments).
    pub name: String,
    /// ξk in the format's axes, m.
    pub xi: Vector3<f64>,
    /// mk, kg.
    pub mass: f64,
    /// rk in the format's axes, m.
    pub com: Vector3<f64>,
    /// I(Bk/Gk) in the format's axes, kg m^2: matrix elements I_ij (I_12 = -Σ m x y).
    pub inertia: Matrix3<f64>,
}

/// The model's bodies in the format's axes, with identifiers made by `sanitize` and unique
/// among themselves (body and joint identifiers share one name space; a clash gets `_<k>`).
pub(crate) fn parts(model: &Model, format: Format, sanitize: fn(&str) -> String) -> Vec<Part> {
    let c = format.axes();
    let mut used: HashSet<String> = HashSet::new();
    let mut unique = |base: String, k: usize, what: &str| -> String {
        let mut id = base;
        if used.contains(&id) {
            id = format!("{id}_{what}{k}");
        }
        while used.contains(&id) {
            id.push('_');
        }
        used.insert(id.clone());
        id
    };
    let mut out = Vec::with_capacity(model.len());
    for b in model.bodies() {
        let body_id = unique(sanitize(&b.name), b.number, "body");
        let joint = if b.joint.is_empty() {
            crate::model::joint_name_from(&b.name)
        } else {
            b.joint.clone()
        };
        let joint_id = unique(sanitize(&joint), b.number, "joint");
        let i = b.I_Gk_K.matrix;
        let i_sym = (i + i.transpose()) * 0.5;
        out.push(Part {
            number: b.number,
            lower: b.lower,
            parent: b.parent_index(),
            body_id,
            joint_id,
            name: b.name.clone(),
            xi: c * b.p_OjOk_J,
            mass: b.mass,
            com: c * b.p_OkGk_K,
            inertia: c * i_sym * c.transpose(),
        });
    }
    out
}

/// For a reader that requires the principal moments A, B, C to satisfy the triangle inequality
/// strictly in floating point (MuJoCo's compiler: A + B >= C for every order): the inertia
/// unchanged if it does with a margin of 1e-12 of its trace; else the nearest inertia (least
/// change of the principal moments, about the same principal axes) that does, with that
/// margin: the largest moment lowered and the other two raised, each by a third of the deficit.
/// Returns the inertia to write and the deficit (kg m^2) if there was one.
///
/// Huston's male feet are laminae (C = A + B as printed, one unit in the last place over after
/// conversion to SI: a change of about 1e-12 relative); the female hands and feet are over the
/// bound by 1.4e-4 kg m^2 (within the printed rounding), and change by a third of that.
pub(crate) fn strict_triangle(i: &Matrix3<f64>) -> (Matrix3<f64>, Option<f64>) {
    let margin = 1e-12 * i.trace().abs();
    let diagonal = i[(0, 1)] == 0.0
        && i[(0, 2)] == 0.0
        && i[(1, 2)] == 0.0
        && i[(1, 0)] == 0.0
        && i[(2, 0)] == 0.0
        && i[(2, 1)] == 0.0;
    let (mut l, v) = if diagonal {
        (Vector3::new(i[(0, 0)], i[(1, 1)], i[(2, 2)]), None)
    } else {
        let e = nalgebra::SymmetricEigen::new(*i);
        (e.eigenvalues, Some(e.eigenvectors))
    };
    let c = l.imax();
    let (a, b) = ((c + 1) % 3, (c + 2) % 3);
    let slack = l[a] + l[b] - l[c];
    if slack >= margin {
        return (*i, None);
    }
    let d = (margin - slack) / 3.0;
    l[a] += d;
    l[b] += d;
    l[c] -= d;
    let out = match v {
        None => {
            let mut out = *i;
            for k in 0..3 {
                out[(k, k)] = l[k];
            }
            out
        }
        Some(v) => {
            let m = v * Matrix3::from_diagonal(&l) * v.transpose();
            0.5 * (m + m.transpose())
        }
    };
    (out, Some(-slack))
}

/// A body whose central inertia a format's file states differently from the model, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct InertiaAdjustment {
    /// Body number k.
    pub body: usize,
    /// I(Bk/Gk) as the file states it, components in Bk's frame (soma's axes), kg m^2.
    pub written: Matrix3<f64>,
    /// By how much the model's principal moments miss the triangle inequality A + B >= C
    /// (kg m^2, >= 0).
    pub deficit: f64,
}

/// The bodies whose inertia the file of `format` states differently from the model: none
/// but for MJCF, whose compiler rejects principal moments that miss A + B >= C at all (soma
/// accepts them within the model's stated rounding), so such a body's moments are moved to the
/// nearest ones that satisfy it (see the file's comments and docs/export.md).
pub fn inertia_adjustments(model: &Model, format: Format) -> Vec<InertiaAdjustment> {
    if format != Format::Mjcf {
        return Vec::new();
    }
    model
        .bodies()
        .iter()
        .filter_map(|b| {
            let m = b.I_Gk_K.matrix;
            let (written, deficit) = strict_triangle(&(0.5 * (m + m.transpose())));
            deficit.map(|deficit| InertiaAdjustment {
                body: b.number,
                written,
                deficit,
            })
        })
        .collect()
}

/// An identifier for XML formats: ASCII letters, digits and `_`, other runs as one `_`,
/// starting with a letter or `_` (an XML NCName that every one of URDF, MJCF, OpenSim accepts).
pub(crate) fn xml_id(name: &str) -> String {
    let mut out = String::new();
    for ch in name.chars() {
        if ch.is_ascii_alphanumeric() {
            out.push(ch);
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let trimmed = out.trim_matches('_').to_string();
    let mut id = if trimmed.is_empty() {
        "unnamed".to_string()
    } else {
        trimmed
    };
    if id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    id
}

/// A number as text: the shortest decimal that reads back as the same `f64` (never in
/// exponent notation, so every reader can parse it); `-0` is written `0`.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 {
        "0".to_string()
    } else {
        format!("{x}")
    }
}

/// Three numbers separated by spaces.
pub(crate) fn vec3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

/// Text safe inside an XML attribute value or element.
pub(crate) fn xml_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c if c.is_control() && c != '\n' && c != '\t' => out.push(' '),
            c => out.push(c),
        }
    }
    out
}

/// Text safe inside an XML comment: no `--` and no trailing `-`.
pub(crate) fn xml_comment(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for ch in s.chars() {
        if ch == '-' && out.ends_with('-') {
            out.push(' ');
        }
        out.push(if ch.is_control() && ch != '\n' {
            ' '
        } else {
            ch
        });
    }
    if out.ends_with('-') {
        out.push(' ');
    }
    out
}

/// The one-line provenance of a model for a header comment.
pub(crate) fn provenance_line(model: &Model) -> String {
    let mut s = format!("soma model '{}'", model.name());
    if !model.description().is_empty() {
        s.push_str(": ");
        s.push_str(model.description());
    }
    if let Some(src) = &model.provenance().source {
        s.push_str(". Source: ");
        s.push_str(src);
    }
    s.replace(['\n', '\r'], " ")
}

#[cfg(test)]
mod tests;
