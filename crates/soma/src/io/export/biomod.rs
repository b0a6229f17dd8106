//! biorbd (`.bioMod`, version 4) writer.
//!
//! Axes: biorbd is Z up, like soma (X forward, Y left, Z up): no conversion. Gravity is soma's
//! standard gravity along -Z.
//!
//! Joints: every segment has `rotations xyz`, successive rotations about its own x, y, z axes,
//! i.e. `R = Rx(α) Ry(β) Rz(γ)`, Huston's Bryant angles (11.30/11.33); the root segment also has
//! `translations xyz` (the position of O1 in the world, taken before the rotations). biorbd's
//! generalized velocities are the rates of these coordinates, so its mass matrix is in
//! coordinate-rate coordinates (the Bryant angle rates: `ω̂k = W(αk, βk) θ̇k`, Huston 11.7). Each
//! segment's `RT` places its origin Ok at ξk in the parent segment's frame (no rotation); the
//! root's `RT` is the identity, so its translations are absolute. A model whose root is pinned
//! ([`crate::model::RootJoint::Pinned`]) has no root translations, and the root's `RT` is ξ1.
//!
//! Inertias: `inertia` is the 3x3 matrix of matrix elements of the central inertia in the
//! segment frame (I12 = -Σ m x y), `com` the mass centre rk.
//!
//! Names: segment names are the body names with every run of characters other than ASCII
//! letters and digits as `_`.

use super::{num, parts, provenance_line, vec3, xml_id, Format};
use nalgebra::Vector3;
use std::fmt::Write;

pub(super) fn write(model: &crate::model::Model) -> String {
    let parts = parts(model, Format::Biomod, xml_id);
    let pinned = model.root() == crate::model::RootJoint::Pinned;
    let g = crate::dynamics::DEFAULT_GRAVITY;
    let mut s = String::new();
    s.push_str("version 4\n\n");
    let comment = |t: String| t.replace("*/", "* /").replace(['\n', '\r'], " ");
    let _ = writeln!(
        s,
        "/* {} */",
        comment(format!(
            "Exported by soma {}. {}.",
            env!("CARGO_PKG_VERSION"),
            provenance_line(model)
        ))
    );
    s.push_str(
        "/* Units: m, kg, kg m^2, rad. Axes: X forward, Y left, Z up (as soma); every segment frame\n   \
         is aligned with the world in the reference (standing) configuration (q = 0 but the root\n   \
         translations, which are the position of the root origin).\n   \
         Every spherical joint: rotations xyz = Rx(alpha) Ry(beta) Rz(gamma) (Huston's Bryant\n   \
         angles); the root: translations xyz (none if soma's root is pinned), then rotations xyz.\n   \
         Inertia: matrix elements about the mass centre in the segment frame (I12 = -sum m x y). */\n\n",
    );
    let _ = writeln!(s, "gravity {}\n", vec3(&g));
    for p in &parts {
        let _ = writeln!(
            s,
            "// body {}: {}, joint {}",
            p.number,
            comment(p.name.clone()),
            p.joint_id
        );
        let _ = writeln!(s, "segment {}", p.body_id);
        if let Some(j) = p.parent {
            let _ = writeln!(s, "    parent {}", parts[j].body_id);
        }
        let xi = if p.lower == 0 && !pinned {
            Vector3::zeros()
        } else {
            p.xi
        };
        s.push_str("    rtinmatrix 0\n");
        let _ = writeln!(s, "    RT 0 0 0 xyz {}", vec3(&xi));
        if p.lower == 0 && !pinned {
            s.push_str("    translations xyz\n");
        }
        s.push_str("    rotations xyz\n");
        let _ = writeln!(s, "    mass {}", num(p.mass));
        let _ = writeln!(s, "    com {}", vec3(&p.com));
        s.push_str("    inertia\n");
        for r in 0..3 {
            let i = &p.inertia;
            let _ = writeln!(
                s,
                "        {} {} {}",
                num(i[(r, 0)]),
                num(i[(r, 1)]),
                num(i[(r, 2)])
            );
        }
        s.push_str("endsegment\n\n");
    }
    s
}
