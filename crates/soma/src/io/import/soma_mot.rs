//! soma's own `.mot` (OpenSim Storage) of a motion, as `soma import -o F.mot` and `soma
//! simulate`'s `trajectory.mot` write it, and its angle sequences (docs/motion-import.md).
//!
//! Columns: `time`, `root_tx root_ty root_tz` (the position of O1 in OpenSim's axes, m: soma's
//! (x, y, z) is (tx, −tz, ty)), then for each body `<joint>_alpha _beta _gamma`, the angles
//! (deg) of S_JK about the lower body's X, Y and Z axes, body-fixed, taken in the joint's
//! **sequence**: `XYZ` (Huston's Bryant angles, S_JK = Rx(α) Ry(β) Rz(γ)) for most joints, `YXZ`
//! (flexion first: S_JK = Ry(β) Rx(α) Rz(γ)) for the hips, knees and elbows, whose flexion about
//! y passes 90° (a knee flexed 112°), where the Bryant angles are singular and would fold it back
//! to 68° with α and γ jumping by 180°. The sequences are those of the simulation's range-of-
//! motion limits (`data/scenarios/fall.toml`). The shoulders stay `XYZ`: a BVH rest pose holds
//! the arms abducted 90° about x, the singularity of `YXZ`, and a lab's arm flexion rarely
//! reaches 90°. Each angle is unwrapped in time (no jump of 360°).
//!
//! The header records the sequences in a line [`SEQUENCE_KEY`]`=pelvis:xyz ... right_knee:yxz
//! ...`; a file without it (soma before this line existed) is read as `XYZ` at every joint,
//! as it was written.

use super::ImportError;
use crate::model::{coordinate_names, mot_names, to_opensim, Model};
use crate::motion::Motion;
use crate::rotation::{angles_from_matrix_lenient, Convention, Sequence};
use crate::signal::unwrap_angles;
use nalgebra::{Matrix3, Vector3};
use std::fmt::Write as _;

/// The header key of the per-joint angle sequences in soma's `.mot`.
pub const SEQUENCE_KEY: &str = "soma_angle_sequences";

/// The clinical sequence of a joint by its name: `YXZ` (flexion about y first) for a hip,
/// knee or elbow (a name ending in `hip`, `knee` or `elbow`), `XYZ` elsewhere.
pub fn clinical_sequence(joint: &str) -> Sequence {
    let j = joint.to_ascii_lowercase();
    if ["hip", "knee", "elbow"].iter().any(|s| j.ends_with(s)) {
        Sequence::YXZ
    } else {
        Sequence::XYZ
    }
}

/// The clinical sequence of each body of `model` ([`clinical_sequence`]), by body index.
pub fn clinical_sequences(model: &Model) -> Vec<Sequence> {
    model
        .bodies()
        .iter()
        .map(|b| clinical_sequence(&b.joint))
        .collect()
}

/// The value of the [`SEQUENCE_KEY`] header line: `joint:seq` per body, space-separated.
pub fn sequences_value(model: &Model, sequences: &[Sequence]) -> String {
    let parts: Vec<String> = model
        .bodies()
        .iter()
        .zip(sequences)
        .map(|(b, s)| format!("{}:{}", b.joint, s.to_string().to_ascii_lowercase()))
        .collect();
    parts.join(" ")
}

/// The sequences a [`SEQUENCE_KEY`] value gives (joints not named: `XYZ`), by body index;
/// `file` names it in messages. Unknown joints and sequences that are not Tait-Bryan are
/// errors.
pub fn parse_sequences(
    model: &Model,
    value: &str,
    file: &str,
) -> Result<Vec<Sequence>, ImportError> {
    let mut out = vec![Sequence::XYZ; model.len()];
    for part in value.split_whitespace() {
        let bad = |m: String| ImportError::file(file, format!("header {SEQUENCE_KEY}: {m}"));
        let (joint, seq) = part
            .split_once(':')
            .ok_or_else(|| bad(format!("`{part}` is not JOINT:SEQUENCE")))?;
        let body = model.find_joint(joint).ok_or_else(|| {
            bad(format!(
                "`{joint}` is not a joint of model {}",
                model.name()
            ))
        })?;
        let s: Sequence = seq
            .parse()
            .ok()
            .filter(|s: &Sequence| s.is_tait_bryan())
            .ok_or_else(|| {
                bad(format!(
                    "`{seq}` is not a Tait-Bryan sequence (xyz, yxz, ...)"
                ))
            })?;
        out[body.number - 1] = s;
    }
    Ok(out)
}

/// The angles (rad) of `s` in `sequence` (body-fixed), put in the slots of the axes they turn
/// about: `[about X, about Y, about Z]` (α, β, γ). At the sequence's singularity the first
/// angle is 0 (the lenient decomposition). `None` if `s` is not a rotation.
pub fn angles_about_axes(sequence: Sequence, s: &Matrix3<f64>) -> Option<[f64; 3]> {
    let (theta, _) = angles_from_matrix_lenient(sequence, Convention::BodyFixed, s).ok()?;
    let mut xyz = [0.0; 3];
    for (a, t) in sequence.axes().iter().zip(theta) {
        xyz[a.index()] = t;
    }
    Some(xyz)
}

/// The rotation of the angles `xyz` (rad, about X, Y, Z) taken in `sequence`, body-fixed.
pub fn matrix_about_axes(sequence: Sequence, xyz: [f64; 3]) -> Matrix3<f64> {
    let mut m = Matrix3::identity();
    for a in sequence.axes() {
        m *= a.rotation_matrix(xyz[a.index()]);
    }
    m
}

/// The coordinates of each sample of `motion` in the sequences `sequences` (by body index):
/// per sample, the root position p_OO1 in R (m), then per body the angles about X, Y, Z (rad,
/// [`angles_about_axes`]), each angle unwrapped over the samples.
pub fn motion_angles(
    model: &Model,
    motion: &Motion,
    sequences: &[Sequence],
) -> Result<Vec<Vec<f64>>, ImportError> {
    let mut rows = Vec::with_capacity(motion.frames.len());
    for (t, c) in motion.time_s.iter().zip(&motion.frames) {
        c.validate(model)
            .map_err(|e| ImportError::file(&motion.source, format!("at t = {t} s: {e}")))?;
        let mut q = Vec::with_capacity(3 + 3 * model.len());
        q.extend(c.p_OO1_0.iter());
        for (s, seq) in c.S_JK.iter().zip(sequences) {
            let a = angles_about_axes(*seq, s).ok_or_else(|| {
                ImportError::file(&motion.source, format!("at t = {t} s: not a rotation"))
            })?;
            q.extend(a);
        }
        rows.push(q);
    }
    let mut column = Vec::with_capacity(rows.len());
    for j in 3..3 + 3 * model.len() {
        column.clear();
        column.extend(rows.iter().map(|r| r[j]));
        unwrap_angles(&mut column);
        for (r, v) in rows.iter_mut().zip(&column) {
            r[j] = *v;
        }
    }
    Ok(rows)
}

/// soma's `.mot` of `motion` (its angles in the [`clinical_sequences`], unwrapped; the
/// sequences in the header), readable by `soma import` and OpenSim. 10 significant digits.
pub fn soma_mot(model: &Model, motion: &Motion) -> Result<String, ImportError> {
    let sequences = clinical_sequences(model);
    let rows = motion_angles(model, motion, &sequences)?;
    let mut s = format!(
        "{}\nversion=1\nnRows={}\nnColumns={}\ninDegrees=yes\n{SEQUENCE_KEY}={}\nConverted by soma from {}; columns as soma simulate's trajectory.mot: <joint>_alpha _beta _gamma are the angles about X, Y, Z taken in the joint's sequence ({SEQUENCE_KEY}; docs/motion-import.md).\nendheader\ntime",
        motion.source.split_whitespace().next().unwrap_or("motion"),
        rows.len(),
        3 * model.len() + 4,
        sequences_value(model, &sequences),
        motion.source
    );
    for c in mot_names(&coordinate_names(model)) {
        let _ = write!(s, "\t{c}");
    }
    s.push('\n');
    for (t, q) in motion.time_s.iter().zip(&rows) {
        let r = to_opensim(Vector3::new(q[0], q[1], q[2]));
        let _ = write!(s, "{t:.9}\t{:.9e}\t{:.9e}\t{:.9e}", r.x, r.y, r.z);
        for v in &q[3..] {
            let _ = write!(s, "\t{:.9e}", v.to_degrees());
        }
        s.push('\n');
    }
    Ok(s)
}
