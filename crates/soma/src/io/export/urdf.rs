//! URDF writer.
//!
//! Axes: URDF is Z up, like soma (X forward, Y left, Z up): no conversion.
//!
//! Joints: URDF has no spherical joint. Each of soma's spherical joints (Bk in Bj, Bryant angles
//! `S_JK = Rx(α) Ry(β) Rz(γ)`, Huston 11.30/11.33) is three `revolute` joints in series, about
//! x, then y, then z, named `<joint>_x`, `<joint>_y`, `<joint>_z`, with two massless
//! intermediate links `<joint>_link_x`, `<joint>_link_y` (links without `<inertial>`, i.e. zero
//! mass and inertia, which Pinocchio accepts). Their angles are exactly α, β, γ; their rates are
//! the Bryant angle rates, so the joint-space mass matrix is in angle-rate coordinates:
//! `ω̂k = W(αk, βk) θ̇k` (Huston 11.7). Limits are ±π (the angles, not the anatomy) and effort
//! and velocity placeholders: URDF requires them for a revolute joint.
//!
//! Root: URDF has no floating joint in the file; body 1's link is the root link, and the
//! loader adds the floating base (e.g. `pinocchio.buildModelFromUrdf(path,
//! pinocchio.JointModelFreeFlyer())`). The file says so in a comment. A model with a pinned
//! root ([`RootJoint::Pinned`]) gets a `world` link instead, and body 1 hangs from it by three
//! revolute joints at ξ1 like every other spherical joint: load it without a floating base.
//!
//! Inertias: `<inertia ixx ixy ixz iyy iyz izz>` are the matrix elements of the central inertia
//! in the link frame (`ixy = I_12 = -Σ m x y`), with `<inertial><origin>` at the mass centre.

use super::{num, parts, provenance_line, vec3, xml_comment, xml_escape, xml_id, Format, Part};
use crate::model::RootJoint;
use std::fmt::Write;

pub(super) fn write(model: &crate::model::Model) -> String {
    let parts = parts(model, Format::Urdf, xml_id);
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\"?>\n");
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
        "<!-- Units: m, kg, kg m^2, rad. Axes: X forward, Y left, Z up (as soma); every link frame\n     \
         is aligned with the world in the reference (standing) configuration.\n     \
         URDF has no spherical joint: each of soma's spherical joints is three revolute joints about\n     \
         x, then y, then z (Huston's Bryant angles, S_JK = Rx(alpha) Ry(beta) Rz(gamma)), joined by two\n     \
         massless links (no <inertial>). Limits of +/-pi and the effort and velocity values are\n     \
         placeholders that URDF requires, not properties of the body.\n     \
         Inertia: matrix elements about the mass centre in the link frame (ixy = I12 = -sum m x y).\n",
    );
    if model.root() == RootJoint::Pinned {
        s.push_str(
            "     Root: body 1 is pinned to the world at xi1 (link 'world', three revolute joints):\n     \
             load this file without a floating base. -->\n",
        );
    } else {
        s.push_str(
            "     URDF has no floating joint: the root link is free in soma, and the loader must add\n     \
             the floating base, e.g. pinocchio.buildModelFromUrdf(path, pinocchio.JointModelFreeFlyer()). -->\n",
        );
    }
    let _ = writeln!(s, "<robot name=\"{}\">", xml_escape(&xml_id(model.name())));
    let pinned = model.root() == RootJoint::Pinned;
    for p in &parts {
        link(&mut s, p);
    }
    let mut links: std::collections::HashSet<String> =
        parts.iter().map(|p| p.body_id.clone()).collect();
    let mut fresh = |mut id: String| {
        while links.contains(&id) {
            id.push('_');
        }
        links.insert(id.clone());
        id
    };
    let world = if pinned {
        let w = fresh("world".to_string());
        let _ = writeln!(
            s,
            "  <!-- the inertial frame R: body 1 is pinned to it at xi1 -->"
        );
        let _ = writeln!(s, "  <link name=\"{w}\"/>");
        w
    } else {
        String::new()
    };
    for p in parts.iter().filter(|p| p.lower != 0 || pinned) {
        let parent = p.parent.map_or(&world, |j| &parts[j].body_id);
        let j = &p.joint_id;
        let lx = fresh(format!("{j}_link_x"));
        let ly = fresh(format!("{j}_link_y"));
        let _ = writeln!(
            s,
            "  <!-- {}: spherical joint of body {} ({}) in {} -->",
            xml_comment(j),
            p.number,
            xml_comment(&p.name),
            if p.lower == 0 {
                "the world".to_string()
            } else {
                format!("body {}", p.lower)
            }
        );
        let _ = writeln!(s, "  <link name=\"{lx}\"/>");
        let _ = writeln!(s, "  <link name=\"{ly}\"/>");
        revolute(
            &mut s,
            &format!("{j}_x"),
            parent,
            &lx,
            &vec3(&p.xi),
            "1 0 0",
        );
        revolute(&mut s, &format!("{j}_y"), &lx, &ly, "0 0 0", "0 1 0");
        revolute(&mut s, &format!("{j}_z"), &ly, &p.body_id, "0 0 0", "0 0 1");
    }
    s.push_str("</robot>\n");
    s
}

fn link(s: &mut String, p: &Part) {
    let i = &p.inertia;
    let _ = writeln!(s, "  <!-- body {}: {} -->", p.number, xml_comment(&p.name));
    let _ = writeln!(s, "  <link name=\"{}\">", p.body_id);
    s.push_str("    <inertial>\n");
    let _ = writeln!(s, "      <origin xyz=\"{}\" rpy=\"0 0 0\"/>", vec3(&p.com));
    let _ = writeln!(s, "      <mass value=\"{}\"/>", num(p.mass));
    let _ = writeln!(
        s,
        "      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>",
        num(i[(0, 0)]),
        num(i[(0, 1)]),
        num(i[(0, 2)]),
        num(i[(1, 1)]),
        num(i[(1, 2)]),
        num(i[(2, 2)])
    );
    s.push_str("    </inertial>\n  </link>\n");
}

fn revolute(s: &mut String, name: &str, parent: &str, child: &str, xyz: &str, axis: &str) {
    let pi = num(std::f64::consts::PI);
    let _ = writeln!(s, "  <joint name=\"{name}\" type=\"revolute\">");
    let _ = writeln!(s, "    <parent link=\"{parent}\"/>");
    let _ = writeln!(s, "    <child link=\"{child}\"/>");
    let _ = writeln!(s, "    <origin xyz=\"{xyz}\" rpy=\"0 0 0\"/>");
    let _ = writeln!(s, "    <axis xyz=\"{axis}\"/>");
    let _ = writeln!(
        s,
        "    <limit lower=\"-{pi}\" upper=\"{pi}\" effort=\"1000\" velocity=\"100\"/>"
    );
    s.push_str("  </joint>\n");
}
