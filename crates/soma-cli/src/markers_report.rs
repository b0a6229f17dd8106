//! The summary `soma import FILE.c3d|.trc` prints of a marker file, and its conversion to
//! .csv or .trc (called by `crate::import::import`).

use crate::export::write_atomically;
use crate::import::printable;
use crate::CliError;
use soma::io::import::{load_c3d, load_trc};
use std::fmt::Write as _;
use std::path::Path;

/// `soma import FILE` for a marker file (`kind` "c3d" or "trc"): its summary; with `-o`, the
/// markers written as .csv or .trc.
pub fn import_markers(file: &str, kind: &str, output: Option<&str>) -> Result<String, CliError> {
    let path = Path::new(file);
    let mut s = String::new();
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
    Ok(s)
}
