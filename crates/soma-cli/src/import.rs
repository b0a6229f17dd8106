//! `soma inverse --motion FILE` (inverse dynamics over an imported motion) and `soma import
//! FILE` (a summary of a motion or C3D file, and its conversion). Every number comes from the
//! `soma` library.

use crate::export::write_atomically;
use crate::{CliError, Format};
use serde_json::json;
use soma::inverse_motion::{
    inverse_dynamics_of_motion, InverseMotion, InverseSettings, DEFAULT_CUTOFF_HZ,
};
use soma::io::import::BvhAxes;
use soma::io::import::{load_motion, ImportOptions, MotionFormat};
use soma::io::scenario::load_scenario;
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

/// `soma inverse MODEL --motion FILE`: filtering, differentiation and RNEA at every sample;
/// the moments CSV to `output` (atomically), the summary as the returned text.
#[allow(clippy::too_many_arguments)]
pub fn inverse_motion(
    model: &Model,
    file: &str,
    args: &MotionArgs,
    cutoff: Option<f64>,
    no_filter: bool,
    loads_from: Option<&str>,
    output: Option<&str>,
    format: Format,
) -> Result<String, CliError> {
    let motion = load_motion(model, Path::new(file), &args.options()?)?;
    let settings = inverse_settings(model, cutoff, no_filter, loads_from)?;
    let r = inverse_dynamics_of_motion(model, &motion, &settings)
        .map_err(|e| CliError(format!("{file}: {e}")))?;
    if let Some(o) = output {
        write_atomically(Path::new(o), r.moments_csv(model).as_bytes())?;
    }
    let summary = MotionSummary {
        model,
        file,
        motion: &motion,
        peaks: r.peaks(),
        r: &r,
        settings: &settings,
        loads_from,
        output,
    };
    if format == Format::Json {
        return Ok(summary.json());
    }
    Ok(summary.text())
}

/// The filter of `--cutoff` / `--no-filter`, and the gravity and loads of `--loads-from`.
fn inverse_settings(
    model: &Model,
    cutoff: Option<f64>,
    no_filter: bool,
    loads_from: Option<&str>,
) -> Result<InverseSettings, CliError> {
    let mut settings = InverseSettings {
        cutoff_hz: if no_filter {
            None
        } else {
            Some(cutoff.unwrap_or(DEFAULT_CUTOFF_HZ))
        },
        ..InverseSettings::default()
    };
    if let Some(c) = cutoff {
        if no_filter {
            return Err(CliError(format!(
                "--cutoff {c} and --no-filter: give one or the other"
            )));
        }
    }
    if let Some(sc) = loads_from {
        settings = load_scenario(sc)?
            .inverse_settings(model, settings.cutoff_hz)
            .map_err(|e| CliError(format!("--loads-from {sc}: {e}")))?;
    }
    Ok(settings)
}

/// What the summary of `soma inverse --motion` shows.
struct MotionSummary<'a> {
    model: &'a Model,
    file: &'a str,
    motion: &'a Motion,
    r: &'a InverseMotion,
    /// (peak magnitude, its time s) of the root force and of each joint's moment, index the
    /// body number.
    peaks: Vec<(f64, f64)>,
    settings: &'a InverseSettings,
    loads_from: Option<&'a str>,
    output: Option<&'a str>,
}

impl MotionSummary<'_> {
    /// The JSON summary (keys in docs/cli-json.md).
    fn json(&self) -> String {
        let MotionSummary {
            model,
            file,
            motion,
            r,
            peaks,
            settings,
            output,
            ..
        } = self;
        let (t0, t1) = (r.time_s[0], r.time_s[r.time_s.len() - 1]);
        let joints: Vec<_> = model
            .bodies()
            .iter()
            .map(|b| {
                json!({"number": b.number, "joint": b.joint, "peak_moment_Nm": peaks[b.number].0, "at_s": peaks[b.number].1})
            })
            .collect();
        let v = json!({
            "model": model.name(),
            "motion": file,
            "source": motion.source,
            "samples": r.time_s.len(),
            "start_s": t0,
            "end_s": t1,
            "sample_hz": r.sample_hz,
            "cutoff_hz": settings.cutoff_hz,
            "loads": settings.loads.len(),
            "output": output,
            "root_force_peak_N": peaks[0].0,
            "root_force_peak_at_s": peaks[0].1,
            "joints": joints,
        });
        serde_json::to_string_pretty(&v).unwrap_or_default() + "\n"
    }

    /// The text summary.
    fn text(&self) -> String {
        let MotionSummary {
            model,
            file,
            motion,
            r,
            peaks,
            settings,
            loads_from,
            output,
        } = self;
        let filter = match settings.cutoff_hz {
            Some(fc) => format!(
                "zero-lag 4th-order Butterworth low-pass, cut-off {fc} Hz (2nd order forward and back, Winter's correction); rates by central differences"
            ),
            None => "none; rates by central differences of the raw samples".to_string(),
        };
        let (t0, t1) = (r.time_s[0], r.time_s[r.time_s.len() - 1]);
        let mut s = String::new();
        let _ = writeln!(
            s,
            "Inverse dynamics of {} over the motion {file}",
            model.name()
        );
        let _ = writeln!(s, "source:   {}", motion.source);
        let _ = writeln!(
            s,
            "samples:  {} from {t0:.6} s to {t1:.6} s ({:.3} Hz)",
            r.time_s.len(),
            r.sample_hz
        );
        let _ = writeln!(s, "filter:   {filter}");
        let _ = writeln!(
            s,
            "loads:    gravity ({}, {}, {}) m/s^2; {} external load(s){}",
            settings.gravity.x,
            settings.gravity.y,
            settings.gravity.z,
            settings.loads.len(),
            loads_from
                .map(|l| format!(" from scenario {l}"))
                .unwrap_or_default()
        );
        let _ = writeln!(
            s,
            "moments:  {}",
            match output {
                Some(o) =>
                    format!("{o} (time_s, root.fx_N.., <joint>.mx_Nm..: docs/motion-import.md)"),
                None => "not written (-o FILE writes the CSV)".into(),
            }
        );
        let _ = writeln!(
            s,
            "\nroot residual force (N):  peak {:.4} at t = {:.6} s",
            peaks[0].0, peaks[0].1
        );
        let _ = writeln!(
            s,
            "peak |moment| per joint (N m; the pelvis joint: the root residual moment):"
        );
        for b in model.bodies() {
            let (p, t) = peaks[b.number];
            let _ = writeln!(
                s,
                "  {:>2}  {:<16} {:>12.4} at t = {:.6} s",
                b.number, b.joint, p, t
            );
        }
        s
    }
}

/// The soma `.mot` of a motion: the columns `soma simulate` writes (root_tx.. in OpenSim
/// axes, m; `<joint>_alpha/_beta/_gamma`, deg), readable by `soma import` and OpenSim.
fn soma_mot(model: &Model, m: &Motion) -> Result<String, CliError> {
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
