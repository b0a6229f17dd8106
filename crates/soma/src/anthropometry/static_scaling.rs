//! Scaling a model to a subject from a static trial, as OpenSim's scale tool does (Delp et
//! al. 2007; OpenSim's "Scaling" documentation): for each measurement, the distance between
//! marker pairs in the static trial (marker positions averaged over the trial's frames) divided
//! by the same distance between the marker set's markers on the unscaled model in its reference
//! posture, averaged over the measurement's pairs, is the scale factor s of the segments it
//! names.
//!
//! A segment k scaled by s_k has every length fixed in it multiplied by s_k: its mass-centre
//! offset rk, its landmarks, and the joint positions ξ of the bodies it carries. Masses are the
//! source model's percentages of the subject's total mass M (OpenSim's "preserve mass
//! distribution"): m_k = M m_k,ref / M_ref; inertias follow mass × length²:
//! I_k = I_k,ref (m_k / m_k,ref) s_k². Segments no measurement names take the torso's factor
//! when there is one, else the mean of the factors measured (reported).
//!
//! The measurements are those of OpenSim's Gait2392 example (subject01_Setup_Scale.xml, read by
//! hand): torso V.Sacral–Top.Head (soma's lumbar, chest, neck, head and arms), pelvis
//! R.ASIS–L.ASIS, thigh R.ASIS–R.Knee.Lat and L.ASIS–L.Knee.Lat, shank Knee.Lat–Ankle.Lat, foot
//! Heel–Toe.Tip; with Plug-in Gait's names where a set has those instead (SACR–C7 for the
//! torso, RASI–LASI, RASI–RKNE, RKNE–RANK, RHEE–RTOE).

#![allow(non_snake_case)]

use super::scaling::{reference_stature, ScaleError, MASS_LIMITS};
use crate::ik::MarkerSet;
use crate::inertia::Inertia;
use crate::markers::Markers;
use crate::model::{Landmark, Model, ModelInfo, Provenance};
use nalgebra::Vector3;
use thiserror::Error;

/// One measurement: its name, alternative lists of marker pairs (the first whose markers the
/// set and the trial both have is used), and the joints of the bodies it scales.
struct MeasurementSpec {
    name: &'static str,
    pairs: &'static [&'static [[&'static str; 2]]],
    joints: &'static [&'static str],
}

/// The measurements (see the module documentation).
const MEASUREMENTS: &[MeasurementSpec] = &[
    MeasurementSpec {
        name: "torso",
        pairs: &[&[["V.Sacral", "Top.Head"]], &[["SACR", "C7"]]],
        joints: &[
            "lumbar",
            "thoracic",
            "lower_neck",
            "upper_neck",
            "left_shoulder",
            "left_elbow",
            "left_wrist",
            "right_shoulder",
            "right_elbow",
            "right_wrist",
        ],
    },
    MeasurementSpec {
        name: "pelvis",
        pairs: &[&[["R.ASIS", "L.ASIS"]], &[["RASI", "LASI"]]],
        joints: &["pelvis"],
    },
    MeasurementSpec {
        name: "thigh",
        pairs: &[
            &[["R.ASIS", "R.Knee.Lat"], ["L.ASIS", "L.Knee.Lat"]],
            &[["RASI", "RKNE"], ["LASI", "LKNE"]],
        ],
        joints: &["right_hip", "left_hip"],
    },
    MeasurementSpec {
        name: "shank",
        pairs: &[
            &[["R.Knee.Lat", "R.Ankle.Lat"], ["L.Knee.Lat", "L.Ankle.Lat"]],
            &[["RKNE", "RANK"], ["LKNE", "LANK"]],
        ],
        joints: &["right_knee", "left_knee"],
    },
    MeasurementSpec {
        name: "foot",
        pairs: &[
            &[["R.Heel", "R.Toe.Tip"], ["L.Heel", "L.Toe.Tip"]],
            &[["RHEE", "RTOE"], ["LHEE", "LTOE"]],
        ],
        joints: &["right_ankle", "left_ankle"],
    },
];

/// One measurement's result.
#[derive(Debug, Clone, PartialEq)]
pub struct SegmentFactor {
    /// The measurement (`torso`, `pelvis`, `thigh`, `shank`, `foot`).
    pub measurement: String,
    /// The marker pairs used.
    pub pairs: Vec<(String, String)>,
    /// The mean distance in the static trial, m.
    pub subject_m: f64,
    /// The mean distance on the unscaled model, m.
    pub model_m: f64,
    /// The factor s = the mean over the pairs of subject / model distance.
    pub factor: f64,
    /// The bodies scaled by it.
    pub bodies: Vec<usize>,
}

/// A model scaled from a static trial.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticScaling {
    /// The scaled model.
    pub model: Model,
    /// The measurements made.
    pub factors: Vec<SegmentFactor>,
    /// The factor of each body k at index k-1.
    pub body_factors: Vec<f64>,
    /// The scaled model's stature (head top above the sole, reference posture), m.
    pub stature_m: f64,
    /// The frames averaged.
    pub frames: usize,
    /// What a user should know (a measurement not made, bodies given another's factor).
    pub warnings: Vec<String>,
}

/// Why a static trial cannot scale a model.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum StaticScaleError {
    /// A mass out of range.
    #[error("--mass {mass} kg is not a possible body mass ({} to {} kg)", MASS_LIMITS.0, MASS_LIMITS.1)]
    Mass {
        /// The mass given, kg.
        mass: f64,
    },
    /// No frame in the window.
    #[error("{file}: no frame between {start} s and {end} s")]
    NoFrames {
        /// The trial.
        file: String,
        /// Start, s.
        start: f64,
        /// End, s.
        end: f64,
    },
    /// No measurement could be made.
    #[error("{file}: no measurement can be made with marker set '{set}': it needs marker pairs such as R.ASIS–L.ASIS or RASI–LASI seen in the trial")]
    NoMeasurement {
        /// The trial.
        file: String,
        /// The set.
        set: String,
    },
    /// The scaled model breaks a rule.
    #[error(transparent)]
    Scale(ScaleError),
}

/// Each marker's mean position over the frames `range` of the trial (the frames it is seen
/// in), m, file axes; `None` if never seen.
fn mean_positions(markers: &Markers, range: std::ops::Range<usize>) -> Vec<Option<Vector3<f64>>> {
    (0..markers.labels.len())
        .map(|m| {
            let (mut s, mut n) = (Vector3::zeros(), 0usize);
            for row in &markers.positions[range.clone()] {
                if let Some(p) = row.get(m).copied().flatten() {
                    s += p;
                    n += 1;
                }
            }
            (n > 0).then(|| s / n as f64)
        })
        .collect()
}

/// One measurement made with the first pair list the set and trial both have.
fn measure(
    spec: &MeasurementSpec,
    model: &Model,
    set: &MarkerSet,
    markers: &Markers,
    means: &[Option<Vector3<f64>>],
    on_model: &[Vector3<f64>],
) -> Option<SegmentFactor> {
    let point = |name: &str| -> Option<(Vector3<f64>, Vector3<f64>)> {
        let i = set
            .markers
            .iter()
            .position(|m| m.names().any(|n| n.eq_ignore_ascii_case(name)))?;
        let def = &set.markers[i];
        let col = def.names().find_map(|n| markers.index_of(n))?;
        Some((means[col]?, on_model[i]))
    };
    for list in spec.pairs {
        let got: Option<Vec<_>> = list
            .iter()
            .map(|[a, b]| Some((point(a)?, point(b)?)))
            .collect();
        let Some(got) = got else { continue };
        let (mut subject, mut on, mut factor) = (0.0, 0.0, 0.0);
        for ((sa, ma), (sb, mb)) in &got {
            let (d_s, d_m) = ((sa - sb).norm(), (ma - mb).norm());
            subject += d_s;
            on += d_m;
            factor += d_s / d_m;
        }
        let n = got.len() as f64;
        return Some(SegmentFactor {
            measurement: spec.name.to_string(),
            pairs: list
                .iter()
                .map(|[a, b]| (a.to_string(), b.to_string()))
                .collect(),
            subject_m: subject / n,
            model_m: on / n,
            factor: factor / n,
            bodies: spec
                .joints
                .iter()
                .filter_map(|j| model.find_joint(j).map(|b| b.number))
                .collect(),
        });
    }
    None
}

/// Scale `model` (its marker set `set`, read for it) to the subject of the static trial
/// `markers` (frames from `window.0` to `window.1` s, all by default) of total mass `mass_kg`;
/// the scaled model is named `name`.
pub fn scale_from_static(
    model: &Model,
    set: &MarkerSet,
    markers: &Markers,
    mass_kg: f64,
    window: (Option<f64>, Option<f64>),
    name: &str,
) -> Result<StaticScaling, StaticScaleError> {
    if !(mass_kg.is_finite() && (MASS_LIMITS.0..=MASS_LIMITS.1).contains(&mass_kg)) {
        return Err(StaticScaleError::Mass { mass: mass_kg });
    }
    let (start, end) = (
        window.0.unwrap_or(f64::NEG_INFINITY),
        window.1.unwrap_or(f64::INFINITY),
    );
    let n = markers.positions.len();
    let first = (0..n).find(|&f| markers.time(f) >= start - 1e-9);
    let last = (0..n).rev().find(|&f| markers.time(f) <= end + 1e-9);
    let range = match (first, last) {
        (Some(a), Some(b)) if a <= b => a..b + 1,
        _ => {
            return Err(StaticScaleError::NoFrames {
                file: markers.file.clone(),
                start,
                end,
            })
        }
    };
    let frames = range.len();
    let means = mean_positions(markers, range);
    let on_model = set.reference_positions(model);
    let mut warnings = vec![];
    let mut factors = vec![];
    for spec in MEASUREMENTS {
        match measure(spec, model, set, markers, &means, &on_model) {
            Some(f) => factors.push(f),
            None => warnings.push(format!(
                "measurement '{}' not made: the set or the trial lacks its markers ({})",
                spec.name,
                spec.pairs
                    .iter()
                    .map(|l| l
                        .iter()
                        .map(|[a, b]| format!("{a}–{b}"))
                        .collect::<Vec<_>>()
                        .join(" and "))
                    .collect::<Vec<_>>()
                    .join(", or ")
            )),
        }
    }
    if factors.is_empty() {
        return Err(StaticScaleError::NoMeasurement {
            file: markers.file.clone(),
            set: set.name.clone(),
        });
    }
    let mut body_factors = vec![f64::NAN; model.len()];
    for f in &factors {
        for &k in &f.bodies {
            body_factors[k - 1] = f.factor;
        }
    }
    let fallback = factors
        .iter()
        .find(|f| f.measurement == "torso")
        .map(|f| f.factor)
        .unwrap_or_else(|| factors.iter().map(|f| f.factor).sum::<f64>() / factors.len() as f64);
    let unscaled: Vec<String> = body_factors
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_nan())
        .map(|(i, _)| {
            model
                .body(i + 1)
                .map(|b| b.name.clone())
                .unwrap_or_default()
        })
        .collect();
    if !unscaled.is_empty() {
        warnings.push(format!(
            "no measurement for {}: scaled by {fallback:.4} (the torso's factor, else the mean)",
            unscaled.join(", ")
        ));
    }
    for s in body_factors.iter_mut().filter(|s| s.is_nan()) {
        *s = fallback;
    }
    let scaled = build_scaled(model, &body_factors, mass_kg, name, &factors, &markers.file)?;
    let stature_m = reference_stature(&scaled).map_err(StaticScaleError::Scale)?;
    Ok(StaticScaling {
        model: scaled,
        factors,
        body_factors,
        stature_m,
        frames,
        warnings,
    })
}

/// The model with each body's lengths scaled by its factor, masses distributed as the source's
/// over `mass_kg`, inertias by mass ratio × factor².
fn build_scaled(
    model: &Model,
    s: &[f64],
    mass_kg: f64,
    name: &str,
    factors: &[SegmentFactor],
    file: &str,
) -> Result<Model, StaticScaleError> {
    let mu = mass_kg / model.total_mass();
    let bodies = model
        .bodies()
        .iter()
        .map(|b| {
            let mut c = b.clone();
            let sk = s[b.number - 1];
            // ξk is fixed in the lower body Bj: scaled with Bj (body 1's with itself).
            let sj = if b.lower == 0 { sk } else { s[b.lower - 1] };
            c.p_OjOk_J *= sj;
            c.p_OkGk_K *= sk;
            c.mass *= mu;
            c.I_Gk_K = Inertia::from_matrix(b.I_Gk_K.matrix * (mu * sk * sk));
            c.source = Some(format!(
                "{}, body {}, scaled from a static trial by {sk:.5}",
                model.name(),
                b.number
            ));
            c.printed.clear();
            c
        })
        .collect();
    let how = factors
        .iter()
        .map(|f| format!("{} {:.4}", f.measurement, f.factor))
        .collect::<Vec<_>>()
        .join(", ");
    let p = model.provenance();
    let info = ModelInfo {
        name: name.to_string(),
        description: format!(
            "{} scaled from the static trial {file} (segment factors: {how}), mass {mass_kg:.3} kg",
            model.name()
        ),
        provenance: Provenance {
            source: p.source.clone(),
            tables: p.tables.clone(),
            pages: p.pages.clone(),
            notes: Some(format!(
                "scaled as OpenSim's scale tool does: segment factors from marker distances in {file} over those of the marker set on {} ({how}); masses the source's percentages of {mass_kg:.3} kg; inertias by mass ratio x factor^2. Source notes: {}",
                model.name(),
                p.notes.as_deref().unwrap_or("none")
            )),
        },
        errata: vec![],
        tolerance: model.tolerance().map(|t| crate::inertia::Tolerance {
            rounding: t.rounding * mu * s.iter().fold(0.0_f64, |m, v| m.max(*v)).powi(2),
        }),
        landmarks: model
            .landmarks()
            .iter()
            .map(|l| Landmark {
                p_OkP_K: l.p_OkP_K * s[l.body - 1],
                ..l.clone()
            })
            .collect(),
        root: model.root(),
    };
    Model::new(info, bodies).map_err(|e| StaticScaleError::Scale(ScaleError::Build(e)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::marker_set::load_marker_set;
    use crate::io::model_file::load_builtin;

    /// A static trial made from the model's own markers, moved and with lengths scaled: the
    /// factors come back.
    #[test]
    fn factors_of_a_synthetic_trial_are_recovered() {
        let m = load_builtin("huston-male-50").unwrap();
        let set = load_marker_set(&m, "gait2392").unwrap();
        let p = set.reference_positions(&m);
        let markers = Markers {
            file: "static.trc".into(),
            labels: set.markers.iter().map(|x| x.name.clone()).collect(),
            rate_hz: 60.0,
            units: "m".into(),
            first_frame: 1,
            start_time_s: 0.0,
            positions: vec![
                p.iter()
                    .map(|x| Some(x * 1.1 + Vector3::new(0.3, 0.0, 1.0)))
                    .collect();
                3
            ],
        };
        let s = scale_from_static(&m, &set, &markers, 70.0, (None, None), "subject").unwrap();
        for f in &s.factors {
            assert!((f.factor - 1.1).abs() < 1e-12, "{f:?}");
        }
        assert!((s.model.total_mass() - 70.0).abs() < 1e-9);
        let h = reference_stature(&m).unwrap();
        assert!(
            (s.stature_m - 1.1 * h).abs() < 1e-9,
            "{} vs {}",
            s.stature_m,
            1.1 * h
        );
        assert!(s.warnings.is_empty(), "{:?}", s.warnings);
        // A leg body: inertia by (70 / 80.42) x 1.1².
        let (a, b) = (m.body(13).unwrap(), s.model.body(13).unwrap());
        let k = 70.0 / m.total_mass() * 1.21;
        assert!((b.I_Gk_K.matrix - a.I_Gk_K.matrix * k).norm() < 1e-12);
        assert!(matches!(
            scale_from_static(&m, &set, &markers, f64::NAN, (None, None), "x"),
            Err(StaticScaleError::Mass { .. })
        ));
    }
}
