//! Biovision Hierarchy (`.bvh`) files: a `HIERARCHY` section (a tree of joints, `ROOT`,
//! `JOINT` and `End Site`, each with an `OFFSET` from its parent and its `CHANNELS`), then a
//! `MOTION` section (`Frames: N`, `Frame Time: dt`, and N rows of channel values).
//!
//! Conventions (as BVH defines them): the rest pose is all channels zero (every joint's
//! rotation the identity, the skeleton laid out by its offsets). A joint's local rotation is
//! the product of its rotation channels in the order listed, intrinsic: `Zrotation Xrotation
//! Yrotation` is `Rz(θz) Rx(θx) Ry(θy)`, angles in degrees; its local translation is its offset
//! plus its position channels. A joint's global orientation is its parent's times its local
//! rotation, `G_k = G_parent R_local`, and its position is
//! `p_k = p_parent + G_parent (offset + position channels)`.
//!
//! Lengths are in the file's unit, converted to metres by a scale the user gives (0.01 for
//! cm, 0.0254 for inches); axes are converted from the file's (default: Y up, Z forward, so X
//! is the skeleton's left) to soma's X forward, Y left, Z up by [`BvhAxes`].
//!
//! Every fault names the 1-based line: unknown keywords, unbalanced braces, unknown channel
//! names, a `MOTION` section missing or cut short, a row with the wrong number of values, a
//! value that is not a finite number, a frame time that is not positive. The reader never
//! allocates from the `Frames:` count (rows grow as they are read), parses the joint tree
//! without recursion, and refuses joints nested deeper than [`MAX_BVH_DEPTH`].

use super::mapping::SignedAxis;
use super::ImportError;
use crate::rotation::Axis;
use nalgebra::{Matrix3, Vector3};

/// One channel of a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// A translation along an axis of the file (in its length unit).
    Position(Axis),
    /// A rotation about an axis of the file (degrees).
    Rotation(Axis),
}

impl Channel {
    fn parse(s: &str) -> Option<Channel> {
        let axis = match s.chars().next()?.to_ascii_uppercase() {
            'X' => Axis::X,
            'Y' => Axis::Y,
            'Z' => Axis::Z,
            _ => return None,
        };
        match &s[1..].to_ascii_lowercase()[..] {
            "position" => Some(Channel::Position(axis)),
            "rotation" => Some(Channel::Rotation(axis)),
            _ => None,
        }
    }
}

/// A joint of the skeleton.
#[derive(Debug, Clone, PartialEq)]
pub struct BvhJoint {
    /// Its name.
    pub name: String,
    /// The parent joint's index (`None` for the root).
    pub parent: Option<usize>,
    /// OFFSET from the parent, file axes and units.
    pub offset: Vector3<f64>,
    /// The channels, in the file's order.
    pub channels: Vec<Channel>,
    /// The index of its first channel in a motion row.
    pub first_channel: usize,
    /// The End Site's OFFSET, if the joint has one.
    pub end_site: Option<Vector3<f64>>,
    /// The 1-based line of its ROOT/JOINT keyword.
    pub line: usize,
}

/// A parsed BVH file.
#[derive(Debug, Clone, PartialEq)]
pub struct Bvh {
    /// The file (as given), for messages.
    pub file: String,
    /// The joints, parents before children (file order).
    pub joints: Vec<BvhJoint>,
    /// Frame Time, s.
    pub frame_time: f64,
    /// One row of channel values per frame.
    pub frames: Vec<Vec<f64>>,
    /// The file's index (0-based) of `frames[0]`: 0 as read, more once leading frames are
    /// dropped (`drop_leading_frames`), so that frame i is at t = (first_index + i) · Frame
    /// Time on the file's time base.
    pub first_index: usize,
    /// The 1-based line of each frame.
    pub frame_lines: Vec<usize>,
}

/// The axes of a BVH file: which of its axes points up and which forward (the way the
/// skeleton faces in its rest pose). Default: up +Y, forward +Z (the common convention, and
/// the CMU conversion's), so that the file's +X is the skeleton's left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhAxes {
    /// The file's up axis.
    pub up: SignedAxis,
    /// The file's forward axis.
    pub forward: SignedAxis,
}

impl Default for BvhAxes {
    fn default() -> Self {
        BvhAxes {
            up: SignedAxis {
                axis: Axis::Y,
                sign: 1.0,
            },
            forward: SignedAxis {
                axis: Axis::Z,
                sign: 1.0,
            },
        }
    }
}

impl BvhAxes {
    /// From names such as `y` and `z`, `-x`: `None` unless both parse and differ in axis.
    pub fn parse(up: &str, forward: &str) -> Option<BvhAxes> {
        let (u, f) = (SignedAxis::parse(up)?, SignedAxis::parse(forward)?);
        (u.axis != f.axis).then_some(BvhAxes { up: u, forward: f })
    }

    /// The matrix A that takes file components to soma components: rows forward, left
    /// (= up × forward), up, each as a unit vector in the file's axes.
    pub fn to_soma(&self) -> Matrix3<f64> {
        let f = self.forward.unit_vector();
        let u = self.up.unit_vector();
        let l = u.cross(&f);
        Matrix3::from_rows(&[f.transpose(), l.transpose(), u.transpose()])
    }
}

struct Tokens<'a> {
    toks: Vec<(&'a str, usize)>,
    pos: usize,
    file: &'a str,
    last_line: usize,
}

impl<'a> Tokens<'a> {
    fn new(file: &'a str, lines: &[&'a str]) -> Tokens<'a> {
        let mut toks = Vec::new();
        for (i, l) in lines.iter().enumerate() {
            for w in l.split_whitespace() {
                // Braces may touch their neighbours: `{` `}` are tokens of their own.
                let mut rest = w;
                while !rest.is_empty() {
                    if let Some(p) = rest.find(['{', '}']) {
                        if p > 0 {
                            toks.push((&rest[..p], i + 1));
                        }
                        toks.push((&rest[p..p + 1], i + 1));
                        rest = &rest[p + 1..];
                    } else {
                        toks.push((rest, i + 1));
                        rest = "";
                    }
                }
            }
        }
        Tokens {
            toks,
            pos: 0,
            file,
            last_line: lines.len().max(1),
        }
    }

    fn peek(&self) -> Option<(&'a str, usize)> {
        self.toks.get(self.pos).copied()
    }

    fn next(&mut self, what: &str) -> Result<(&'a str, usize), ImportError> {
        let t = self.peek().ok_or_else(|| {
            ImportError::at(
                self.file,
                self.last_line,
                format!("the file ends where {what} was expected (truncated?)"),
            )
        })?;
        self.pos += 1;
        Ok(t)
    }

    fn expect(&mut self, word: &str) -> Result<usize, ImportError> {
        let (t, l) = self.next(&format!("`{word}`"))?;
        if t.eq_ignore_ascii_case(word) {
            Ok(l)
        } else {
            Err(ImportError::at(
                self.file,
                l,
                format!("expected `{word}`, found `{t}`"),
            ))
        }
    }

    fn number(&mut self, what: &str) -> Result<f64, ImportError> {
        let (t, l) = self.next(what)?;
        match t.parse::<f64>() {
            Ok(v) if v.is_finite() => Ok(v),
            _ => Err(ImportError::at(
                self.file,
                l,
                format!("{what}: `{t}` is not a finite number"),
            )),
        }
    }

    fn vector(&mut self, what: &str) -> Result<Vector3<f64>, ImportError> {
        Ok(Vector3::new(
            self.number(what)?,
            self.number(what)?,
            self.number(what)?,
        ))
    }
}

/// The deepest joint nesting a BVH file may have (ROOT is depth 1). Real skeletons are a few
/// tens of joints deep (CMU: 9 from the hips to a finger tip); the limit keeps a hostile file
/// from building an absurd tree, as the TOML reader limits its nesting.
pub const MAX_BVH_DEPTH: usize = 256;

/// The header of one joint, from its name to its CHANNELS, pushed onto `joints`; returns its
/// index.
fn parse_joint_header(
    t: &mut Tokens,
    parent: Option<usize>,
    keyword_line: usize,
    joints: &mut Vec<BvhJoint>,
    names: &mut std::collections::HashSet<String>,
    n_channels: &mut usize,
) -> Result<usize, ImportError> {
    let (name, _) = t.next("a joint name")?;
    if !names.insert(name.to_string()) {
        return Err(ImportError::at(
            t.file,
            keyword_line,
            format!("joint `{name}` is defined twice"),
        ));
    }
    t.expect("{")?;
    t.expect("OFFSET")?;
    let offset = t.vector(&format!("OFFSET of {name}"))?;
    let cl = t.expect("CHANNELS")?;
    let (nt, nl) = t.next("the channel count")?;
    let n: usize = nt.parse().map_err(|_| {
        ImportError::at(
            t.file,
            nl,
            format!("CHANNELS of {name}: `{nt}` is not a count"),
        )
    })?;
    if n > 6 {
        return Err(ImportError::at(
            t.file,
            cl,
            format!("CHANNELS of {name}: {n} channels; a joint has at most 6"),
        ));
    }
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let (c, l) = t.next("a channel name")?;
        let ch = Channel::parse(c).ok_or_else(|| {
            ImportError::at(
                t.file,
                l,
                format!(
                    "CHANNELS of {name}: `{c}` is not a channel (Xposition, Yposition, Zposition, Xrotation, Yrotation, Zrotation); the count says {n}"
                ),
            )
        })?;
        if channels.contains(&ch) {
            return Err(ImportError::at(
                t.file,
                l,
                format!("CHANNELS of {name}: `{c}` appears twice"),
            ));
        }
        channels.push(ch);
    }
    let index = joints.len();
    joints.push(BvhJoint {
        name: name.to_string(),
        parent,
        offset,
        channels,
        first_channel: *n_channels,
        end_site: None,
        line: keyword_line,
    });
    *n_channels += n;
    Ok(index)
}

/// The joint tree from the ROOT keyword (at `root_line`) to the root's closing brace, without
/// recursion: an explicit stack of open joints, at most [`MAX_BVH_DEPTH`] deep.
fn parse_tree(
    t: &mut Tokens,
    root_line: usize,
    joints: &mut Vec<BvhJoint>,
    n_channels: &mut usize,
) -> Result<(), ImportError> {
    let mut names = std::collections::HashSet::new();
    let root = parse_joint_header(t, None, root_line, joints, &mut names, n_channels)?;
    let mut open = vec![root];
    while let Some(&index) = open.last() {
        let (w, l) = t.next(&format!("`}}` closing joint {}", joints[index].name))?;
        match w {
            "}" => {
                open.pop();
            }
            _ if w.eq_ignore_ascii_case("JOINT") => {
                if open.len() == MAX_BVH_DEPTH {
                    return Err(ImportError::at(
                        t.file,
                        l,
                        format!(
                            "joints nested more than {MAX_BVH_DEPTH} deep (in joint {}): not a skeleton",
                            joints[index].name
                        ),
                    ));
                }
                let child = parse_joint_header(t, Some(index), l, joints, &mut names, n_channels)?;
                open.push(child);
            }
            _ if w.eq_ignore_ascii_case("End") => {
                let name = &joints[index].name;
                t.expect("Site")?;
                t.expect("{")?;
                t.expect("OFFSET")?;
                let e = t.vector(&format!("End Site OFFSET of {name}"))?;
                t.expect("}")?;
                joints[index].end_site = Some(e);
            }
            _ => {
                return Err(ImportError::at(
                    t.file,
                    l,
                    format!(
                        "in joint {}: expected JOINT, End Site or `}}`, found `{w}`",
                        joints[index].name
                    ),
                ))
            }
        }
    }
    Ok(())
}

/// The 0-based index of the `MOTION` line.
fn find_motion(lines: &[&str], file: &str) -> Result<usize, ImportError> {
    lines
        .iter()
        .position(|l| l.trim().eq_ignore_ascii_case("MOTION"))
        .ok_or_else(|| {
            ImportError::at(
                file,
                lines.len().max(1),
                "no MOTION section (a BVH file is HIERARCHY, then MOTION; truncated?)",
            )
        })
}

/// The `HIERARCHY` section (the lines before `MOTION`, at 0-based `motion_at`): the joints
/// and the total number of channels.
fn parse_hierarchy(
    lines: &[&str],
    motion_at: usize,
    file: &str,
) -> Result<(Vec<BvhJoint>, usize), ImportError> {
    let mut t = Tokens::new(file, &lines[..motion_at]);
    t.last_line = motion_at + 1;
    t.expect("HIERARCHY")?;
    let rl = t.expect("ROOT")?;
    let mut joints = Vec::new();
    let mut n_channels = 0;
    parse_tree(&mut t, rl, &mut joints, &mut n_channels)?;
    if let Some((w, l)) = t.peek() {
        return Err(ImportError::at(
            file,
            l,
            format!("`{w}` after the root joint's closing brace: one ROOT per file, then MOTION"),
        ));
    }
    Ok((joints, n_channels))
}

/// What the `MOTION` section's two header lines say.
struct MotionHeader {
    /// `Frames: N`.
    n_frames: usize,
    /// The 1-based line of `Frames:`.
    frames_line: usize,
    /// `Frame Time: dt`, s.
    frame_time: f64,
    /// The frame time as written.
    frame_time_text: String,
    /// The 1-based line of `Frame Time:`.
    frame_time_line: usize,
    /// The 0-based index of the line after `Frame Time:` (where the rows start).
    rows_from: usize,
}

/// The next non-blank line from 0-based index `*k` on, which must start with `key` (any case):
/// the rest of it, trimmed, and its 1-based line; `*k` moves past it.
fn motion_header_line(
    lines: &[&str],
    k: &mut usize,
    key: &str,
    file: &str,
) -> Result<(String, usize), ImportError> {
    while *k < lines.len() && lines[*k].trim().is_empty() {
        *k += 1;
    }
    let l = lines.get(*k).ok_or_else(|| {
        ImportError::at(
            file,
            lines.len(),
            format!("the file ends where `{key}` was expected (truncated?)"),
        )
    })?;
    let ln = *k + 1;
    *k += 1;
    let lower = l.trim().to_ascii_lowercase();
    match lower.strip_prefix(&key.to_ascii_lowercase()) {
        Some(v) => Ok((v.trim().to_string(), ln)),
        None => Err(ImportError::at(
            file,
            ln,
            format!("expected `{key}`, found `{}`", l.trim()),
        )),
    }
}

impl MotionHeader {
    /// `Frames: N` and `Frame Time: dt` after the `MOTION` line (0-based `motion_at`).
    fn parse(lines: &[&str], motion_at: usize, file: &str) -> Result<MotionHeader, ImportError> {
        let mut k = motion_at + 1;
        let (nf, nfl) = motion_header_line(lines, &mut k, "Frames:", file)?;
        let n_frames: usize = nf
            .parse()
            .map_err(|_| ImportError::at(file, nfl, format!("Frames: `{nf}` is not a count")))?;
        let (ft, ftl) = motion_header_line(lines, &mut k, "Frame Time:", file)?;
        let frame_time = match ft.parse::<f64>() {
            Ok(v) if v.is_finite() && v > 0.0 => v,
            _ => {
                return Err(ImportError::at(
                    file,
                    ftl,
                    format!("Frame Time: `{ft}` is not a positive number of seconds"),
                ))
            }
        };
        Ok(MotionHeader {
            n_frames,
            frames_line: nfl,
            frame_time,
            frame_time_text: ft,
            frame_time_line: ftl,
            rows_from: k,
        })
    }
}

/// One frame's row `l` on 1-based line `ln` (`frame`: its 1-based number; `last_line`: the
/// file's last line): one finite number per channel.
fn parse_frame_row(
    l: &str,
    ln: usize,
    frame: usize,
    last_line: bool,
    joints: &[BvhJoint],
    n_channels: usize,
    file: &str,
) -> Result<Vec<f64>, ImportError> {
    let words: Vec<&str> = l.split_whitespace().collect();
    if words.len() != n_channels {
        return Err(ImportError::at(
            file,
            ln,
            format!(
                "frame {frame}: {} values, but the hierarchy has {n_channels} channels{}",
                words.len(),
                if last_line && words.len() < n_channels {
                    " (the last frame is cut short: truncated file?)"
                } else {
                    ""
                }
            ),
        ));
    }
    let mut row = Vec::with_capacity(n_channels);
    for (c, w) in words.iter().enumerate() {
        match w.parse::<f64>() {
            Ok(v) if v.is_finite() => row.push(v),
            _ => {
                let j = joints
                    .iter()
                    .rev()
                    .find(|j| j.first_channel <= c)
                    .map(|j| j.name.as_str())
                    .unwrap_or("?");
                return Err(ImportError::at(
                    file,
                    ln,
                    format!(
                        "frame {frame}, channel {} ({j}): `{w}` is not a finite number",
                        c + 1
                    ),
                ));
            }
        }
    }
    Ok(row)
}

/// The frame rows after the MOTION header: the rows and the 1-based line of each, no more
/// than `Frames:` says.
fn parse_frames(
    lines: &[&str],
    header: &MotionHeader,
    joints: &[BvhJoint],
    n_channels: usize,
    file: &str,
) -> Result<(Vec<Vec<f64>>, Vec<usize>), ImportError> {
    let (n_frames, nfl) = (header.n_frames, header.frames_line);
    // Never allocate from the header's count: the rows grow as they are read (a file saying
    // `Frames: 4000000000` holds what it holds).
    let mut frames = Vec::new();
    let mut frame_lines = Vec::new();
    for (i, l) in lines.iter().enumerate().skip(header.rows_from) {
        if l.trim().is_empty() {
            continue;
        }
        let ln = i + 1;
        if frames.len() == n_frames {
            return Err(ImportError::at(
                file,
                ln,
                format!("more frames than `Frames: {n_frames}` (line {nfl}) says"),
            ));
        }
        let last_line = i + 1 == lines.len();
        let frame = frames.len() + 1;
        frames.push(parse_frame_row(
            l, ln, frame, last_line, joints, n_channels, file,
        )?);
        frame_lines.push(ln);
    }
    Ok((frames, frame_lines))
}

/// As many frames as `Frames:` says, at least one, and the last one's time finite.
fn check_frames(
    frames: usize,
    header: &MotionHeader,
    n_lines: usize,
    file: &str,
) -> Result<(), ImportError> {
    let (n_frames, nfl) = (header.n_frames, header.frames_line);
    if frames < n_frames {
        return Err(ImportError::at(
            file,
            n_lines,
            format!(
                "{frames} frames, but `Frames: {n_frames}` (line {nfl}) says more (truncated file?)"
            ),
        ));
    }
    if frames == 0 {
        return Err(ImportError::at(file, nfl, "no frames"));
    }
    let last_time = header.frame_time * (frames - 1) as f64;
    if !last_time.is_finite() {
        return Err(ImportError::at(
            file,
            header.frame_time_line,
            format!(
                "Frame Time: {} s over {frames} frames ends past the largest number of seconds",
                header.frame_time_text
            ),
        ));
    }
    Ok(())
}

/// Parse the text of a BVH file named `file` (for messages).
pub fn parse_bvh(text: &str, file: &str) -> Result<Bvh, ImportError> {
    let lines: Vec<&str> = text.lines().collect();
    let motion_at = find_motion(&lines, file)?;
    let (joints, n_channels) = parse_hierarchy(&lines, motion_at, file)?;
    // MOTION: Frames: N, Frame Time: dt, N rows.
    let header = MotionHeader::parse(&lines, motion_at, file)?;
    let (frames, frame_lines) = parse_frames(&lines, &header, &joints, n_channels, file)?;
    check_frames(frames.len(), &header, lines.len(), file)?;
    Ok(Bvh {
        file: file.to_string(),
        joints,
        frame_time: header.frame_time,
        frames,
        first_index: 0,
        frame_lines,
    })
}

impl Bvh {
    /// The index of a joint by name (exact, then case-insensitive).
    pub fn joint(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name).or_else(|| {
            self.joints
                .iter()
                .position(|j| j.name.eq_ignore_ascii_case(name))
        })
    }

    /// The local rotation (file axes) and translation (file units) of joint `j` in frame `f`.
    pub fn local(&self, j: usize, f: usize) -> (Matrix3<f64>, Vector3<f64>) {
        let jt = &self.joints[j];
        let row = &self.frames[f];
        let mut r = Matrix3::identity();
        let mut p = jt.offset;
        for (c, ch) in jt.channels.iter().enumerate() {
            let v = row[jt.first_channel + c];
            match ch {
                Channel::Rotation(a) => r *= a.rotation_matrix(v.to_radians()),
                Channel::Position(a) => p[a.index()] += v,
            }
        }
        (r, p)
    }

    /// Every joint's global orientation G (file axes) and position (file units) in frame `f`.
    pub fn globals(&self, f: usize) -> Vec<(Matrix3<f64>, Vector3<f64>)> {
        let mut out: Vec<(Matrix3<f64>, Vector3<f64>)> = Vec::with_capacity(self.joints.len());
        for (j, jt) in self.joints.iter().enumerate() {
            let (r, p) = self.local(j, f);
            let g = match jt.parent {
                Some(pi) => {
                    let (gp, pp) = out[pi];
                    (gp * r, pp + gp * p)
                }
                None => (r, p),
            };
            out.push(g);
        }
        out
    }
}
