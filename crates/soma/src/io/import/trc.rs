//! TRC marker files (OpenSim / Motion Analysis `.trc`, PathFileType 4), as soma writes them
//! ([`Markers::to_trc`]) and as OpenSim and others do: tab-separated,
//!
//! 1. `PathFileType  4  (X/Y/Z)  name`,
//! 2. the header keys (`DataRate CameraRate NumFrames NumMarkers Units OrigDataRate
//!    OrigDataStartFrame OrigNumFrames`, any order; `DataRate`, `NumFrames`, `NumMarkers` and
//!    `Units` are required),
//! 3. their values,
//! 4. `Frame#  Time` and the marker names (each followed by two empty fields),
//! 5. the component names (`X1 Y1 Z1 X2 ...`),
//!
//! then one row per frame: the frame number, the time (s), and x y z per marker in the file's
//! units (mm, cm, m or in; converted to metres), all three empty where the marker is missing
//! (trailing missing markers may be left out; empty fields after the last marker, a trailing
//! tab, are ignored). Blank lines are skipped.
//!
//! Every fault names the 1-based line. Nothing is allocated from a header count: `NumFrames`
//! is checked against the rows read and `NumMarkers` against the names on line 4.

use super::c3d::{unit_scale, Markers};
use super::ImportError;
use nalgebra::Vector3;
use std::path::Path;

/// The fields of a line: split at tabs, a trailing CR dropped.
fn fields(line: &str) -> Vec<&str> {
    line.strip_suffix('\r')
        .unwrap_or(line)
        .split('\t')
        .collect()
}

/// Line `k` (0-based) of `lines`, or a truncation error naming `what` was expected there.
fn line<'a>(lines: &[&'a str], k: usize, what: &str, file: &str) -> Result<&'a str, ImportError> {
    lines.get(k).copied().ok_or_else(|| {
        ImportError::at(
            file,
            lines.len().max(1),
            format!("the file ends where {what} was expected (truncated?)"),
        )
    })
}

/// What lines 1-3 (`PathFileType`, the header keys, their values) say.
struct TrcHeader {
    /// `DataRate`, frames per second.
    rate_hz: f64,
    /// `NumFrames`.
    n_frames: usize,
    /// `NumMarkers`.
    n_markers: usize,
    /// `Units`, as written.
    units: String,
    /// Metres per file unit.
    scale: f64,
}

impl TrcHeader {
    /// Read lines 1-3.
    fn parse(lines: &[&str], file: &str) -> Result<TrcHeader, ImportError> {
        let at = |l: usize, m: String| ImportError::at(file, l, m);
        let first = fields(line(lines, 0, "the `PathFileType` line", file)?);
        if first[0].trim() != "PathFileType" {
            return Err(at(
                1,
                format!(
                    "the first line starts with `{}`; a TRC file starts with `PathFileType`",
                    first[0].trim()
                ),
            ));
        }
        let keys = fields(line(lines, 1, "the header keys (DataRate, ...)", file)?);
        let values = fields(line(lines, 2, "the header values", file)?);
        let value = |key: &str| -> Result<&str, ImportError> {
            let i = keys
                .iter()
                .position(|k| k.trim() == key)
                .ok_or_else(|| at(2, format!("the header has no `{key}`")))?;
            Ok(values.get(i).map(|v| v.trim()).unwrap_or(""))
        };
        let count = |key: &str| -> Result<usize, ImportError> {
            let v = value(key)?;
            v.parse()
                .map_err(|_| at(3, format!("{key} `{v}` is not a count")))
        };
        let rate = value("DataRate")?;
        let rate_hz = match rate.parse::<f64>() {
            Ok(r) if r.is_finite() && r > 0.0 => r,
            _ => {
                return Err(at(
                    3,
                    format!("DataRate `{rate}` is not a positive number of frames per second"),
                ))
            }
        };
        let n_frames = count("NumFrames")?;
        let n_markers = count("NumMarkers")?;
        let units = value("Units")?.to_string();
        let scale = unit_scale(&units)
            .ok_or_else(|| at(3, format!("Units `{units}` is not mm, cm, m or in")))?;
        Ok(TrcHeader {
            rate_hz,
            n_frames,
            n_markers,
            units,
            scale,
        })
    }
}

/// The marker names of line 4, checked against `NumMarkers` and line 5's component names.
fn parse_marker_names(
    lines: &[&str],
    n_markers: usize,
    file: &str,
) -> Result<Vec<String>, ImportError> {
    let at = |l: usize, m: String| ImportError::at(file, l, m);
    let names = fields(line(
        lines,
        3,
        "the marker names (`Frame#  Time  ...`)",
        file,
    )?);
    if names[0].trim() != "Frame#" {
        return Err(at(
            4,
            format!(
                "the marker-name line starts with `{}`, not `Frame#`",
                names[0].trim()
            ),
        ));
    }
    let labels: Vec<String> = names
        .iter()
        .skip(2)
        .map(|n| n.trim())
        .filter(|n| !n.is_empty())
        .map(str::to_string)
        .collect();
    if labels.len() != n_markers {
        return Err(at(
            4,
            format!(
                "{} marker names, but NumMarkers (line 3) says {n_markers}",
                labels.len()
            ),
        ));
    }
    let components = fields(line(
        lines,
        4,
        "the component names (`X1  Y1  Z1 ...`)",
        file,
    )?)
    .iter()
    .filter(|c| !c.trim().is_empty())
    .count();
    if components != 3 * n_markers {
        return Err(at(
            5,
            format!(
                "{components} component names (X1 Y1 Z1 ...), but {n_markers} markers need {}",
                3 * n_markers
            ),
        ));
    }
    Ok(labels)
}

/// The frame number and time (s) of a data row's fields `f` on 1-based line `ln`.
fn frame_and_time(f: &[&str], ln: usize, file: &str) -> Result<(usize, f64), ImportError> {
    let frame: usize = f[0].trim().parse().map_err(|_| {
        ImportError::at(
            file,
            ln,
            format!("Frame# `{}` is not a frame number", f[0].trim()),
        )
    })?;
    let time = f.get(1).map(|t| t.trim()).unwrap_or("");
    match time.parse::<f64>() {
        Ok(t) if t.is_finite() => Ok((frame, t)),
        _ => Err(ImportError::at(
            file,
            ln,
            format!("Time `{time}` is not a finite number"),
        )),
    }
}

/// The marker positions (m) of a data row's fields `f` on 1-based line `ln`; `None` for a
/// missing marker (all three fields empty).
fn marker_positions(
    f: &[&str],
    ln: usize,
    labels: &[String],
    scale: f64,
    file: &str,
) -> Result<Vec<Option<Vector3<f64>>>, ImportError> {
    let at = |l: usize, m: String| ImportError::at(file, l, m);
    let mut row = Vec::with_capacity(labels.len());
    for (m, label) in labels.iter().enumerate() {
        let mut xyz = [None; 3];
        for (c, v) in xyz.iter_mut().enumerate() {
            let s = f.get(2 + 3 * m + c).map(|s| s.trim()).unwrap_or("");
            if s.is_empty() {
                continue;
            }
            match s.parse::<f64>() {
                Ok(x) if x.is_finite() => *v = Some(x * scale),
                _ => {
                    return Err(at(
                        ln,
                        format!(
                            "marker {label}, {}: `{s}` is not a finite number",
                            ["X", "Y", "Z"][c]
                        ),
                    ))
                }
            }
        }
        row.push(match xyz {
            [Some(x), Some(y), Some(z)] => Some(Vector3::new(x, y, z)),
            [None, None, None] => None,
            _ => {
                return Err(at(
                    ln,
                    format!("marker {label}: give all of X, Y, Z or none (missing)"),
                ))
            }
        });
    }
    Ok(row)
}

/// `positions[f][m]`: marker m in frame f, m; `None` where missing (as [`Markers::positions`]).
type FramePositions = Vec<Vec<Option<Vector3<f64>>>>;

/// The data rows from line 6 on: the first row's frame number and time (s), and the
/// positions (m) per frame.
fn parse_frames(
    lines: &[&str],
    labels: &[String],
    scale: f64,
    file: &str,
) -> Result<(Option<(usize, f64)>, FramePositions), ImportError> {
    let at = |l: usize, m: String| ImportError::at(file, l, m);
    let n_markers = labels.len();
    let width = 2 + 3 * n_markers;
    let mut positions = Vec::new();
    let mut first_frame = None;
    let mut last: Option<(f64, usize)> = None;
    for (i, raw) in lines.iter().enumerate().skip(5) {
        let ln = i + 1;
        if raw.trim().is_empty() {
            continue;
        }
        let f = fields(raw);
        // Trailing empty fields (a tab at the line end, as OpenSim's example files have) are
        // not values.
        if f.len() > width && f[width..].iter().any(|x| !x.trim().is_empty()) {
            return Err(at(
                ln,
                format!(
                    "{} fields, but Frame#, Time and {n_markers} markers are {width}",
                    f.len()
                ),
            ));
        }
        let (frame, t) = frame_and_time(&f, ln, file)?;
        if let Some((prev, pl)) = last {
            if t <= prev {
                return Err(at(
                    ln,
                    format!("time {t} s is not after the previous row's {prev} s (line {pl})"),
                ));
            }
        }
        last = Some((t, ln));
        first_frame.get_or_insert((frame, t));
        positions.push(marker_positions(&f, ln, labels, scale, file)?);
    }
    Ok((first_frame, positions))
}

/// Parse the text of a TRC file named `file` (for messages).
pub fn parse_trc(text: &str, file: &str) -> Result<Markers, ImportError> {
    let lines: Vec<&str> = text.lines().collect();
    let at = |l: usize, m: String| ImportError::at(file, l, m);
    let header = TrcHeader::parse(&lines, file)?;
    let n_frames = header.n_frames;
    let labels = parse_marker_names(&lines, header.n_markers, file)?;
    let (first_frame, positions) = parse_frames(&lines, &labels, header.scale, file)?;
    if positions.len() != n_frames {
        return Err(at(
            lines.len().max(1),
            format!(
                "{} frames, but NumFrames (line 3) says {n_frames}{}",
                positions.len(),
                if positions.len() < n_frames {
                    " (truncated file?)"
                } else {
                    ""
                }
            ),
        ));
    }
    if positions.is_empty() {
        return Err(at(lines.len().max(1), "no frames".to_string()));
    }
    Ok(Markers {
        file: file.to_string(),
        labels,
        rate_hz: header.rate_hz,
        units: header.units,
        first_frame: first_frame.map_or(1, |f| f.0),
        start_time_s: first_frame.map_or(0.0, |f| f.1),
        positions,
    })
}

/// Parse a TRC file from its bytes (`file` names it in messages): UTF-8 text, then
/// [`parse_trc`].
pub fn parse_trc_bytes(bytes: &[u8], file: &str) -> Result<Markers, ImportError> {
    parse_trc(&super::utf8_text(bytes.to_vec(), file)?, file)
}

/// Read the markers of a TRC file.
pub fn load_trc(path: &Path) -> Result<Markers, ImportError> {
    parse_trc(&super::read_text(path)?, &path.display().to_string())
}
