//! `soma inverse --motion FILE` (docs/motion-import.md): inverse dynamics over an imported
//! motion, its moments CSV and its summary. Every number comes from the `soma` library.

use crate::export::write_atomically;
use crate::import::MotionArgs;
use crate::{CliError, Format};
use serde_json::json;
use soma::inverse_motion::{
    inverse_dynamics_of_motion, InverseMotion, InverseSettings, DEFAULT_CUTOFF_HZ,
};
use soma::io::import::load_motion;
use soma::io::scenario::load_scenario;
use soma::model::Model;
use soma::motion::Motion;
use std::fmt::Write as _;
use std::path::Path;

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
