//! C3D marker files (points only), read with the `c3dio` crate: the marker labels
//! (POINT:LABELS), the frame rate, the length unit (POINT:UNITS: mm, cm or m) and each
//! marker's position per frame, converted to metres in the file's laboratory axes. A point
//! with a negative residual is missing in that frame (the C3D convention).
//!
//! A file that is not a C3D file, or one cut short, is an [`ImportError`]. The header and the
//! parameter counts the parser sizes its tables from are checked before it runs (see
//! [`parse_c3d`] and docs/motion-import.md), and the parser runs so that a malformed file
//! cannot take the process down: a panic inside it becomes an error, without panic text.

use super::ImportError;
pub use crate::markers::Markers;
use nalgebra::Vector3;
use std::path::Path;

/// Metres per unit of a POINT:UNITS (C3D) or Units (TRC) value: mm, cm, m, in.
pub(crate) fn unit_scale(units: &str) -> Option<f64> {
    match units.trim().to_ascii_lowercase().as_str() {
        "mm" => Some(1e-3),
        "cm" => Some(1e-2),
        "m" => Some(1.0),
        "in" | "inch" | "inches" => Some(0.0254),
        _ => None,
    }
}

/// The byte order of a C3D file, from its processor type (parameter section byte 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Processor {
    /// 84: Intel, little-endian IEEE floats.
    Intel,
    /// 85: DEC, little-endian integers, DEC (VAX F) floats.
    Dec,
    /// 86: SGI/MIPS, big-endian IEEE floats.
    Mips,
}

impl Processor {
    fn u16(self, b: &[u8]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes([b[0], b[1]]),
            _ => u16::from_le_bytes([b[0], b[1]]),
        }
    }

    fn i16(self, b: &[u8]) -> i16 {
        self.u16(b) as i16
    }

    /// A REAL as the `c3dio` crate reads it (DEC: the words swapped and the exponent one
    /// less, VAX F to IEEE).
    fn f32(self, b: &[u8]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Mips => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Dec => f32::from_le_bytes([b[2], b[3], b[0], b[1].saturating_sub(1)]),
        }
    }
}

/// One parameter of the parameter section: its group's name, its name, its type (-1 char,
/// 1 byte, 2 integer, 4 real), its element count and its data bytes.
struct RawParameter<'a> {
    group_id: i8,
    name: String,
    kind: i8,
    count: usize,
    data: &'a [u8],
}

/// The groups (id → name) and parameters of a parameter section, walked as the `c3dio` crate
/// walks it (records from byte 4, each pointing at the next, until a group id of 0 or the
/// section's end). The parser indexes the section without bounds checks, so every read it
/// would make is checked here first: a record whose name, pointer, dimensions or description
/// runs past the section, or a name length or group id of -128 (which it negates; a name
/// length of -128 would step the walk back, forever in a loop, its tables growing without
/// bound) is an `Err` with the record's offset and what is wrong. Where the parser itself
/// returns an error (an unknown data type, data past the section) the walk stops quietly and
/// the parser reports it. Linear in the section's size.
#[allow(clippy::type_complexity)]
fn walk_parameters(
    section: &[u8],
    proc: Processor,
) -> Result<(Vec<(i8, String)>, Vec<RawParameter<'_>>), (usize, &'static str)> {
    let (mut groups, mut params) = (Vec::new(), Vec::new());
    let len = section.len();
    // `section[at..at + n]`, or the error of a record at `i` running past the section.
    let get = |at: usize, n: usize, i: usize, what: &'static str| {
        at.checked_add(n)
            .and_then(|end| section.get(at..end))
            .ok_or((i, what))
    };
    let mut i = 4usize;
    while i + 1 < len {
        let (nc, id) = (section[i] as i8, section[i + 1] as i8);
        if id == 0 {
            break;
        }
        if nc == i8::MIN || id == i8::MIN {
            return Err((i, "a name length or group id of -128"));
        }
        let name = get(
            i + 2,
            usize::from(nc.unsigned_abs()),
            i,
            "its name runs past the parameter section",
        )?;
        let name = String::from_utf8_lossy(name).into_owned();
        let at = i + 2 + usize::from(nc.unsigned_abs());
        let next = usize::from(proc.u16(get(
            at,
            2,
            i,
            "its pointer to the next record runs past the parameter section",
        )?));
        let description_at = if id < 0 {
            groups.push((id.abs(), name));
            at + 2
        } else {
            let head = get(
                at + 2,
                2,
                i,
                "its data type and dimensions run past the parameter section",
            )?;
            let (kind, nd) = (head[0] as i8, usize::from(head[1]));
            if ![-1, 1, 2, 4].contains(&kind) {
                break; // the parser refuses the data type
            }
            let dims = get(
                at + 4,
                nd,
                i,
                "its dimensions run past the parameter section",
            )?;
            let count = dims
                .iter()
                .filter(|&&d| d != 0 && (kind == -1 || d != 1))
                .try_fold(1usize, |c, &d| c.checked_mul(usize::from(d)))
                .unwrap_or(usize::MAX);
            let start = at + 4 + nd;
            let size = count.saturating_mul(usize::from(kind.unsigned_abs()));
            let Some(data) = start
                .checked_add(size)
                .and_then(|end| section.get(start..end))
            else {
                // The parser refuses data past the section, unless its size overflows, which
                // check_layout refuses.
                params.push(RawParameter {
                    group_id: id,
                    name: name.to_ascii_uppercase(),
                    kind,
                    count,
                    data: &[],
                });
                break;
            };
            params.push(RawParameter {
                group_id: id,
                name: name.to_ascii_uppercase(),
                kind,
                count,
                data,
            });
            start + size
        };
        let n = get(
            description_at,
            1,
            i,
            "its description length runs past the parameter section",
        )?[0];
        get(
            description_at + 1,
            usize::from(n),
            i,
            "its description runs past the parameter section",
        )?;
        // Past this record's name: the walk always moves on (with a name length of -128, the
        // parser, built without overflow checks, would step back and could loop forever).
        i = at + next;
    }
    Ok((groups, params))
}

/// The groups the `c3dio` parser adds when a file lacks them, numbered from the largest group
/// id up (in an `i8`).
const C3DIO_REQUIRED_GROUPS: [&str; 8] = [
    "POINT",
    "ANALOG",
    "FORCE_PLATFORM",
    "EVENT",
    "EVENT_CONTEXT",
    "TRIAL",
    "MANUFACTURER",
    "SEG",
];

/// Where a C3D file's sections are, as its header and parameter block say.
struct Sections {
    /// The byte order.
    proc: Processor,
    /// The data section's first block (1-based, 512-byte blocks).
    data_block: usize,
}

/// The 512-byte header, the parameter section's start and processor type, and the data
/// section's start: present, in order, and inside the file.
fn check_sections(bytes: &[u8]) -> Result<Sections, String> {
    let len = bytes.len();
    if len < 512 {
        return Err(format!(
            "{len} bytes: shorter than the 512-byte C3D header (truncated, or not a C3D file)"
        ));
    }
    let h = &bytes[..512];
    if h[1] != 0x50 {
        return Err(format!(
            "not a C3D file: header byte 2 is 0x{:02x}, not the C3D key 0x50",
            h[1]
        ));
    }
    let p = usize::from(h[0]);
    if p < 2 {
        return Err(format!(
            "header byte 1: the parameter section starts at block {p}; it must be block 2 or later (block 1 is the header)"
        ));
    }
    if len < 512 * p {
        return Err(format!(
            "the parameter section (block {p}) starts past the end of the file ({len} bytes; truncated?)"
        ));
    }
    let pb = &bytes[512 * (p - 1)..512 * p];
    let proc = match pb[3] {
        0x54 => Processor::Intel,
        0x55 => Processor::Dec,
        0x56 => Processor::Mips,
        other => {
            return Err(format!(
                "the parameter section's processor type is {other}; C3D knows 84 (Intel), 85 (DEC) and 86 (MIPS)"
            ))
        }
    };
    let n_blocks = usize::from(pb[2]).max(1);
    let d = usize::from(proc.u16(&h[16..18]));
    if d < p + n_blocks {
        return Err(format!(
            "header word 9: the data section starts at block {d}, before the end of the parameter section (blocks {p} to {})",
            p + n_blocks - 1
        ));
    }
    if len < 512 * d {
        return Err(format!(
            "the data section (block {d}) starts past the end of the file ({len} bytes; truncated?)"
        ));
    }
    Ok(Sections {
        proc,
        data_block: d,
    })
}

/// The header's analog layout: (samples per frame, samples per channel per frame).
struct AnalogLayout {
    /// Header word 3: analog samples per frame.
    per_frame: u64,
    /// Header word 10: samples per channel per frame.
    per_channel: u64,
}

/// The header's frames: the first before the last, some data per frame, and every frame the
/// header announces inside the data section.
fn check_frames(bytes: &[u8], s: &Sections) -> Result<AnalogLayout, String> {
    let (h, proc, d, len) = (&bytes[..512], s.proc, s.data_block, bytes.len());
    let markers = u64::from(proc.u16(&h[2..4]));
    let analog_per_frame = u64::from(proc.u16(&h[4..6]));
    let (first, last) = (proc.u16(&h[6..8]), proc.u16(&h[8..10]));
    let float = proc.f32(&h[12..16]) <= 0.0;
    let per_channel = u64::from(proc.u16(&h[18..20]));
    if last < first {
        return Err(format!(
            "header words 4 and 5: the last frame {last} is before the first {first}"
        ));
    }
    let (point_bytes, analog_bytes) = if float { (16, 4) } else { (8, 2) };
    let frame_bytes = markers * point_bytes + analog_per_frame * analog_bytes;
    if frame_bytes == 0 {
        return Err(
            "the header gives 0 markers and 0 analog samples per frame: there is no data"
                .to_string(),
        );
    }
    let frames = u64::from(last - first) + 1;
    let data_len = (len - 512 * (d - 1)) as u64;
    if frames * frame_bytes > data_len {
        return Err(format!(
            "the header says frames {first} to {last} ({frames} frames of {frame_bytes} bytes), but the data section holds {data_len} bytes (truncated file?)"
        ));
    }
    Ok(AnalogLayout {
        per_frame: analog_per_frame,
        per_channel,
    })
}

/// The groups (id, name) and parameters of the parameter section, as [`walk_parameters`]
/// finds them.
struct Parameters<'a> {
    /// (id, name) of each group.
    groups: Vec<(i8, String)>,
    /// The parameters, in file order.
    params: Vec<RawParameter<'a>>,
    /// The byte order.
    proc: Processor,
}

impl<'a> Parameters<'a> {
    /// The parameter section (from block 2 to the data section), walked.
    fn read(bytes: &'a [u8], s: &Sections) -> Result<Parameters<'a>, String> {
        let (groups, params) = walk_parameters(&bytes[512..512 * (s.data_block - 1)], s.proc)
            .map_err(|(at, what)| {
                format!("the parameter record at byte {}: {what}", 512 + at + 1)
            })?;
        Ok(Parameters {
            groups,
            params,
            proc: s.proc,
        })
    }

    /// The id of the last group named `name`.
    fn group(&self, name: &str) -> Option<i8> {
        self.groups.iter().rev().find(|g| g.1 == name).map(|g| g.0)
    }

    /// The last parameter `g:n`.
    fn find(&self, g: &str, n: &str) -> Option<&RawParameter<'a>> {
        let id = self.group(g)?;
        self.params
            .iter()
            .rev()
            .find(|q| q.group_id == id && q.name == n)
    }

    /// Room for the required groups the parser adds, and no parameter's data larger than the
    /// file (`len` bytes).
    fn check_sizes(&self, len: usize) -> Result<(), String> {
        let groups = &self.groups;
        // The parser numbers the required groups a file lacks from its largest group id up,
        // in an i8 (found by fuzzing: an overflow).
        let missing = C3DIO_REQUIRED_GROUPS
            .iter()
            .filter(|r| !groups.iter().any(|g| g.1 == **r))
            .count();
        let largest = groups.iter().map(|g| i32::from(g.0)).max().unwrap_or(0);
        if largest + missing as i32 > i32::from(i8::MAX) {
            return Err(format!(
                "group id {largest} leaves no room for the {missing} standard groups the file lacks (group ids are at most 127)"
            ));
        }
        // A parameter's data size is the product of its dimensions times its type's size,
        // which the parser multiplies unchecked (found by fuzzing: 1 byte dimensions
        // multiplying past 2^64 panicked with overflow checks on and wrapped without them): a
        // size larger than the whole file cannot be a parameter's.
        if let Some(q) = self.params.iter().find(|q| {
            q.count
                .checked_mul(usize::from(q.kind.unsigned_abs()))
                .is_none_or(|size| size > len)
        }) {
            let g = groups.iter().rev().find(|g| g.0 == q.group_id.abs());
            return Err(format!(
                "parameter {}:{}: its dimensions give more data than the file holds (a corrupt parameter record)",
                g.map_or("?", |g| g.1.as_str()),
                q.name
            ));
        }
        Ok(())
    }

    /// ANALOG:USED agrees with the header's analog layout, and FORCE_PLATFORM:USED has its
    /// CHANNEL.
    fn check_analog(&self, analog: &AnalogLayout) -> Result<(), String> {
        let used = match self.find("ANALOG", "USED") {
            Some(q) if q.kind == 2 && q.count == 1 && q.data.len() >= 2 => {
                u64::from(self.proc.i16(q.data) as u16)
            }
            _ => 0,
        };
        let (analog_per_frame, per_channel) = (analog.per_frame, analog.per_channel);
        if analog_per_frame != used * per_channel {
            return Err(format!(
                "the header's {analog_per_frame} analog samples per frame are not ANALOG:USED {used} times the {per_channel} samples per channel (header word 10)"
            ));
        }
        // c3dio unwraps FORCE_PLATFORM:CHANNEL whenever FORCE_PLATFORM:USED is not zero
        // (found by fuzzing: a panic).
        if let Some(q) = self.find("FORCE_PLATFORM", "USED") {
            if q.data.iter().any(|&b| b != 0) && self.find("FORCE_PLATFORM", "CHANNEL").is_none() {
                return Err(
                    "FORCE_PLATFORM:USED is not zero, but there is no FORCE_PLATFORM:CHANNEL parameter (which analog channels the plates use)".to_string(),
                );
            }
        }
        Ok(())
    }

    /// POINT:FRAMES / LONG_FRAMES are frame counts, and TRIAL's end field is not before its
    /// start.
    fn check_counts(&self) -> Result<(), String> {
        let proc = self.proc;
        for name in ["FRAMES", "LONG_FRAMES"] {
            if let Some(q) = self.find("POINT", name) {
                if q.kind == 4 && q.data.len() >= 4 {
                    let v = proc.f32(q.data);
                    if !(v.is_finite() && (0.0..=u32::MAX as f32).contains(&v)) {
                        return Err(format!("POINT:{name} {v:e} is not a frame count"));
                    }
                }
            }
        }
        let field = |n: &str| {
            self.find("TRIAL", n)
                .filter(|q| q.kind == 2 && q.count == 2 && q.data.len() >= 4)
                .map(|q| {
                    // As the parser computes it: the high word times 65535 in 16 bits.
                    let (lo, hi) = (
                        proc.i16(&q.data[..2]) as u16,
                        proc.i16(&q.data[2..4]) as u16,
                    );
                    u64::from(lo) + u64::from(hi.wrapping_mul(65535))
                })
        };
        if let (Some(s), Some(e)) = (field("ACTUAL_START_FIELD"), field("ACTUAL_END_FIELD")) {
            if e < s {
                return Err(format!(
                    "TRIAL:ACTUAL_END_FIELD {e} is before TRIAL:ACTUAL_START_FIELD {s}"
                ));
            }
        }
        Ok(())
    }
}

/// The facts of a C3D file that the `c3dio` crate trusts for its allocations, read and
/// checked before it sees the file (a header count is never trusted: every frame it
/// announces must be in the file).
fn check_layout(bytes: &[u8], file: &str) -> Result<(), ImportError> {
    let check = || -> Result<(), String> {
        let sections = check_sections(bytes)?;
        let analog = check_frames(bytes, &sections)?;
        // The parameters the parser sizes its tables from (it reads the section from block 2).
        let params = Parameters::read(bytes, &sections)?;
        params.check_sizes(bytes.len())?;
        params.check_analog(&analog)?;
        params.check_counts()
    };
    check().map_err(|m| ImportError::file(file, m))
}

/// Read the markers of a C3D file from its bytes (`file` names it in messages).
///
/// The header and the counts in the parameter section are checked first (the parameter
/// section at block 2 or later, the data section after it and in the file, every frame the
/// header announces present, the analog layout consistent), so that the `c3dio` parser never
/// sizes a table from a count the file does not back; the parser then runs under
/// `catch_quietly`, so that a fault it panics on is an error and its panic text never
/// reaches the user.
pub fn parse_c3d(bytes: &[u8], file: &str) -> Result<Markers, ImportError> {
    check_layout(bytes, file)?;
    let parsed = super::catch_quietly(|| c3dio::C3d::from_bytes(bytes).map_err(Box::new));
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
    parse_c3d(&super::read_bytes(path)?, &path.display().to_string())
}

impl Markers {
    /// The markers as CSV: `frame,time_s,<label>.x_m,<label>.y_m,<label>.z_m,...`, empty
    /// fields where a marker is missing; each column name quoted and neutralized by
    /// [`crate::io::csv_text_field`] (RFC 4180; a leading `= + - @` prefixed with `'`).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("frame,time_s");
        for l in &self.labels {
            for axis in ["x", "y", "z"] {
                s.push(',');
                s.push_str(&crate::io::csv_text_field(&format!("{l}.{axis}_m")));
            }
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
    /// axes), empty fields where a marker is missing; control characters (tab, CR, LF) in the
    /// labels and `name` written as `_` ([`crate::io::tsv_text_field`]).
    pub fn to_trc(&self, name: &str) -> String {
        let n = self.positions.len();
        let mut s = format!(
            "PathFileType\t4\t(X/Y/Z)\t{}\n",
            crate::io::tsv_text_field(name)
        );
        s.push_str("DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n");
        s.push_str(&format!(
            "{r}\t{r}\t{n}\t{}\tm\t{r}\t{}\t{n}\n",
            self.labels.len(),
            self.first_frame,
            r = self.rate_hz
        ));
        s.push_str("Frame#\tTime");
        for l in &self.labels {
            s.push_str(&format!("\t{}\t\t", crate::io::tsv_text_field(l)));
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
