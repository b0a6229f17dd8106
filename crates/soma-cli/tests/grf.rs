//! `soma inverse --motion --grf`: measured ground reactions on OpenSim's Gait2392 example
//! (tests/data/opensim-models/Gait2392_Simbody), the automatic assignment against the
//! example's ExternalLoads file, `--per-kg`, the JSON keys, and the bad-input paths.

use std::path::{Path, PathBuf};

mod common;
use common::soma_in;

/// A fresh folder with the example's IK motion, GRF and ExternalLoads files.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-grf-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/opensim-models/Gait2392_Simbody");
    for f in [
        "subject01_walk1_ik.mot",
        "subject01_walk1_grf.mot",
        "subject01_walk1_grf.xml",
    ] {
        std::fs::copy(src.join(f), d.join(f)).unwrap();
    }
    d
}

const IK: &str = "subject01_walk1_ik.mot";
const GRF: &str = "subject01_walk1_grf.mot";
const XML: &str = "subject01_walk1_grf.xml";

/// The lines of the summary that give the loaded intervals: "a s to b s: plate `p` -> body".
fn intervals(out: &str) -> Vec<String> {
    out.lines()
        .filter(|l| l.contains(" -> "))
        .map(|l| {
            let (head, _) = l.split_once(" (").unwrap_or((l, ""));
            head.trim().to_string()
        })
        .collect()
}

#[test]
fn automatic_assignment_matches_the_external_loads_file() {
    let d = scratch("auto");
    let auto = soma_in(&d, &["inverse", "--motion", IK, "--grf", GRF]);
    assert!(auto.starts_with("exit: 0"), "{auto}");
    // The ExternalLoads file gives plate `` (ground_force_*) to calcn_r and plate `1_` to
    // calcn_l; the nearest-foot rule finds the same feet for every loaded interval.
    let got = intervals(&auto);
    assert_eq!(
        got,
        [
            "0.6183 s to 1.4083 s: plate `` -> right foot",
            "1.8533 s to 2.5000 s: plate `` -> right foot",
            "0.0000 s to 0.7867 s: plate `1_` -> left foot",
            "1.2467 s to 2.0167 s: plate `1_` -> left foot",
            "2.4600 s to 2.5000 s: plate `1_` -> left foot",
        ],
        "{auto}"
    );
    // Plate `` is loaded from 0 s to 0.1633 s, before the motion starts (0.5 s): not used,
    // with a warning; the motion runs to 4 s, past the GRF's 2.5 s: a warning too.
    assert!(auto.contains("outside the motion: not used"), "{auto}");
    assert!(
        auto.contains("90 of the motion's 211 samples lie outside"),
        "{auto}"
    );
    let xml = soma_in(&d, &["inverse", "--motion", IK, "--external-loads", XML]);
    assert!(xml.starts_with("exit: 0"), "{xml}");
    let bodies: Vec<String> = intervals(&xml)
        .iter()
        .map(|l| l.rsplit("-> ").next().unwrap().to_string())
        .collect();
    assert_eq!(bodies.iter().filter(|b| *b == "right foot").count(), 3);
    assert_eq!(bodies.iter().filter(|b| *b == "left foot").count(), 3);
    assert!(xml.contains("bodies from the ExternalLoads file"), "{xml}");
}

#[test]
fn residual_per_kg_and_json() {
    let d = scratch("perkg");
    let out = soma_in(
        &d,
        &[
            "inverse", "--motion", IK, "--grf", GRF, "--per-kg", "-o", "m.csv",
        ],
    );
    assert!(out.starts_with("exit: 0"), "{out}");
    assert!(out.contains("root residual force (N/kg)"), "{out}");
    assert!(out.contains("(N m/kg; the pelvis joint"), "{out}");
    let csv = std::fs::read_to_string(d.join("m.csv")).unwrap();
    let head = csv.lines().next().unwrap();
    assert!(head.starts_with("time_s,root.fx_N_per_kg,"), "{head}");
    assert!(head.contains(",right_knee.my_Nm_per_kg,"), "{head}");
    // The per-kg CSV is the plain one divided by the model's mass (80.42 kg).
    let plain = soma_in(
        &d,
        &["inverse", "--motion", IK, "--grf", GRF, "-o", "p.csv"],
    );
    assert!(plain.starts_with("exit: 0"), "{plain}");
    let p = std::fs::read_to_string(d.join("p.csv")).unwrap();
    let row = |s: &str| -> Vec<f64> {
        s.lines()
            .nth(60)
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (a, b) = (row(&csv), row(&p));
    for j in 1..a.len() {
        assert!(
            (a[j] * 80.42 - b[j]).abs() <= 1e-6 * b[j].abs().max(1.0),
            "column {j}"
        );
    }
    let json = soma_in(
        &d,
        &[
            "inverse",
            "--motion",
            IK,
            "--external-loads",
            XML,
            "--format",
            "json",
        ],
    );
    let body = json.split("--- stdout\n").nth(1).unwrap();
    let body = body.split("--- stderr").next().unwrap();
    let v: serde_json::Value = serde_json::from_str(body).unwrap();
    assert_eq!(v["measured"]["assignment"], "external_loads");
    assert_eq!(v["measured"]["plates"][1]["force"], "1_ground_force_v");
    assert_eq!(v["measured"]["intervals"].as_array().unwrap().len(), 6);
    assert!(v["residual"]["force_rms_N"].as_f64().unwrap() > 0.0);
    assert!((v["residual"]["weight_N"].as_f64().unwrap() - 80.42 * 9.80665).abs() < 1e-6);
    // Without --grf the residual force is the whole ground load: about the body weight.
    // The motion runs to 4 s, the GRF to 2.5 s: 90 of the 211 samples have no measured load
    // (measured: RMS 530 N with the loads, 808 N without; crates/soma/tests/gait2392_id.rs
    // measures 0.5-2.5 s: 40 N against 732 N).
    let none = soma_in(&d, &["inverse", "--motion", IK, "--format", "json"]);
    let body = none.split("--- stdout\n").nth(1).unwrap();
    let v0: serde_json::Value =
        serde_json::from_str(body.split("--- stderr").next().unwrap()).unwrap();
    assert!(v0["measured"].is_null());
    let (with, without) = (
        v["residual"]["force_rms_N"].as_f64().unwrap(),
        v0["residual"]["force_rms_N"].as_f64().unwrap(),
    );
    assert!(with < 0.7 * without, "with {with} N, without {without} N");
}

#[test]
fn bad_inputs() {
    let d = scratch("bad");
    let run = |args: &[&str]| soma_in(&d, args);
    let e = run(&["inverse", "--motion", IK, "--grf", "plates.c3d"]);
    assert!(e.contains("plates.c3d: cannot read the file"), "{e}");
    assert!(e.starts_with("exit: 1"), "{e}");
    let e = run(&["inverse", "--motion", IK, "--grf", "nope.mot"]);
    assert!(e.starts_with("exit: 1") && e.contains("nope.mot"), "{e}");
    let e = run(&[
        "inverse",
        "--motion",
        IK,
        "--grf",
        GRF,
        "--grf-threshold",
        "-1",
    ]);
    assert!(e.contains("--grf-threshold -1"), "{e}");
    let e = run(&["inverse", "--state", "s.toml", "--grf", GRF]);
    assert!(e.contains("are for --motion"), "{e}");
    // An unknown body in the ExternalLoads file: the file, the line and the body.
    let x = std::fs::read_to_string(d.join(XML)).unwrap();
    std::fs::write(d.join("bad.xml"), x.replace("calcn_l", "scapula_l")).unwrap();
    let e = run(&["inverse", "--motion", IK, "--external-loads", "bad.xml"]);
    assert!(
        e.contains("bad.xml:28:") && e.contains("`scapula_l`: no soma body"),
        "{e}"
    );
    // A frame other than ground.
    std::fs::write(
        d.join("frame.xml"),
        x.replacen(
            "<force_expressed_in_body> ground",
            "<force_expressed_in_body> calcn_r",
            1,
        ),
    )
    .unwrap();
    let e = run(&["inverse", "--motion", IK, "--external-loads", "frame.xml"]);
    assert!(
        e.contains("only loads expressed in `ground` are supported"),
        "{e}"
    );
    // A datafile that does not exist.
    std::fs::write(d.join("nodata.xml"), x.replace(GRF, "missing.mot")).unwrap();
    let e = run(&["inverse", "--motion", IK, "--external-loads", "nodata.xml"]);
    assert!(e.contains("missing.mot: no such file"), "{e}");
    // Columns the ExternalLoads file names but the GRF file lacks.
    std::fs::write(
        d.join("cols.xml"),
        x.replace("1_ground_force_v", "2_ground_force_v"),
    )
    .unwrap();
    let e = run(&["inverse", "--motion", IK, "--external-loads", "cols.xml"]);
    assert!(e.contains("no force columns `2_ground_force_vx`"), "{e}");
    // A GRF file without plates.
    let e = run(&["inverse", "--motion", IK, "--grf", IK]);
    assert!(e.contains("no force-plate columns"), "{e}");
}

/// A soma `.mot` of the reference posture standing still at `root` (soma's R, m) from `t0` to
/// `t1` s at `hz`.
fn standing_mot(root: [f64; 3], t0: f64, t1: f64, hz: f64) -> String {
    let joints = [
        "pelvis",
        "lumbar",
        "thoracic",
        "left_shoulder",
        "left_elbow",
        "left_wrist",
        "lower_neck",
        "upper_neck",
        "right_shoulder",
        "right_elbow",
        "right_wrist",
        "right_hip",
        "right_knee",
        "right_ankle",
        "left_hip",
        "left_knee",
        "left_ankle",
    ];
    let n = ((t1 - t0) * hz).round() as usize + 1;
    let mut s = format!(
        "standing\nversion=1\nnRows={n}\nnColumns={}\ninDegrees=yes\nendheader\ntime\troot_tx\troot_ty\troot_tz",
        4 + 3 * joints.len()
    );
    for j in joints {
        s.push_str(&format!("\t{j}_alpha\t{j}_beta\t{j}_gamma"));
    }
    s.push('\n');
    for i in 0..n {
        // OpenSim's axes: (tx, ty, tz) = (x, z, -y).
        s.push_str(&format!(
            "{}\t{}\t{}\t{}",
            t0 + i as f64 / hz,
            root[0],
            root[2],
            -root[1]
        ));
        s.push_str(&"\t0".repeat(3 * joints.len()));
        s.push('\n');
    }
    s
}

#[test]
fn c3d_force_platforms_are_applied_to_the_nearest_feet() {
    // ezc3d's Qualisys.c3d: two type 2 plates (centres x 0.254 and 0.763 m, y 0.232 m), 2000 Hz,
    // 3.52 to 5.215 s on the file's time origin, read with the default lab axes (Z up, X
    // forward). A body standing still at the origin over the file's times checks the wiring:
    // each loaded interval goes to a foot and the residual is reported (the walk's markers are
    // not fitted here, so the residual is large).
    let d = scratch("c3d");
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/ezc3d-testFiles/Qualisys.c3d");
    std::fs::copy(src, d.join("q.c3d")).unwrap();
    std::fs::write(
        d.join("stand.mot"),
        standing_mot([0.0, 0.0, 1.0], 3.52, 5.2, 100.0),
    )
    .unwrap();
    let out = soma_in(&d, &["inverse", "--motion", "stand.mot", "--grf", "q.c3d"]);
    assert!(out.starts_with("exit: 0"), "{out}");
    assert!(out.contains("plate `1` ->"), "{out}");
    assert!(out.contains("root residual force"), "{out}");
    let bad = soma_in(
        &d,
        &[
            "inverse",
            "--motion",
            "stand.mot",
            "--grf",
            "q.c3d",
            "--lab-up",
            "z",
            "--lab-forward",
            "-z",
        ],
    );
    assert!(
        bad.starts_with("exit: 1") && bad.contains("--lab-up z --lab-forward -z"),
        "{bad}"
    );
}
