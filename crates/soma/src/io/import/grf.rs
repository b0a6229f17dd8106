//! OpenSim ground-reaction files (`.mot` / `.sto`, read by [`super::parse_storage`]): per
//! plate three force columns, three centre-of-pressure columns and (optionally) three torque
//! columns, in OpenSim's ground axes (X forward, Y up, Z right; N, m, N m), turned into soma's
//! R ([`crate::ground_reaction::GroundReactions`]).
//!
//! The column names real files use (OpenSim's example pipelines):
//!
//! - `ground_force_vx vy vz`, `ground_force_px py pz`, `ground_torque_x y z`, prefixed for the
//!   other plates by `1_`, `2_`, ... (Gait2392, Gait2354, Gait10dof18musc: the Gait2392 file's
//!   second plate is `1_ground_force_vx`, `1_ground_torque_x`, not a repeated label);
//! - a side in the prefix or after `force_` (`R_ground_force_vx`, `l_ground_force_vx`,
//!   `ground_force_r_vx`, `ground_torque_r_x`: Rajagopal 2016);
//! - another stem (`right_foot_force_vx`, `right_foot_torque_x`);
//! - `ground_moment_*` for the torque (`ground_moment_x`);
//! - the labels of several plates repeated unchanged (older exports): the k-th occurrence
//!   (k ≥ 2) of a label is read as `#k_<label>`, the k-th plate (plate name `#k_`).
//!
//! A plate is found from its force columns `<stem>force_<side>vx/vy/vz`; its point is
//! `<stem>force_<side>px/py/pz` (required), its torque `<stem>torque_<side>x/y/z` or
//! `<stem>moment_<side>x/y/z` (zero, with a warning, if absent). An OpenSim ExternalLoads file
//! names the columns itself ([`PlateColumns`] from `super::external_loads`).

use super::storage::Storage;
use super::ImportError;
use crate::ground_reaction::{GroundReactions, Plate};
use crate::markers::LabAxes;
use nalgebra::{Matrix3, Vector3};
use std::path::Path;

/// Where one plate's columns are: identifiers as an OpenSim ExternalForce names them (the
/// label less its final `x`, `y` or `z`).
#[derive(Debug, Clone, PartialEq)]
pub struct PlateColumns {
    /// The plate's name ([`Plate::name`]): the identifier's prefix (`""`, `"1_"`, `"r_"`).
    pub name: String,
    /// The force identifier, e.g. `ground_force_v` (columns `ground_force_vx/vy/vz`).
    pub force: String,
    /// The point identifier, e.g. `ground_force_p`.
    pub point: String,
    /// The torque identifier, e.g. `ground_torque_`; `None`: no torque (zero).
    pub torque: Option<String>,
}

/// A GRF file read: the plates in R, the columns they came from, and what the reader warns
/// about (for the CLI to print).
#[derive(Debug, Clone, PartialEq)]
pub struct GrfFile {
    /// The plates, in soma's R.
    pub reactions: GroundReactions,
    /// Each plate's columns, in the plates' order.
    pub columns: Vec<PlateColumns>,
    /// Warnings (a plate without torque columns).
    pub warnings: Vec<String>,
}

/// The 0-based column of `label` (exact, then ASCII case ignored).
fn column_of(t: &Storage, label: &str) -> Option<usize> {
    t.column(label)
}

/// The three columns `<id>x`, `<id>y`, `<id>z`, if all are there.
fn triple(t: &Storage, id: &str) -> Option<[usize; 3]> {
    let c = |a: &str| column_of(t, &format!("{id}{a}"));
    Some([c("x")?, c("y")?, c("z")?])
}

/// The text with the repeated labels of its labels line (the first non-blank line after
/// `endheader`) renamed: the k-th occurrence (k ≥ 2) of `L` becomes `#k_L`. Other lines, and
/// so every line number, are unchanged; a text without repeats is returned as it is.
fn renamed_repeats(text: &str) -> std::borrow::Cow<'_, str> {
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    let Some(end) = lines
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case("endheader"))
    else {
        return text.into();
    };
    let Some(k) = (end + 1..lines.len()).find(|&k| !lines[k].trim().is_empty()) else {
        return text.into();
    };
    let labels: Vec<&str> = lines[k].split_whitespace().collect();
    let mut seen: std::collections::HashMap<&str, usize> = std::collections::HashMap::new();
    let mut renamed = Vec::with_capacity(labels.len());
    let mut any = false;
    for l in &labels {
        let c = seen.entry(l).or_insert(0);
        *c += 1;
        if *c > 1 {
            any = true;
            renamed.push(format!("#{c}_{l}"));
        } else {
            renamed.push((*l).to_string());
        }
    }
    if !any {
        return text.into();
    }
    let mut out = String::with_capacity(text.len() + 8 * labels.len());
    for l in &lines[..k] {
        out.push_str(l);
    }
    out.push_str(&renamed.join("\t"));
    out.push('\n');
    for l in &lines[k + 1..] {
        out.push_str(l);
    }
    out.into()
}

/// Splits a force identifier `<stem>force_<side>v` into (stem, side); `None` if the label is
/// not of that form.
fn split_force_id(id: &str) -> Option<(&str, &str)> {
    let lower = id.to_ascii_lowercase();
    let body = lower.strip_suffix('v')?;
    let at = body.rfind("force_")?;
    let side = &id[at + "force_".len()..id.len() - 1];
    // The side is empty or a short tag such as `r_`, `l_`.
    (side.is_empty() || (side.len() <= 6 && side.ends_with('_'))).then_some((&id[..at], side))
}

/// The plate name of a force identifier's (stem, side): the stem less `ground_`, then the side
/// (`""`, `"1_"`, `"r_"`, `"right_foot_"`).
fn plate_name(stem: &str, side: &str) -> String {
    let s = stem
        .strip_suffix("ground_")
        .or_else(|| stem.strip_suffix("GROUND_"))
        .unwrap_or(stem);
    format!("{s}{side}")
}

/// The plates of a Storage table found from its labels (module doc). Errors at the labels
/// line: no plate at all, a plate's point columns missing, a point (`..._px`) column without
/// force columns.
pub fn plate_columns(t: &Storage) -> Result<Vec<PlateColumns>, ImportError> {
    let mut out: Vec<PlateColumns> = Vec::new();
    for label in &t.labels {
        let Some(id) = label
            .strip_suffix("vx")
            .or_else(|| label.strip_suffix("VX"))
            .map(|s| format!("{s}v"))
        else {
            continue;
        };
        let Some((stem, side)) = split_force_id(&id) else {
            continue;
        };
        let (stem, side) = (stem.to_string(), side.to_string());
        let point = format!("{stem}force_{side}p");
        let torque = [
            format!("{stem}torque_{side}"),
            format!("{stem}moment_{side}"),
        ]
        .into_iter()
        .find(|tid| triple(t, tid).is_some());
        out.push(PlateColumns {
            name: plate_name(&stem, &side),
            force: id,
            point,
            torque,
        });
    }
    check_orphan_points(t, &out)?;
    if out.is_empty() {
        return Err(ImportError::at(
            &t.file,
            t.labels_line,
            "no force-plate columns: expected `ground_force_vx`, `ground_force_vy`, `ground_force_vz` (and `_px..`, `ground_torque_x..`), or prefixed `1_ground_force_vx`, ...",
        ));
    }
    Ok(out)
}

/// An error for a centre-of-pressure column (`..force_px`) whose plate has no force columns.
fn check_orphan_points(t: &Storage, plates: &[PlateColumns]) -> Result<(), ImportError> {
    for label in &t.labels {
        let Some(id) = label
            .strip_suffix("px")
            .or_else(|| label.strip_suffix("PX"))
            .map(|s| format!("{s}p"))
        else {
            continue;
        };
        let lower = id.to_ascii_lowercase();
        if !lower.contains("force_") {
            continue;
        }
        if !plates.iter().any(|p| p.point.eq_ignore_ascii_case(&id)) {
            return Err(ImportError::at(
                &t.file,
                t.labels_line,
                format!(
                    "column `{label}`: a centre of pressure without its force columns `{}vx`, `{}vy`, `{}vz`",
                    &id[..id.len() - 1],
                    &id[..id.len() - 1],
                    &id[..id.len() - 1]
                ),
            ));
        }
    }
    Ok(())
}

/// One plate's columns `c` read from `t`, components turned into R by `a`.
fn read_plate(
    t: &Storage,
    c: &PlateColumns,
    a: &Matrix3<f64>,
    warnings: &mut Vec<String>,
) -> Result<Plate, ImportError> {
    let need = |id: &str, what: &str| {
        triple(t, id).ok_or_else(|| {
            ImportError::at(
                &t.file,
                t.labels_line,
                format!(
                    "plate `{}`: no {what} columns `{id}x`, `{id}y`, `{id}z`",
                    c.name
                ),
            )
        })
    };
    let f = need(&c.force, "force")?;
    let p = need(&c.point, "point (centre of pressure)")?;
    let m = match &c.torque {
        Some(id) => Some(need(id, "torque")?),
        None => {
            warnings.push(format!(
                "{}: plate `{}` has no torque columns: its free moment is taken as zero",
                t.file, c.name
            ));
            None
        }
    };
    let v = |row: &[f64], j: [usize; 3]| a * Vector3::new(row[j[0]], row[j[1]], row[j[2]]);
    Ok(Plate {
        name: c.name.clone(),
        force: t.rows.iter().map(|r| v(r, f)).collect(),
        cop: t.rows.iter().map(|r| v(r, p)).collect(),
        free_moment: t
            .rows
            .iter()
            .map(|r| m.map_or_else(Vector3::zeros, |m| v(r, m)))
            .collect(),
    })
}

/// The plates `columns` of a Storage table, in the file's axes `axes`, as soma's R; warnings
/// for plates without torque. Errors at the labels line for missing columns.
pub fn grf_from_storage(
    t: &Storage,
    columns: &[PlateColumns],
    axes: &LabAxes,
) -> Result<GrfFile, ImportError> {
    if t.rows.is_empty() {
        return Err(ImportError::at(
            &t.file,
            t.labels_line,
            "no rows: a ground-reaction file needs at least one sample",
        ));
    }
    let a = axes.to_soma();
    let mut warnings = Vec::new();
    let plates = columns
        .iter()
        .map(|c| read_plate(t, c, &a, &mut warnings))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(GrfFile {
        reactions: GroundReactions {
            source: t.file.clone(),
            time_s: t.times(),
            plates,
        },
        columns: columns.to_vec(),
        warnings,
    })
}

/// An OpenSim GRF file's text (`file` names it in messages), in OpenSim's ground axes
/// ([`LabAxes::OPENSIM`]): the plates `columns` (as an ExternalLoads file names them), or
/// with `None` every plate found from the labels ([`plate_columns`]).
pub fn parse_grf(
    text: &str,
    file: &str,
    columns: Option<&[PlateColumns]>,
) -> Result<GrfFile, ImportError> {
    let t = super::storage::parse_storage(&renamed_repeats(text), file)?;
    match columns {
        Some(c) => grf_from_storage(&t, c, &LabAxes::OPENSIM),
        None => grf_from_storage(&t, &plate_columns(&t)?, &LabAxes::OPENSIM),
    }
}

/// Read an OpenSim GRF `.mot`/`.sto` file (bounded reading): the plates `columns`, or every
/// plate found from the labels ([`parse_grf`]).
pub fn load_grf(path: &Path, columns: Option<&[PlateColumns]>) -> Result<GrfFile, ImportError> {
    let text = super::read_text(path)?;
    parse_grf(&text, &path.display().to_string(), columns)
}

#[cfg(test)]
mod tests {
    use super::*;

    const GAIT2392: &str =
        "../../tests/data/opensim-models/Gait2392_Simbody/subject01_walk1_grf.mot";

    fn grf(labels: &str, rows: &[&str]) -> Result<GrfFile, ImportError> {
        let n = labels.split_whitespace().count();
        let mut s = format!(
            "grf\nnRows={}\nnColumns={n}\nendheader\n{labels}\n",
            rows.len()
        );
        for r in rows {
            s.push_str(r);
            s.push('\n');
        }
        parse_grf(&s, "t.mot", None)
    }

    #[test]
    fn gait2392_plates_and_first_row() {
        let g = load_grf(Path::new(GAIT2392), None).unwrap();
        let r = &g.reactions;
        assert!(g.warnings.is_empty());
        assert_eq!(r.time_s.len(), 1501);
        assert_eq!(r.plates.len(), 2);
        assert_eq!(r.plates[0].name, "");
        assert_eq!(r.plates[1].name, "1_");
        assert_eq!(g.columns[1].force, "1_ground_force_v");
        assert_eq!(g.columns[1].torque.as_deref(), Some("1_ground_torque_"));
        // The file's first row (OpenSim: X forward, Y up, Z right) in R: (x, -z, y).
        let f = r.plates[0].force[0];
        assert_eq!(f, Vector3::new(101.5119767, 47.44870554, 745.4661142));
        let p = r.plates[0].cop[0];
        assert_eq!(p, Vector3::new(0.37898285, -0.12774652, -0.0075));
        let t = r.plates[1].free_moment[0];
        assert_eq!(t, Vector3::new(1.5550397, -6.88030347, -0.75741936));
        assert_eq!(r.time_s[1500], 2.5);
    }

    #[test]
    fn column_name_variants() {
        let row = "0 1 2 3 4 5 6 7 8 9";
        let g = grf(
            "time ground_force_r_vx ground_force_r_vy ground_force_r_vz ground_force_r_px ground_force_r_py ground_force_r_pz ground_moment_r_x ground_moment_r_y ground_moment_r_z",
            &[row],
        )
        .unwrap();
        assert_eq!(g.reactions.plates[0].name, "r_");
        assert_eq!(g.columns[0].torque.as_deref(), Some("ground_moment_r_"));
        assert_eq!(
            g.reactions.plates[0].free_moment[0],
            Vector3::new(7.0, -9.0, 8.0)
        );
        let g = grf(
            "time L_ground_force_vx L_ground_force_vy L_ground_force_vz L_ground_force_px L_ground_force_py L_ground_force_pz",
            &["0 1 2 3 4 5 6"],
        )
        .unwrap();
        assert_eq!(g.reactions.plates[0].name, "L_");
        assert_eq!(g.warnings.len(), 1, "no torque columns: a warning");
        assert_eq!(g.reactions.plates[0].free_moment[0], Vector3::zeros());
        // Two plates under the same labels: by occurrence.
        let g = grf(
            "time ground_force_vx ground_force_vy ground_force_vz ground_force_px ground_force_py ground_force_pz ground_force_vx ground_force_vy ground_force_vz ground_force_px ground_force_py ground_force_pz",
            &["0 1 2 3 4 5 6 10 20 30 40 50 60"],
        )
        .unwrap();
        assert_eq!(g.reactions.plates.len(), 2);
        assert_eq!(g.reactions.plates[1].name, "#2_");
        assert_eq!(g.columns[1].force, "#2_ground_force_v");
        assert_eq!(
            g.reactions.plates[1].force[0],
            Vector3::new(10.0, -30.0, 20.0)
        );
    }

    #[test]
    fn bad_inputs() {
        let e = grf("time a b c", &["0 1 2 3"]).unwrap_err();
        assert!(e.message.contains("no force-plate columns"), "{e}");
        assert_eq!(e.line, Some(5));
        // Point columns without force columns.
        let e = grf(
            "time ground_force_px ground_force_py ground_force_pz",
            &["0 1 2 3"],
        )
        .unwrap_err();
        assert!(e.message.contains("without its force columns"), "{e}");
        // Force columns without point columns.
        let e = grf(
            "time ground_force_vx ground_force_vy ground_force_vz",
            &["0 1 2 3"],
        )
        .unwrap_err();
        assert!(
            e.message.contains("no point (centre of pressure) columns"),
            "{e}"
        );
        // A missing force component.
        let e = grf(
            "time ground_force_vx ground_force_vy ground_force_px ground_force_py ground_force_pz",
            &["0 1 2 3 4 5"],
        )
        .unwrap_err();
        assert!(e.message.contains("no force columns"), "{e}");
        // NaN and non-increasing times: refused by the Storage reader, at their line.
        let l = "time ground_force_vx ground_force_vy ground_force_vz ground_force_px ground_force_py ground_force_pz";
        let e = grf(l, &["0 1 2 NaN 4 5 6"]).unwrap_err();
        assert_eq!(e.line, Some(6), "{e}");
        let e = grf(l, &["0 1 2 3 4 5 6", "0 1 2 3 4 5 6"]).unwrap_err();
        assert_eq!(e.line, Some(7), "{e}");
        let e = grf(l, &["0 1 2 3 4 5"]).unwrap_err();
        assert_eq!(e.line, Some(6), "{e}");
        let e = grf(l, &[]).unwrap_err();
        assert!(e.message.contains("no data rows"), "{e}");
        // Huge numbers are finite numbers: read, not an error.
        let g = grf(l, &["0 1e300 2 3 4 5 6"]).unwrap();
        assert_eq!(g.reactions.plates[0].force[0].x, 1e300);
        let e = parse_grf("not a storage file", "x.mot", None).unwrap_err();
        assert!(e.message.contains("endheader"), "{e}");
    }
}
