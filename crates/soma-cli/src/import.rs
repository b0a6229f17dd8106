//! The motion-reading options shared by `soma import`, `soma inverse --motion` and `soma view`, and `soma import
//! FILE` (a summary of a motion or C3D file, and its conversion). Every number comes from the
//! `soma` library.

use crate::export::write_atomically;
use crate::CliError;
use soma::io::import::BvhAxes;
use soma::io::import::{clinical_sequences, motion_angles};
use soma::io::import::{load_motion_report, ImportOptions, MotionFormat};
use soma::model::Model;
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
    /// A mapping (docs/motion-import.md): a built-in name (opensim-full-body; the BVH
    /// skeletons cmu-bvh, cmu-3dsmax-bvh, mixamo-bvh, poser-bvh, humanik-bvh) or a TOML file,
    /// a .mot coordinate mapping or a BVH skeleton mapping [default: soma's own columns or
    /// OpenSim's full-body names; the CMU BVH skeleton].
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
    /// Keep the samples from this time on (s, on the file's time base).
    #[arg(long, allow_hyphen_values = true)]
    pub start: Option<f64>,
    /// Keep the samples up to this time (s, on the file's time base).
    #[arg(long, allow_hyphen_values = true)]
    pub end: Option<f64>,
    /// BVH: drop the rest-pose (T-pose) frames the file begins with (a warning says how many).
    #[arg(long = "drop-tpose")]
    pub drop_tpose: bool,
    /// BVH: strip this prefix from the joint names (e.g. `mixamorig:`), so that a mapping
    /// written without it matches.
    #[arg(long = "bvh-prefix")]
    pub bvh_prefix: Option<String>,
    /// BVH: leave the root's OFFSET out of its position (a file whose root OFFSET repeats the
    /// height its position channels give).
    #[arg(long = "bvh-ignore-root-offset")]
    pub bvh_ignore_root_offset: bool,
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
        for (flag, v) in [("--start", self.start), ("--end", self.end)] {
            if v.is_some_and(|t| !t.is_finite()) {
                return Err(CliError(format!(
                    "{flag} {}: must be a finite number of seconds",
                    v.unwrap_or_default()
                )));
            }
        }
        if let (Some(a), Some(b)) = (self.start, self.end) {
            if a >= b {
                return Err(CliError(format!(
                    "--start {a} --end {b}: the start must be before the end"
                )));
            }
        }
        if self.bvh_prefix.as_deref() == Some("") {
            return Err(CliError("--bvh-prefix: give a non-empty prefix".into()));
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
            start_s: self.start,
            end_s: self.end,
            drop_tpose: self.drop_tpose,
            bvh_prefix: self.bvh_prefix.clone(),
            bvh_ignore_root_offset: self.bvh_ignore_root_offset,
        })
    }
}

/// Load the motion `file` for `model` as `args` say (formats, mapping, window, BVH options),
/// printing the library's warnings on standard error as `warning: FILE: ...`.
pub(crate) fn load_motion_warned(
    model: &Model,
    file: &str,
    args: &MotionArgs,
) -> Result<Motion, CliError> {
    let r = load_motion_report(model, Path::new(file), &args.options()?)?;
    for w in &r.warnings {
        eprintln!(
            "warning: {}: {}",
            crate::printable(file),
            crate::printable(w)
        );
    }
    Ok(r.motion)
}

/// The soma `.mot` of a motion (`soma::io::import::soma_mot`): the columns `soma simulate`
/// writes (root_tx.. in OpenSim axes, m; `<joint>_alpha/_beta/_gamma`, deg, about X, Y, Z in
/// each joint's clinical sequence, recorded in the header), readable by `soma import` and
/// OpenSim.
pub(crate) fn soma_mot(model: &Model, m: &Motion) -> Result<String, CliError> {
    Ok(soma::io::import::soma_mot(model, m)?)
}

/// A label from a file as shown in a summary: control characters (tab, newline, escape)
/// written as Rust escapes (`\t`, `\n`, `\u{1b}`), so that a label cannot break the lines
/// or drive the terminal.
pub(crate) fn printable(label: &str) -> std::borrow::Cow<'_, str> {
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
        return crate::markers_report::import_markers(file, kind, output);
    }
    let m = load_motion_warned(model, file, args)?;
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
        "range of each joint's angles (sequence) over the motion (deg, about X, Y, Z; unwrapped):"
    );
    let sequences = clinical_sequences(model);
    let qs = motion_angles(model, &m, &sequences)?;
    for (b, seq) in model.bodies().iter().zip(&sequences) {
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
        let label = format!("{} ({})", b.joint, seq.to_string().to_ascii_lowercase());
        let _ = writeln!(s, "  {label:<22} {}", parts.join("  "));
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
