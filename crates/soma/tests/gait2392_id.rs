//! OpenSim's Gait2392 example (tests/data/opensim-models/Gait2392_Simbody): inverse dynamics
//! of OpenSim's own IK coordinates with the measured ground reactions of the example's GRF
//! file, assigned by its ExternalLoads file, against OpenSim's `InverseDynamicsOutput.sto`
//! (docs/motion-import.md, "Measured ground reactions"). Also the root residual with and
//! without the measured loads.
//!
//! The soma body: huston-male-50 scaled to the subject's mass, 72.6 kg (the sum of the body
//! masses of `OutputReference/subject01_simbody.osim`), and to its leg: lengths by the ratio of
//! the subject's hip-to-ankle length (0.45410 + 0.42507 m, femur and tibia of the scaled
//! osim, from OpenSim's joint frames in the default pose) to Huston's (upper + lower right
//! leg).
//!
//! The motion's root: the IK file gives OpenSim's pelvis origin, which lies 7.24 cm in front of
//! and 6.77 cm above the subject's hip centres (in the pelvis frame), while soma's O1 is
//! 1.6 cm above its hip centres. Without a correction soma's legs stand 7 cm forward and 5 cm
//! higher than OpenSim's, and every stance moment carries the measured force times that
//! offset. [`opensim_pelvis_to_o1`] moves the root to the point of the pelvis where soma's O1
//! belongs (hip centres aligned); both runs are measured.

use nalgebra::Vector3;
use soma::anthropometry::load_builtin;
use soma::anthropometry::scaling::{scale_model, Subject};
use soma::ground_reaction::{measured_loads, root_residual, Assignment, DEFAULT_THRESHOLD_N};
use soma::inverse_motion::{inverse_dynamics_of_motion, InverseMotion, InverseSettings};
use soma::io::import::{
    load_external_loads, load_grf, load_motion, parse_storage, ImportOptions, Storage,
};
use soma::model::Model;
use soma::motion::Motion;
use std::path::{Path, PathBuf};

/// The subject's mass, kg: the sum of the 12 body masses of subject01_simbody.osim.
const SUBJECT_KG: f64 = 72.6;
/// The subject's femur (hip to knee) and tibia (knee to ankle) lengths, m.
const FEMUR_M: f64 = 0.454_101_3;
const TIBIA_M: f64 = 0.425_065;
/// The subject's hip centres from the pelvis origin in the pelvis frame (OpenSim: X forward,
/// Y up), m: hip_r's location in the pelvis.
const HIP_X_M: f64 = -0.072_437_6;
const HIP_Y_M: f64 = -0.067_724_5;

fn data(f: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/opensim-models/Gait2392_Simbody")
        .join(f)
}

/// huston-male-50 scaled to the subject (module doc).
fn subject_model() -> Model {
    let m = load_builtin("huston-male-50").unwrap();
    let leg = -(m.body(13).unwrap().p_OjOk_J.z + m.body(14).unwrap().p_OjOk_J.z);
    let lambda = (FEMUR_M + TIBIA_M) / leg;
    let h = soma::anthropometry::scaling::reference_stature(&m).unwrap();
    let subject = Subject {
        stature: lambda * h,
        mass: SUBJECT_KG,
    };
    scale_model(&m, subject, "gait2392-subject", m.tolerance())
        .unwrap()
        .model
}

/// The IK motion from `start` to `end` s.
fn ik_motion(model: &Model, start: f64, end: f64) -> Motion {
    let mut m = load_motion(
        model,
        &data("subject01_walk1_ik.mot"),
        &ImportOptions::default(),
    )
    .unwrap();
    let keep: Vec<usize> = (0..m.time_s.len())
        .filter(|&i| m.time_s[i] >= start - 1e-9 && m.time_s[i] <= end + 1e-9)
        .collect();
    m.time_s = keep.iter().map(|&i| m.time_s[i]).collect();
    m.frames = keep.iter().map(|&i| m.frames[i].clone()).collect();
    m
}

/// Moves each frame's root from OpenSim's pelvis origin to soma's O1 with the hip centres
/// aligned: O1 = P + S_01 d, d the offset in the pelvis frame (soma's axes: X forward, Z up).
fn opensim_pelvis_to_o1(model: &Model, motion: &mut Motion) {
    let hip_below_o1 = -model.body(12).unwrap().p_OjOk_J.z;
    let d = Vector3::new(HIP_X_M, 0.0, HIP_Y_M + hip_below_o1);
    for c in &mut motion.frames {
        c.p_OO1_0 += c.S_JK[0] * d;
    }
}

/// The inverse dynamics of `motion` with the example's measured loads (ExternalLoads file)
/// or without.
fn run(model: &Model, motion: &Motion, with_loads: bool) -> InverseMotion {
    let mut settings = InverseSettings::default();
    if with_loads {
        let xml = load_external_loads(&data("subject01_walk1_grf.xml"), model).unwrap();
        let cols: Vec<_> = xml.forces.iter().map(|f| f.columns.clone()).collect();
        let grf = load_grf(xml.datafile.as_ref().unwrap(), Some(&cols)).unwrap();
        let bodies: Vec<_> = xml.forces.iter().map(|f| Some(f.body)).collect();
        let loads = measured_loads(
            model,
            motion,
            &grf.reactions,
            Assignment::Bodies(&bodies),
            DEFAULT_THRESHOLD_N,
            settings.cutoff_hz,
        )
        .unwrap();
        assert!(loads.warnings.is_empty(), "{:?}", loads.warnings);
        settings.measured = Some(loads);
    }
    inverse_dynamics_of_motion(model, motion, &settings).unwrap()
}

fn reference() -> Storage {
    let p = data("OutputReference/InverseDynamicsOutput.sto");
    parse_storage(&std::fs::read_to_string(&p).unwrap(), "ref").unwrap()
}

fn interp(t: &[f64], v: &[f64], x: f64) -> f64 {
    let j = t.partition_point(|&a| a <= x).clamp(1, t.len() - 1);
    let w = (x - t[j - 1]) / (t[j] - t[j - 1]);
    v[j - 1] * (1.0 - w) + v[j] * w
}

/// (correlation, RMS difference in N m/kg) of OpenSim's `column` against −(soma's joint
/// moment about y), over OpenSim's samples within soma's time range.
fn agreement(
    model: &Model,
    r: &InverseMotion,
    st: &Storage,
    column: &str,
    joint: &str,
) -> (f64, f64) {
    let c = st.column(column).unwrap();
    let k = model.find_joint(joint).unwrap().number;
    let (t0, t1) = (r.time_s[0], *r.time_s.last().unwrap());
    let soma_y: Vec<f64> = r.tau.iter().map(|tau| -tau[3 * k + 1]).collect();
    let mass = model.total_mass();
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for row in &st.rows {
        if row[0] >= t0 - 1e-6 && row[0] <= t1 + 1e-6 {
            a.push(row[c] / mass);
            b.push(interp(&r.time_s, &soma_y, row[0].clamp(t0, t1)) / mass);
        }
    }
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb, mut sd) = (0.0, 0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(&b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
        sd += (x - y).powi(2);
    }
    (sab / (saa * sbb).sqrt(), (sd / n).sqrt())
}

const PAIRS: [(&str, &str); 6] = [
    ("hip_flexion_r_moment", "right_hip"),
    ("knee_angle_r_moment", "right_knee"),
    ("ankle_angle_r_moment", "right_ankle"),
    ("hip_flexion_l_moment", "left_hip"),
    ("knee_angle_l_moment", "left_knee"),
    ("ankle_angle_l_moment", "left_ankle"),
];

#[test]
fn gait2392_moments_agree_with_opensim_inverse_dynamics() {
    let model = subject_model();
    assert!((model.total_mass() - SUBJECT_KG).abs() < 1e-9);
    // The IK file runs from 0.5 s, the GRF to 2.5 s; OpenSim's reference covers 0.4-1.6 s.
    // The filter runs over 0.5-2.5 s, the comparison over 0.5-1.6 s.
    let mut motion = ik_motion(&model, 0.5, 2.5);
    let st = reference();
    let raw = run(&model, &motion, true);
    opensim_pelvis_to_o1(&model, &mut motion);
    let aligned = run(&model, &motion, true);
    let window = |r: &InverseMotion| {
        let keep: Vec<usize> = (0..r.time_s.len())
            .filter(|&i| r.time_s[i] <= 1.6 + 1e-9)
            .collect();
        InverseMotion {
            time_s: keep.iter().map(|&i| r.time_s[i]).collect(),
            tau: keep.iter().map(|&i| r.tau[i].clone()).collect(),
            ..r.clone()
        }
    };
    let (raw, aligned) = (window(&raw), window(&aligned));
    // Measured (correlation, RMS N m/kg), hips aligned: hip_r 0.983 0.063, knee_r 0.992 0.064,
    // ankle_r 1.000 0.020, hip_l 0.980 0.063, knee_l 0.991 0.056, ankle_l 0.999 0.029.
    // Unaligned (OpenSim's pelvis origin as O1): r 0.57-0.89, RMS 0.43-0.52 N m/kg.
    let mut table = String::new();
    for (col, joint) in PAIRS {
        let (r_al, rms_al) = agreement(&model, &aligned, &st, col, joint);
        let (r_raw, rms_raw) = agreement(&model, &raw, &st, col, joint);
        table.push_str(&format!(
            "{col:24} aligned r {r_al:.3} rms {rms_al:.3} N m/kg; unaligned r {r_raw:.3} rms {rms_raw:.3}\n"
        ));
        assert!(r_al > 0.96, "{col}: r {r_al}\n{table}");
        assert!(rms_al < 0.09, "{col}: rms {rms_al} N m/kg\n{table}");
        assert!(
            rms_raw > 2.0 * rms_al,
            "{col}: the alignment matters\n{table}"
        );
    }
    eprintln!("{table}");
}

#[test]
fn gait2392_root_residual_is_small_with_the_measured_loads() {
    let model = subject_model();
    let mut motion = ik_motion(&model, 0.5, 2.5);
    opensim_pelvis_to_o1(&model, &mut motion);
    let g = InverseSettings::default().gravity;
    let res = |r: &InverseMotion| root_residual(&r.time_s, &r.tau, SUBJECT_KG, g, 1.0);
    let with = res(&run(&model, &motion, true));
    let without = res(&run(&model, &motion, false));
    eprintln!("with loads: {with:?}\nwithout: {without:?}");
    // Without the measured loads the residual force is the whole ground reaction: about the
    // body weight, 712 N (measured RMS 731.6 N, peak 897.4 N). With them (measured): RMS
    // 39.9 N, peak 105.9 N (at 2.5 s, the GRF's last sample); the residual moment about O1
    // RMS 19.7 N m (peak 35.4) against 34.8 N m (peak 70.5) without.
    assert!(without.force_rms_N > 0.9 * with.weight_N);
    assert!(with.force_rms_N < 0.08 * with.weight_N, "{with:?}");
    assert!(with.force_rms_N < 0.1 * without.force_rms_N);
    assert!(
        with.moment_rms_Nm < 0.8 * without.moment_rms_Nm,
        "{with:?} {without:?}"
    );
}
