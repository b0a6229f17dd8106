//! A marker set written as a marker-set file (TOML), for the model it was read for: bodies by
//! joint name, positions in m, no `placed_on` (the positions are that model's).

use crate::ik::MarkerSet;
use crate::model::Model;
use std::fmt::Write as _;

/// A TOML string (quoted, escaped).
fn q(s: &str) -> String {
    toml::Value::String(s.to_string()).to_string()
}

/// The marker-set file of `set` on `model`.
pub fn marker_set_toml(model: &Model, set: &MarkerSet) -> String {
    let mut s = format!(
        "format = \"{}\"\ndescription = {}\n",
        super::FORMAT_TAG,
        q(&set.description)
    );
    if let Some(l) = set.lab_axes {
        let name = |a: crate::markers::LabAxis| {
            format!(
                "{}{}",
                if a.sign < 0.0 { "-" } else { "" },
                ["x", "y", "z"][a.axis.index()]
            )
        };
        let _ = writeln!(
            s,
            "lab_up = \"{}\"\nlab_forward = \"{}\"",
            name(l.up),
            name(l.forward)
        );
    }
    for m in &set.markers {
        let joint = model.body(m.body).map(|b| b.joint.as_str()).unwrap_or("");
        let p = m.p_OkM_K;
        let _ = write!(
            s,
            "\n[[marker]]\nname = {}\nbody = {}\nposition = [{:.6}, {:.6}, {:.6}]\nweight = {}\n",
            q(&m.name),
            q(joint),
            p.x,
            p.y,
            p.z,
            m.weight
        );
        if !m.aliases.is_empty() {
            let a: Vec<String> = m.aliases.iter().map(|x| q(x)).collect();
            let _ = writeln!(s, "aliases = [{}]", a.join(", "));
        }
        if let Some(n) = &m.note {
            let _ = writeln!(s, "note = {}", q(n));
        }
    }
    s
}
