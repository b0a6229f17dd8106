//! OpenSim 4.x (`.osim`) writer.
//!
//! Axes: OpenSim is Y up (X forward, Y up, Z to the subject's right). The whole model is rotated
//! so that soma's Z (up) becomes Y and X stays forward: every vector v (joint centres ξk, mass
//! centres rk) is written as `C v` and every inertia as `C I Cᵀ`, with
//!
//! ```text
//! C = [1 0  0]      (x, y, z)_OpenSim = (x, z, -y)_soma
//!     [0 0  1]
//!     [0 -1 0]
//! ```
//!
//! so every OpenSim body frame is still aligned with ground in the reference (standing)
//! configuration, and a relative rotation becomes `C S_JK Cᵀ`. Gravity is (0, -g, 0).
//!
//! Joints: body 1 has a `FreeJoint` to ground (coordinates `<joint>_rx, _ry, _rz, _tx, _ty,
//! _tz`; the translations are the position of O1 in ground, their defaults the reference
//! position `C ξ1`); every other body a `BallJoint` (coordinates `<joint>_rx, _ry, _rz`) whose
//! parent frame is an offset frame on the lower body at `C ξk` and whose child frame is the body's
//! own frame. A model whose root is pinned ([`crate::model::RootJoint::Pinned`]) has a
//! `BallJoint` to ground at `C ξ1` instead of the `FreeJoint`. Coordinate ranges of ±π (and ±100 m) are nominal and unclamped.
//!
//! Inertias: `<inertia>Ixx Iyy Izz Ixy Ixz Iyz</inertia>`, the matrix elements of the central
//! inertia in the body frame (Ixy = I12 = -Σ m x y), with `<mass_center>` rk.

use super::{num, parts, provenance_line, vec3, xml_comment, xml_escape, xml_id, Format, Part};
use std::fmt::Write;

pub(super) fn write(model: &crate::model::Model) -> String {
    let parts = parts(model, Format::Osim, xml_id);
    let pinned = model.root() == crate::model::RootJoint::Pinned;
    let c = Format::Osim.axes();
    let g = c * crate::dynamics::DEFAULT_GRAVITY;
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n");
    let _ = writeln!(
        s,
        "<!-- {} -->",
        xml_comment(&format!(
            "Exported by soma {}. {}.",
            env!("CARGO_PKG_VERSION"),
            provenance_line(model)
        ))
    );
    s.push_str(
        "<!-- Units: m, kg, kg m^2, rad. Axes: OpenSim is Y up: soma's model (X forward, Y left,\n     \
         Z up) is rotated so that (x, y, z)_OpenSim = (x, z, -y)_soma; every body frame is aligned\n     \
         with ground in the reference (standing) configuration.\n     \
         Root: FreeJoint (translations: position of the body origin in ground), or BallJoint if\n     \
         soma's root is pinned. Every other joint: BallJoint at the body origin. Inertia: Ixx Iyy Izz Ixy Ixz Iyz, the matrix elements about\n     \
         the mass centre in the body frame (Ixy = I12 = -sum m x y). -->\n",
    );
    s.push_str("<OpenSimDocument Version=\"40000\">\n");
    let _ = writeln!(s, "  <Model name=\"{}\">", xml_id(model.name()));
    let _ = writeln!(
        s,
        "    <credits>{}</credits>",
        xml_escape(&provenance_line(model))
    );
    s.push_str("    <length_units>meters</length_units>\n    <force_units>N</force_units>\n");
    let _ = writeln!(s, "    <gravity>{}</gravity>", vec3(&g));
    s.push_str("    <Ground name=\"ground\"/>\n");
    s.push_str("    <BodySet name=\"bodyset\">\n      <objects>\n");
    for p in &parts {
        body(&mut s, p);
    }
    s.push_str("      </objects>\n    </BodySet>\n");
    s.push_str("    <JointSet name=\"jointset\">\n      <objects>\n");
    for p in &parts {
        joint(&mut s, p, &parts, pinned);
    }
    s.push_str("      </objects>\n    </JointSet>\n");
    s.push_str("  </Model>\n</OpenSimDocument>\n");
    s
}

fn body(s: &mut String, p: &Part) {
    let i = &p.inertia;
    let _ = writeln!(
        s,
        "        <!-- body {}: {} -->",
        p.number,
        xml_comment(&p.name)
    );
    let _ = writeln!(s, "        <Body name=\"{}\">", p.body_id);
    let _ = writeln!(s, "          <mass>{}</mass>", num(p.mass));
    let _ = writeln!(s, "          <mass_center>{}</mass_center>", vec3(&p.com));
    let _ = writeln!(
        s,
        "          <inertia>{} {} {} {} {} {}</inertia>",
        num(i[(0, 0)]),
        num(i[(1, 1)]),
        num(i[(2, 2)]),
        num(i[(0, 1)]),
        num(i[(0, 2)]),
        num(i[(1, 2)])
    );
    s.push_str("        </Body>\n");
}

fn coordinate(s: &mut String, name: &str, default: f64, translational: bool) {
    let range = if translational {
        "-100 100".to_string()
    } else {
        let pi = num(std::f64::consts::PI);
        format!("-{pi} {pi}")
    };
    let _ = writeln!(s, "            <Coordinate name=\"{name}\">");
    let _ = writeln!(
        s,
        "              <default_value>{}</default_value>",
        num(default)
    );
    s.push_str("              <default_speed_value>0</default_speed_value>\n");
    let _ = writeln!(s, "              <range>{range}</range>");
    s.push_str("              <clamped>false</clamped>\n              <locked>false</locked>\n");
    s.push_str("            </Coordinate>\n");
}

fn offset_frame(s: &mut String, name: &str, parent: &str, translation: &str) {
    let _ = writeln!(s, "            <PhysicalOffsetFrame name=\"{name}\">");
    let _ = writeln!(s, "              <socket_parent>{parent}</socket_parent>");
    let _ = writeln!(s, "              <translation>{translation}</translation>");
    s.push_str("              <orientation>0 0 0</orientation>\n");
    s.push_str("            </PhysicalOffsetFrame>\n");
}

fn joint(s: &mut String, p: &Part, parts: &[Part], pinned: bool) {
    let j = &p.joint_id;
    let free = p.lower == 0 && !pinned;
    let (kind, parent_path, parent_name) = if free {
        ("FreeJoint", "/ground".to_string(), "ground".to_string())
    } else if let Some(parent) = p.parent {
        let b = &parts[parent].body_id;
        ("BallJoint", format!("/bodyset/{b}"), b.clone())
    } else {
        ("BallJoint", "/ground".to_string(), "ground".to_string())
    };
    let parent_frame = format!("{parent_name}_offset_{j}");
    let child_frame = format!("{}_offset_{j}", p.body_id);
    let _ = writeln!(
        s,
        "        <!-- joint of body {} ({}) in {} -->",
        p.number,
        xml_comment(&p.name),
        if p.lower == 0 {
            "ground".to_string()
        } else {
            format!("body {}", p.lower)
        }
    );
    let _ = writeln!(s, "        <{kind} name=\"{j}\">");
    let _ = writeln!(
        s,
        "          <socket_parent_frame>{parent_frame}</socket_parent_frame>"
    );
    let _ = writeln!(
        s,
        "          <socket_child_frame>{child_frame}</socket_child_frame>"
    );
    s.push_str("          <coordinates>\n");
    for a in ["rx", "ry", "rz"] {
        coordinate(s, &format!("{j}_{a}"), 0.0, false);
    }
    if free {
        for (a, v) in ["tx", "ty", "tz"].iter().zip(p.xi.iter()) {
            coordinate(s, &format!("{j}_{a}"), *v, true);
        }
    }
    s.push_str("          </coordinates>\n          <frames>\n");
    let translation = if free {
        "0 0 0".to_string()
    } else {
        vec3(&p.xi)
    };
    offset_frame(s, &parent_frame, &parent_path, &translation);
    offset_frame(s, &child_frame, &format!("/bodyset/{}", p.body_id), "0 0 0");
    s.push_str("          </frames>\n");
    let _ = writeln!(s, "        </{kind}>");
}
