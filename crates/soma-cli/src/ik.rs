//! `soma ik`: a marker file (.trc or .c3d) fitted by inverse kinematics (`soma::ik`) with a
//! marker set; writes a soma .mot (as `soma import` does) and, optionally, the per-frame marker
//! errors. This file parses, reports and writes.

use crate::export::write_atomically;
use crate::import::soma_mot;
use crate::CliError;
use soma::ik::{solve, IkOptions, IkResult, MarkerSet};
use soma::io::import::{load_c3d, load_trc};
use soma::io::marker_set::{apply_weights, load_marker_set, load_weights};
use soma::markers::{LabAxes, Markers};
use soma::model::Model;
use std::fmt::Write as _;
use std::path::Path;

/// The options of `soma ik`.
pub struct IkRequest<'a> {
    /// The marker file.
    pub markers: &'a str,
    /// The motion to write.
    pub output: &'a str,
    /// --marker-set NAME|FILE.
    pub marker_set: &'a str,
    /// --weights FILE.
    pub weights: Option<&'a str>,
    /// --lab-up, --lab-forward.
    pub lab: (Option<&'a str>, Option<&'a str>),
    /// --start, --end (s).
    pub window: (Option<f64>, Option<f64>),
    /// --errors FILE.csv.
    pub errors: Option<&'a str>,
}

/// Read a .trc or .c3d marker file, by its extension.
pub(crate) fn load_markers(file: &str) -> Result<Markers, CliError> {
    let p = Path::new(file);
    match p
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .as_deref()
    {
        Some("trc") => Ok(load_trc(p)?),
        Some("c3d") => Ok(load_c3d(p)?),
        _ => Err(CliError(format!(
            "{file}: a marker file must be .trc or .c3d"
        ))),
    }
}

/// The laboratory axes: --lab-up/--lab-forward, else the marker set's, else the file type's
/// (TRC: OpenSim's Y up, X forward; C3D: Z up, X forward).
pub(crate) fn lab_axes(
    file: &str,
    set: &MarkerSet,
    lab: (Option<&str>, Option<&str>),
) -> Result<LabAxes, CliError> {
    let default = set
        .lab_axes
        .unwrap_or(if file.to_ascii_lowercase().ends_with(".c3d") {
            LabAxes::Z_UP
        } else {
            LabAxes::OPENSIM
        });
    match lab {
        (None, None) => Ok(default),
        (up, fwd) => {
            let name = |a: soma::markers::LabAxis| {
                format!("{}{:?}", if a.sign < 0.0 { "-" } else { "" }, a.axis).to_lowercase()
            };
            let up = up.map(str::to_string).unwrap_or_else(|| name(default.up));
            let fwd = fwd
                .map(str::to_string)
                .unwrap_or_else(|| name(default.forward));
            LabAxes::parse(&up, &fwd).ok_or_else(|| {
                CliError(format!(
                    "--lab-up {up} --lab-forward {fwd}: each must be one of x, y, z, -x, -y, -z, and they must be different axes"
                ))
            })
        }
    }
}

/// A marker set for `model` with the weights of `--weights`, if given.
pub(crate) fn marker_set(
    model: &Model,
    arg: &str,
    weights: Option<&str>,
) -> Result<MarkerSet, CliError> {
    let mut set = load_marker_set(model, arg)?;
    if let Some(w) = weights {
        let pairs = load_weights(Path::new(w))?;
        apply_weights(&mut set, &pairs, w)?;
    }
    Ok(set)
}

/// `soma ik`.
pub fn run(model: &Model, r: &IkRequest) -> Result<String, CliError> {
    let set = marker_set(model, r.marker_set, r.weights)?;
    let markers = load_markers(r.markers)?;
    let opts = IkOptions {
        lab_axes: lab_axes(r.markers, &set, r.lab)?,
        start_s: r.window.0,
        end_s: r.window.1,
        ..IkOptions::default()
    };
    let res = solve(model, &set, &markers, &opts).map_err(|e| CliError(e.to_string()))?;
    for w in &res.warnings {
        eprintln!("soma: warning: {}", crate::printable(w));
    }
    let text = soma_mot(model, &res.motion)?;
    write_atomically(Path::new(r.output), text.as_bytes())?;
    if let Some(e) = r.errors {
        write_atomically(Path::new(e), errors_csv(&res).as_bytes())?;
    }
    Ok(summary(model, &set, &markers, &res, r))
}

/// The per-frame errors: `time_s,markers,rms_m,max_m,worst` (empty where no marker was seen).
pub(crate) fn errors_csv(res: &IkResult) -> String {
    let mut s = String::from("time_s,markers,rms_m,max_m,worst_marker\n");
    for f in &res.frames {
        let _ = write!(s, "{:.6},{}", f.time_s, f.markers_used);
        match &f.error {
            Some(e) => {
                let _ = writeln!(
                    s,
                    ",{:.6e},{:.6e},{}",
                    e.rms_m,
                    e.max_m,
                    soma::io::csv_text_field(&res.markers[e.worst])
                );
            }
            None => s.push_str(",,,\n"),
        }
    }
    s
}

/// The summary printed on stdout.
fn summary(
    model: &Model,
    set: &MarkerSet,
    markers: &Markers,
    res: &IkResult,
    r: &IkRequest,
) -> String {
    let fitted: Vec<_> = res.frames.iter().filter_map(|f| f.error).collect();
    let mut s = format!(
        "soma ik: {} ({} frames at {} Hz), marker set {} ({} markers; {} in the file and fitted), model {}\n",
        markers.file,
        markers.positions.len(),
        markers.rate_hz,
        set.name,
        set.markers.len(),
        res.markers.len(),
        model.name()
    );
    let (t0, t1) = (
        res.motion.time_s.first().copied().unwrap_or(0.0),
        res.motion.time_s.last().copied().unwrap_or(0.0),
    );
    let _ = writeln!(
        s,
        "  frames fitted: {} (t = {t0:.3} s to {t1:.3} s from the first frame), {} without markers",
        fitted.len(),
        res.frames.len() - fitted.len()
    );
    if !fitted.is_empty() {
        let n = fitted.len() as f64;
        let mean = fitted.iter().map(|e| e.rms_m).sum::<f64>() / n;
        let max_rms = fitted.iter().map(|e| e.rms_m).fold(0.0, f64::max);
        let worst = fitted
            .iter()
            .zip(res.frames.iter().filter(|f| f.error.is_some()))
            .max_by(|a, b| a.0.max_m.total_cmp(&b.0.max_m));
        let _ = writeln!(
            s,
            "  marker error RMS per frame: mean {:.2} cm, max {:.2} cm",
            mean * 100.0,
            max_rms * 100.0
        );
        if let Some((e, f)) = worst {
            let _ = writeln!(
                s,
                "  largest marker error: {:.2} cm ({} at t = {:.3} s)",
                e.max_m * 100.0,
                res.markers[e.worst],
                f.time_s
            );
        }
    }
    let mut per: Vec<(&String, f64)> = res
        .markers
        .iter()
        .zip(&res.marker_rms_m)
        .filter_map(|(m, e)| e.map(|e| (m, e)))
        .collect();
    per.sort_by(|a, b| b.1.total_cmp(&a.1));
    let list: Vec<String> = per
        .iter()
        .take(5)
        .map(|(m, e)| format!("{m} {:.2} cm", e * 100.0))
        .collect();
    let _ = writeln!(
        s,
        "  worst markers (RMS over the frames): {}",
        list.join(", ")
    );
    if !res.unmatched.is_empty() {
        let _ = writeln!(s, "  not in the file: {}", res.unmatched.join(", "));
    }
    let _ = write!(
        s,
        "wrote {} ({} postures)",
        r.output,
        res.motion.frames.len()
    );
    if let Some(e) = r.errors {
        let _ = write!(s, " and {e}");
    }
    s.push('\n');
    s
}
