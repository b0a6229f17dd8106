//! OpenSim ExternalLoads files (`.xml`, as the Inverse Dynamics tool reads them): which body
//! each plate's load is applied to and which GRF columns hold it.
//!
//! Read: the `ExternalLoads` element's `ExternalForce` entries (`applied_to_body`,
//! `force_expressed_in_body`, `point_expressed_in_body`, `force_identifier`,
//! `point_identifier`, `torque_identifier`, `data_source_name`, `isDisabled`) and its
//! `datafile` (the GRF file, relative to the XML file's folder). Other elements (the
//! `defaults` block of older files, `external_loads_model_kinematics_file`, ...) are ignored.
//!
//! Each OpenSim body is mapped onto one of soma's bodies by [`soma_body_of`]: the feet's
//! bones (`calcn`, `talus`, `toes`) onto soma's foot, `tibia`/`patella` onto the lower leg, and
//! so on. Only loads expressed in the ground frame are supported (force and point), as in
//! every OpenSim example; another frame is an error naming it.
//!
//! The XML is parsed by `roxmltree` (a read-only tree, no DTD entities expanded beyond its own
//! limits), after bounded reading ([`MAX_XML_BYTES`]).

use super::grf::PlateColumns;
use super::ImportError;
use crate::io::located::line_of;
use crate::model::Model;
use std::path::{Path, PathBuf};

/// The largest ExternalLoads file read, bytes (a real one is a few kB; OpenSim's oldest, with
/// a `defaults` block of muscle models, 20 kB).
pub const MAX_XML_BYTES: u64 = 4 * 1024 * 1024;

/// The deepest element nesting accepted (a real file nests 6 deep).
pub const MAX_XML_DEPTH: usize = 64;

/// One `ExternalForce` entry.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalForceEntry {
    /// Its `name` attribute.
    pub name: String,
    /// The OpenSim body (`applied_to_body`), as written.
    pub opensim_body: String,
    /// The soma body it maps onto (1..=N).
    pub body: usize,
    /// The GRF columns (force, point and torque identifiers).
    pub columns: PlateColumns,
    /// The 1-based line of the entry.
    pub line: usize,
}

/// An ExternalLoads file read for a model.
#[derive(Debug, Clone, PartialEq)]
pub struct ExternalLoads {
    /// The file (as given).
    pub file: String,
    /// `datafile`, resolved against the XML file's folder; `None` if absent or empty.
    pub datafile: Option<PathBuf>,
    /// The enabled entries, in file order.
    pub forces: Vec<ExternalForceEntry>,
    /// Disabled entries skipped (`isDisabled` true), by name.
    pub disabled: Vec<String>,
}

/// The soma body name an OpenSim body name maps onto (gait2392, gait2354, Rajagopal 2016,
/// Hamner's full-body model), or `None` for a body with no counterpart.
pub fn soma_body_of(opensim: &str) -> Option<&'static str> {
    let (stem, side) = match opensim.rsplit_once('_') {
        Some((s, "r")) => (s, "right"),
        Some((s, "l")) => (s, "left"),
        _ => (opensim, ""),
    };
    let name = match (stem, side) {
        ("pelvis", "") => "lower torso (pelvis)",
        ("torso", "") => "upper torso (chest)",
        ("head", "") => "head",
        ("femur", "right") => "upper right leg",
        ("femur", "left") => "upper left leg",
        ("tibia" | "patella", "right") => "lower right leg",
        ("tibia" | "patella", "left") => "lower left leg",
        ("talus" | "calcn" | "toes", "right") => "right foot",
        ("talus" | "calcn" | "toes", "left") => "left foot",
        ("humerus", "right") => "upper right arm",
        ("humerus", "left") => "upper left arm",
        ("ulna" | "radius", "right") => "lower right arm",
        ("ulna" | "radius", "left") => "lower left arm",
        ("hand", "right") => "right hand",
        ("hand", "left") => "left hand",
        _ => return None,
    };
    Some(name)
}

/// The trimmed text of `node`'s child element `tag`, with its 1-based line, if present.
fn child_text<'a>(node: roxmltree::Node<'a, 'a>, tag: &str, text: &str) -> Option<(String, usize)> {
    node.children()
        .find(|c| c.is_element() && c.has_tag_name(tag))
        .map(|c| {
            (
                c.text().unwrap_or_default().trim().to_string(),
                line_of(text, c.range().start),
            )
        })
}

/// An error if elements nest deeper than [`MAX_XML_DEPTH`] (one pass in document order, each
/// node's depth from its parent's).
fn depth_ok(doc: &roxmltree::Document, file: &str, text: &str) -> Result<(), ImportError> {
    let mut depth = vec![0usize; doc.descendants().count() + 1];
    for n in doc.descendants() {
        let d = n.parent().map_or(0, |p| depth[p.id().get_usize()] + 1);
        depth[n.id().get_usize()] = d;
        if n.is_element() && d > MAX_XML_DEPTH {
            return Err(ImportError::at(
                file,
                line_of(text, n.range().start),
                format!(
                    "elements nested more than {MAX_XML_DEPTH} deep: not an ExternalLoads file"
                ),
            ));
        }
    }
    Ok(())
}

/// One `ExternalForce` element `n`, for `model`; `None` if disabled.
fn entry(
    n: roxmltree::Node,
    model: &Model,
    file: &str,
    text: &str,
) -> Result<Option<ExternalForceEntry>, ImportError> {
    let line = line_of(text, n.range().start);
    let name = n.attribute("name").unwrap_or("").to_string();
    let what = |k: &str| format!("ExternalForce `{name}`: {k}");
    if let Some((v, l)) = child_text(n, "isDisabled", text) {
        match v.to_ascii_lowercase().as_str() {
            "true" => return Ok(None),
            "false" | "" => {}
            _ => {
                return Err(ImportError::at(
                    file,
                    l,
                    what(&format!("isDisabled `{v}` is not true or false")),
                ))
            }
        }
    }
    let required = |tag: &str| -> Result<(String, usize), ImportError> {
        match child_text(n, tag, text) {
            Some((v, l)) if !v.is_empty() => Ok((v, l)),
            Some((_, l)) => Err(ImportError::at(file, l, what(&format!("{tag} is empty")))),
            None => Err(ImportError::at(file, line, what(&format!("no {tag}")))),
        }
    };
    for tag in ["force_expressed_in_body", "point_expressed_in_body"] {
        if let Some((v, l)) = child_text(n, tag, text) {
            if !v.is_empty() && v != "ground" {
                return Err(ImportError::at(
                    file,
                    l,
                    what(&format!(
                        "{tag} `{v}`: only loads expressed in `ground` are supported"
                    )),
                ));
            }
        }
    }
    let (body_name, bl) = required("applied_to_body")?;
    let body = soma_body_of(&body_name)
        .and_then(|s| model.find_body(s))
        .map(|b| b.number)
        .ok_or_else(|| {
            ImportError::at(
                file,
                bl,
                what(&format!(
                    "applied_to_body `{body_name}`: no soma body for it (known: pelvis, torso, head, femur_r/l, tibia_r/l, patella_r/l, talus_r/l, calcn_r/l, toes_r/l, humerus_r/l, ulna_r/l, radius_r/l, hand_r/l, in model {})",
                    model.name()
                )),
            )
        })?;
    let force = required("force_identifier")?.0;
    let point = required("point_identifier")?.0;
    let torque = child_text(n, "torque_identifier", text)
        .map(|(v, _)| v)
        .filter(|v| !v.is_empty());
    Ok(Some(ExternalForceEntry {
        name: name.clone(),
        opensim_body: body_name,
        body,
        columns: PlateColumns {
            name,
            force,
            point,
            torque,
        },
        line,
    }))
}

/// An ExternalLoads file's text (`file` names it in messages and is the folder `datafile` is
/// resolved against) for `model`. Errors name the line: not XML, no `ExternalLoads`, an
/// unknown body, a missing or empty identifier, a frame other than ground, nesting deeper
/// than [`MAX_XML_DEPTH`], no enabled entry.
pub fn parse_external_loads(
    text: &str,
    file: &str,
    model: &Model,
) -> Result<ExternalLoads, ImportError> {
    let opts = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: 1_000_000,
        ..roxmltree::ParsingOptions::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, opts).map_err(|e| {
        let p = e.pos();
        ImportError::at(file, p.row as usize, format!("not XML: {e}"))
    })?;
    depth_ok(&doc, file, text)?;
    let root = doc
        .descendants()
        .find(|n| n.has_tag_name("ExternalLoads"))
        .ok_or_else(|| {
            ImportError::file(
                file,
                "no <ExternalLoads> element: not an OpenSim ExternalLoads file",
            )
        })?;
    let mut forces = Vec::new();
    let mut disabled = Vec::new();
    for n in root
        .descendants()
        .filter(|n| n.has_tag_name("ExternalForce"))
    {
        match entry(n, model, file, text)? {
            Some(e) => forces.push(e),
            None => disabled.push(n.attribute("name").unwrap_or("").to_string()),
        }
    }
    if forces.is_empty() {
        return Err(ImportError::at(
            file,
            line_of(text, root.range().start),
            "no enabled <ExternalForce> entry",
        ));
    }
    let folder = Path::new(file).parent().unwrap_or(Path::new(""));
    let datafile = child_text(root, "datafile", text)
        .map(|(v, _)| v)
        .filter(|v| !v.is_empty())
        .map(|v| folder.join(v));
    Ok(ExternalLoads {
        file: file.to_string(),
        datafile,
        forces,
        disabled,
    })
}

/// Read an ExternalLoads file (bounded: at most [`MAX_XML_BYTES`]) for `model`; its
/// `datafile`, if named, must exist.
pub fn load_external_loads(path: &Path, model: &Model) -> Result<ExternalLoads, ImportError> {
    let shown = path.display().to_string();
    let bytes = crate::io::read::read_bytes(path, MAX_XML_BYTES)
        .map_err(|e| ImportError::file(&shown, format!("cannot read the file: {e}")))?;
    let text = super::utf8_text(bytes, &shown)?;
    let loads = parse_external_loads(&text, &shown, model)?;
    if let Some(d) = &loads.datafile {
        if !d.is_file() {
            let line = text.find("<datafile").map_or(1, |at| line_of(&text, at));
            return Err(ImportError::at(
                &shown,
                line,
                format!("datafile {}: no such file", d.display()),
            ));
        }
    }
    Ok(loads)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::anthropometry::load_builtin;

    const GAIT2392: &str =
        "../../tests/data/opensim-models/Gait2392_Simbody/subject01_walk1_grf.xml";

    fn doc(forces: &str) -> String {
        format!("<?xml version=\"1.0\"?>\n<OpenSimDocument Version=\"20302\">\n<ExternalLoads name=\"x\">\n<objects>\n{forces}</objects>\n<datafile> grf.mot </datafile>\n</ExternalLoads>\n</OpenSimDocument>\n")
    }

    fn force(body: &str, extra: &str) -> String {
        format!("<ExternalForce name=\"f\">\n<applied_to_body>{body}</applied_to_body>\n<force_identifier>ground_force_v</force_identifier>\n<point_identifier>ground_force_p</point_identifier>\n{extra}</ExternalForce>\n")
    }

    #[test]
    fn gait2392_external_loads() {
        let m = load_builtin("huston-male-50").unwrap();
        let e = load_external_loads(Path::new(GAIT2392), &m).unwrap();
        assert_eq!(e.forces.len(), 2);
        assert_eq!(e.forces[0].opensim_body, "calcn_r");
        assert_eq!(m.body(e.forces[0].body).unwrap().name, "right foot");
        assert_eq!(m.body(e.forces[1].body).unwrap().name, "left foot");
        assert_eq!(e.forces[1].columns.force, "1_ground_force_v");
        assert_eq!(e.forces[1].columns.point, "1_ground_force_p");
        assert_eq!(
            e.forces[1].columns.torque.as_deref(),
            Some("1_ground_torque_")
        );
        assert_eq!(e.forces[0].line, 5);
        let d = e.datafile.unwrap();
        assert!(d.ends_with("Gait2392_Simbody/subject01_walk1_grf.mot") && d.is_file());
    }

    #[test]
    fn bad_inputs() {
        let m = load_builtin("huston-male-50").unwrap();
        let p = |t: &str| parse_external_loads(t, "dir/x.xml", &m);
        let e = p("not xml at all").unwrap_err();
        assert!(e.message.starts_with("not XML"), "{e}");
        let e = p("<a><b></a>").unwrap_err();
        assert!(e.message.starts_with("not XML"), "{e}");
        let e = p("<OpenSimDocument/>").unwrap_err();
        assert!(e.message.contains("no <ExternalLoads>"), "{e}");
        let e = p(&doc(&force("scapula_r", ""))).unwrap_err();
        assert!(e.message.contains("`scapula_r`: no soma body"), "{e}");
        assert_eq!(e.line, Some(6));
        let e = p(&doc("<ExternalForce name=\"f\">\n<applied_to_body>calcn_r</applied_to_body>\n</ExternalForce>\n")).unwrap_err();
        assert!(e.message.contains("no force_identifier"), "{e}");
        let e = p(&doc(&force(
            "calcn_r",
            "<point_identifier> </point_identifier>\n",
        )));
        // A second, empty point_identifier: the first one counts; still fine.
        assert!(e.is_ok());
        let e = p(&doc("<ExternalForce name=\"f\"><applied_to_body>calcn_r</applied_to_body><force_identifier>v</force_identifier><point_identifier/></ExternalForce>")).unwrap_err();
        assert!(e.message.contains("point_identifier is empty"), "{e}");
        let e = p(&doc(&force(
            "calcn_r",
            "<force_expressed_in_body>calcn_r</force_expressed_in_body>\n",
        )))
        .unwrap_err();
        assert!(
            e.message.contains("only loads expressed in `ground`"),
            "{e}"
        );
        let e = p(&doc(&force("calcn_r", "<isDisabled>true</isDisabled>\n"))).unwrap_err();
        assert!(e.message.contains("no enabled"), "{e}");
        let e = p(&doc(&force("calcn_r", "<isDisabled>maybe</isDisabled>\n"))).unwrap_err();
        assert!(e.message.contains("isDisabled `maybe`"), "{e}");
        // Deep nesting: refused, without overflowing the stack.
        let deep = format!("{}{}", "<a>".repeat(20_000), "</a>".repeat(20_000));
        let e = p(&deep).unwrap_err();
        assert!(
            e.message.contains("nested") || e.message.starts_with("not XML"),
            "{e}"
        );
        // A DTD (entity expansion): refused.
        let e = p("<!DOCTYPE x [<!ENTITY a \"aaaa\">]><x>&a;</x>").unwrap_err();
        assert!(e.message.starts_with("not XML"), "{e}");
        // The datafile is resolved against the XML's folder.
        let ok = p(&doc(&force("toes_l", ""))).unwrap();
        assert_eq!(ok.datafile, Some(PathBuf::from("dir/grf.mot")));
        assert_eq!(m.body(ok.forces[0].body).unwrap().name, "left foot");
        assert_eq!(ok.forces[0].columns.torque, None);
    }

    #[test]
    fn files_that_cannot_be_used() {
        let m = load_builtin("huston-male-50").unwrap();
        let dir = std::env::temp_dir().join(format!("soma-xl-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let x = dir.join("loads.xml");
        std::fs::write(&x, doc(&force("calcn_r", ""))).unwrap();
        let e = load_external_loads(&x, &m).unwrap_err();
        assert!(e.message.contains("grf.mot: no such file"), "{e}");
        assert_eq!(e.line, Some(11));
        // A huge file: refused before parsing.
        let big = dir.join("big.xml");
        let f = std::fs::File::create(&big).unwrap();
        f.set_len(MAX_XML_BYTES + 1).unwrap();
        let e = load_external_loads(&big, &m).unwrap_err();
        assert!(e.message.contains("cannot read"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
