//! The C3D data section: its layout (which counts, rates and scales apply, from the header and
//! the POINT and ANALOG groups) and its frames: per frame, each point's x, y, z and residual
//! word, then the analog samples (samples per channel × channels, sample by sample).
//!
//! Where the header and the parameters disagree, the parameters win, as ezc3d reads them
//! (pyomeca/ezc3d `c3d::updateHeader`: POINT:USED, POINT:FRAMES and POINT:RATE over the
//! header's words), with a warning; the data section must then hold every frame.

use super::format::{Parameters, Processor, Sections};
use super::{unit_scale, AnalogChannel, Analogs};
use nalgebra::Vector3;

/// How the data section is laid out.
#[derive(Debug, Clone)]
pub(crate) struct Layout {
    /// Floats (POINT:SCALE < 0) or scaled int16.
    pub float: bool,
    /// |POINT:SCALE|: file units per int16 step (integer data).
    pub point_scale: f64,
    /// Points per frame.
    pub n_markers: usize,
    /// Analog channels (ANALOG:USED).
    pub n_channels: usize,
    /// Analog samples per channel per frame.
    pub per_channel: usize,
    /// The first frame's number (1-based).
    pub first_frame: usize,
    /// Frames.
    pub n_frames: usize,
    /// Point frames per second.
    pub point_rate: f64,
    /// Analog samples per second.
    pub analog_rate: f64,
    /// The data section's first byte.
    pub data_at: usize,
    /// The byte order.
    pub proc: Processor,
}

impl Layout {
    /// Bytes per frame.
    pub fn frame_bytes(&self) -> usize {
        let (p, a) = if self.float { (16, 4) } else { (8, 2) };
        self.n_markers * p + self.n_channels * self.per_channel * a
    }
}

/// The layout from the header and the parameters; `warnings` gets each disagreement between
/// them. Every frame it gives is in the data section (an error otherwise).
pub(crate) fn layout(
    bytes: &[u8],
    s: &Sections,
    p: &Parameters,
    warnings: &mut Vec<String>,
) -> Result<Layout, String> {
    let (h, proc) = (&bytes[..512], s.proc);
    let word = |i: usize| usize::from(proc.u16(&h[2 * i..2 * i + 2]));
    let (h_markers, h_analog, h_first, h_last) = (word(1), word(2), word(3), word(4));
    let h_scale = f64::from(proc.f32(&h[12..16]));
    let h_per_channel = word(9);
    let h_rate = f64::from(proc.f32(&h[20..24]));
    if h_last < h_first {
        return Err(format!(
            "header words 4 and 5: the last frame {h_last} is before the first {h_first}"
        ));
    }
    let mut differs = |what: &str, header: String, param: String| {
        if header != param {
            warnings.push(format!(
                "the header's {what} is {header} but the parameters say {param}: the parameters are used (as ezc3d does)"
            ));
        }
    };
    let n_markers = p.count("POINT", "USED").unwrap_or(h_markers);
    differs("marker count", h_markers.to_string(), n_markers.to_string());
    let n_channels = p
        .count("ANALOG", "USED")
        .unwrap_or(h_analog.checked_div(h_per_channel).unwrap_or(0));
    if h_analog != n_channels * h_per_channel {
        return Err(format!(
            "the header's {h_analog} analog samples per frame are not ANALOG:USED {n_channels} times the {h_per_channel} samples per channel (header word 10)"
        ));
    }
    let scale = p
        .number("POINT", "SCALE")
        .filter(|v| v.is_finite() && *v != 0.0)
        .unwrap_or(h_scale);
    if !(scale.is_finite() && scale != 0.0) {
        return Err(format!(
            "POINT:SCALE and the header's scale ({h_scale:e}) are not a nonzero number"
        ));
    }
    if (scale < 0.0) != (h_scale < 0.0) && h_scale.is_finite() {
        differs(
            "data format",
            if h_scale < 0.0 { "float" } else { "integer" }.to_string(),
            if scale < 0.0 { "float" } else { "integer" }.to_string(),
        );
    }
    let first_frame = h_first.max(1);
    // A first frame of 0 (some writers count from 0) numbers the frames from 0.
    let h_frames = h_last - h_first + 1;
    let long = p.count("POINT", "LONG_FRAMES").filter(|&n| n > 0);
    let n_frames = long
        .or_else(|| p.count("POINT", "FRAMES").filter(|&n| n > 0))
        .unwrap_or(h_frames);
    differs("frame count", h_frames.to_string(), n_frames.to_string());
    let (point_rate, analog_rate) = rates(p, h_rate, h_per_channel, n_channels, warnings)?;
    let mut layout = Layout {
        float: scale < 0.0,
        point_scale: scale.abs(),
        n_markers,
        n_channels,
        per_channel: h_per_channel,
        first_frame,
        n_frames,
        point_rate,
        analog_rate,
        data_at: 512 * (s.data_block - 1),
        proc,
    };
    let frame_bytes = layout.frame_bytes() as u64;
    if frame_bytes == 0 && !p.has_group("ROTATION") {
        return Err(
            "the header gives 0 markers and 0 analog samples per frame: there is no data"
                .to_string(),
        );
    }
    let data_len = (bytes.len() - layout.data_at) as u64;
    if (n_frames as u64) * frame_bytes > data_len {
        // A data section that ends exactly after a whole frame, short of the count announced,
        // was written short (Optotrak.c3d of ezc3d's tests: 1149 frames announced, 29
        // written): its frames are read, as ezc3d reads them. One that ends inside a frame
        // is cut short: an error.
        let whole = data_len / frame_bytes;
        if whole == 0 || !data_len.is_multiple_of(frame_bytes) {
            return Err(format!(
                "frames {first_frame} to {} ({n_frames} frames of {frame_bytes} bytes), but the data section holds {data_len} bytes (truncated file?)",
                first_frame + n_frames - 1
            ));
        }
        warnings.push(format!(
            "{n_frames} frames are announced, but the data section ends after {whole} whole frames: those {whole} are read (as ezc3d does)"
        ));
        layout.n_frames = whole as usize;
    }
    Ok(layout)
}

/// The point rate (POINT:RATE, else the header's) and the analog rate (the point rate times
/// the samples per channel per frame, which times the samples; ANALOG:RATE where there are
/// no channels), with a warning where ANALOG:RATE or the header's rate disagree.
fn rates(
    p: &Parameters,
    h_rate: f64,
    h_per_channel: usize,
    n_channels: usize,
    warnings: &mut Vec<String>,
) -> Result<(f64, f64), String> {
    let point_rate = match p.number("POINT", "RATE") {
        Some(r) if r.is_finite() && r > 0.0 => r,
        _ => h_rate,
    };
    if !(point_rate.is_finite() && point_rate > 0.0) {
        return Err(format!(
            "the point frame rate {point_rate} (POINT:RATE, else header words 11-12) is not a positive number"
        ));
    }
    if h_rate.is_finite() && h_rate > 0.0 && ((h_rate - point_rate) / point_rate).abs() > 1e-6 {
        warnings.push(format!(
            "the header's frame rate is {h_rate} Hz but POINT:RATE says {point_rate} Hz: POINT:RATE is used (as ezc3d does)"
        ));
    }
    let implied = point_rate * h_per_channel as f64;
    let analog_rate = match p.number("ANALOG", "RATE") {
        Some(r) if r.is_finite() && r > 0.0 => r,
        _ => implied,
    };
    if n_channels > 0 && ((analog_rate - implied) / implied.max(1e-300)).abs() > 1e-6 {
        warnings.push(format!(
            "ANALOG:RATE {analog_rate} Hz is not the frame rate {point_rate} Hz times the {h_per_channel} analog samples per frame: the samples are timed at {implied} Hz"
        ));
    }
    Ok((
        point_rate,
        if n_channels > 0 { implied } else { analog_rate },
    ))
}

/// The points: `positions[f][m]` in m (file units × `metres`), `None` where the residual
/// word is negative (the C3D convention for a point not seen) or a coordinate is not finite.
pub(crate) fn read_points(bytes: &[u8], l: &Layout, metres: f64) -> Vec<Vec<Option<Vector3<f64>>>> {
    let fb = l.frame_bytes();
    let mut positions = Vec::with_capacity(l.n_frames);
    for f in 0..l.n_frames {
        let frame = &bytes[l.data_at + f * fb..l.data_at + (f + 1) * fb];
        let mut row = Vec::with_capacity(l.n_markers);
        for m in 0..l.n_markers {
            let (v, missing) = if l.float {
                let b = &frame[16 * m..16 * m + 16];
                let c = |k: usize| f64::from(l.proc.f32(&b[4 * k..4 * k + 4]));
                (
                    Vector3::new(c(0), c(1), c(2)),
                    l.proc.f32(&b[12..16]).is_sign_negative(),
                )
            } else {
                let b = &frame[8 * m..8 * m + 8];
                let c = |k: usize| f64::from(l.proc.i16(&b[2 * k..2 * k + 2])) * l.point_scale;
                (Vector3::new(c(0), c(1), c(2)), l.proc.i16(&b[6..8]) < 0)
            };
            let v = v * metres;
            row.push((!missing && v.iter().all(|x| x.is_finite())).then_some(v));
        }
        positions.push(row);
    }
    positions
}

/// The analog channels, in physical units: (raw − ANALOG:OFFSET) × ANALOG:SCALE ×
/// ANALOG:GEN_SCALE per channel (C3D User Guide, "ANALOG:SCALE"); raw an int16 (unsigned
/// with ANALOG:FORMAT `UNSIGNED`) or a float as the points are. A channel without a SCALE or
/// OFFSET entry takes 1 and 0, with a warning.
pub(crate) fn read_analogs(
    bytes: &[u8],
    l: &Layout,
    p: &Parameters,
    warnings: &mut Vec<String>,
) -> Analogs {
    let n = l.n_channels;
    let labels = p.strings_continued("ANALOG", "LABELS", n);
    let descriptions = p.strings_continued("ANALOG", "DESCRIPTIONS", n);
    let units = p.strings_continued("ANALOG", "UNITS", n);
    let scales = p.numbers_continued("ANALOG", "SCALE", n);
    let offsets = p.numbers_continued("ANALOG", "OFFSET", n);
    if n > 0 && (scales.len() < n || offsets.len() < n) {
        warnings.push(format!(
            "ANALOG:SCALE has {} and ANALOG:OFFSET {} entries for {n} channels: the missing ones are taken as 1 and 0",
            scales.len(),
            offsets.len()
        ));
    }
    let gen = p
        .number("ANALOG", "GEN_SCALE")
        .filter(|g| g.is_finite())
        .unwrap_or(1.0);
    let unsigned = p
        .strings("ANALOG", "FORMAT")
        .and_then(|f| f.first().cloned())
        .is_some_and(|f| f.eq_ignore_ascii_case("UNSIGNED"));
    let samples = l.n_frames * l.per_channel;
    let mut channels: Vec<AnalogChannel> = (0..n)
        .map(|c| AnalogChannel {
            label: labels
                .get(c)
                .filter(|s| !s.is_empty())
                .cloned()
                .unwrap_or_else(|| format!("A{:03}", c + 1)),
            description: descriptions.get(c).cloned().unwrap_or_default(),
            units: units.get(c).cloned().unwrap_or_default(),
            values: Vec::with_capacity(samples),
        })
        .collect();
    let fb = l.frame_bytes();
    let (pb, ab) = if l.float { (16, 4) } else { (8, 2) };
    let factor: Vec<(f64, f64)> = (0..n)
        .map(|c| {
            (
                offsets.get(c).copied().unwrap_or(0.0),
                scales.get(c).copied().unwrap_or(1.0) * gen,
            )
        })
        .collect();
    for f in (0..l.n_frames).take_while(|_| n > 0) {
        let at = l.data_at + f * fb + l.n_markers * pb;
        let frame = &bytes[at..at + n * l.per_channel * ab];
        for sample in frame.chunks_exact(n * ab).take(l.per_channel) {
            for (c, ch) in channels.iter_mut().enumerate() {
                let b = &sample[c * ab..c * ab + ab];
                let raw = if l.float {
                    f64::from(l.proc.f32(b))
                } else if unsigned {
                    f64::from(l.proc.u16(b))
                } else {
                    f64::from(l.proc.i16(b))
                };
                ch.values.push((raw - factor[c].0) * factor[c].1);
            }
        }
    }
    Analogs {
        rate_hz: l.analog_rate,
        samples_per_frame: l.per_channel,
        channels,
    }
}

/// POINT:UNITS (its first entry): metres per unit, and the unit as written; absent or
/// empty, millimetres with a warning (the usual C3D unit; ezc3d assumes m for its force
/// platforms then).
pub(crate) fn point_units(
    p: &Parameters,
    n_markers: usize,
    warnings: &mut Vec<String>,
) -> Result<(String, f64), String> {
    let units = p
        .strings("POINT", "UNITS")
        .and_then(|u| u.first().cloned())
        .unwrap_or_default();
    if units.is_empty() {
        if n_markers > 0 || p.count("FORCE_PLATFORM", "USED").unwrap_or(0) > 0 {
            warnings.push("POINT:UNITS is not given: lengths are taken as mm".to_string());
        }
        return Ok(("mm".to_string(), 1e-3));
    }
    match unit_scale(&units) {
        Some(s) => Ok((units, s)),
        None if n_markers == 0 => {
            warnings.push(format!(
                "POINT:UNITS `{units}` is not mm, cm, m or in: lengths are taken as mm"
            ));
            Ok(("mm".to_string(), 1e-3))
        }
        None => Err(format!("POINT:UNITS `{units}` is not mm, cm, m or in")),
    }
}
