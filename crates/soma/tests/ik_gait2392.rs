//! Inverse kinematics and static scaling on OpenSim's Gait2392 example (tests/data/
//! opensim-models/Gait2392_Simbody): subject01_walk1.trc fitted with the built-in `gait2392`
//! marker set on huston-male-50, its knee flexion compared with OpenSim's own IK
//! (subject01_walk1_ik.mot); subject01_static.trc scaling the model.
//!
//! The thresholds are what was measured (docs/ik.md), with a margin: the models differ
//! (Huston's 17 segments, spherical knees and one-segment feet vs Gait2392's), and the markers
//! are placed on Huston's geometry, not fitted to the subject.

use soma::anthropometry::static_scaling::scale_from_static;
use soma::ik::{solve, IkOptions};
use soma::io::import::parse_trc;
use soma::io::marker_set::load_marker_set;
use soma::load_builtin;
use soma::markers::Markers;
use std::path::PathBuf;

fn data(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/opensim-models/Gait2392_Simbody")
        .join(name)
}

/// The TRC, read by soma's reader. OpenSim's files end each data row with a tab, which the
/// reader of this branch counts as a field; the rows' trailing whitespace is removed first.
fn trc(name: &str) -> Markers {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let clean: String = text
        .lines()
        .map(|l| format!("{}\n", l.trim_end_matches(['\t', ' '])))
        .collect();
    parse_trc(&clean, name).unwrap()
}

/// An OpenSim .mot: column names and rows.
fn mot(name: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(data(name)).unwrap();
    let mut lines = text.lines().skip_while(|l| l.trim() != "endheader").skip(1);
    let names = lines
        .next()
        .unwrap()
        .split_whitespace()
        .map(String::from)
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().map(|x| x.parse().unwrap()).collect())
        .collect();
    (names, rows)
}

/// Linear interpolation of (t, y) at time x (t increasing).
fn interp(t: &[f64], y: &[f64], x: f64) -> f64 {
    let i = t.partition_point(|&v| v < x).clamp(1, t.len() - 1);
    let (t0, t1) = (t[i - 1], t[i]);
    y[i - 1] + (y[i] - y[i - 1]) * (x - t0) / (t1 - t0)
}

fn correlation(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn walk1_fits_and_its_knee_follows_opensim() {
    let model = load_builtin("huston-male-50").unwrap();
    let set = load_marker_set(&model, "gait2392").unwrap();
    let markers = trc("subject01_walk1.trc");
    let r = solve(&model, &set, &markers, &IkOptions::default()).unwrap();
    assert_eq!(r.frames.len(), 151);
    assert_eq!(r.markers.len(), 41);
    r.motion.validate(&model).unwrap();
    let rms: Vec<f64> = r.frames.iter().map(|f| f.error.unwrap().rms_m).collect();
    let mean = rms.iter().sum::<f64>() / rms.len() as f64;
    let max = rms.iter().fold(0.0_f64, |m, v| m.max(*v));
    // Measured: RMS per frame mean 2.73 cm, max 2.96 cm (OpenSim's own IK, on its scaled
    // Gait2392 with markers placed on the subject: about 1-2 cm).
    assert!(
        mean < 0.031 && max < 0.034,
        "RMS mean {mean} m, max {max} m"
    );

    // Knee flexion: the shank's axis in the thigh's frame, projected on the sagittal plane
    // (θ = atan2(-d_x, -d_z), d = S_JK (0, 0, -1)), against OpenSim's -knee_angle.
    let (names, rows) = mot("subject01_walk1_ik.mot");
    let ot: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    for (joint, column, corr_min, rms_max) in [
        // Measured: right r = 0.988, RMS 3.1°; left r = 0.980, RMS 9.1° (a 7.5° offset).
        ("right_knee", "knee_angle_r", 0.975, 4.5),
        ("left_knee", "knee_angle_l", 0.965, 11.0),
    ] {
        let c = names.iter().position(|n| n == column).unwrap();
        let oy: Vec<f64> = rows.iter().map(|r| -r[c]).collect();
        let k = model.find_joint(joint).unwrap().number - 1;
        let (mut soma, mut osim) = (vec![], vec![]);
        for (t, cfg) in r.motion.time_s.iter().zip(&r.motion.frames) {
            if *t < ot[0] - 1e-9 || *t > ot[ot.len() - 1] + 1e-9 {
                continue;
            }
            let d = cfg.S_JK[k] * nalgebra::Vector3::new(0.0, 0.0, -1.0);
            soma.push((-d.x).atan2(-d.z).to_degrees());
            osim.push(interp(&ot, &oy, *t));
        }
        assert_eq!(soma.len(), 121);
        let r = correlation(&soma, &osim);
        let rms = (soma
            .iter()
            .zip(&osim)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            / soma.len() as f64)
            .sqrt();
        assert!(
            r > corr_min && rms < rms_max,
            "{joint}: r = {r}, RMS {rms}°"
        );
    }
}

#[test]
fn static_trial_scales_the_model() {
    let model = load_builtin("huston-male-50").unwrap();
    let set = load_marker_set(&model, "gait2392").unwrap();
    let markers = trc("subject01_static.trc");
    // subject01_Setup_Scale.xml: mass 72.6 kg, height 1803.4 mm, time range 1 to 2 s.
    let s = scale_from_static(
        &model,
        &set,
        &markers,
        72.6,
        (Some(1.0), Some(2.0)),
        "subject01",
    )
    .unwrap();
    assert_eq!(s.frames, 61);
    assert!(s.warnings.is_empty(), "{:?}", s.warnings);
    let f = |name: &str| {
        s.factors
            .iter()
            .find(|f| f.measurement == name)
            .unwrap()
            .factor
    };
    // Measured: torso 1.0128, pelvis 1.0706, thigh 0.9503, shank 1.1073, foot 1.0701.
    for (name, value) in [
        ("torso", 1.0128),
        ("pelvis", 1.0706),
        ("thigh", 0.9503),
        ("shank", 1.1073),
        ("foot", 1.0701),
    ] {
        assert!((f(name) - value).abs() < 5e-4, "{name}: {}", f(name));
    }
    assert!((s.model.total_mass() - 72.6).abs() < 1e-9);
    // Measured 1.893 m against the subject's 1.803 m: 5 % tall (the pelvis's width factor
    // scales its heights too, and Huston's sole is deep).
    assert!(s.stature_m > 1.75 && s.stature_m < 1.95, "{}", s.stature_m);
}

/// Knee flexion (the shank's axis in the thigh's sagittal plane) against OpenSim's
/// -knee_angle: (correlation, RMS difference in degrees) over OpenSim's 0.5 to 2.5 s.
fn knee_against_opensim(
    model: &soma::Model,
    motion: &soma::motion::Motion,
    joint: &str,
    column: &str,
) -> (f64, f64) {
    let (names, rows) = mot("subject01_walk1_ik.mot");
    let ot: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    let c = names.iter().position(|n| n == column).unwrap();
    let oy: Vec<f64> = rows.iter().map(|r| -r[c]).collect();
    let k = model.find_joint(joint).unwrap().number - 1;
    let (mut soma, mut osim) = (vec![], vec![]);
    for (t, cfg) in motion.time_s.iter().zip(&motion.frames) {
        if *t < ot[0] - 1e-9 || *t > ot[ot.len() - 1] + 1e-9 {
            continue;
        }
        let d = cfg.S_JK[k] * nalgebra::Vector3::new(0.0, 0.0, -1.0);
        soma.push((-d.x).atan2(-d.z).to_degrees());
        osim.push(interp(&ot, &oy, *t));
    }
    let rms = (soma
        .iter()
        .zip(&osim)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        / soma.len() as f64)
        .sqrt();
    (correlation(&soma, &osim), rms)
}

#[test]
fn scaled_subject_with_placed_markers_follows_opensim_closer() {
    let base = load_builtin("huston-male-50").unwrap();
    let set = load_marker_set(&base, "gait2392").unwrap();
    let stat = trc("subject01_static.trc");
    let window = (Some(1.0), Some(2.0));
    let s = scale_from_static(&base, &set, &stat, 72.6, window, "subject01").unwrap();
    let on_subject = load_marker_set(&s.model, "gait2392").unwrap();
    let opts = IkOptions {
        start_s: window.0,
        end_s: window.1,
        ..IkOptions::default()
    };
    let (placed, _) = soma::ik::place_markers(&s.model, &on_subject, &stat, &opts).unwrap();
    let r = solve(
        &s.model,
        &placed,
        &trc("subject01_walk1.trc"),
        &IkOptions::default(),
    )
    .unwrap();
    let rms: Vec<f64> = r.frames.iter().map(|f| f.error.unwrap().rms_m).collect();
    let mean = rms.iter().sum::<f64>() / rms.len() as f64;
    let max = rms.iter().fold(0.0_f64, |m, v| m.max(*v));
    // Measured: RMS per frame mean 2.20 cm, max 2.41 cm (the acromia worst: 8.6 and 6.2 cm,
    // the static trial's arms are raised); knees r = 0.995 / 0.996, RMS 2.4° / 4.3°.
    assert!(
        mean < 0.025 && max < 0.027,
        "RMS mean {mean} m, max {max} m"
    );
    let (cr, rr) = knee_against_opensim(&s.model, &r.motion, "right_knee", "knee_angle_r");
    let (cl, rl) = knee_against_opensim(&s.model, &r.motion, "left_knee", "knee_angle_l");
    assert!(cr > 0.99 && rr < 3.5, "right: r = {cr}, RMS {rr}°");
    assert!(cl > 0.99 && rl < 5.5, "left: r = {cl}, RMS {rl}°");
}
