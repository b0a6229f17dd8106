//! The summary `soma import FILE.c3d|.trc` prints of a marker file, and its conversion to
//! .csv or .trc (called by `crate::import::import`): the frames on the file's time origin,
//! the units, each marker's visibility; for a C3D file also its analog channels, force
//! platforms and events. The reader's warnings go to stderr.

use crate::export::write_atomically;
use crate::import::printable;
use crate::CliError;
use soma::io::import::{load_c3d_file, load_trc, C3dFile};
use soma::markers::Markers;
use std::fmt::Write as _;
use std::path::Path;

/// The frames line: count, rate, frame numbers, the first and last frames' times on the
/// file's time origin, and the duration between them.
fn frames_line(m: &Markers) -> String {
    let n = m.positions.len();
    let (t0, t1) = (m.time(0), m.time(n.saturating_sub(1)));
    format!(
        "frames:  {n} at {} Hz, frame {} to {}, {t0:.6} s to {t1:.6} s (duration {:.6} s)",
        m.rate_hz,
        m.first_frame,
        m.first_frame + n.saturating_sub(1),
        t1 - t0
    )
}

/// At most `k` items, joined by ", ", with "..." when there are more.
fn some<T: AsRef<str>>(items: &[T], k: usize) -> String {
    let mut s: Vec<String> = items
        .iter()
        .take(k)
        .map(|i| printable(i.as_ref()).into_owned())
        .collect();
    if items.len() > k {
        s.push("...".to_string());
    }
    s.join(", ")
}

/// A C3D file's analog channels, force platforms and events.
fn c3d_extras(s: &mut String, c: &C3dFile) {
    let a = &c.analogs;
    if a.channels.is_empty() {
        let _ = writeln!(s, "analog:  none");
    } else {
        let mut units: Vec<&str> = Vec::new();
        for ch in &a.channels {
            if !units.contains(&ch.units.as_str()) {
                units.push(&ch.units);
            }
        }
        let _ = writeln!(
            s,
            "analog:  {} channels at {} Hz ({} samples per frame), units {}",
            a.channels.len(),
            a.rate_hz,
            a.samples_per_frame,
            some(&units, 6)
        );
        let labels: Vec<&str> = a.channels.iter().map(|c| c.label.as_str()).collect();
        let _ = writeln!(s, "  labels: {}", some(&labels, 8));
    }
    let _ = writeln!(s, "force platforms: {}", c.platforms.len());
    for p in &c.platforms {
        let centre = p.centre();
        let _ = writeln!(
            s,
            "  {}: type {}, analog channels {}, centre ({:.4}, {:.4}, {:.4}) m",
            p.number,
            p.plate_type,
            p.channels
                .iter()
                .map(|i| (i + 1).to_string())
                .collect::<Vec<_>>()
                .join(" "),
            centre.x,
            centre.y,
            centre.z
        );
    }
    if let Some(why) = &c.platform_fault {
        let _ = writeln!(s, "  not read: {}", printable(why));
    }
    let _ = writeln!(s, "events:  {}", c.events.len());
    for e in &c.events {
        let context = if e.context.is_empty() {
            String::new()
        } else {
            format!(" ({})", printable(&e.context))
        };
        let _ = writeln!(s, "  {}{context} at {:.6} s", printable(&e.label), e.time_s);
    }
}

/// `soma import FILE` for a marker file (`kind` "c3d" or "trc"): its summary; with `-o`, the
/// markers written as .csv or .trc.
pub fn import_markers(file: &str, kind: &str, output: Option<&str>) -> Result<String, CliError> {
    let path = Path::new(file);
    let mut s = String::new();
    let c3d = if kind == "c3d" {
        Some(load_c3d_file(path)?)
    } else {
        None
    };
    let m = match &c3d {
        Some(c) => c.markers.clone(),
        None => load_trc(path)?,
    };
    let seen = m.visible_counts();
    let n = m.positions.len();
    let _ = writeln!(s, "{} markers: {file}", kind.to_ascii_uppercase());
    let _ = writeln!(s, "{}", frames_line(&m));
    let _ = writeln!(s, "units:   {} (written in m)", m.units);
    let _ = writeln!(s, "markers: {}", m.labels.len());
    for (l, c) in m.labels.iter().zip(&seen) {
        let _ = writeln!(s, "  {:<16} seen in {c} of {n} frames", printable(l));
    }
    if let Some(c) = &c3d {
        c3d_extras(&mut s, c);
        for w in &c.warnings {
            eprintln!("soma: warning: {file}: {}", printable(w));
        }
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
    Ok(s)
}
