//! The C3D container: the 512-byte header, the parameter section (groups and parameters) and
//! where the data section starts; the processor type's byte order and float format.
//!
//! C3D (c3d.org, "The C3D File Format User Guide", Motion Lab Systems 2008): 512-byte blocks;
//! block 1 the header (byte 1 the parameter section's block, byte 2 the key 0x50, then 16-bit
//! words); the parameter section (byte 4 of its first block the processor type, 84 Intel,
//! 85 DEC, 86 MIPS), then records, each `name length (i8, negative: locked), group id (i8,
//! negative: a group, positive: a parameter of that group), name, offset to the next record
//! (u16, from the offset's own first byte; 0: the last)`, and for a parameter `type (i8: -1
//! char, 1 byte, 2 int16, 4 float), dimension count, dimensions (u8 each), data`, then a
//! description (length byte and text).
//!
//! Every read here is bounds-checked against the section: a record that runs past it is an
//! error naming its byte. The walk always moves forward and stops at the section's end, so it
//! is linear in the section's size, and nothing is sized from a count it has not read.

/// The byte order and float format of a C3D file, from its processor type (parameter
/// section byte 4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Processor {
    /// 84: Intel, little-endian integers and IEEE floats.
    Intel,
    /// 85: DEC, little-endian integers, DEC (VAX F) floats.
    Dec,
    /// 86: SGI/MIPS, big-endian integers and IEEE floats.
    Mips,
}

impl Processor {
    /// A 16-bit word (`b` holds at least 2 bytes).
    pub(crate) fn u16(self, b: &[u8]) -> u16 {
        match self {
            Processor::Mips => u16::from_be_bytes([b[0], b[1]]),
            _ => u16::from_le_bytes([b[0], b[1]]),
        }
    }

    /// A signed 16-bit word.
    pub(crate) fn i16(self, b: &[u8]) -> i16 {
        self.u16(b) as i16
    }

    /// A REAL (`b` holds at least 4 bytes). DEC: VAX F floats store the words in the other
    /// order and bias the exponent by 2 more than IEEE (so the value is the word-swapped
    /// IEEE number over 4); a VAX exponent of 0 is zero, or with the sign bit set the
    /// reserved operand, read as NaN.
    pub(crate) fn f32(self, b: &[u8]) -> f32 {
        match self {
            Processor::Intel => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Mips => f32::from_be_bytes([b[0], b[1], b[2], b[3]]),
            Processor::Dec => {
                let exponent = ((b[1] & 0x7f) << 1) | (b[0] >> 7);
                if exponent == 0 {
                    if b[1] & 0x80 != 0 {
                        f32::NAN
                    } else {
                        0.0
                    }
                } else {
                    f32::from_le_bytes([b[2], b[3], b[0], b[1]]) / 4.0
                }
            }
        }
    }
}

/// One parameter record: its group id, name (upper case), type (-1 char, 1 byte, 2 int16,
/// 4 float), dimensions and data bytes.
#[derive(Debug, Clone)]
pub(crate) struct RawParameter<'a> {
    /// The id of the group it belongs to (positive).
    pub group_id: i8,
    /// The name, upper case.
    pub name: String,
    /// The data type.
    pub kind: i8,
    /// The dimensions (for char data, the first is the string length).
    pub dims: Vec<usize>,
    /// The data, `|kind|` bytes per element.
    pub data: &'a [u8],
}

/// The groups (id → name) and parameters of a parameter section, walked from byte 4, each
/// record pointing at the next, until a name length of 0, a group id of 0, an offset of 0 or
/// the section's end. A record whose name, offset, type, dimensions, data or description
/// runs past the section, whose type is not -1, 1, 2 or 4, or whose name length or group id
/// is -128 (no group number 128 exists) is an `Err` with the record's offset and what is
/// wrong. Linear in the section's size.
#[allow(clippy::type_complexity)]
pub(crate) fn walk_parameters(
    section: &[u8],
    proc: Processor,
) -> Result<(Vec<(i8, String)>, Vec<RawParameter<'_>>), (usize, String)> {
    let (mut groups, mut params) = (Vec::new(), Vec::new());
    let len = section.len();
    // `section[at..at + n]`, or the error of a record at `i` running past the section.
    let get = |at: usize, n: usize, i: usize, what: &str| {
        at.checked_add(n)
            .and_then(|end| section.get(at..end))
            .ok_or_else(|| (i, what.to_string()))
    };
    let mut i = 4usize;
    while i + 1 < len {
        let (nc, id) = (section[i] as i8, section[i + 1] as i8);
        if nc == 0 || id == 0 {
            break;
        }
        if nc == i8::MIN || id == i8::MIN {
            return Err((i, "a name length or group id of -128".to_string()));
        }
        let n_name = usize::from(nc.unsigned_abs());
        let name = get(i + 2, n_name, i, "its name runs past the parameter section")?;
        let name = String::from_utf8_lossy(name).trim().to_ascii_uppercase();
        let at = i + 2 + n_name;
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
                return Err((
                    i,
                    format!("parameter {name}: data type {kind} is not -1 (char), 1 (byte), 2 (integer) or 4 (real)"),
                ));
            }
            let dims: Vec<usize> = get(
                at + 4,
                nd,
                i,
                "its dimensions run past the parameter section",
            )?
            .iter()
            .map(|&d| usize::from(d))
            .collect();
            let size = dims
                .iter()
                .try_fold(usize::from(kind.unsigned_abs()), |c, &d| c.checked_mul(d));
            let start = at + 4 + nd;
            let data = size
                .and_then(|s| get(start, s, i, "").ok())
                .ok_or_else(|| {
                    (
                        i,
                        format!("parameter {name}: its dimensions give more data than the file holds (a corrupt parameter record)"),
                    )
                })?;
            params.push(RawParameter {
                group_id: id,
                name,
                kind,
                dims,
                data,
            });
            start + data.len()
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
        if next == 0 {
            break;
        }
        // Past this record's name: the walk always moves forward.
        i = at + next;
    }
    Ok((groups, params))
}

/// Where a C3D file's sections are, as its header and parameter block say.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sections {
    /// The byte order.
    pub proc: Processor,
    /// The data section's first block (1-based, 512-byte blocks).
    pub data_block: usize,
    /// How many of the parameter section's blocks (parameter block byte 3) the data section's
    /// start leaves out.
    pub short_by: usize,
}

/// The 512-byte header, the parameter section's start and processor type, and the data
/// section's start: present, in order, and inside the file.
pub(crate) fn check_sections(bytes: &[u8]) -> Result<Sections, String> {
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
    // Some writers (Kistler.c3d of ezc3d's tests) count one parameter block too many; the
    // section then ends where the data starts, and its records must fit there.
    if d <= p {
        return Err(format!(
            "header word 9: the data section starts at block {d}, before the end of the parameter section (blocks {p} to {})",
            p + n_blocks - 1
        ));
    }
    if len < 512 * (d - 1) {
        return Err(format!(
            "the data section (block {d}) starts past the end of the file ({len} bytes; truncated?)"
        ));
    }
    Ok(Sections {
        proc,
        data_block: d,
        short_by: (p + n_blocks).saturating_sub(d),
    })
}

/// The groups (id, name) and parameters of the parameter section, as [`walk_parameters`]
/// finds them, with typed look-ups.
pub(crate) struct Parameters<'a> {
    /// (id, name) of each group.
    pub groups: Vec<(i8, String)>,
    /// The parameters, in file order.
    pub params: Vec<RawParameter<'a>>,
    /// The byte order.
    pub proc: Processor,
}

impl<'a> Parameters<'a> {
    /// The parameter section (from the parameter block to the data section), walked.
    pub fn read(bytes: &'a [u8], s: &Sections) -> Result<Parameters<'a>, String> {
        let start = 512 * (usize::from(bytes[0]) - 1);
        let (groups, params) = walk_parameters(&bytes[start..512 * (s.data_block - 1)], s.proc)
            .map_err(|(at, what)| {
                format!("the parameter record at byte {}: {what}", start + at + 1)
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

    /// Whether the file has a group named `name`.
    pub fn has_group(&self, name: &str) -> bool {
        self.group(name).is_some()
    }

    /// The last parameter `g:n`.
    pub fn find(&self, g: &str, n: &str) -> Option<&RawParameter<'a>> {
        let id = self.group(g)?;
        self.params
            .iter()
            .rev()
            .find(|q| q.group_id == id && q.name == n)
    }

    /// `g:n` as numbers (byte, int16 or float data; an int16 as written, signed).
    pub fn numbers(&self, g: &str, n: &str) -> Option<Vec<f64>> {
        let q = self.find(g, n)?;
        let proc = self.proc;
        Some(match q.kind {
            1 => q.data.iter().map(|&b| f64::from(b as i8)).collect(),
            2 => q
                .data
                .chunks_exact(2)
                .map(|c| f64::from(proc.i16(c)))
                .collect(),
            4 => q
                .data
                .chunks_exact(4)
                .map(|c| f64::from(proc.f32(c)))
                .collect(),
            _ => return None,
        })
    }

    /// The first value of `g:n`, if it is a number.
    pub fn number(&self, g: &str, n: &str) -> Option<f64> {
        self.numbers(g, n)?.first().copied()
    }

    /// A count `g:n`: an int16 read as unsigned (counts past 32767 are written so), a byte,
    /// or a float that is a whole non-negative number; `None` otherwise.
    pub fn count(&self, g: &str, n: &str) -> Option<usize> {
        let q = self.find(g, n)?;
        match q.kind {
            2 if q.data.len() >= 2 => Some(usize::from(self.proc.u16(q.data))),
            1 if !q.data.is_empty() => Some(usize::from(q.data[0])),
            4 if q.data.len() >= 4 => {
                let v = self.proc.f32(q.data);
                (v.is_finite() && v >= 0.0 && v.fract() == 0.0 && v <= u32::MAX as f32)
                    .then_some(v as usize)
            }
            _ => None,
        }
    }

    /// `g:n` as strings, each trimmed (char data; the first dimension the length).
    pub fn strings(&self, g: &str, n: &str) -> Option<Vec<String>> {
        let q = self.find(g, n)?;
        if q.kind != -1 {
            return None;
        }
        let width = q.dims.first().copied().unwrap_or(q.data.len());
        if width == 0 {
            return Some(Vec::new());
        }
        Some(
            q.data
                .chunks(width)
                .map(|c| String::from_utf8_lossy(c).trim().to_string())
                .collect(),
        )
    }

    /// `g:n` as strings, continued by `g:n2`, `g:n3`, ... (the C3D convention past 255
    /// entries), up to `n_max` entries.
    pub fn strings_continued(&self, g: &str, n: &str, n_max: usize) -> Vec<String> {
        let mut out = self.strings(g, n).unwrap_or_default();
        for k in 2..=9 {
            if out.len() >= n_max {
                break;
            }
            match self.strings(g, &format!("{n}{k}")) {
                Some(more) => out.extend(more),
                None => break,
            }
        }
        out.truncate(n_max);
        out
    }

    /// `g:n` as numbers, continued by `g:n2`, ..., up to `n_max` entries.
    pub fn numbers_continued(&self, g: &str, n: &str, n_max: usize) -> Vec<f64> {
        let mut out = self.numbers(g, n).unwrap_or_default();
        for k in 2..=9 {
            if out.len() >= n_max {
                break;
            }
            match self.numbers(g, &format!("{n}{k}")) {
                Some(more) => out.extend(more),
                None => break,
            }
        }
        out.truncate(n_max);
        out
    }
}
