//! `soma import FILE` (a summary of a motion or marker file, and its conversion) and the
//! motion-reading options it shares with `soma inverse --motion` (crate::inverse). Every number
//! comes from the `soma` library.

use crate::export::write_atomically;
use crate::CliError;
use soma::io::import::load_c3d;
use soma::io::import::load_trc;
use soma::io::import::BvhAxes;
use soma::io::import::{load_motion, ImportOptions, MotionFormat};
use soma::model::{coordinate_names, mot_names, to_opensim, Model};
use soma::motion::Motion;
use std::fmt::Write as _;
use std::path::Path;

/// The motion file format option.
#[derive(Clone, Copy, Debug, clap::ValueEnum, PartialEq, Eq)]
pub enum MotionFormatArg {
    /// From the file name (.mot, .sto, .bvh).
    Auto,
    /// OpenSim .mot / .sto.
    Mot,
    /// Biovision Hierarchy.
    Bvh,
}

/// How to read a motion file (shared by `soma inverse --motion` and `soma import`).
#[derive(clap::Args, Debug, Clone)]
pub struct MotionArgs {
    /// The motion file's format.
    #[arg(long = "motion-format", value_enum, default_value_t = MotionFormatArg::Auto)]
    pub motion_format: MotionFormatArg,
    /// A mapping file (TOML; docs/motion-import.md): a .mot coordinate mapping or a BVH
    /// skeleton mapping [default: soma's own columns or OpenSim's full-body names; the CMU BVH
    /// skeleton].
    #[arg(long)]
    pub mapping: Option<String>,
    /// BVH: metres per file length unit (0.01 for cm, 0.0254 for inches).
    #[arg(long, default_value_t = 1.0, allow_hyphen_values = true)]
    pub scale: f64,
    /// BVH: the file's up axis (x, y, z, -x, -y, -z).
    #[arg(long = "bvh-up", default_value = "y", allow_hyphen_values = true)]
    pub bvh_up: String,
    /// BVH: the file's forward axis (the way the skeleton faces in its rest pose).
    #[arg(long = "bvh-forward", default_value = "z", allow_hyphen_values = true)]
    pub bvh_forward: String,
}

impl MotionArgs {
    pub(crate) fn options(&self) -> Result<ImportOptions, CliError> {
        let bvh_axes = BvhAxes::parse(&self.bvh_up, &self.bvh_forward).ok_or_else(|| {
            CliError(format!(
                "--bvh-up {} --bvh-forward {}: each must be one of x, y, z, -x, -y, -z, and they must be different axes",
                self.bvh_up, self.bvh_forward
            ))
        })?;
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return Err(CliError(format!(
                "--scale {}: must be a positive number of metres per file unit",
                self.scale
            )));
        }
        Ok(ImportOptions {
            format: match self.motion_format {
                MotionFormatArg::Auto => None,
                MotionFormatArg::Mot => Some(MotionFormat::Storage),
                MotionFormatArg::Bvh => Some(MotionFormat::Bvh),
            },
            mapping: self.mapping.as_ref().map(Into::into),
            scale: self.scale,
            bvh_axes,
        })
    }
}

/// The soma `.mot` of a motion: the columns `soma simulate` writes (root_tx.. in OpenSim
/// axes, m; `<joint>_alpha/_beta/_gamma`, deg), readable by `soma import` and OpenSim.
pub(crate) fn soma_mot(model: &Model, m: &Motion) -> Result<String, CliError> {
    let mut s = format!(
        "{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\nConverted by soma import from {}; columns as soma simulate's trajectory.mot (docs/motion-import.md).\nendheader\ntime",
        m.source.split_whitespace().next().unwrap_or("motion"),
        m.time_s.len(),
        3 * model.len() + 4,
        m.source
    );
    for c in mot_names(&coordinate_names(model)) {
        let _ = write!(s, "\t{c}");
    }
    s.push('\n');
    for (t, c) in m.time_s.iter().zip(&m.frames) {
        let q = c
            .coordinates()
            .map_err(|e| CliError(format!("{}: at t = {t} s: {e}", m.source)))?;
        let r = to_opensim(nalgebra::Vector3::new(q[0], q[1], q[2]));
        let _ = write!(s, "{t:.9}\t{:.9e}\t{:.9e}\t{:.9e}", r.x, r.y, r.z);
        for v in &q[3..] {
            let _ = write!(s, "\t{:.9e}", v.to_degrees());
        }
        s.push('\n');
    }
    Ok(s)
}

/// A label from a file as shown in a summary: control characters (tab, newline, escape)
/// written as Rust escapes (`\t`, `\n`, `\u{1b}`), so that a label cannot break the lines
/// or drive the terminal.
fn printable(label: &str) -> std::borrow::Cow<'_, str> {
    if !label.chars().any(char::is_control) {
        return label.into();
    }
    label
        .chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect::<String>()
        .into()
}

/// `soma import FILE`: a summary of a motion (.mot, .sto, .bvh) or marker (.c3d, .trc) file;
/// with `-o`, the motion as a soma .mot, or the markers as .csv or .trc.
pub fn import(
    model: &Model,
    file: &str,
    args: &MotionArgs,
    output: Option<&str>,
) -> Result<String, CliError> {
    let path = Path::new(file);
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let mut s = String::new();
    if let Some(kind @ ("c3d" | "trc")) = ext.as_deref() {
        let m = if kind == "c3d" {
            load_c3d(path)?
        } else {
            load_trc(path)?
        };
        let seen = m.visible_counts();
        let n = m.positions.len();
        let _ = writeln!(s, "{} markers: {file}", kind.to_ascii_uppercase());
        let _ = writeln!(
            s,
            "frames:  {n} at {} Hz from frame {} ({:.6} s)",
            m.rate_hz,
            m.first_frame,
            n.saturating_sub(1) as f64 / m.rate_hz
        );
        let _ = writeln!(s, "units:   {} (written in m)", m.units);
        let _ = writeln!(s, "markers: {}", m.labels.len());
        for (l, c) in m.labels.iter().zip(&seen) {
            let _ = writeln!(s, "  {:<16} seen in {c} of {n} frames", printable(l));
        }
        if let Some(o) = output {
            let lower = o.to_ascii_lowercase();
            let text = if lower.ends_with(".trc") {
                m.to_trc(
                    Path::new(o)
                        .file_name()
                        .and_then(|f| f.to_str())
                        .unwrap_or(o),
                )
            } else if lower.ends_with(".csv") {
                m.to_csv()
            } else {
                return Err(CliError(format!(
                    "-o {o}: markers are written as .csv or .trc"
                )));
            };
            write_atomically(Path::new(o), text.as_bytes())?;
            let _ = writeln!(s, "written: {o}");
        }
        return Ok(s);
    }
    let m = load_motion(model, path, &args.options()?)?;
    m.validate(model)
        .map_err(|e| CliError(format!("{file}: {e}")))?;
    let n = m.time_s.len();
    let _ = writeln!(s, "Motion of {}: {file}", model.name());
    let _ = writeln!(s, "source:  {}", m.source);
    let _ = writeln!(
        s,
        "samples: {n} from {:.6} s to {:.6} s",
        m.time_s[0],
        m.time_s[n - 1]
    );
    let first = m.frames[0]
        .p_OO1_0
        .map(|v| if v.abs() < 5e-9 { 0.0 } else { v });
    let _ = writeln!(
        s,
        "root:    ({:.4}, {:.4}, {:.4}) m at the start",
        first.x, first.y, first.z
    );
    let _ = writeln!(
        s,
        "range of each joint's Bryant angles over the motion (deg):"
    );
    let qs: Vec<Vec<f64>> = m
        .frames
        .iter()
        .zip(&m.time_s)
        .map(|(c, t)| {
            c.coordinates()
                .map_err(|e| CliError(format!("{file}: at t = {t} s: {e}")))
        })
        .collect::<Result<_, _>>()?;
    for b in model.bodies() {
        let mut parts = Vec::new();
        for (a, name) in ["alpha", "beta", "gamma"].iter().enumerate() {
            let col = 3 * b.number + a;
            let (lo, hi) = qs
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
                    (l.min(q[col]), h.max(q[col]))
                });
            // Rounding noise (e.g. -1e-17) is shown as 0, not -0.00.
            let deg = |v: f64| if v.abs() < 5e-9 { 0.0 } else { v.to_degrees() };
            parts.push(format!("{name} {:>8.2} ..{:>8.2}", deg(lo), deg(hi)));
        }
        let _ = writeln!(s, "  {:<16} {}", b.joint, parts.join("  "));
    }
    if let Some(o) = output {
        if !o.to_ascii_lowercase().ends_with(".mot") {
            return Err(CliError(format!("-o {o}: a motion is written as .mot")));
        }
        write_atomically(Path::new(o), soma_mot(model, &m)?.as_bytes())?;
        let _ = writeln!(s, "written: {o}");
    }
    Ok(s)
}
