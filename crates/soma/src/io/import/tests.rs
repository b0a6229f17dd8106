//! Tests of the importers: round trips through each format from known motions, the
//! defaults, and every bad-input path (each an error naming the line, never a panic).

use super::bvh::{parse_bvh, BvhAxes};
use super::mapping::CoordinateMapping;
use super::skeleton::SkeletonMapping;
use super::storage::parse_storage;
use super::*;
use crate::anthropometry::load_builtin;
use crate::kinematics::{update_positions_unchecked, Configuration, Data};
use crate::rotation::{angles_from_matrix, Axis, Convention, Sequence};
use nalgebra::{Matrix3, Vector3};

fn model() -> Model {
    load_builtin("huston-male-50").unwrap().unwrap()
}

/// A deterministic motion: every joint moves on its own sinusoids (up to ~40 degrees).
fn known_motion(m: &Model, frames: usize) -> Motion {
    let mut time_s = Vec::new();
    let mut out = Vec::new();
    for f in 0..frames {
        let t = f as f64 * 0.01;
        let mut q = vec![0.1 * t, -0.05 * t, 1.0 + 0.02 * (3.0 * t).sin()];
        for k in 0..m.len() {
            for a in 0..3 {
                let w = 1.0 + 0.37 * (k * 3 + a) as f64;
                q.push(0.6 * (w * t + 0.3 * a as f64 + 0.1 * k as f64).sin());
            }
        }
        time_s.push(t);
        out.push(Configuration::from_coordinates(m, &q).unwrap());
    }
    Motion {
        source: "known".into(),
        time_s,
        frames: out,
    }
}

fn max_rotation_difference(a: &Motion, b: &Motion) -> f64 {
    let mut worst = 0.0f64;
    for (x, y) in a.frames.iter().zip(&b.frames) {
        for (s, r) in x.S_JK.iter().zip(&y.S_JK) {
            worst = worst.max((s - r).abs().max());
        }
        worst = worst.max((x.p_OO1_0 - y.p_OO1_0).abs().max());
    }
    worst
}

// ------------------------------------------------------------------------------------------
// Storage (.mot / .sto)
// ------------------------------------------------------------------------------------------

/// soma's own .mot text of a motion, at full precision (as soma simulate's columns).
fn soma_mot_text(m: &Model, motion: &Motion, header: &str) -> String {
    let mut s = format!("{header}endheader\ntime\troot_tx\troot_ty\troot_tz");
    for b in m.bodies() {
        for a in ["alpha", "beta", "gamma"] {
            s.push_str(&format!("\t{}_{a}", b.joint));
        }
    }
    s.push('\n');
    for (t, c) in motion.time_s.iter().zip(&motion.frames) {
        let q = c.coordinates().unwrap();
        s.push_str(&format!("{t:e}\t{:e}\t{:e}\t{:e}", q[0], q[2], -q[1]));
        for v in &q[3..] {
            s.push_str(&format!("\t{:e}", v.to_degrees()));
        }
        s.push('\n');
    }
    s
}

#[test]
fn soma_mot_reads_back_both_header_styles() {
    let m = model();
    let motion = known_motion(&m, 20);
    let n = 3 * m.len() + 4;
    for header in [
        format!("trial\nversion=1\nnRows=20\nnColumns={n}\ninDegrees=yes\nsome words\n"),
        format!("version=1\nnRows=20\nnColumns={n}\ninDegrees=yes\n"),
        format!("trial.mot\ndatacolumns {n}\ndatarows 20\nrange 0 0.19\n"),
    ] {
        let text = soma_mot_text(&m, &motion, &header);
        let table = parse_storage(&text, "t.mot").unwrap();
        let map = CoordinateMapping::default_for(&m, &table).unwrap();
        let back = map.apply(&m, &table).unwrap();
        assert_eq!(back.time_s, motion.time_s);
        let d = max_rotation_difference(&motion, &back);
        assert!(d < 1e-13, "difference {d} with header {header:?}");
        assert!(map.unused_columns(&table).is_empty());
    }
}

#[test]
fn in_degrees_no_means_radians() {
    let m = model();
    let text = "version=1\ninDegrees=no\nendheader\ntime pelvis_tilt pelvis_list pelvis_rotation pelvis_tx pelvis_ty pelvis_tz hip_flexion_r hip_adduction_r hip_rotation_r knee_angle_r hip_flexion_l hip_adduction_l hip_rotation_l knee_angle_l\n0 0 0 0 0 0.9 0 0.5 0 0 0 0 0 0 0\n0.01 0 0 0 0 0.9 0 0.5 0 0 0 0 0 0 0\n";
    let table = parse_storage(text, "r.mot").unwrap();
    let back = CoordinateMapping::default_for(&m, &table)
        .unwrap()
        .apply(&m, &table)
        .unwrap();
    // Right hip flexed 0.5 rad: a rotation of -0.5 rad about y (the thigh swings forward).
    let s = back.frames[0].S_JK[11];
    assert!((s - Axis::Y.rotation_matrix(-0.5)).abs().max() < 1e-15);
}

#[test]
fn opensim_full_body_defaults_have_the_documented_signs() {
    let m = model();
    let cols = [
        "pelvis_tilt",
        "pelvis_list",
        "pelvis_rotation",
        "pelvis_tx",
        "pelvis_ty",
        "pelvis_tz",
        "hip_flexion_r",
        "hip_adduction_r",
        "hip_rotation_r",
        "knee_angle_r",
        "ankle_angle_r",
        "hip_flexion_l",
        "hip_adduction_l",
        "hip_rotation_l",
        "knee_angle_l",
        "ankle_angle_l",
        "lumbar_extension",
        "lumbar_bending",
        "lumbar_rotation",
        "arm_flex_r",
        "arm_add_r",
        "arm_rot_r",
        "elbow_flex_r",
        "pro_sup_r",
        "subtalar_angle_r",
        "subtalar_angle_l",
        "mtp_angle_r",
    ];
    let row = |vals: &[(&str, f64)]| {
        cols.iter()
            .map(|c| {
                vals.iter()
                    .find(|v| v.0 == *c)
                    .map_or(0.0, |v| v.1)
                    .to_string()
            })
            .collect::<Vec<_>>()
            .join("\t")
    };
    let vals = [
        ("pelvis_tx", 0.3),
        ("pelvis_ty", 0.95),
        ("pelvis_tz", 0.2),
        ("hip_flexion_r", 40.0),
        ("knee_angle_r", -60.0),
        ("hip_adduction_l", 10.0),
        ("arm_flex_r", 90.0),
        ("elbow_flex_r", 90.0),
    ];
    let text = format!(
        "gait\nversion=1\nnRows=1\nnColumns={}\ninDegrees=yes\nendheader\ntime\t{}\n0\t{}\n",
        cols.len() + 1,
        cols.join("\t"),
        row(&vals)
    );
    let table = parse_storage(&text, "g.mot").unwrap();
    let map = CoordinateMapping::default_for(&m, &table).unwrap();
    assert_eq!(map.unused_columns(&table), vec!["mtp_angle_r".to_string()]);
    let motion = map.apply(&m, &table).unwrap();
    let c = &motion.frames[0];
    // OpenSim (tx, ty, tz) = (0.3, 0.95, 0.2) is soma (0.3, -0.2, 0.95).
    assert!((c.p_OO1_0 - Vector3::new(0.3, -0.2, 0.95)).norm() < 1e-15);
    let mut d = Data::new(&m);
    update_positions_unchecked(&m, c, &mut d);
    let down = -Vector3::z();
    // Right thigh flexed 40 degrees: its axis (down in the reference) swings forward.
    let thigh = d.S_0K[11] * down;
    assert!(
        (thigh - Vector3::new(40f64.to_radians().sin(), 0.0, -40f64.to_radians().cos())).norm()
            < 1e-12
    );
    // Knee -60 (flexion in gait2392): the shank points 20 degrees backward of down.
    let shank = d.S_0K[12] * down;
    assert!(
        (shank - Vector3::new(-20f64.to_radians().sin(), 0.0, -20f64.to_radians().cos())).norm()
            < 1e-12
    );
    // Left hip adducted 10 degrees: the left thigh swings toward the right (-y).
    let lthigh = d.S_0K[14] * down;
    assert!(lthigh.y < -0.17 && lthigh.y > -0.18, "{lthigh}");
    // Right arm flexed 90: forward; elbow flexed 90: the forearm points up.
    assert!((d.S_0K[8] * down - Vector3::x()).norm() < 1e-12);
    assert!((d.S_0K[9] * down - Vector3::z()).norm() < 1e-12);
    // The left arm (no columns) stays in the reference posture.
    assert_eq!(c.S_JK[3], Matrix3::identity());
}

fn err_line(r: Result<impl std::fmt::Debug, ImportError>) -> (Option<usize>, String) {
    let e = r.unwrap_err();
    (e.line, e.message)
}

#[test]
fn storage_faults_name_the_line() {
    let ok = "version=1\nnRows=2\nnColumns=3\nendheader\ntime\ta\tb\n0\t1\t2\n0.1\t1\t2\n";
    assert!(parse_storage(ok, "f.mot").is_ok());
    let cases: Vec<(String, usize, &str)> = vec![
        (ok.replace("endheader\n", ""), 6, "endheader"),
        (ok.replace("0.1\t1\t2", "0.1\t1"), 7, "2 values"),
        (ok.replace("0.1\t1\t2", "0.1\t1\t2\t4"), 7, "4 values"),
        (
            ok.replace("0.1\t1\t2", "0.1\tNaN\t2"),
            7,
            "not a finite number",
        ),
        (ok.replace("0.1\t1\t2", "0.1\tx\t2"), 7, "not a number"),
        (ok.replace("0.1\t1\t2", "0\t1\t2"), 7, "increase strictly"),
        (ok.replace("0.1\t1\t2\n", ""), 6, "says 2 (truncated"),
        (ok.replace("nColumns=3", "nColumns=4"), 5, "says 4 columns"),
        (ok.replace("nRows=2", "nRows=two"), 2, "whole number"),
        (ok.replace("version=1", "inDegrees=maybe"), 1, "yes or no"),
        (ok.replace("time\ta", "t\ta"), 5, "starts with `time`"),
        (ok.replace("time\ta\tb", "time\ta\ta"), 5, "twice"),
        ("version=1\nendheader\n".to_string(), 2, "no column labels"),
        (
            "version=1\nendheader\ntime\ta\n".to_string(),
            3,
            "no data rows",
        ),
        (
            "x.mot\ndatacolumns 2\nrange 0\nendheader\n".to_string(),
            3,
            "range",
        ),
    ];
    for (text, line, what) in cases {
        let (l, msg) = err_line(parse_storage(&text, "f.mot"));
        assert_eq!(l, Some(line), "{what}: {msg}");
        assert!(msg.contains(what), "expected `{what}` in `{msg}`");
    }
    // Display names the file and the line.
    let e = parse_storage(&ok.replace("0.1\t1\t2", "0.1\t1"), "dir/f.mot").unwrap_err();
    assert!(e.to_string().starts_with("dir/f.mot:7: "), "{e}");
}

#[test]
fn mapping_faults_name_the_line() {
    let m = model();
    let table = parse_storage("endheader\ntime\ttilt\tknee\n0\t1\t2\n", "f.mot").unwrap();
    let good = "[root]\nx = \"tilt\"\n\n[[joint]]\njoint = \"right_knee\"\nrotations = [{ column = \"knee\", axis = \"-y\" }]\n";
    let motion = CoordinateMapping::parse(good, "map.toml")
        .unwrap()
        .apply(&m, &table)
        .unwrap();
    assert!(
        (motion.frames[0].S_JK[12] - Axis::Y.rotation_matrix(-2f64.to_radians()))
            .abs()
            .max()
            < 1e-15
    );
    let cases = [
        (
            good.replace("right_knee", "right_knee_x"),
            4,
            "not a joint of model",
        ),
        (
            good.replace("column = \"knee\"", "column = \"kne\""),
            4,
            "column `kne` is not in the file",
        ),
        (good.replace("\"-y\"", "\"w\""), 6, "axis `w`"),
        (
            good.replace("x = \"tilt\"", "x = \"tx\""),
            1,
            "root: column `tx`",
        ),
        (good.replace("rotations", "rotation"), 6, "unknown field"),
        (
            good.replace("joint = \"right_knee\"", "joint = 3"),
            5,
            "invalid type",
        ),
    ];
    for (text, line, what) in cases {
        let r = CoordinateMapping::parse(&text, "map.toml").and_then(|mp| mp.apply(&m, &table));
        let e = r.unwrap_err();
        assert_eq!(
            (e.file.as_str(), e.line),
            ("map.toml", Some(line)),
            "{what}: {e}"
        );
        assert!(e.message.contains(what), "expected `{what}` in `{e}`");
    }
    // Columns neither soma's nor OpenSim's: asks for a mapping, at the labels line.
    let e = CoordinateMapping::default_for(&m, &table).unwrap_err();
    assert_eq!((e.file.as_str(), e.line), ("f.mot", Some(2)));
    assert!(e.message.contains("give a mapping file"));
}

// ------------------------------------------------------------------------------------------
// BVH
// ------------------------------------------------------------------------------------------

const ORDERS: [[Axis; 3]; 6] = [
    [Axis::Z, Axis::X, Axis::Y],
    [Axis::X, Axis::Y, Axis::Z],
    [Axis::Y, Axis::Z, Axis::X],
    [Axis::Z, Axis::Y, Axis::X],
    [Axis::X, Axis::Z, Axis::Y],
    [Axis::Y, Axis::X, Axis::Z],
];

fn axis_name(a: Axis) -> &'static str {
    match a {
        Axis::X => "X",
        Axis::Y => "Y",
        Axis::Z => "Z",
    }
}

/// A BVH joint of the synthetic skeleton: name, parent index, offset in soma axes (m), the
/// soma body it carries (0 none), the rest correction C (soma axes).
struct SynJoint {
    name: &'static str,
    parent: Option<usize>,
    offset: Vector3<f64>,
    body: usize,
    c: Matrix3<f64>,
    end: Option<Vector3<f64>>,
}

/// A CMU-named skeleton built from soma's model, arms in a T-pose.
fn synthetic_skeleton(m: &Model) -> Vec<SynJoint> {
    let xi = |k: usize| m.body(k).unwrap().p_OjOk_J;
    let len = |k: usize| xi(k).norm();
    let left = Axis::X.rotation_matrix(std::f64::consts::FRAC_PI_2);
    let right = Axis::X.rotation_matrix(-std::f64::consts::FRAC_PI_2);
    let i = Matrix3::identity();
    let z = Vector3::zeros();
    let foot = m.body(17).unwrap().p_OkGk_K.normalize() * 0.15;
    let mut v = Vec::new();
    let mut add = |name, parent: Option<usize>, offset, body, c, end| {
        v.push(SynJoint {
            name,
            parent,
            offset,
            body,
            c,
            end,
        });
        v.len() - 1
    };
    let hips = add("Hips", None, z, 1, i, None);
    let lb = add("LowerBack", Some(hips), z, 0, i, None);
    let sp = add("Spine", Some(lb), xi(2), 2, i, None);
    let sp1 = add("Spine1", Some(sp), xi(3), 3, i, None);
    let neck = add("Neck", Some(sp1), xi(7), 7, i, None);
    let n1 = add("Neck1", Some(neck), xi(8) * 0.5, 0, i, None);
    add(
        "Head",
        Some(n1),
        xi(8) * 0.5,
        8,
        i,
        Some(Vector3::new(0.0, 0.0, 0.2)),
    );
    for (side, sh, arm, fore, hand, c, s) in [
        (
            "L",
            "LeftShoulder",
            "LeftArm",
            "LeftForeArm",
            "LeftHand",
            left,
            1.0,
        ),
        (
            "R",
            "RightShoulder",
            "RightArm",
            "RightForeArm",
            "RightHand",
            right,
            -1.0,
        ),
    ] {
        let k = if side == "L" { 4 } else { 9 };
        let a = add(sh, Some(sp1), xi(k) * 0.5, 0, i, None);
        let b = add(arm, Some(a), xi(k) * 0.5, k, c, None);
        let f = add(
            fore,
            Some(b),
            Vector3::new(0.0, s * len(k + 1), 0.0),
            k + 1,
            c,
            None,
        );
        add(
            hand,
            Some(f),
            Vector3::new(0.0, s * len(k + 2), 0.0),
            k + 2,
            c,
            Some(Vector3::new(0.0, s * 0.1, 0.0)),
        );
    }
    for (hj, up, leg, ft, toe, k) in [
        (
            "LHipJoint",
            "LeftUpLeg",
            "LeftLeg",
            "LeftFoot",
            "LeftToeBase",
            15,
        ),
        (
            "RHipJoint",
            "RightUpLeg",
            "RightLeg",
            "RightFoot",
            "RightToeBase",
            12,
        ),
    ] {
        let a = add(hj, Some(hips), xi(k) * 0.5, 0, i, None);
        let b = add(up, Some(a), xi(k) * 0.5, k, i, None);
        let c = add(leg, Some(b), xi(k + 1), k + 1, i, None);
        let d = add(ft, Some(c), xi(k + 2), k + 2, i, None);
        add(toe, Some(d), foot, 0, i, Some(Vector3::new(0.05, 0.0, 0.0)));
    }
    v
}

/// soma axes to the default BVH file axes (Y up, Z forward, X left): (x, y, z) -> (y, z, x).
fn to_file(v: &Vector3<f64>) -> Vector3<f64> {
    Vector3::new(v.y, v.z, v.x)
}

/// Write a BVH (cm, default axes) of a soma motion on the synthetic skeleton; joint j's
/// rotation channels in order `ORDERS[(j + shift) % 6]`.
fn synthetic_bvh(m: &Model, motion: &Motion, shift: usize) -> String {
    let sk = synthetic_skeleton(m);
    let a = BvhAxes::default().to_soma();
    let mut s = String::from("HIERARCHY\n");
    fn write(s: &mut String, sk: &[SynJoint], j: usize, depth: usize, shift: usize) {
        let pad = "  ".repeat(depth);
        let kw = if j == 0 { "ROOT" } else { "JOINT" };
        let o = to_file(&sk[j].offset) * 100.0;
        let ord = ORDERS[(j + shift) % 6];
        let rot: Vec<String> = ord
            .iter()
            .map(|x| format!("{}rotation", axis_name(*x)))
            .collect();
        let pos = if j == 0 {
            "Xposition Yposition Zposition "
        } else {
            ""
        };
        let n = if j == 0 { 6 } else { 3 };
        s.push_str(&format!(
            "{pad}{kw} {}\n{pad}{{\n{pad}  OFFSET {} {} {}\n{pad}  CHANNELS {n} {pos}{}\n",
            sk[j].name,
            o.x,
            o.y,
            o.z,
            rot.join(" ")
        ));
        for c in (0..sk.len()).filter(|&c| sk[c].parent == Some(j)) {
            write(s, sk, c, depth + 1, shift);
        }
        if let Some(e) = sk[j].end {
            let e = to_file(&e) * 100.0;
            s.push_str(&format!(
                "{pad}  End Site\n{pad}  {{\n{pad}    OFFSET {} {} {}\n{pad}  }}\n",
                e.x, e.y, e.z
            ));
        }
        s.push_str(&format!("{pad}}}\n"));
    }
    write(&mut s, &sk, 0, 0, shift);
    // Channel order of the file: depth-first, as written.
    let mut order = Vec::new();
    fn visit(sk: &[SynJoint], j: usize, order: &mut Vec<usize>) {
        order.push(j);
        for c in (0..sk.len()).filter(|&c| sk[c].parent == Some(j)) {
            visit(sk, c, order);
        }
    }
    visit(&sk, 0, &mut order);
    s.push_str(&format!(
        "MOTION\nFrames: {}\nFrame Time: 0.01\n",
        motion.frames.len()
    ));
    for c in &motion.frames {
        let mut d = Data::new(m);
        update_positions_unchecked(m, c, &mut d);
        // Global orientation of each BVH joint, soma axes.
        let mut g = vec![Matrix3::identity(); sk.len()];
        for &j in &order {
            g[j] = if sk[j].body > 0 {
                d.S_0K[sk[j].body - 1] * sk[j].c.transpose()
            } else {
                sk[j].parent.map_or(Matrix3::identity(), |p| g[p])
            };
        }
        let mut row = Vec::new();
        for &j in &order {
            if j == 0 {
                let p = to_file(&c.p_OO1_0) * 100.0;
                row.extend([p.x, p.y, p.z]);
            }
            let local = sk[j].parent.map_or(g[j], |p| g[p].transpose() * g[j]);
            let lb = a.transpose() * local * a;
            let ord = ORDERS[(j + shift) % 6];
            let seq = Sequence::from_axes(ord).unwrap();
            let ang = angles_from_matrix(seq, Convention::BodyFixed, &lb).unwrap();
            row.extend(ang.iter().map(|v| v.to_degrees()));
        }
        let r: Vec<String> = row.iter().map(|v| format!("{v:e}")).collect();
        s.push_str(&r.join(" "));
        s.push('\n');
    }
    s
}

#[test]
fn bvh_of_a_known_motion_imports_back_in_every_channel_order() {
    let m = model();
    let motion = known_motion(&m, 12);
    for shift in 0..6 {
        let text = synthetic_bvh(&m, &motion, shift);
        let b = parse_bvh(&text, "syn.bvh").unwrap();
        assert_eq!(b.frames.len(), 12);
        let back = SkeletonMapping::cmu()
            .apply(&m, &b, 0.01, BvhAxes::default())
            .unwrap();
        let d = max_rotation_difference(&motion, &back);
        assert!(d < 1e-12, "channel order shift {shift}: difference {d}");
        assert!((back.time_s[11] - 0.11).abs() < 1e-15);
    }
}

#[test]
fn bvh_other_axes_option() {
    // The same file with its axes relabelled (Z up, X forward: soma's own) imports the same
    // when told so.
    let m = model();
    let motion = known_motion(&m, 3);
    let text = synthetic_bvh(&m, &motion, 0);
    let b = parse_bvh(&text, "syn.bvh").unwrap();
    let default = SkeletonMapping::cmu()
        .apply(&m, &b, 0.01, BvhAxes::default())
        .unwrap();
    assert!(max_rotation_difference(&motion, &default) < 1e-12);
    // With wrong axes the posture differs (the option is used).
    let wrong = SkeletonMapping::cmu()
        .apply(&m, &b, 0.01, BvhAxes::parse("z", "x").unwrap())
        .unwrap();
    assert!(max_rotation_difference(&motion, &wrong) > 0.1);
    assert!(BvhAxes::parse("y", "-y").is_none());
    assert!(BvhAxes::parse("q", "x").is_none());
    let a = BvhAxes::parse("z", "-y").unwrap().to_soma();
    assert!((a.determinant() - 1.0).abs() < 1e-15);
}

#[test]
fn cmu_fixture_imports_with_the_default_mapping() {
    let m = model();
    let text = include_str!("../../../tests/fixtures/cmu-like.bvh");
    let b = parse_bvh(text, "cmu-like.bvh").unwrap();
    assert_eq!(b.frames.len(), 3);
    assert_eq!(b.joints.len(), 31);
    // CMU files are in inches-like units: ~0.056 m per unit makes a 1.7 m body.
    let motion = SkeletonMapping::cmu()
        .apply(&m, &b, 0.056444, BvhAxes::default())
        .unwrap();
    motion.validate(&m).unwrap();
    let mut d = Data::new(&m);
    // Frame 1 is the T-pose (all rotations zero): the arms point sideways, the legs down.
    update_positions_unchecked(&m, &motion.frames[0], &mut d);
    let down = -Vector3::z();
    let larm = d.S_0K[3] * down;
    let rarm = d.S_0K[8] * down;
    assert!(larm.y > 0.99 && rarm.y < -0.99, "{larm} {rarm}");
    // The right thigh lies along its rest-pose bone, RightUpLeg -> RightLeg, (-2.59502,
    // -7.12977, 0) in the file: soma (0, -2.59502, -7.12977), normalized.
    let bone = Vector3::new(0.0, -2.59502, -7.12977).normalize();
    assert!((d.S_0K[11] * down - bone).norm() < 1e-12);
    // Root: Hips position (0, 17.8, 0) units -> soma z = 17.8 * 0.056444 m.
    assert!((motion.frames[0].p_OO1_0.z - 17.8 * 0.056444).abs() < 1e-12);
    // Frame 3 bends the left elbow 80 degrees about the file's Y axis (soma's up in the
    // T-pose): the forearm turns forward, 10 degrees short of straight ahead. (90 degrees
    // would be the Bryant singularity of the elbow, beta = -90 degrees.)
    update_positions_unchecked(&m, &motion.frames[2], &mut d);
    let fore = d.S_0K[4] * down;
    let a = 80f64.to_radians();
    assert!(
        (fore - Vector3::new(a.sin(), a.cos(), 0.0)).norm() < 1e-12,
        "{fore}"
    );
}

#[test]
fn bvh_faults_name_the_line() {
    let ok = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT Spine\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\nMOTION\nFrames: 2\nFrame Time: 0.0333\n0 90 0 0 0 0 0 0 0\n0 90 0 1 2 3 4 5 6\n";
    assert!(parse_bvh(ok, "f.bvh").is_ok());
    let cases: Vec<(String, usize, &str)> = vec![
        (
            ok.replace("4 5 6\n", "4 5\n"),
            20,
            "8 values, but the hierarchy has 9 channels",
        ),
        (ok.replace("4 5 6\n", "4 5 6 7\n"), 20, "10 values"),
        (
            ok.replace("0 90 0 1 2 3 4 5 6\n", ""),
            19,
            "1 frames, but `Frames: 2`",
        ),
        (ok.replace("4 5 6", "4 nan 6"), 20, "channel 8 (Spine)"),
        (ok.replace("Frames: 2", "Frames: 1"), 20, "more frames"),
        (
            ok.replace("Frame Time: 0.0333", "Frame Time: -1"),
            18,
            "positive number",
        ),
        (
            ok.replace("Frames: 2", "Frame: 2"),
            17,
            "expected `Frames:`",
        ),
        (
            ok.replace("CHANNELS 3 Zrotation", "CHANNELS 3 Wrotation"),
            9,
            "`Wrotation` is not a channel",
        ),
        (
            ok.replace("CHANNELS 3", "CHANNELS 2"),
            9,
            "expected JOINT, End Site",
        ),
        (
            ok.replace(
                "CHANNELS 3 Zrotation Xrotation Yrotation",
                "CHANNELS 3 Zrotation Zrotation Yrotation",
            ),
            9,
            "twice",
        ),
        (
            ok.replace("OFFSET 0 10 0", "OFFSET 0 NaN 0"),
            8,
            "OFFSET of Spine",
        ),
        (ok.replace("JOINT Spine", "JOINT Hips"), 6, "defined twice"),
        (ok.replace("ROOT", "RUT"), 2, "expected `ROOT`"),
        (ok.replace("MOTION\n", ""), 19, "no MOTION"),
        (ok.replace("}\nMOTION", "MOTION"), 15, "ends where"),
        (ok.replace("CHANNELS 3", "CHANNELS 7"), 9, "at most 6"),
    ];
    for (text, line, what) in cases {
        let e = parse_bvh(&text, "f.bvh").unwrap_err();
        assert_eq!(e.line, Some(line), "{what}: {e}");
        assert!(e.message.contains(what), "expected `{what}` in `{e}`");
    }
    // Mapping faults: a skeleton without the CMU names, bad scale, bad mapping file.
    let m = model();
    let b = parse_bvh(ok, "f.bvh").unwrap();
    let e = SkeletonMapping::cmu()
        .apply(&m, &b, 1.0, BvhAxes::default())
        .unwrap_err();
    assert!(
        e.message.contains("no joint `Spine1`") && e.file == "f.bvh",
        "{e}"
    );
    let map = "[[segment]]\njoint = \"pelvis\"\nbvh = \"Hips\"\n[[segment]]\njoint = \"lumbar\"\nbvh = \"Spine\"\ntoward = \"end\"\n";
    let mp = SkeletonMapping::parse(map, "s.toml").unwrap();
    let motion = mp.apply(&m, &b, 0.01, BvhAxes::default()).unwrap();
    assert_eq!(motion.frames.len(), 2);
    assert!(matches!(
        mp.apply(&m, &b, 0.0, BvhAxes::default()),
        Err(ImportError { line: None, .. })
    ));
    for (text, line, what) in [
        (
            map.replace("\"Spine\"\ntoward", "\"Spin\"\ntoward"),
            4,
            "no joint `Spin`",
        ),
        (
            map.replace("\"lumbar\"", "\"lumbr\""),
            4,
            "not a joint of model",
        ),
        (
            map.replace("\"end\"", "\"Hips\""),
            4,
            "not a BVH joint below",
        ),
        (
            map.replace("toward = \"end\"", "align = \"up\""),
            4,
            "align `up`",
        ),
        (
            map.replace("toward = \"end\"", "toward = \"end\"\nalign = \"lower\""),
            4,
            "not both",
        ),
        (
            map.replace("bvh = \"Hips\"", "bvh = \"Hips\"\nfoo = 1"),
            4,
            "unknown field",
        ),
    ] {
        let e = SkeletonMapping::parse(&text, "s.toml")
            .and_then(|mp| mp.apply(&m, &b, 0.01, BvhAxes::default()))
            .unwrap_err();
        assert_eq!(
            (e.file.as_str(), e.line),
            ("s.toml", Some(line)),
            "{what}: {e}"
        );
        assert!(e.message.contains(what), "expected `{what}` in `{e}`");
    }
}

#[test]
fn load_motion_picks_the_format_and_reports_files() {
    let m = model();
    let dir = std::env::temp_dir().join(format!("soma-import-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let motion = known_motion(&m, 5);
    let p = dir.join("a.sto");
    std::fs::write(&p, soma_mot_text(&m, &motion, "version=1\n")).unwrap();
    let back = load_motion(&m, &p, &ImportOptions::default()).unwrap();
    assert!(max_rotation_difference(&motion, &back) < 1e-13);
    let p = dir.join("a.bvh");
    std::fs::write(&p, synthetic_bvh(&m, &motion, 2)).unwrap();
    let opts = ImportOptions {
        scale: 0.01,
        ..ImportOptions::default()
    };
    let back = load_motion(&m, &p, &opts).unwrap();
    assert!(max_rotation_difference(&motion, &back) < 1e-12);
    let e = load_motion(&m, &dir.join("a.txt"), &opts).unwrap_err();
    assert!(e.message.contains("cannot tell the motion format"));
    let e = load_motion(&m, &dir.join("missing.mot"), &opts).unwrap_err();
    assert!(e.message.contains("cannot read"));
    let p = dir.join("bin.mot");
    std::fs::write(&p, b"version=1\n\xff\xfe\n").unwrap();
    let e = load_motion(&m, &p, &opts).unwrap_err();
    assert_eq!(e.line, Some(2));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ------------------------------------------------------------------------------------------
// C3D
// ------------------------------------------------------------------------------------------

/// The c3d.org sample 02 file `pc_int.c3d` (Vicon 370 / AMASS, Intel integer format; the
/// public C3D sample files, as kept in the c3dio crate's repository): 36 markers, frames 1 to
/// 89.
const PC_INT: &[u8] = include_bytes!("../../../tests/fixtures/c3d-org-sample02-pc_int.c3d");

#[test]
fn c3d_sample_file_reads() {
    let mk = c3d::parse_c3d(PC_INT, "pc_int.c3d").unwrap();
    assert_eq!(mk.labels.len(), 36);
    assert_eq!(mk.positions.len(), 89);
    assert_eq!(mk.first_frame, 1);
    assert!(mk.rate_hz > 0.0);
    let seen = mk.visible_counts();
    assert!(seen.iter().any(|&c| c > 0));
    // Positions in metres: a lab of a few metres, not millimetres.
    let far = mk
        .positions
        .iter()
        .flatten()
        .flatten()
        .fold(0.0f64, |m, v| m.max(v.norm()));
    assert!(far > 0.1 && far < 20.0, "{far} m");
    let csv = mk.to_csv();
    assert_eq!(csv.lines().count(), 90);
    assert!(csv.starts_with(&format!("frame,time_s,{}.x_m", mk.labels[0])));
    let trc = mk.to_trc("pc_int.trc");
    assert!(trc.lines().nth(2).unwrap().contains("\t89\t36\tm\t"));
    // Truncated and garbage files are errors, not panics.
    for cut in [0, 10, 511, 600, 2000, PC_INT.len() / 2] {
        match c3d::parse_c3d(&PC_INT[..cut], "cut.c3d") {
            Err(e) => assert_eq!(e.file, "cut.c3d"),
            Ok(m) => panic!("cut at {cut}: read {} frames", m.positions.len()),
        }
    }
    assert!(c3d::parse_c3d(b"not a c3d file at all", "x.c3d").is_err());
}

/// Found by fuzzing (fuzz/regressions/c3d/header-frames-times-points-beyond-file.c3d): a
/// header claiming 22 786 frames of 16 420 points in a 7 kB file made c3dio allocate 2 GB.
#[test]
fn c3d_header_frames_times_points_beyond_the_file_is_an_error() {
    let mut bytes = PC_INT.to_vec();
    bytes[2..4].copy_from_slice(&16420u16.to_le_bytes());
    bytes[8..10].copy_from_slice(&22785u16.to_le_bytes());
    let start = std::time::Instant::now();
    let e = c3d::parse_c3d(&bytes, "big.c3d").unwrap_err();
    assert!(start.elapsed().as_secs_f64() < 0.1);
    assert_eq!(e.file, "big.c3d");
    assert!(e.message.contains("16420 points"), "{}", e.message);
    assert!(e.message.contains("truncated"), "{}", e.message);
    // The header's last frame before its first.
    let mut bytes = PC_INT.to_vec();
    bytes[6..8].copy_from_slice(&5u16.to_le_bytes());
    bytes[8..10].copy_from_slice(&4u16.to_le_bytes());
    let e = c3d::parse_c3d(&bytes, "back.c3d").unwrap_err();
    assert!(
        e.message
            .contains("last frame 4 is before its first frame 5"),
        "{}",
        e.message
    );
    // The sample file itself still fits its header.
    assert_eq!(
        c3d::parse_c3d(PC_INT, "pc_int.c3d")
            .unwrap()
            .positions
            .len(),
        89
    );
}
