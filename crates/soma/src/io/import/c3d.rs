//! C3D marker files (points only), read with the `c3dio` crate: the marker labels
//! (POINT:LABELS), the frame rate, the length unit (POINT:UNITS: mm, cm or m) and each
//! marker's position per frame, converted to metres in the file's laboratory axes. A point
//! with a negative residual is missing in that frame (the C3D convention).
//!
//! A file that is not a C3D file, or one cut short, is an [`ImportError`]; the parser is run
//! so that a malformed file cannot take the process down (a panic inside it becomes an error).

use super::ImportError;
use nalgebra::Vector3;
use std::path::Path;

/// Marker trajectories from a C3D file.
#[derive(Debug, Clone, PartialEq)]
pub struct Markers {
    /// The file (as given).
    pub file: String,
    /// POINT:LABELS, trimmed.
    pub labels: Vec<String>,
    /// Frames per second.
    pub rate_hz: f64,
    /// POINT:UNITS as written.
    pub units: String,
    /// The first frame's number (C3D frames count from 1).
    pub first_frame: usize,
    /// `positions[f][m]`: marker m in frame f, m, in the file's axes; `None` where missing.
    pub positions: Vec<Vec<Option<Vector3<f64>>>>,
}

/// Metres per unit of a POINT:UNITS value.
fn unit_scale(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(1e-3),
        "cm" => Some(1e-2),
        "m" => Some(1.0),
        "in" | "inch" | "inches" => Some(0.0254),
        _ => None,
    }
}

/// The header's frames (words 4 and 5: first and last frame) times its points (word 2) must
/// fit in the file: c3dio allocates that many points before it reads any data (a 7 kB file
/// whose header says 22 786 frames of 16 420 points took 2 GB and 13 s in it), and a file
/// shorter than its header's points is truncated. Each point of a frame takes at least 8
/// bytes (four 16-bit integers). The word order is the processor's (byte 4 of the parameter
/// section: 84 Intel, 85 DEC, 86 MIPS, big-endian); a header this cannot read, or a file without
/// the C3D key (0x50 in byte 2) and a processor, is left to c3dio.
fn check_header_size(bytes: &[u8]) -> Result<(), String> {
    let Some(block) = usize::from(*bytes.first().unwrap_or(&0)).checked_sub(1) else {
        return Ok(());
    };
    let (Some(&processor), true) = (bytes.get(block * 512 + 3), bytes.len() >= 512) else {
        return Ok(());
    };
    if bytes[1] != 0x50 || !(84..=86).contains(&processor) {
        return Ok(()); // not a C3D header (no 0x50 key, no processor): c3dio says so
    }
    let word = |i: usize| {
        let b = [bytes[i], bytes[i + 1]];
        if processor == 86 {
            u16::from_be_bytes(b)
        } else {
            u16::from_le_bytes(b)
        }
    };
    let (points, first, last) = (word(2), word(6), word(8));
    if last < first {
        return Err(format!(
            "the header's last frame {last} is before its first frame {first}"
        ));
    }
    let frames = usize::from(last - first) + 1;
    let need = frames.saturating_mul(usize::from(points)).saturating_mul(8);
    if need > bytes.len() {
        return Err(format!(
            "the header says {frames} frames of {points} points (at least {need} bytes), but the file has {} bytes (truncated file?)",
            bytes.len()
        ));
    }
    Ok(())
}

/// Read the markers of a C3D file from its bytes (`file` names it in messages).
pub fn parse_c3d(bytes: &[u8], file: &str) -> Result<Markers, ImportError> {
    check_header_size(bytes).map_err(|m| ImportError::file(file, m))?;
    let parsed = std::panic::catch_unwind(|| c3dio::C3d::from_bytes(bytes).map_err(Box::new));
    let c3d = match parsed {
        Ok(Ok(c)) => c,
        Ok(Err(e)) => {
            return Err(ImportError::file(
                file,
                format!("not a readable C3D file: {e:?}"),
            ))
        }
        Err(_) => {
            return Err(ImportError::file(
                file,
                "not a readable C3D file (the C3D reader failed on it: truncated or corrupt?)",
            ))
        }
    };
    let p = &c3d.points;
    let units: String = p.units.iter().collect::<String>().trim().to_string();
    let scale = unit_scale(&units).ok_or_else(|| {
        ImportError::file(
            file,
            format!("POINT:UNITS `{units}` is not mm, cm, m or in"),
        )
    })?;
    let rate_hz = f64::from(p.frame_rate);
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(ImportError::file(
            file,
            format!("the point frame rate {rate_hz} is not a positive number"),
        ));
    }
    let expected = usize::from(p.last_frame).saturating_sub(usize::from(p.first_frame)) + 1;
    if p.last_frame >= p.first_frame && p.points.rows() < expected {
        return Err(ImportError::file(
            file,
            format!(
                "{} frames of points, but the header says frames {} to {} (truncated file?)",
                p.points.rows(),
                p.first_frame,
                p.last_frame
            ),
        ));
    }
    let n_markers = p.points.cols();
    let mut labels: Vec<String> = p.labels.iter().map(|l| l.trim().to_string()).collect();
    labels.resize(n_markers, String::new());
    for (i, l) in labels.iter_mut().enumerate() {
        if l.is_empty() {
            *l = format!("M{:03}", i + 1);
        }
    }
    let mut positions = Vec::with_capacity(p.points.rows());
    for f in 0..p.points.rows() {
        let mut row = Vec::with_capacity(n_markers);
        for m in 0..n_markers {
            let mp = &p.points[(f, m)];
            let v = Vector3::new(
                f64::from(mp.point[0]),
                f64::from(mp.point[1]),
                f64::from(mp.point[2]),
            ) * scale;
            row.push((mp.residual >= 0.0 && v.iter().all(|x| x.is_finite())).then_some(v));
        }
        positions.push(row);
    }
    Ok(Markers {
        file: file.to_string(),
        labels,
        rate_hz,
        units,
        first_frame: usize::from(p.first_frame.max(1)),
        positions,
    })
}

/// Read the markers of a C3D file.
pub fn load_c3d(path: &Path) -> Result<Markers, ImportError> {
    let shown = path.display().to_string();
    let bytes =
        std::fs::read(path).map_err(|e| ImportError::file(&shown, format!("cannot read: {e}")))?;
    parse_c3d(&bytes, &shown)
}

impl Markers {
    /// The time of frame `f`, s, from the first frame.
    pub fn time(&self, f: usize) -> f64 {
        f as f64 / self.rate_hz
    }

    /// How many frames each marker is seen in.
    pub fn visible_counts(&self) -> Vec<usize> {
        (0..self.labels.len())
            .map(|m| self.positions.iter().filter(|r| r[m].is_some()).count())
            .collect()
    }

    /// The markers as CSV: `frame,time_s,<label>.x_m,<label>.y_m,<label>.z_m,...`, empty
    /// fields where a marker is missing.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("frame,time_s");
        for l in &self.labels {
            s.push_str(&format!(",{l}.x_m,{l}.y_m,{l}.z_m"));
        }
        s.push('\n');
        for (f, row) in self.positions.iter().enumerate() {
            s.push_str(&format!("{},{:.6}", f + self.first_frame, self.time(f)));
            for p in row {
                match p {
                    Some(v) => s.push_str(&format!(",{:.6},{:.6},{:.6}", v.x, v.y, v.z)),
                    None => s.push_str(",,,"),
                }
            }
            s.push('\n');
        }
        s
    }

    /// The markers as an OpenSim `.trc` file (PathFileType 4, (X/Y/Z), units m, the file's
    /// axes), empty fields where a marker is missing.
    pub fn to_trc(&self, name: &str) -> String {
        let n = self.positions.len();
        let mut s = format!("PathFileType\t4\t(X/Y/Z)\t{name}\n");
        s.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
        s.push_str(&format!(
            "{r}\t{r}\t{n}\t{}\tm\t{r}\t{}\t{n}\n",
            self.labels.len(),
            self.first_frame,
            r = self.rate_hz
        ));
        s.push_str("Frame#\tTime");
        for l in &self.labels {
            s.push_str(&format!("\t{l}\t\t"));
        }
        s.push_str("\n\t");
        for i in 1..=self.labels.len() {
            s.push_str(&format!("\tX{i}\tY{i}\tZ{i}"));
        }
        s.push_str("\n\n");
        for (f, row) in self.positions.iter().enumerate() {
            s.push_str(&format!("{}\t{:.6}", f + self.first_frame, self.time(f)));
            for p in row {
                match p {
                    Some(v) => s.push_str(&format!("\t{:.6}\t{:.6}\t{:.6}", v.x, v.y, v.z)),
                    None => s.push_str("\t\t\t"),
                }
            }
            s.push('\n');
        }
        s
    }
}
