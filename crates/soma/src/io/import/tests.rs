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
    load_builtin("huston-male-50").unwrap()
}

/// A deterministic motion: every joint moves on its own sinusoids (up to ~40 degrees).
pub(super) fn known_motion(m: &Model, frames: usize) -> Motion {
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

pub(super) fn max_rotation_difference(a: &Motion, b: &Motion) -> f64 {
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
    // A row count that differs from the rows read, every row complete: a warning.
    for (text, what) in [
        (
            ok.replace("0.1\t1\t2\n", ""),
            "1 data rows, every one complete, but the header (line 2) says 2 (truncated file?)",
        ),
        (
            ok.replace("nRows=2", "nRows=5"),
            "2 data rows, every one complete, but the header (line 2) says 5",
        ),
        (
            ok.replace("nRows=2", "nRows=1"),
            "says 1: the 2 rows are read",
        ),
    ] {
        let t = parse_storage(&text, "f.mot").unwrap();
        assert_eq!(t.warnings.len(), 1, "{what}");
        assert!(t.warnings[0].contains(what), "{}", t.warnings[0]);
    }
    assert!(parse_storage(ok, "f.mot").unwrap().warnings.is_empty());
    // Display names the file and the line.
    let e = parse_storage(&ok.replace("0.1\t1\t2", "0.1\t1"), "dir/f.mot").unwrap_err();
    assert!(e.to_string().starts_with("dir/f.mot:7: "), "{e}");
}

#[test]
fn storage_range_nan_is_an_error() {
    for range in ["range 0 NaN", "range inf 1", "range 0 x"] {
        let text = format!("x.mot\ndatacolumns 2\n{range}\nendheader\ntime\ta\n0\t1\n");
        let (l, msg) = err_line(parse_storage(&text, "f.mot"));
        assert_eq!(l, Some(3), "{range}: {msg}");
        assert!(msg.contains("two finite numbers"), "{msg}");
    }
}

#[test]
fn storage_60000_columns_read_and_a_repeat_is_found() {
    // The duplicate-label check was a scan of all labels per label (quadratic).
    let n = 60_000;
    let labels: Vec<String> = (0..n).map(|i| format!("c{i}")).collect();
    let text = format!(
        "version=1\nendheader\ntime\t{}\n0\t{}\n",
        labels.join("\t"),
        vec!["1"; n].join("\t")
    );
    let t = parse_storage(&text, "wide.mot").unwrap();
    assert_eq!(t.labels.len(), n + 1);
    let dup = text.replacen("\tc59999\n", "\tc17\n", 1);
    let (l, msg) = err_line(parse_storage(&dup, "wide.mot"));
    assert_eq!(l, Some(3));
    assert!(
        msg.contains("the column label `c17` appears twice"),
        "{msg}"
    );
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
        (good.replace("\"-y\"", "\"w\""), 6, "axis `w`"),
        (
            good.replace("x = \"tilt\"", "x = \"tx\"")
                .replace("column = \"knee\"", "column = \"kne\""),
            1,
            "none of the mapping's columns is in the file (its labels are on line 2; missing: tx (root x, m), kne (right_knee, deg))",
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
    // A column the file lacks is taken as 0, with a warning naming it.
    for (text, what) in [
        (
            good.replace("column = \"knee\"", "column = \"kne\""),
            "1 column(s) of the mapping not in the file, taken as 0: kne (right_knee, deg)",
        ),
        (
            good.replace("x = \"tilt\"", "x = \"tx\""),
            "1 column(s) of the mapping not in the file, taken as 0: tx (root x, m)",
        ),
    ] {
        let (mo, w) = CoordinateMapping::parse(&text, "map.toml")
            .unwrap()
            .apply_with_warnings(&m, &table)
            .unwrap();
        assert_eq!(w, vec![what.to_string()]);
        mo.validate(&m).unwrap();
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
pub(super) fn synthetic_bvh(m: &Model, motion: &Motion, shift: usize) -> String {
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

/// A one-joint BVH with `frames_line` as its `Frames:` line and two frames of data.
fn small_bvh(frames_line: &str, frame_time: &str) -> String {
    format!("HIERARCHY\nROOT Hips\n{{\n  OFFSET 0 0 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {{\n    OFFSET 0 5 0\n  }}\n}}\nMOTION\n{frames_line}\nFrame Time: {frame_time}\n1 2 3\n4 5 6\n")
}

/// A chain of `depth` joints, each the child of the one before, one channel each.
fn deep_bvh(depth: usize) -> String {
    let mut s = String::from("HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for i in 1..depth {
        s.push_str(&format!(
            "JOINT J{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"
        ));
    }
    s.push_str(&"}\n".repeat(depth));
    s.push_str(&format!(
        "MOTION\nFrames: 1\nFrame Time: 0.01\n{}\n",
        "0 ".repeat(depth)
    ));
    s
}

#[test]
fn bvh_frames_count_overflow_is_an_error() {
    let e = parse_bvh(&small_bvh("Frames: 18446744073709551615", "0.01"), "f.bvh").unwrap_err();
    assert_eq!(e.line, Some(15), "{e}");
    assert!(
        e.message
            .contains("2 frames, but `Frames: 18446744073709551615`"),
        "{e}"
    );
    // One past usize::MAX is not a count.
    let e = parse_bvh(&small_bvh("Frames: 18446744073709551616", "0.01"), "f.bvh").unwrap_err();
    assert_eq!(e.line, Some(12), "{e}");
    assert!(e.message.contains("is not a count"), "{e}");
}

#[test]
fn bvh_frames_count_four_billion_is_an_error() {
    let e = parse_bvh(&small_bvh("Frames: 4000000000", "0.01"), "f.bvh").unwrap_err();
    assert!(e.message.contains("says more (truncated file?)"), "{e}");
    // The count is still honoured when it is right.
    assert_eq!(
        parse_bvh(&small_bvh("Frames: 2", "0.01"), "f.bvh")
            .unwrap()
            .frames
            .len(),
        2
    );
}

#[test]
fn bvh_30000_joints_deep_is_an_error() {
    let e = parse_bvh(&deep_bvh(30_000), "deep.bvh").unwrap_err();
    // Line of the JOINT keyword that would be joint MAX_BVH_DEPTH + 1: 5 header lines, then
    // 4 lines per joint.
    assert_eq!(e.line, Some(6 + 4 * (bvh::MAX_BVH_DEPTH - 1)), "{e}");
    assert!(e.message.contains("nested more than 256 deep"), "{e}");
    // At the limit it reads, and so does the root-to-leaf walk over it.
    let b = parse_bvh(&deep_bvh(bvh::MAX_BVH_DEPTH), "deep.bvh").unwrap();
    assert_eq!(b.joints.len(), bvh::MAX_BVH_DEPTH);
    let g = b.globals(0);
    assert!((g[bvh::MAX_BVH_DEPTH - 1].1.y - 255.0).abs() < 1e-12);
}

#[test]
fn bvh_30000_sibling_joints_read_and_a_repeat_is_found() {
    // The duplicate-name check was a scan of all joints per joint (quadratic).
    let n = 30_000;
    let mut s = String::from("HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for i in 0..n {
        s.push_str(&format!("JOINT J{i}\n{{\nOFFSET 0 1 0\nCHANNELS 0\n}}\n"));
    }
    s.push_str("}\nMOTION\nFrames: 1\nFrame Time: 0.01\n30\n");
    let b = parse_bvh(&s, "wide.bvh").unwrap();
    assert_eq!(b.joints.len(), n + 1);
    assert_eq!(b.joints[n].parent, Some(0));
    let dup = s.replace("JOINT J29999", "JOINT J7");
    let e = parse_bvh(&dup, "wide.bvh").unwrap_err();
    assert!(e.message.contains("joint `J7` is defined twice"), "{e}");
}

#[test]
fn bvh_frame_time_overflow_is_an_error() {
    // Two frames end at 1e308 s: still a number.
    assert!(parse_bvh(&small_bvh("Frames: 2", "1e308"), "f.bvh").is_ok());
    let mut frames = small_bvh("Frames: 3", "1e308");
    frames.push_str("7 8 9\n");
    let e = parse_bvh(&frames, "f.bvh").unwrap_err();
    assert_eq!(e.line, Some(13), "{e}");
    assert!(
        e.message
            .contains("Frame Time: 1e308 s over 3 frames ends past"),
        "{e}"
    );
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

/// `PC_INT` with `patch` applied at byte offsets.
fn pc_int_with(patch: &[(usize, &[u8])]) -> Vec<u8> {
    let mut b = PC_INT.to_vec();
    for (at, bytes) in patch {
        b[*at..*at + bytes.len()].copy_from_slice(bytes);
    }
    b
}

/// The error message of reading `bytes` as a C3D file.
fn c3d_error(bytes: &[u8]) -> String {
    let e = c3d::parse_c3d(bytes, "h.c3d").unwrap_err();
    assert_eq!((e.file.as_str(), e.line), ("h.c3d", None), "{e}");
    e.message
}

#[test]
fn c3d_parameter_block_0_is_an_error() {
    let m = c3d_error(&pc_int_with(&[(0, &[0])]));
    assert!(
        m.contains("starts at block 0; it must be block 2 or later"),
        "{m}"
    );
    let m = c3d_error(&pc_int_with(&[(0, &[1])]));
    assert!(m.contains("starts at block 1;"), "{m}");
    let m = c3d_error(&pc_int_with(&[(0, &[200])]));
    assert!(
        m.contains("(block 200) starts past the end of the file"),
        "{m}"
    );
}

#[test]
fn c3d_data_block_0_is_an_error() {
    // Header word 9 (bytes 17-18): the data start block; the parameter section is blocks 2
    // to 12 in this file.
    for d in [0u16, 1, 2] {
        let m = c3d_error(&pc_int_with(&[(16, &d.to_le_bytes())]));
        assert!(
            m.contains(&format!(
                "starts at block {d}, before the end of the parameter section (blocks 2 to 12)"
            )),
            "{d}: {m}"
        );
    }
    // A data section that starts inside the parameter section's last block leaves the
    // parameters to that block (as Kistler.c3d of ezc3d's tests is read): here a record then
    // runs past it.
    let m = c3d_error(&pc_int_with(&[(16, &12u16.to_le_bytes())]));
    assert!(
        m.contains("the parameter record at byte 5574: parameter LABELS: its dimensions give more data than the file holds"),
        "{m}"
    );
    let m = c3d_error(&pc_int_with(&[(16, &u16::MAX.to_le_bytes())]));
    assert!(m.contains("(block 65535) starts past the end"), "{m}");
}

#[test]
fn c3d_header_frames_beyond_the_data_are_an_error() {
    // 65535 markers in 65535 frames (the header's words and POINT:USED and POINT:FRAMES,
    // bytes 5019 and 5057): a 100 GB table, were it sized from the counts.
    let m = c3d_error(&pc_int_with(&[
        (2, &u16::MAX.to_le_bytes()),
        (6, &1u16.to_le_bytes()),
        (8, &u16::MAX.to_le_bytes()),
        (5018, &u16::MAX.to_le_bytes()),
        (5056, &u16::MAX.to_le_bytes()),
    ]));
    assert!(
        m.contains("frames 1 to 65535 (65535 frames of 524408 bytes), but the data section holds 37376 bytes"),
        "{m}"
    );
    let m = c3d_error(&pc_int_with(&[(6, &90u16.to_le_bytes())]));
    assert!(
        m.contains("the last frame 89 is before the first 90"),
        "{m}"
    );
    // No markers and no analog channels, in the header and in POINT:USED and ANALOG:USED.
    let m = c3d_error(&pc_int_with(&[
        (2, &[0, 0]),
        (4, &[0, 0]),
        (5018, &[0, 0]),
        (5172, &[0, 0]),
    ]));
    assert!(
        m.contains("0 markers and 0 analog samples per frame"),
        "{m}"
    );
    let m = c3d_error(&pc_int_with(&[(1, &[0x51])]));
    assert!(m.contains("not the C3D key 0x50"), "{m}");
    let m = c3d_error(&PC_INT[..511]);
    assert!(
        m.contains("511 bytes: shorter than the 512-byte C3D header"),
        "{m}"
    );
}

#[test]
fn c3d_analog_counts_that_disagree_are_an_error() {
    // No analog samples per frame in the header, but ANALOG:USED 16 channels of 4 samples:
    // the parser would size its analog table from the parameters and then index past the
    // frame.
    let m = c3d_error(&pc_int_with(&[(4, &[0, 0])]));
    assert!(
        m.contains("the header's 0 analog samples per frame are not ANALOG:USED 16 times the 4 samples per channel"),
        "{m}"
    );
    let m = c3d_error(&pc_int_with(&[(18, &u16::MAX.to_le_bytes())]));
    assert!(m.contains("not ANALOG:USED 16 times the 65535"), "{m}");
}

#[test]
fn c3d_point_frames_of_1e30_is_an_error() {
    // POINT:FRAMES (its type at byte 5055, its data at 5057, 1-based) made a REAL 1e30.
    let mut patch: Vec<(usize, &[u8])> = vec![(5054, &[4])];
    let v = 1e30f32.to_le_bytes();
    patch.push((5056, &v));
    let m = c3d_error(&pc_int_with(&patch));
    assert!(m.contains("POINT:FRAMES 1e30 is not a frame count"), "{m}");
}

/// `PC_INT` with a TRIAL group and its ACTUAL_START_FIELD / ACTUAL_END_FIELD (low word, high
/// word) appended to the parameter section, where its last record ends (byte 5749).
fn trial(start: [i16; 2], end: [i16; 2]) -> Vec<u8> {
    let mut rec: Vec<u8> = vec![5, (-6i8) as u8];
    rec.extend(b"TRIAL");
    rec.extend([3, 0, 0]);
    for (name, v) in [("ACTUAL_START_FIELD", start), ("ACTUAL_END_FIELD", end)] {
        rec.extend([name.len() as u8, 6]);
        rec.extend(name.as_bytes());
        rec.extend([10, 0, 2, 1, 2]);
        rec.extend(v[0].to_le_bytes());
        rec.extend(v[1].to_le_bytes());
        rec.push(0);
    }
    pc_int_with(&[(5748, &rec)])
}

#[test]
fn c3d_actual_end_field_before_start_is_an_error() {
    let m = c3d_error(&trial([100, 0], [5, 0]));
    assert!(
        m.contains("TRIAL:ACTUAL_END_FIELD 5 is before TRIAL:ACTUAL_START_FIELD 100"),
        "{m}"
    );
    // In order, the file reads (its 89 frames).
    let mk = c3d::parse_c3d(&trial([1, 0], [89, 0]), "t.c3d").unwrap();
    assert_eq!(mk.positions.len(), 89);
}

#[test]
fn c3d_actual_end_field_past_65535_reads() {
    // ACTUAL_END_FIELD's high word 2: field 131072 (c3dio overflowed its 16-bit product and
    // panicked here); the frames are POINT:FRAMES's 89.
    let r = c3d::parse_c3d(&trial([1, 0], [0, 2]), "p.c3d");
    assert_eq!(r.unwrap().positions.len(), 89);
}

#[test]
fn c3d_single_byte_corruptions_are_errors_or_reads() {
    // Every byte of the header and the parameter section set to 0x00, 0x80 and 0xff in turn:
    // each is read or refused, none takes the process down, none takes long.
    let mut refused = 0;
    for (at, &was) in PC_INT[..512 * 12].iter().enumerate() {
        for v in [0x00u8, 0x80, 0xff] {
            if was == v {
                continue;
            }
            if c3d::parse_c3d(&pc_int_with(&[(at, &[v])]), "c.c3d").is_err() {
                refused += 1;
            }
        }
    }
    assert!(refused > 0);
}

#[test]
fn c3d_parameter_record_pointing_back_is_an_error() {
    // The FPLOC group record (byte 3307) given a name length of -128 steps back 128 bytes, to
    // an offset of 126 that leads to itself: the parser (built without overflow checks) would
    // walk this loop forever, adding a group each time round.
    let m = c3d_error(&pc_int_with(&[
        (3306, &[0x80]),
        (3180, &126u16.to_le_bytes()),
    ]));
    assert!(
        m.contains("the parameter record at byte 3307: a name length or group id of -128"),
        "{m}"
    );
}

/// `PC_INT` with its first POINT:LABELS (4 characters each, from byte 5261) replaced.
fn pc_int_labelled(labels: &[&[u8; 4]]) -> Vec<u8> {
    let mut b = PC_INT.to_vec();
    for (i, l) in labels.iter().enumerate() {
        b[5260 + 4 * i..5264 + 4 * i].copy_from_slice(*l);
    }
    b
}

/// The fields of one CSV record (RFC 4180: quoted fields, doubled quotes; no newline in a
/// field here).
fn csv_record(line: &str) -> Vec<String> {
    let (mut fields, mut f, mut quoted, mut chars) =
        (Vec::new(), String::new(), false, line.chars().peekable());
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', false) if f.is_empty() => quoted = true,
            ('"', true) if chars.peek() == Some(&'"') => {
                f.push('"');
                chars.next();
            }
            ('"', true) => quoted = false,
            (',', false) => fields.push(std::mem::take(&mut f)),
            _ => f.push(c),
        }
    }
    fields.push(f);
    fields
}

#[test]
fn c3d_labels_with_comma_quote_or_tab_keep_the_csv_and_trc_columns() {
    let b = pc_int_labelled(&[b"a,\"b", b"t\tab", b"q\"\"q"]);
    let mk = c3d::parse_c3d(&b, "l.c3d").unwrap();
    assert_eq!(&mk.labels[..3], ["a,\"b", "t\tab", "q\"\"q"]);
    let csv = mk.to_csv();
    let header = csv_record(csv.lines().next().unwrap());
    assert_eq!(header.len(), 2 + 3 * 36);
    assert_eq!(header[2..5], ["a,\"b.x_m", "a,\"b.y_m", "a,\"b.z_m"]);
    assert_eq!(header[5], "t\tab.x_m");
    assert_eq!(header[8], "q\"\"q.x_m");
    assert!(csv.starts_with("frame,time_s,\"a,\"\"b.x_m\","), "{csv}");
    for l in csv.lines().skip(1) {
        assert_eq!(l.split(',').count(), 2 + 3 * 36);
    }
    let trc = mk.to_trc("l\t.trc");
    let lines: Vec<&str> = trc.lines().collect();
    assert_eq!(lines[0], "PathFileType\t4\t(X/Y/Z)\tl_.trc");
    let names: Vec<&str> = lines[3].split('\t').collect();
    // Frame#, Time, then each marker name and two empty fields.
    assert_eq!(names.len(), 2 + 3 * 36);
    assert_eq!(names[2..6], ["a,\"b", "", "", "t_ab"]);
    for l in &lines[6..] {
        assert_eq!(l.split('\t').count(), 2 + 3 * 36);
    }
}

#[test]
fn c3d_label_formula_is_neutralized_in_csv() {
    let b = pc_int_labelled(&[b"=c|x", b"+SUM", b"-2+3", b"@A1 "]);
    let mk = c3d::parse_c3d(&b, "f.c3d").unwrap();
    let csv = mk.to_csv();
    let header = csv_record(csv.lines().next().unwrap());
    assert_eq!(header[2], "'=c|x.x_m");
    assert_eq!(header[5], "'+SUM.x_m");
    assert_eq!(header[8], "'-2+3.x_m");
    assert_eq!(header[11], "'@A1.x_m");
    // Numbers, negative ones too, are left alone.
    assert!(csv.lines().skip(1).any(|l| l.contains(",-")));
}

// ------------------------------------------------------------------------------------------
// TRC
// ------------------------------------------------------------------------------------------

#[test]
fn trc_written_by_soma_reads_back() {
    let mk = c3d::parse_c3d(PC_INT, "pc_int.c3d").unwrap();
    let text = mk.to_trc("pc_int.trc");
    let back = trc::parse_trc(&text, "pc_int.trc").unwrap();
    assert_eq!(back.labels, mk.labels);
    assert_eq!(back.rate_hz, mk.rate_hz);
    assert_eq!(back.first_frame, mk.first_frame);
    assert_eq!(back.units, "m");
    assert_eq!(back.positions.len(), mk.positions.len());
    assert_eq!(back.visible_counts(), mk.visible_counts());
    let mut worst = 0.0f64;
    for (a, b) in mk.positions.iter().zip(&back.positions) {
        for (p, q) in a.iter().zip(b) {
            match (p, q) {
                (Some(p), Some(q)) => worst = worst.max((p - q).amax()),
                (None, None) => {}
                _ => panic!("missing differs"),
            }
        }
    }
    // Written with 6 decimals in metres.
    assert!(worst <= 5e-7, "{worst} m");
    // And it writes the same again.
    assert_eq!(back.to_trc("pc_int.trc"), text);
    // From bytes, as a fuzzer calls it; CRLF line ends read the same.
    let crlf = text.replace('\n', "\r\n");
    assert_eq!(
        trc::parse_trc_bytes(crlf.as_bytes(), "pc_int.trc").unwrap(),
        back
    );
    let e = trc::parse_trc_bytes(b"PathFileType\t4\n\xff\n", "b.trc").unwrap_err();
    assert_eq!(e.line, Some(2), "{e}");
}

#[test]
fn trc_faults_name_the_line() {
    let ok = "PathFileType\t4\t(X/Y/Z)\tt.trc\nDataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\n100\t100\t2\t2\tmm\nFrame#\tTime\tA\t\t\tB\t\t\n\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n\n1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\n";
    let t = trc::parse_trc(ok, "t.trc").unwrap();
    assert_eq!(t.labels, ["A", "B"]);
    assert_eq!(t.positions[0][1], Some(Vector3::new(4e-3, 5e-3, 6e-3)));
    // Trailing missing markers may be left out.
    assert_eq!(t.positions[1][1], None);
    let cases: Vec<(String, usize, &str)> = vec![
        (
            ok.replace("PathFileType", "Path"),
            1,
            "starts with `PathFileType`",
        ),
        (ok.replace("DataRate\t", "Rate\t"), 2, "no `DataRate`"),
        (ok.replace("100\t100", "0\t100"), 3, "DataRate `0`"),
        (ok.replace("100\t100", "NaN\t100"), 3, "DataRate `NaN`"),
        (
            ok.replace("\t2\t2\tmm", "\t2\t-2\tmm"),
            3,
            "NumMarkers `-2`",
        ),
        (
            ok.replace("\t2\t2\tmm", "\t18446744073709551615\t2\tmm"),
            8,
            "2 frames, but NumFrames (line 3) says 18446744073709551615 (truncated",
        ),
        (ok.replace("\t2\t2\tmm", "\t1\t2\tmm"), 8, "says 1"),
        (ok.replace("\tmm\n", "\tfeet\n"), 3, "Units `feet`"),
        (
            ok.replace("\t2\tmm", "\t3\tmm"),
            4,
            "2 marker names, but NumMarkers",
        ),
        (ok.replace("\tZ2\n", "\n"), 5, "5 component names"),
        (ok.replace("Frame#", "Frame"), 4, "not `Frame#`"),
        (ok.replace("4\t5\t6\n", "4\t5\t6\t7\n"), 7, "9 fields"),
        (
            ok.replace("\t4\t5\t6", "\t4\tnan\t6"),
            7,
            "marker B, Y: `nan`",
        ),
        (
            ok.replace("\t4\t5\t6", "\t4\t\t6"),
            7,
            "all of X, Y, Z or none",
        ),
        (
            ok.replace("2\t0.01", "2\t0.00"),
            8,
            "not after the previous row",
        ),
        (ok.replace("2\t0.01", "x\t0.01"), 8, "Frame# `x`"),
        (ok.replace("2\t0.01", "2\tinf"), 8, "Time `inf`"),
        (
            ok[..ok.find("Frame#").unwrap()].to_string(),
            3,
            "the file ends where the marker names",
        ),
        (
            ok.replace("\t2\t2\tmm", "\t0\t2\tmm")
                .replace("1\t0.00\t1\t2\t3\t4\t5\t6\n2\t0.01\t1\t2\t3\n", ""),
            6,
            "no frames",
        ),
    ];
    for (text, line, what) in cases {
        let e = trc::parse_trc(&text, "t.trc").unwrap_err();
        assert_eq!(e.line, Some(line), "{what}: {e}");
        assert!(e.message.contains(what), "expected `{what}` in `{e}`");
    }
}

/// Found by fuzzing (fuzz/regressions/c3d/header-frames-times-points-beyond-file.c3d): a
/// header claiming 22 786 frames of 16 420 points in a 7 kB file made c3dio allocate 2 GB.
#[test]
fn c3d_header_frames_times_points_beyond_the_file_is_an_error() {
    let mut bytes = PC_INT.to_vec();
    bytes[2..4].copy_from_slice(&16420u16.to_le_bytes());
    bytes[8..10].copy_from_slice(&22785u16.to_le_bytes());
    // POINT:USED and POINT:FRAMES, which the reader takes over the header's words.
    bytes[5018..5020].copy_from_slice(&16420u16.to_le_bytes());
    bytes[5056..5058].copy_from_slice(&22785u16.to_le_bytes());
    let e = c3d::parse_c3d(&bytes, "big.c3d").unwrap_err();
    assert_eq!(e.file, "big.c3d");
    assert!(e.message.contains("22785 frames"), "{}", e.message);
    assert!(e.message.contains("truncated"), "{}", e.message);
    // The header's last frame before its first.
    let mut bytes = PC_INT.to_vec();
    bytes[6..8].copy_from_slice(&5u16.to_le_bytes());
    bytes[8..10].copy_from_slice(&4u16.to_le_bytes());
    let e = c3d::parse_c3d(&bytes, "back.c3d").unwrap_err();
    assert!(
        e.message.contains("the last frame 4 is before the first 5"),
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

/// Every saved crash of the c3d fuzz target (fuzz/regressions/c3d/, found against the
/// `c3dio` crate soma used before its own reader) is read or refused without a panic; all
/// but two are refused, by the rule that refuses each: a record whose name runs past the
/// parameter section, dimensions whose product overflows, ... The two read are legal for
/// soma's reader: a group id that left no room for the standard groups c3dio added (its i8
/// overflowed), and FORCE_PLATFORM:USED without FORCE_PLATFORM:CHANNEL (c3dio unwrapped it:
/// soma reads the markers and says why the platforms cannot be read).
#[test]
fn c3d_saved_fuzz_crashes_are_read_or_refused() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/regressions/c3d");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert!(files.len() >= 17, "{}", files.len());
    let read = [
        "c3dio-force-platform-channel-missing.c3d",
        "c3dio-required-group-id-overflow.c3d",
    ];
    for f in files {
        let r = c3d::parse_c3d_file(&std::fs::read(&f).unwrap(), "crash.c3d");
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(r.is_ok(), read.contains(&name.as_str()), "{name}: {r:?}");
    }
    let message = |f: &str| {
        c3d::parse_c3d(&std::fs::read(dir.join(f)).unwrap(), "c.c3d")
            .unwrap_err()
            .message
    };
    for (f, says) in [
        (
            "c3dio-parameter-name-past-the-section.c3d",
            "runs past the parameter section",
        ),
        (
            "c3dio-parameter-dimensions-product-overflow.c3d",
            "its dimensions give more data than the file holds",
        ),
        (
            "header-frames-times-points-beyond-file.c3d",
            "but the data section holds 856 bytes (truncated file?)",
        ),
    ] {
        let m = message(f);
        assert!(m.contains(says), "{f}: {m}");
    }
    let c = c3d::parse_c3d_file(
        &std::fs::read(dir.join("c3dio-force-platform-channel-missing.c3d")).unwrap(),
        "c.c3d",
    )
    .unwrap();
    assert_eq!(c.markers.positions.len(), 89);
    assert!(c.platforms.is_empty());
    let why = c.platform_fault.as_deref().unwrap();
    assert!(why.contains("no numeric FORCE_PLATFORM:CHANNEL"), "{why}");
}
