//! Plots of a results folder: chosen quantities against time, as SVG (the charting of
//! [`super::chart`], which the folder's own plots use too) with labelled axes and units, legends and
//! titles. The unit of each column is read from its name's suffix (`_deg`, `_N`, `_Nm`, ...,
//! see [`unit_of`]).

use super::chart::{draw_panels, render, time_range, Panel, PANEL_HEIGHT, PLOT_WIDTH};
use super::ViewError;
use crate::results::{ReadError, ResultsFolder, Table, CSV_FILES};
use plotters::prelude::IntoDrawingArea;

/// A quantity to plot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// Bryant angles of each body relative to its lower body (trajectory.csv), one panel per
    /// joint, deg.
    JointAngles,
    /// Joint moments (joint_moments.csv, totals), one panel per joint, N m; the root force, N.
    JointMoments,
    /// Ground contact forces (contacts.csv): the vertical force of each contact that touched,
    /// and the total force's components, N.
    ContactForces,
    /// Energies (energy.csv), J, and the relative drift of the total.
    Energy,
    /// Linear momentum, kg m/s, and angular momentum about the mass centre, kg m^2/s
    /// (momentum.csv).
    Momentum,
    /// Mass-centre position (momentum.csv), m.
    MassCentre,
}

/// Every quantity, in the order of the documentation.
pub const QUANTITIES: [Quantity; 6] = [
    Quantity::JointAngles,
    Quantity::JointMoments,
    Quantity::ContactForces,
    Quantity::Energy,
    Quantity::Momentum,
    Quantity::MassCentre,
];

impl Quantity {
    /// The name on the command line, e.g. `joint-angles`.
    pub fn name(self) -> &'static str {
        match self {
            Quantity::JointAngles => "joint-angles",
            Quantity::JointMoments => "joint-moments",
            Quantity::ContactForces => "contact-forces",
            Quantity::Energy => "energy",
            Quantity::Momentum => "momentum",
            Quantity::MassCentre => "mass-centre",
        }
    }

    /// The quantity of a name.
    pub fn from_name(name: &str) -> Option<Quantity> {
        QUANTITIES.iter().copied().find(|q| q.name() == name)
    }

    /// The CSV file of the results folder it comes from.
    pub fn file(self) -> &'static str {
        match self {
            Quantity::JointAngles => "trajectory.csv",
            Quantity::JointMoments => "joint_moments.csv",
            Quantity::ContactForces => "contacts.csv",
            Quantity::Energy => "energy.csv",
            Quantity::Momentum | Quantity::MassCentre => "momentum.csv",
        }
    }
}

/// The unit of a column from its name's suffix, and the axis label for it: `_deg` gives
/// ("deg", "angle (deg)"). `None` for a name with no known unit suffix.
pub fn unit_of(column: &str) -> Option<(&'static str, &'static str)> {
    let suffix = column.rsplit('_').next()?;
    Some(match suffix {
        "s" => ("s", "time (s)"),
        "m" => ("m", "position (m)"),
        "deg" => ("deg", "angle (deg)"),
        "mps" => ("m/s", "velocity (m/s)"),
        "radps" => ("rad/s", "angular velocity (rad/s)"),
        "N" => ("N", "force (N)"),
        "Nm" => ("N m", "moment (N m)"),
        "J" => ("J", "energy (J)"),
        "kgmps" => ("kg m/s", "linear momentum (kg m/s)"),
        "kgm2ps" => ("kg m^2/s", "angular momentum (kg m^2/s)"),
        "rel" => ("1", "relative value (1)"),
        _ => return None,
    })
}

/// A column's name without its unit suffix: `left_knee.beta_deg` gives `left_knee.beta`.
fn stem(column: &str) -> &str {
    match (unit_of(column), column.rfind('_')) {
        (Some(_), Some(i)) => &column[..i],
        _ => column,
    }
}

fn table<'a>(folder: &'a ResultsFolder, file: &str) -> Result<&'a Table, ViewError> {
    folder
        .table(file)
        .ok_or_else(|| ReadError::MissingFile(folder.dir.join(file)).into())
}

fn series(t: &Table, time: &[f64], name: &str) -> (String, Vec<(f64, f64)>) {
    let v = t.column(name).unwrap_or(&[]);
    (
        stem(name).to_string(),
        time.iter().copied().zip(v.iter().copied()).collect(),
    )
}

fn time_of(t: &Table) -> Result<&[f64], ViewError> {
    t.column("time_s").ok_or_else(|| {
        ReadError::MissingColumn {
            path: t.path.clone(),
            column: "time_s".into(),
            model: "the time axis".into(),
        }
        .into()
    })
}

/// Panels grouping columns by their joint (the part of the name before the first '.').
fn by_joint(
    t: &Table,
    time: &[f64],
    keep: impl Fn(&str) -> bool,
    title: impl Fn(&str) -> String,
) -> Vec<Panel> {
    let mut panels: Vec<(String, Panel)> = Vec::new();
    for name in t.names.iter().filter(|n| keep(n)) {
        let joint = name.split('.').next().unwrap_or(name).to_string();
        let y_desc = unit_of(name).map_or("value", |u| u.1).to_string();
        let s = series(t, time, name);
        match panels
            .iter_mut()
            .find(|(j, p)| *j == joint && p.y_desc == y_desc)
        {
            Some((_, p)) => p.series.push(s),
            None => panels.push((
                joint.clone(),
                Panel {
                    title: title(&joint),
                    y_desc,
                    series: vec![s],
                },
            )),
        }
    }
    panels.into_iter().map(|(_, p)| p).collect()
}

fn panel(title: &str, t: &Table, time: &[f64], names: &[String]) -> Panel {
    Panel {
        title: title.to_string(),
        y_desc: names
            .first()
            .and_then(|n| unit_of(n))
            .map_or("value", |u| u.1)
            .to_string(),
        series: names.iter().map(|n| series(t, time, n)).collect(),
    }
}

fn names_where(t: &Table, f: impl Fn(&str) -> bool) -> Vec<String> {
    t.names.iter().filter(|n| f(n)).cloned().collect()
}

/// The panels of a quantity.
fn quantity_panels(folder: &ResultsFolder, q: Quantity) -> Result<(Vec<Panel>, &Table), ViewError> {
    let t = table(folder, q.file())?;
    let time = time_of(t)?;
    let panels = match q {
        Quantity::JointAngles => by_joint(
            t,
            time,
            |n| n.ends_with("_deg"),
            |j| format!("{j}: Bryant angles relative to the lower body"),
        ),
        Quantity::JointMoments => by_joint(
            t,
            time,
            |n| n != "time_s" && !n.contains("_driver"),
            |j| {
                if j == "root" {
                    "root: force on body 1 at O1 (in R)".to_string()
                } else {
                    format!("{j}: joint moment (total, in the lower body's frame)")
                }
            },
        ),
        Quantity::ContactForces => {
            let touched = names_where(t, |n| {
                n.ends_with(".fz_N")
                    && !n.starts_with("total.")
                    && t.column(n).is_some_and(|c| c.iter().any(|v| *v != 0.0))
            });
            let mut vertical = touched;
            vertical.push("total.fz_N".into());
            vec![
                panel(
                    "Vertical ground force per contact (contacts that never touched are left out)",
                    t,
                    time,
                    &vertical,
                ),
                panel(
                    "Total ground force (in R: x forward, y left, z up)",
                    t,
                    time,
                    &names_where(t, |n| n.starts_with("total.")),
                ),
            ]
        }
        Quantity::Energy => vec![
            panel("Energy", t, time, &names_where(t, |n| n.ends_with("_J"))),
            panel(
                "Relative drift of the total energy",
                t,
                time,
                &names_where(t, |n| n.ends_with("_rel")),
            ),
        ],
        Quantity::Momentum => vec![
            panel(
                "Linear momentum (in R)",
                t,
                time,
                &names_where(t, |n| n.ends_with("_kgmps")),
            ),
            panel(
                "Angular momentum about the mass centre (in R)",
                t,
                time,
                &names_where(t, |n| n.ends_with("_kgm2ps")),
            ),
        ],
        Quantity::MassCentre => vec![panel(
            "Mass-centre position (in R: x forward, y left, z up)",
            t,
            time,
            &names_where(t, |n| n.starts_with("com.") && n.ends_with("_m")),
        )],
    };
    let panels: Vec<Panel> = panels
        .into_iter()
        .filter(|p| !p.series.is_empty())
        .collect();
    if panels.is_empty() {
        return Err(ReadError::MissingColumn {
            path: t.path.clone(),
            column: format!("any column of {}", q.name()),
            model: q.name().into(),
        }
        .into());
    }
    Ok((panels, t))
}

/// Panels of chosen columns, looked up in `files` (the first file that has each), one panel
/// per file and unit.
fn column_panels<'a>(
    folder: &'a ResultsFolder,
    columns: &[String],
    files: &[&str],
) -> Result<(Vec<Panel>, &'a Table), ViewError> {
    let mut panels: Vec<(String, Panel)> = Vec::new();
    let mut first: Option<&Table> = None;
    for c in columns {
        let t = files
            .iter()
            .filter_map(|f| folder.table(f))
            .find(|t| t.column(c).is_some() && c != "time_s")
            .ok_or_else(|| ViewError::UnknownColumn {
                dir: folder.dir.clone(),
                column: c.clone(),
                files: files.join(", "),
            })?;
        let time = time_of(t)?;
        first.get_or_insert(t);
        let file = t
            .path
            .file_name()
            .map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let y_desc = unit_of(c).map_or("value", |u| u.1).to_string();
        let key = format!("{file} {y_desc}");
        let s = series(t, time, c);
        match panels.iter_mut().find(|(k, _)| *k == key) {
            Some((_, p)) => p.series.push(s),
            None => panels.push((
                key,
                Panel {
                    title: format!("{file}: {}", y_desc),
                    y_desc,
                    series: vec![s],
                },
            )),
        }
    }
    let t = first.ok_or_else(|| ViewError::Option("no columns given".into()))?;
    Ok((panels.into_iter().map(|(_, p)| p).collect(), t))
}

/// The panels and the time range of a plot: a quantity, or chosen columns (of the quantity's
/// file when both are given, of any CSV file of the folder otherwise); energy by default.
fn plot_panels(
    folder: &ResultsFolder,
    quantity: Option<Quantity>,
    columns: Option<&[String]>,
) -> Result<(Vec<Panel>, (f64, f64)), ViewError> {
    let (panels, t) = match (quantity, columns) {
        (q, Some(cols)) => {
            let files: Vec<&str> = match q {
                Some(q) => vec![q.file()],
                None => CSV_FILES.to_vec(),
            };
            column_panels(folder, cols, &files)?
        }
        (Some(q), None) => quantity_panels(folder, q)?,
        (None, None) => quantity_panels(folder, Quantity::Energy)?,
    };
    let time = time_of(t)?;
    Ok((
        panels,
        time_range(time.first().copied(), time.last().copied()),
    ))
}

/// The SVG text of a plot of a results folder (see [`plot_png`] for the same as PNG).
pub fn plot_svg(
    folder: &ResultsFolder,
    quantity: Option<Quantity>,
    columns: Option<&[String]>,
) -> Result<String, ViewError> {
    let (panels, x_range) = plot_panels(folder, quantity, columns)?;
    render(x_range, &panels).map_err(ViewError::Plot)
}

/// The PNG bytes of a plot of a results folder: the same panels and layout as [`plot_svg`],
/// drawn into a bitmap (text in the embedded DejaVu Sans).
pub fn plot_png(
    folder: &ResultsFolder,
    quantity: Option<Quantity>,
    columns: Option<&[String]>,
) -> Result<Vec<u8>, ViewError> {
    let (panels, x_range) = plot_panels(folder, quantity, columns)?;
    let (w, h) = (PLOT_WIDTH, PANEL_HEIGHT * panels.len().max(1) as u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let backend =
            super::glyph_backend::GlyphBackend::new(&mut buf, (w, h)).map_err(ViewError::Plot)?;
        let root = backend.into_drawing_area();
        draw_panels(&root, x_range, &panels).map_err(ViewError::Plot)?;
        root.present().map_err(|e| ViewError::Plot(e.to_string()))?;
    }
    super::raster::encode_png(w, h, &buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_the_suffixes() {
        assert_eq!(unit_of("left_knee.beta_deg"), Some(("deg", "angle (deg)")));
        assert_eq!(unit_of("pelvis.mx_driver_Nm").unwrap().0, "N m");
        assert_eq!(unit_of("h.norm_kgm2ps").unwrap().0, "kg m^2/s");
        assert_eq!(unit_of("drift_rel").unwrap().0, "1");
        assert_eq!(unit_of("nounit"), None);
        assert_eq!(stem("left_knee.beta_deg"), "left_knee.beta");
        assert_eq!(stem("nounit"), "nounit");
        for q in QUANTITIES {
            assert_eq!(Quantity::from_name(q.name()), Some(q));
        }
        assert_eq!(Quantity::from_name("speed"), None);
    }
}
