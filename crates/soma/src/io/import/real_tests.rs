//! Tests on the real files of tests/data (OpenSim's example motions and markers, public BVH
//! files; their sources in the README.md beside them), of the time windows, the BVH options
//! and the built-in mappings, and of soma's `.mot` angle sequences.

use super::bvh::{parse_bvh, Bvh, BvhAxes};
use super::skeleton::SkeletonMapping;
use super::storage::parse_storage;
use super::*;
use crate::anthropometry::load_builtin;
use crate::kinematics::{update_positions_unchecked, Configuration, Data};
use crate::rotation::{Axis, Sequence};
use nalgebra::{Matrix3, Vector3};
use std::path::PathBuf;

fn model() -> Model {
    load_builtin("huston-male-50").unwrap()
}

/// A file of the repository's tests/data.
fn data(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data")
        .join(path)
}

fn options() -> ImportOptions {
    ImportOptions::default()
}

// ------------------------------------------------------------------------------------------
// OpenSim motions
// ------------------------------------------------------------------------------------------

#[test]
fn gait10dof18musc_planar_motion_imports_with_its_missing_coordinates_at_zero() {
    let m = model();
    let p = data("opensim-models/Gait10dof18musc/subject01_walk_IK.mot");
    let r = load_motion_report(&m, &p, &options()).unwrap();
    r.motion.validate(&m).unwrap();
    assert_eq!(r.motion.time_s.len(), 151);
    assert_eq!((r.motion.time_s[0], r.motion.time_s[150]), (0.0, 2.5));
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    let w = &r.warnings[0];
    for c in [
        "pelvis_tz (root y, m)",
        "pelvis_list (pelvis, deg)",
        "pelvis_rotation (pelvis, deg)",
        "hip_adduction_r (right_hip, deg)",
        "hip_rotation_l (left_hip, deg)",
        "subtalar_angle_r (right_ankle, deg)",
        "lumbar_bending (lumbar, deg)",
    ] {
        assert!(w.contains(c), "`{c}` not in `{w}`");
    }
    assert!(w.starts_with("11 column(s) of the mapping not in the file, taken as 0"));
    // The first row: pelvis_tx 0.61213494, pelvis_ty 1.01790250 (OpenSim's Y up: soma's z),
    // knee_angle_r -5.12860733 deg about -y: Ry(+5.12860733 deg).
    let c = &r.motion.frames[0];
    assert_eq!(c.p_OO1_0, Vector3::new(0.61213494, 0.0, 1.0179025));
    let knee = Axis::Y.rotation_matrix(5.12860733f64.to_radians());
    assert!((c.S_JK[12] - knee).abs().max() < 1e-15);
}

#[test]
fn tutorial_normal_gait_imports_without_pelvis_tx() {
    let m = model();
    let p = data("opensim-models/Intro_to_Musculoskeletal_Modeling/normal.mot");
    let r = load_motion_report(&m, &p, &options()).unwrap();
    r.motion.validate(&m).unwrap();
    assert_eq!(r.motion.time_s.len(), 51);
    let w = r.warnings.join("\n");
    for c in [
        "pelvis_tx",
        "pelvis_tz",
        "subtalar_angle_r",
        "subtalar_angle_l",
    ] {
        assert!(w.contains(c), "`{c}` not in `{w}`");
    }
    assert!(!w.contains("pelvis_ty"), "{w}");
    // pelvis_ty 0.96 in every row; pelvis_tx and pelvis_tz absent: 0.
    assert_eq!(r.motion.frames[0].p_OO1_0, Vector3::new(0.0, 0.0, 0.96));
    // A row count that disagrees with the (complete) rows is a warning, not an error.
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("nRows=51", "nRows=60");
    let r2 =
        parse_motion_report(&m, &text, "n.mot", MotionFormat::Storage, None, &options()).unwrap();
    assert_eq!(r2.motion, r.motion);
    assert!(
        r2.warnings[0]
            .contains("51 data rows, every one complete, but the header (line 3) says 60"),
        "{:?}",
        r2.warnings
    );
}

// ------------------------------------------------------------------------------------------
// TRC
// ------------------------------------------------------------------------------------------

#[test]
fn opensim_gait2392_trc_files_read() {
    // (file, frames, markers, first frame's R.ASIS in mm, last frame's time and R.ASIS in mm),
    // read off the files.
    let cases = [
        (
            "subject01_walk1.trc",
            151,
            41,
            [617.247620, 1055.275020, 170.781980],
            (2.5, [597.613650, 1045.068850, 169.864320]),
        ),
        (
            "subject01_static.trc",
            300,
            49,
            [608.664310, 1072.713130, 157.442150],
            (4.983, [602.003660, 1073.367190, 157.648210]),
        ),
    ];
    for (f, frames, markers, first, (t_last, last)) in cases {
        let mk = load_trc(&data(&format!("opensim-models/Gait2392_Simbody/{f}"))).unwrap();
        assert_eq!(
            (mk.positions.len(), mk.labels.len()),
            (frames, markers),
            "{f}"
        );
        assert_eq!(
            (mk.rate_hz, mk.units.as_str(), mk.first_frame),
            (60.0, "mm", 1)
        );
        assert_eq!(
            (mk.labels[0].as_str(), mk.labels[markers - 1].as_str()),
            ("R.ASIS", "Top.Head")
        );
        let mm = |v: [f64; 3]| Vector3::from(v) / 1000.0;
        assert!(
            (mk.positions[0][0].unwrap() - mm(first)).amax() < 1e-15,
            "{f}"
        );
        assert!((mk.positions[frames - 1][0].unwrap() - mm(last)).amax() < 1e-15);
        // Frame/DataRate is the file's time to the rounding of its 3 decimals.
        assert!(((frames - 1) as f64 / mk.rate_hz - t_last).abs() < 5e-4);
        assert_eq!(mk.visible_counts(), vec![frames; markers]);
        // soma's own round trip of a real file: written, read back to 6 decimals in m.
        let back = trc::parse_trc(&mk.to_trc(f), f).unwrap();
        assert_eq!(back.labels, mk.labels);
        assert!((back.positions[0][0].unwrap() - mm(first)).amax() < 5e-7);
    }
}

// ------------------------------------------------------------------------------------------
// Time windows
// ------------------------------------------------------------------------------------------

#[test]
fn time_windows_cut_on_the_file_time_base() {
    let m = model();
    let p = data("opensim-models/Gait10dof18musc/subject01_walk_IK.mot");
    let o = ImportOptions {
        start_s: Some(0.4),
        end_s: Some(1.0),
        ..options()
    };
    let w = load_motion(&m, &p, &o).unwrap();
    // 37 rows of the file have 0.4 <= time <= 1.0 (awk on the file); the times are kept.
    assert_eq!(w.time_s.len(), 37);
    assert!((w.time_s[0] - 0.4).abs() < 1e-8 && (w.time_s[36] - 1.0).abs() < 1e-8);
    let all = load_motion(&m, &p, &options()).unwrap();
    let k = all.time_s.iter().position(|t| *t == w.time_s[0]).unwrap();
    assert_eq!(w.frames[0], all.frames[k]);
    // Only one bound.
    let o = ImportOptions {
        end_s: Some(0.1),
        ..options()
    };
    assert_eq!(load_motion(&m, &p, &o).unwrap().time_s.len(), 7);
    // Bad windows: empty, start after end, start = end.
    for (start, end, what) in [
        (
            Some(3.0),
            None,
            "time window: no sample from 3 s to inf s: the motion runs from 0 s to 2.5 s",
        ),
        // Samples every 1/60 s: 0.41666667 and 0.43333333.
        (Some(0.42), Some(0.43), "no sample from 0.42 s to 0.43 s"),
        (Some(1.0), Some(0.5), "the start must be before the end"),
        (Some(1.0), Some(1.0), "the start must be before the end"),
    ] {
        let o = ImportOptions {
            start_s: start,
            end_s: end,
            ..options()
        };
        let e = load_motion(&m, &p, &o).unwrap_err();
        assert!(e.message.contains(what), "{e}");
        assert_eq!(e.file, p.display().to_string());
    }
}

// ------------------------------------------------------------------------------------------
// BVH: real files and the built-in mappings
// ------------------------------------------------------------------------------------------

/// For every frame and every segment mapped `toward` a child joint, the angle (rad) between
/// the body's reference axis turned by its S_0K and the BVH bone from the joint to the child
/// in that frame (from `Bvh::globals`, converted to soma's axes): the bone directions that
/// the mapping promises to reproduce. Returns the largest.
fn worst_bone_angle(m: &Model, b: &Bvh, map: &SkeletonMapping, motion: &Motion) -> f64 {
    let a = BvhAxes::default().to_soma();
    let mut d = Data::new(m);
    let mut worst = 0.0f64;
    for (f, c) in motion.frames.iter().enumerate() {
        update_positions_unchecked(m, c, &mut d);
        let g = b.globals(f);
        for s in &map.segments {
            let Align::Toward(Some(t)) = &s.align else {
                continue;
            };
            let k = m.find_joint(&s.joint).unwrap().number;
            let (j, ch) = (b.joint(&s.bvh).unwrap(), b.joint(t).unwrap());
            let bone = (a * (g[ch].1 - g[j].1)).normalize();
            let body = d.S_0K[k - 1] * reference_axis(m, k);
            // asin of the cross product: exact for small angles, where acos of the dot is not.
            assert!(body.dot(&bone) > 0.0);
            worst = worst.max(body.cross(&bone).norm().asin());
        }
    }
    worst
}

/// Read a stored BVH with a built-in mapping and options; check it, and its bone directions.
fn real_bvh(file: &str, mapping: &str, o: ImportOptions) -> (Imported, Bvh) {
    let m = model();
    let p = data(&format!("bvh/{file}"));
    let o = ImportOptions {
        mapping: Some(mapping.into()),
        ..o
    };
    let r = load_motion_report(&m, &p, &o).unwrap();
    r.motion.validate(&m).unwrap();
    let mut b = parse_bvh(&std::fs::read_to_string(&p).unwrap(), file).unwrap();
    if let Some(px) = &o.bvh_prefix {
        b.strip_prefix(px).unwrap();
    }
    let map = SkeletonMapping::parse(builtin_mapping(mapping).unwrap(), mapping).unwrap();
    if !o.drop_tpose {
        let worst = worst_bone_angle(&m, &b, &map, &r.motion);
        assert!(worst < 1e-9, "{file}: bone direction off by {worst} rad");
    }
    (r, b)
}

#[test]
fn cmu_walk_with_its_t_pose_frame_dropped() {
    let o = ImportOptions {
        scale: 0.056444,
        ..options()
    };
    let (r, b) = real_bvh("cmu-12_01-walk-cut.bvh", "cmu-bvh", o.clone());
    assert_eq!(r.motion.time_s.len(), 61);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // Frame 1 is the T-pose; frame 2 jumps 50.5 deg in one channel (RightArm's), then the
    // changes are a few degrees a frame.
    assert_eq!(b.leading_rest_frames(), 1);
    let (d, _) = real_bvh(
        "cmu-12_01-walk-cut.bvh",
        "cmu-bvh",
        ImportOptions {
            drop_tpose: true,
            ..o
        },
    );
    assert_eq!(d.motion.time_s.len(), 60);
    assert_eq!(d.motion.time_s[0], 0.0083333);
    assert_eq!(d.motion.frames[0], r.motion.frames[1]);
    assert!(d.warnings[0]
        .starts_with("--drop-tpose: dropped 1 leading rest-pose (T-pose) frame(s) (t = 0 s to 0 s); the motion starts at frame 2, t = 0.0083333 s"));
    // At scale 1 (file units taken as metres) the 30-unit skeleton is 30 m tall: a hint.
    let (s, _) = real_bvh("cmu-12_01-walk-cut.bvh", "cmu-bvh", options());
    assert!(
        s.warnings[0].contains("m tall with --scale 1") && s.warnings[0].contains("0.056444"),
        "{:?}",
        s.warnings
    );
}

#[test]
fn mixamo_file_reads_with_its_prefix_stripped() {
    let o = ImportOptions {
        scale: 0.01,
        bvh_prefix: Some("mixamorig:".into()),
        ..options()
    };
    let (r, b) = real_bvh("mixamo-freebvh-cut.bvh", "mixamo-bvh", o);
    assert_eq!(r.motion.time_s.len(), 20);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert_eq!(b.joints[0].name, "Hips");
    // Root: Xposition -0.2399, Yposition 98.2948, Zposition -0.5224 cm (Y up, Z forward).
    let p = r.motion.frames[0].p_OO1_0;
    assert!(
        (p - Vector3::new(-0.005224, -0.002399, 0.982948)).amax() < 1e-15,
        "{p}"
    );
    // Without the prefix option, the error says which one to give; a prefix that matches
    // nothing is an error.
    let m = model();
    let path = data("bvh/mixamo-freebvh-cut.bvh");
    let no = ImportOptions {
        mapping: Some("mixamo-bvh".into()),
        ..options()
    };
    let e = load_motion(&m, &path, &no).unwrap_err();
    assert!(e.message.contains("try --bvh-prefix mixamorig:"), "{e}");
    let wrong = ImportOptions {
        bvh_prefix: Some("mixamorig7:".into()),
        ..no
    };
    let e = load_motion(&m, &path, &wrong).unwrap_err();
    assert!(
        e.message
            .contains("`mixamorig7:`: no joint name starts with it"),
        "{e}"
    );
}

#[test]
fn humanik_walk_floats_unless_its_root_offset_is_ignored() {
    let o = ImportOptions {
        scale: 0.01,
        ..options()
    };
    let (r, _) = real_bvh("humanik-walk01-cut.bvh", "humanik-bvh", o.clone());
    assert_eq!(r.motion.time_s.len(), 30);
    // Hips OFFSET 0 103.511 0 and Yposition 103.511 cm: 2.07 m up, twice the height.
    let z = r.motion.frames[0].p_OO1_0.z;
    assert!((z - 2.07022).abs() < 1e-12, "{z}");
    let (g, _) = real_bvh(
        "humanik-walk01-cut.bvh",
        "humanik-bvh",
        ImportOptions {
            bvh_ignore_root_offset: true,
            ..o.clone()
        },
    );
    assert!((g.motion.frames[0].p_OO1_0.z - 1.03511).abs() < 1e-12);
    // The postures are the same.
    for (a, b) in r.motion.frames.iter().zip(&g.motion.frames) {
        assert_eq!(a.S_JK, b.S_JK);
    }
    let (e, _) = real_bvh("humanik-pybvh-example-cut.bvh", "humanik-bvh", o);
    assert_eq!(e.motion.time_s.len(), 20);
}

#[test]
fn three_ds_max_naming_file_reads() {
    let o = ImportOptions {
        scale: 0.01,
        ..options()
    };
    let (r, _) = real_bvh("cmu-3dsmax-mocapbank-cut.bvh", "cmu-3dsmax-bvh", o);
    assert_eq!(r.motion.time_s.len(), 20);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    // Hips -44.0003 93.5663 229.0256 cm.
    let p = r.motion.frames[0].p_OO1_0;
    assert!(
        (p - Vector3::new(2.290256, -0.440003, 0.935663)).amax() < 1e-15,
        "{p}"
    );
}

#[test]
fn mapping_names_resolve_or_list_the_built_in_ones() {
    let m = model();
    let p = data("bvh/cmu-12_01-walk-cut.bvh");
    for name in ["cmu-bvh", "builtin:cmu-bvh"] {
        let o = ImportOptions {
            mapping: Some(name.into()),
            scale: 0.056444,
            ..options()
        };
        assert_eq!(load_motion(&m, &p, &o).unwrap().time_s.len(), 61);
    }
    for name in ["no-such-bvh", "builtin:nope"] {
        let o = ImportOptions {
            mapping: Some(name.into()),
            ..options()
        };
        let e = load_motion(&m, &p, &o).unwrap_err();
        assert!(
            e.message.contains("no built-in mapping is named")
                && e.message
                    .contains("cmu-bvh, cmu-3dsmax-bvh, mixamo-bvh, poser-bvh, humanik-bvh"),
            "{e}"
        );
    }
    // A path that does not exist is a file error.
    let o = ImportOptions {
        mapping: Some("dir/missing.toml".into()),
        ..options()
    };
    assert!(load_motion(&m, &p, &o)
        .unwrap_err()
        .message
        .contains("cannot read"));
    // Every built-in mapping parses, and `--drop-tpose` on a .mot is said to be unused.
    for (n, t) in BUILTIN_MAPPINGS {
        if n.ends_with("-bvh") {
            SkeletonMapping::parse(t, n).unwrap();
        } else {
            CoordinateMapping::parse(t, n).unwrap();
        }
    }
    let o = ImportOptions {
        drop_tpose: true,
        ..options()
    };
    let r = load_motion_report(
        &m,
        &data("opensim-models/Intro_to_Musculoskeletal_Modeling/normal.mot"),
        &o,
    )
    .unwrap();
    assert!(r
        .warnings
        .iter()
        .any(|w| w == "--drop-tpose applies to BVH files only: not used"));
}

// ------------------------------------------------------------------------------------------
// Zero-length bones
// ------------------------------------------------------------------------------------------

#[test]
fn a_zero_length_end_site_takes_the_parent_bone() {
    let m = model();
    // A leg Hips -> Thigh -> Shin whose shin ends in an End Site at 0 0 0; the mapping asks the
    // knee's body to follow the bone to that End Site.
    let text = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Thigh\n {\n  OFFSET 10 -5 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  JOINT Shin\n  {\n   OFFSET 0 -40 4\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 0 0\n   }\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.1\n0 90 0 0 0 0 0 0 0 0 0 0\n";
    let b = parse_bvh(text, "z.bvh").unwrap();
    let map = SkeletonMapping::parse(
        "[[segment]]\njoint = \"pelvis\"\nbvh = \"Hips\"\n[[segment]]\njoint = \"left_knee\"\nbvh = \"Shin\"\ntoward = \"end\"\n",
        "z.toml",
    )
    .unwrap();
    let o = BvhOptions {
        scale: 0.01,
        axes: BvhAxes::default(),
        ignore_root_offset: false,
    };
    let (motion, w) = map.apply_with_warnings(&m, &b, &o).unwrap();
    // (and a hint: this leg is 0.45 m tall)
    assert!(w[1].contains("0.450 m tall"));
    assert_eq!(
        w[..1],
        ["segment left_knee: the bone from BVH joint Shin to its End Site has zero length; the body is aligned with the bone from Thigh to Shin instead".to_string()]
    );
    // The shank lies along Thigh -> Shin, (0, -40, 4) in the file: soma (4, 0, -40).
    let mut d = Data::new(&m);
    update_positions_unchecked(&m, &motion.frames[0], &mut d);
    let k = m.find_joint("left_knee").unwrap().number;
    let axis = d.S_0K[k - 1] * reference_axis(&m, k);
    assert!(
        (axis - Vector3::new(4.0, 0.0, -40.0).normalize()).norm() < 1e-12,
        "{axis}"
    );
    // All bones of zero length: an error.
    let flat = text
        .replace("OFFSET 10 -5 0", "OFFSET 0 0 0")
        .replace("OFFSET 0 -40 4", "OFFSET 0 0 0");
    let b = parse_bvh(&flat, "z.bvh").unwrap();
    let e = map.apply_with_warnings(&m, &b, &o).unwrap_err();
    assert!(
        e.message
            .contains("zero length, and so has every bone above it"),
        "{e}"
    );
}

// ------------------------------------------------------------------------------------------
// soma's .mot: angles past 90 degrees
// ------------------------------------------------------------------------------------------

/// The reference posture with the right knee flexed from 0 to `peak` deg and back over 61
/// samples (about soma's +y, the knee's flexion), the right elbow to −`peak`, with 3 deg of
/// abduction at the knee so that the other angles are not all zero.
fn flexing(m: &Model, peak: f64) -> Motion {
    let n = 61;
    let knee = m.find_joint("right_knee").unwrap().number - 1;
    let elbow = m.find_joint("right_elbow").unwrap().number - 1;
    let mut frames = Vec::new();
    for i in 0..n {
        let f = (std::f64::consts::PI * i as f64 / (n - 1) as f64).sin();
        let th = (peak * f).to_radians();
        let mut c = Configuration::reference(m);
        c.S_JK[knee] = Axis::Y.rotation_matrix(th) * Axis::X.rotation_matrix(3f64.to_radians());
        c.S_JK[elbow] = Axis::Y.rotation_matrix(-th);
        frames.push(c);
    }
    Motion {
        source: "flexing".into(),
        time_s: (0..n).map(|i| i as f64 * 0.01).collect(),
        frames,
    }
}

#[test]
fn a_knee_flexed_112_degrees_reads_112_through_the_mot() {
    let m = model();
    let motion = flexing(&m, 112.0);
    let text = soma_mot(&m, &motion).unwrap();
    assert!(
        text.contains("soma_angle_sequences=pelvis:xyz lumbar:xyz"),
        "{}",
        &text[..400]
    );
    assert!(
        text.contains("right_knee:yxz")
            && text.contains("right_elbow:yxz")
            && text.contains("right_shoulder:xyz")
    );
    let table = parse_storage(&text, "k.mot").unwrap();
    let col = |name: &str| -> Vec<f64> {
        let j = table.column(name).unwrap();
        table.rows.iter().map(|r| r[j]).collect()
    };
    let beta = col("right_knee_beta");
    let peak = beta.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
    assert!((peak - 112.0).abs() < 1e-6, "peak {peak}");
    let alpha = col("right_knee_alpha");
    assert!(alpha.iter().all(|a| (a - 3.0).abs() < 1e-6), "{alpha:?}");
    let elbow = col("right_elbow_beta");
    assert!((elbow.iter().cloned().fold(f64::INFINITY, f64::min) + 112.0).abs() < 1e-6);
    for c in [
        "right_knee_alpha",
        "right_knee_beta",
        "right_knee_gamma",
        "right_elbow_alpha",
        "right_elbow_gamma",
    ] {
        let v = col(c);
        let jump = v
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .fold(0.0, f64::max);
        // The largest step of the sweep is 112 sin(pi/60) = 5.9 deg; no 180 deg jumps.
        assert!(jump < 6.0, "{c}: a jump of {jump} deg");
    }
    // It reads back to the same postures (10 significant digits).
    let back = load_motion_via_text(&m, &text);
    for (a, b) in motion.frames.iter().zip(&back.frames) {
        for (s, r) in a.S_JK.iter().zip(&b.S_JK) {
            assert!((s - r).amax() < 1e-9);
        }
    }
    // The Bryant angles (XYZ) cannot hold it: their beta stops short of 90 deg.
    let bryant: Vec<f64> = motion
        .frames
        .iter()
        .map(|c| c.coordinates().unwrap()[3 * 13 + 1].to_degrees())
        .collect();
    assert!(bryant.iter().all(|b| b.abs() <= 90.0));
}

fn load_motion_via_text(m: &Model, text: &str) -> Motion {
    parse_motion(
        m,
        text,
        "k.mot",
        MotionFormat::Storage,
        None,
        &ImportOptions::default(),
    )
    .unwrap()
}

#[test]
fn angles_in_a_sequence_turn_about_their_axes() {
    // YXZ: S = Ry(beta) Rx(alpha) Rz(gamma), the angles kept in the slots of their axes.
    let (a, b, g) = (0.2, 1.9, -0.4);
    let s = Axis::Y.rotation_matrix(b) * Axis::X.rotation_matrix(a) * Axis::Z.rotation_matrix(g);
    let xyz = angles_about_axes(Sequence::YXZ, &s).unwrap();
    assert!((xyz[0] - a).abs() < 1e-12 && (xyz[1] - b).abs() < 1e-12 && (xyz[2] - g).abs() < 1e-12);
    assert!((matrix_about_axes(Sequence::YXZ, xyz) - s).amax() < 1e-15);
    assert_eq!(clinical_sequence("left_knee"), Sequence::YXZ);
    assert_eq!(clinical_sequence("right_shoulder"), Sequence::XYZ);
    let m = model();
    let e = parse_sequences(&m, "right_knee:xyx", "f.mot").unwrap_err();
    assert!(e.message.contains("not a Tait-Bryan sequence"), "{e}");
    let e = parse_sequences(&m, "knee:yxz", "f.mot").unwrap_err();
    assert!(e.message.contains("`knee` is not a joint"), "{e}");
    let e = parse_sequences(&m, "right_knee", "f.mot").unwrap_err();
    assert!(e.message.contains("is not JOINT:SEQUENCE"), "{e}");
    assert_eq!(
        parse_sequences(&m, "", "f.mot").unwrap(),
        vec![Sequence::XYZ; m.len()]
    );
    let _ = Matrix3::<f64>::identity();
}

/// The synthetic CMU-named BVH of a known motion (tests.rs) with its joints renamed by `names`
/// (CMU name -> other) and `prefix` put before every name.
fn renamed_bvh(m: &Model, motion: &Motion, names: &[(&str, &str)], prefix: &str) -> String {
    let text = super::tests::synthetic_bvh(m, motion, 1);
    let mut out = String::with_capacity(text.len());
    for line in text.lines() {
        let t = line.trim_start();
        match t.split_once(' ') {
            Some((kw @ ("ROOT" | "JOINT"), name)) => {
                let new = names
                    .iter()
                    .find(|(a, _)| *a == name)
                    .map_or(name, |(_, b)| b);
                out.push_str(&line[..line.len() - t.len()]);
                out.push_str(&format!("{kw} {prefix}{new}"));
            }
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    out
}

#[test]
fn each_built_in_skeleton_reads_a_known_motion_back() {
    let m = model();
    let motion = super::tests::known_motion(&m, 8);
    let poser: &[(&str, &str)] = &[
        ("Hips", "hip"),
        ("Spine", "abdomen"),
        ("Spine1", "chest"),
        ("Neck", "neck"),
        ("Head", "head"),
        ("LeftShoulder", "lCollar"),
        ("LeftArm", "lShldr"),
        ("LeftForeArm", "lForeArm"),
        ("LeftHand", "lHand"),
        ("RightShoulder", "rCollar"),
        ("RightArm", "rShldr"),
        ("RightForeArm", "rForeArm"),
        ("RightHand", "rHand"),
        ("LHipJoint", "lButtock"),
        ("LeftUpLeg", "lThigh"),
        ("LeftLeg", "lShin"),
        ("LeftFoot", "lFoot"),
        ("LeftToeBase", "lToe"),
        ("RHipJoint", "rButtock"),
        ("RightUpLeg", "rThigh"),
        ("RightLeg", "rShin"),
        ("RightFoot", "rFoot"),
        ("RightToeBase", "rToe"),
    ];
    let max: &[(&str, &str)] = &[
        ("Spine", "Chest"),
        ("Spine1", "Chest2"),
        ("LeftShoulder", "LeftCollar"),
        ("LeftArm", "LeftShoulder"),
        ("LeftForeArm", "LeftElbow"),
        ("LeftHand", "LeftWrist"),
        ("RightShoulder", "RightCollar"),
        ("RightArm", "RightShoulder"),
        ("RightForeArm", "RightElbow"),
        ("RightHand", "RightWrist"),
        ("LeftUpLeg", "LeftHip"),
        ("LeftLeg", "LeftKnee"),
        ("LeftFoot", "LeftAnkle"),
        ("LeftToeBase", "LeftToe"),
        ("RightUpLeg", "RightHip"),
        ("RightLeg", "RightKnee"),
        ("RightFoot", "RightAnkle"),
        ("RightToeBase", "RightToe"),
    ];
    let mixamo: &[(&str, &str)] = &[("Spine1", "Spine2")];
    for (mapping, names, prefix) in [
        ("cmu-bvh", &[][..], ""),
        ("humanik-bvh", &[][..], ""),
        ("poser-bvh", poser, ""),
        ("cmu-3dsmax-bvh", max, ""),
        ("mixamo-bvh", mixamo, "mixamorig:"),
    ] {
        let text = renamed_bvh(&m, &motion, names, prefix);
        let o = ImportOptions {
            scale: 0.01,
            mapping: Some(mapping.into()),
            bvh_prefix: (!prefix.is_empty()).then(|| prefix.to_string()),
            ..options()
        };
        let (f, t) = (
            format!("builtin:{mapping}"),
            builtin_mapping(mapping).unwrap(),
        );
        let r = parse_motion_report(&m, &text, "syn.bvh", MotionFormat::Bvh, Some((&f, t)), &o)
            .unwrap();
        let d = super::tests::max_rotation_difference(&motion, &r.motion);
        assert!(d < 1e-12, "{mapping}: difference {d}");
        assert!(r.warnings.is_empty(), "{mapping}: {:?}", r.warnings);
    }
}
