//! C3D files, read by soma's own parser: the markers (POINT group and data), the analog
//! channels (ANALOG group and data, in physical units), the events (EVENT group), the force
//! platforms (FORCE_PLATFORM group) and the loads they measure.
//!
//! | file | what |
//! |---|---|
//! | `format.rs` | the header, the parameter section, the processor types (Intel, DEC, MIPS) |
//! | `data.rs` | the data section's layout, points and analog samples |
//! | `platforms.rs` | force platforms of types 1-4: force, centre of pressure, free moment |
//!
//! Nothing is sized from a count the file does not back: every frame the header and the
//! parameters announce must be in the data section before a table is allocated, and every
//! parameter read is bounds-checked (docs/motion-import.md, "C3D files"). Time: frame `f`
//! (0-based) is at `(first_frame − 1 + f) / rate`, so a file that starts at frame 705 keeps
//! its time origin; an analog sample `k` at `(first_frame − 1) / rate + k / analog rate`.

mod data;
mod format;
mod platforms;

use super::ImportError;
use crate::ground_reaction::{GroundReactions, Plate};
use crate::markers::LabAxes;
pub use crate::markers::Markers;
pub use format::Processor;
use format::{check_sections, Parameters};
use nalgebra::{Matrix3, Matrix6, Vector3};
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

/// One analog channel.
#[derive(Debug, Clone, PartialEq)]
pub struct AnalogChannel {
    /// ANALOG:LABELS (trimmed; `A001`, ... where empty).
    pub label: String,
    /// ANALOG:DESCRIPTIONS.
    pub description: String,
    /// ANALOG:UNITS, as written (`N`, `Nmm`, `V`, ...).
    pub units: String,
    /// The samples, in `units`: (raw − OFFSET) × SCALE × GEN_SCALE.
    pub values: Vec<f64>,
}

/// The analog channels of a C3D file, all on one time base.
#[derive(Debug, Clone, PartialEq)]
pub struct Analogs {
    /// Samples per second (the point rate × `samples_per_frame`).
    pub rate_hz: f64,
    /// Samples per channel per point frame.
    pub samples_per_frame: usize,
    /// The channels, in ANALOG:LABELS order.
    pub channels: Vec<AnalogChannel>,
}

impl Analogs {
    /// Samples per channel.
    pub fn len(&self) -> usize {
        self.channels.first().map_or(0, |c| c.values.len())
    }

    /// Whether there are no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// One event of the EVENT group.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dEvent {
    /// EVENT:LABELS (`Foot Strike`, `LHS`, ...).
    pub label: String,
    /// EVENT:CONTEXTS (`Left`, `Right`, `General`, or empty).
    pub context: String,
    /// EVENT:DESCRIPTIONS.
    pub description: String,
    /// EVENT:TIMES, s (60 × minutes + seconds), on the file's time origin.
    pub time_s: f64,
}

/// A force platform of the FORCE_PLATFORM group (platforms.rs has the conventions).
#[derive(Debug, Clone, PartialEq)]
pub struct ForcePlatform {
    /// Its number, 1-based, in FORCE_PLATFORM order (a platform that cannot be read keeps
    /// its number free).
    pub number: usize,
    /// FORCE_PLATFORM:TYPE: 1, 2, 3 or 4.
    pub plate_type: u8,
    /// The 0-based analog channels it uses (FORCE_PLATFORM:CHANNEL), 6 or 8.
    pub channels: Vec<usize>,
    /// FORCE_PLATFORM:CORNERS, m, lab axes.
    pub corners: [Vector3<f64>; 4],
    /// FORCE_PLATFORM:ORIGIN, m, in the plate's frame, from its centre to the sensor's
    /// origin (its z made negative; type 1: x and y 0).
    pub origin: Vector3<f64>,
    /// The plate's axes (columns) in lab axes, from the corners.
    pub rotation: Matrix3<f64>,
    /// Type 4: FORCE_PLATFORM:CAL_MATRIX (raw channels to Fx Fy Fz Mx My Mz).
    pub cal_matrix: Option<Matrix6<f64>>,
    /// Type 3: FORCE_PLATFORM:FPCOPPOLY's 12 coefficients, where given.
    pub cop_poly: Option<Vec<f64>>,
}

/// The loads a force platform measures, per analog sample, in the file's (lab) axes, as
/// ezc3d computes them (its `force`, `moment`, `center_of_pressure`, `Tz`).
///
/// Sign: F is the channels' force turned into lab axes by the plate's frame. The channels
/// measure the load between plate and subject with the plate's z axis down into the floor
/// (AMTI, Kistler); in every file of ezc3d's test set where the vertical is known (BTS,
/// FP_Type3, Qualisys), F points up under a standing subject, with a vertical of about the
/// body weight: F is the ground reaction on the subject, the force on the plate is −F.
#[derive(Debug, Clone, PartialEq)]
pub struct PlatformLoads {
    /// F: the ground reaction force on the subject, N (the force on the plate is −F).
    pub force: Vec<Vector3<f64>>,
    /// The moment of that load about the plate's centre, N m.
    pub moment: Vec<Vector3<f64>>,
    /// The centre of pressure on the plate's surface, m, from the lab's origin.
    pub cop: Vec<Vector3<f64>>,
    /// T: the free moment of that load about the centre of pressure, N m (along the plate's
    /// normal; where FPCOPPOLY corrects a Kistler plate's centre of pressure, not exactly).
    pub free_moment: Vec<Vector3<f64>>,
}

/// A C3D file, read.
#[derive(Debug, Clone, PartialEq)]
pub struct C3dFile {
    /// The file (as given).
    pub file: String,
    /// The processor type (byte order and float format).
    pub processor: Processor,
    /// Integer data (POINT:SCALE > 0) rather than floats.
    pub integer_data: bool,
    /// The markers, m, lab axes; their time origin `(first_frame − 1) / rate`.
    pub markers: Markers,
    /// POINT:UNITS as written (`mm` where absent).
    pub point_units: String,
    /// Metres per POINT:UNITS unit.
    pub metres_per_unit: f64,
    /// The analog channels.
    pub analogs: Analogs,
    /// The events, in file order.
    pub events: Vec<C3dEvent>,
    /// The force platforms that can be read (a platform that cannot is left out, with a
    /// warning; none where `platform_fault` says why the group cannot be read).
    pub platforms: Vec<ForcePlatform>,
    /// Why the FORCE_PLATFORM group cannot be read, where it cannot.
    pub platform_fault: Option<String>,
    /// What the reader noticed and worked around (header and parameters that disagree, ...).
    pub warnings: Vec<String>,
}

impl C3dFile {
    /// The time of analog sample `k`, s, on the file's time origin.
    pub fn analog_time(&self, k: usize) -> f64 {
        self.markers.start_time_s + k as f64 / self.analogs.rate_hz
    }

    /// The loads of platform `i` (0-based), per analog sample, lab axes.
    pub fn platform_loads(&self, i: usize) -> Option<PlatformLoads> {
        let p = self.platforms.get(i)?;
        Some(p.loads(&self.analogs, self.metres_per_unit))
    }
}

/// POINT:FRAMES / LONG_FRAMES are frame counts, and TRIAL's end field is not before its
/// start.
fn check_counts(p: &Parameters) -> Result<(), String> {
    for name in ["FRAMES", "LONG_FRAMES"] {
        if let Some(q) = p.find("POINT", name) {
            if q.kind == 4 && q.data.len() >= 4 {
                let v = p.proc.f32(q.data);
                if !(v.is_finite() && (0.0..=u32::MAX as f32).contains(&v)) {
                    return Err(format!("POINT:{name} {v:e} is not a frame count"));
                }
            }
        }
    }
    let field = |n: &str| {
        p.find("TRIAL", n)
            .filter(|q| q.kind == 2 && q.data.len() >= 4)
            .map(|q| {
                let (lo, hi) = (p.proc.u16(&q.data[..2]), p.proc.u16(&q.data[2..4]));
                u64::from(lo) + 65536 * u64::from(hi)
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

/// The EVENT group's events (EVENT:USED of them, as far as LABELS and TIMES go).
fn read_events(p: &Parameters, warnings: &mut Vec<String>) -> Vec<C3dEvent> {
    let used = p.count("EVENT", "USED").unwrap_or(0);
    if used == 0 {
        return Vec::new();
    }
    let times = p.numbers("EVENT", "TIMES").unwrap_or_default();
    let labels = p.strings_continued("EVENT", "LABELS", used);
    let contexts = p.strings_continued("EVENT", "CONTEXTS", used);
    let descriptions = p.strings_continued("EVENT", "DESCRIPTIONS", used);
    let n = used.min(times.len() / 2);
    if n < used {
        warnings.push(format!(
            "EVENT:USED is {used}, but EVENT:TIMES holds {} times: {n} events are read",
            times.len() / 2
        ));
    }
    (0..n)
        .map(|e| C3dEvent {
            label: labels.get(e).cloned().unwrap_or_default(),
            context: contexts.get(e).cloned().unwrap_or_default(),
            description: descriptions.get(e).cloned().unwrap_or_default(),
            time_s: 60.0 * times[2 * e] + times[2 * e + 1],
        })
        .collect()
}

/// Read a C3D file from its bytes (`file` names it in messages): markers, analog channels,
/// events and force platforms.
///
/// The header is checked first (the parameter section at block 2 or later, the data section
/// after it and in the file), then the parameter section is walked with every read
/// bounds-checked, then the layout is fixed (the parameters' counts over the header's, as
/// ezc3d does) and every frame it announces must be in the data section before anything is
/// allocated from it.
pub fn parse_c3d_file(bytes: &[u8], file: &str) -> Result<C3dFile, ImportError> {
    let err = |m: String| ImportError::file(file, m);
    let sections = check_sections(bytes).map_err(err)?;
    let params = Parameters::read(bytes, &sections).map_err(err)?;
    check_counts(&params).map_err(err)?;
    let mut warnings = Vec::new();
    if sections.short_by > 0 {
        warnings.push(format!(
            "the parameter section's block count reaches {} blocks past the data section's start (block {}): the parameters are read up to it",
            sections.short_by, sections.data_block
        ));
    }
    let layout = data::layout(bytes, &sections, &params, &mut warnings).map_err(err)?;
    let (point_units, metres) =
        data::point_units(&params, layout.n_markers, &mut warnings).map_err(err)?;
    let positions = data::read_points(bytes, &layout, metres);
    let mut labels = params.strings_continued("POINT", "LABELS", layout.n_markers);
    labels.resize(layout.n_markers, String::new());
    for (i, l) in labels.iter_mut().enumerate() {
        if l.is_empty() {
            *l = format!("M{:03}", i + 1);
        }
    }
    let analogs = data::read_analogs(bytes, &layout, &params, &mut warnings);
    let events = read_events(&params, &mut warnings);
    let (mut platforms, mut platform_fault) = (Vec::new(), None);
    match platforms::read_platforms(&params, layout.n_channels, metres) {
        Ok(all) => {
            for p in all {
                match p {
                    Ok(p) => platforms.push(p),
                    Err(e) => warnings.push(format!("{e}: the platform is not read")),
                }
            }
        }
        Err(e) => {
            warnings.push(format!("the force platforms are not read: {e}"));
            platform_fault = Some(e);
        }
    }
    if params.has_group("ROTATION") {
        warnings.push("the ROTATION data (segment orientations) is not read".to_string());
    }
    let markers = Markers {
        file: file.to_string(),
        labels,
        rate_hz: layout.point_rate,
        units: point_units.clone(),
        first_frame: layout.first_frame,
        start_time_s: (layout.first_frame - 1) as f64 / layout.point_rate,
        positions,
    };
    Ok(C3dFile {
        file: file.to_string(),
        processor: sections.proc,
        integer_data: !layout.float,
        markers,
        point_units,
        metres_per_unit: metres,
        analogs,
        events,
        platforms,
        platform_fault,
        warnings,
    })
}

/// Read a C3D file: markers, analog channels, events and force platforms.
pub fn load_c3d_file(path: &Path) -> Result<C3dFile, ImportError> {
    parse_c3d_file(&super::read_bytes(path)?, &path.display().to_string())
}

/// Read the markers of a C3D file from its bytes (`file` names it in messages): what
/// [`parse_c3d_file`] reads, its markers.
pub fn parse_c3d(bytes: &[u8], file: &str) -> Result<Markers, ImportError> {
    Ok(parse_c3d_file(bytes, file)?.markers)
}

/// Read the markers of a C3D file.
pub fn load_c3d(path: &Path) -> Result<Markers, ImportError> {
    parse_c3d(&super::read_bytes(path)?, &path.display().to_string())
}

/// The measured ground reactions of a C3D file's force platforms, in soma's R: for each
/// platform that can be read (named by its number, `"1"`, `"2"`, ... in FORCE_PLATFORM
/// order) and analog sample, the force the plate applies to the subject ([`PlatformLoads`]'s
/// F, ezc3d's `force`: the reaction; the subject's push on the plate is −F, by Newton's third
/// law), the centre of pressure, and the free moment the subject receives (T), each turned
/// from the file's axes into R by `axes` ([`LabAxes::to_soma`]); on the analog time base, on
/// the file's time origin.
///
/// An error where the file has no force platforms, or its FORCE_PLATFORM group cannot be
/// read (the message says why).
pub fn ground_reactions(c3d: &C3dFile, axes: &LabAxes) -> Result<GroundReactions, ImportError> {
    if let Some(why) = &c3d.platform_fault {
        return Err(ImportError::file(
            &c3d.file,
            format!("the force platforms cannot be read: {why}"),
        ));
    }
    if c3d.platforms.is_empty() {
        return Err(ImportError::file(
            &c3d.file,
            if c3d.platforms.is_empty()
                && c3d.warnings.iter().any(|w| w.starts_with("force platform"))
            {
                "none of the file's force platforms can be read (see the warnings)"
            } else {
                "the file has no force platforms (FORCE_PLATFORM:USED is 0 or absent)"
            },
        ));
    }
    let a = axes.to_soma();
    let plates = (0..c3d.platforms.len())
        .filter_map(|i| Some((c3d.platforms[i].number, c3d.platform_loads(i)?)))
        .map(|(number, l)| Plate {
            name: number.to_string(),
            force: l.force.iter().map(|f| a * f).collect(),
            cop: l.cop.iter().map(|p| a * p).collect(),
            free_moment: l.free_moment.iter().map(|t| a * t).collect(),
        })
        .collect();
    Ok(GroundReactions {
        source: c3d.file.clone(),
        time_s: (0..c3d.analogs.len()).map(|k| c3d.analog_time(k)).collect(),
        plates,
    })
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

#[cfg(test)]
mod tests;
