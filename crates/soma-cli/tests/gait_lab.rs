//! The gait-lab pipeline end to end on OpenSim's Gait2392 example, as a user runs it
//! (docs/gait-lab.md, scripts/gait2392_pipeline.sh): `soma generate --static` scales the body
//! and places the markers from the static trial, `soma ik` fits the walk, `soma inverse` applies
//! the measured ground reactions of the example's ExternalLoads file, and the hip, knee and
//! ankle flexion moments are compared with OpenSim's own inverse dynamics of the same trial
//! (OutputReference/InverseDynamicsOutput.sto) in N m/kg, over 0.5–1.6 s (soma's motion starts
//! at 0.5 s, as OpenSim's IK of the example; OpenSim's ID ends at 1.6 s).

use std::path::{Path, PathBuf};

mod common;
use common::soma_in;

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/opensim-models/Gait2392_Simbody")
}

/// (labels, rows) of a CSV of numbers, or of an OpenSim storage after `endheader`.
fn table(text: &str, sep: char) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    if text.contains("endheader") {
        lines.by_ref().find(|l| l.trim() == "endheader");
    }
    let labels = lines
        .next()
        .unwrap()
        .split(sep)
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    let rows = lines
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            l.split(sep)
                .filter(|s| !s.trim().is_empty())
                .map(|v| v.trim().parse().unwrap())
                .collect()
        })
        .collect();
    (labels, rows)
}

#[test]
fn static_scaling_ik_and_inverse_dynamics_agree_with_opensim() {
    let d = std::env::temp_dir().join(format!("soma-gait-lab-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let f = |name: &str| data().join(name).display().to_string();
    let run = |args: &[&str]| {
        let out = soma_in(&d, args);
        assert!(out.starts_with("exit: 0"), "{args:?}: {out}");
        out
    };
    run(&[
        "generate",
        "--static",
        &f("subject01_static.trc"),
        "--marker-set",
        "gait2392",
        "--mass",
        "72.6",
        "--start",
        "1",
        "--end",
        "2",
        "--placed-markers",
        "markers.toml",
        "-o",
        "subject.toml",
    ]);
    let ik = run(&[
        "ik",
        &f("subject01_walk1.trc"),
        "--marker-set",
        "markers.toml",
        "--model",
        "subject.toml",
        "--start",
        "0.5",
        "--end",
        "2.5",
        "-o",
        "walk.mot",
    ]);
    assert!(ik.contains("frames fitted: 121"), "{ik}");
    let id = run(&[
        "inverse",
        "subject.toml",
        "--motion",
        "walk.mot",
        "--external-loads",
        &f("subject01_walk1_grf.xml"),
        "--per-kg",
        "-o",
        "moments.csv",
    ]);
    // Measured: root residual force RMS 0.43 N/kg (4.4 % of the body weight).
    assert!(id.contains("root residual force (N/kg):  RMS 0.4"), "{id}");

    let (sl, s) = table(
        &std::fs::read_to_string(d.join("moments.csv")).unwrap(),
        ',',
    );
    let ref_text =
        std::fs::read_to_string(data().join("OutputReference/InverseDynamicsOutput.sto")).unwrap();
    let (rl, r) = table(&ref_text, '\t');
    let st: Vec<f64> = s.iter().map(|row| row[0]).collect();
    let (t0, t1) = (st[0], 1.6);
    // (OpenSim column, soma joint, measured r, measured RMS N m/kg) — the thresholds leave a
    // margin of 0.03 in r and 30 % in RMS.
    let pairs = [
        ("hip_flexion_r_moment", "right_hip", 0.977, 0.077),
        ("knee_angle_r_moment", "right_knee", 0.986, 0.105),
        ("ankle_angle_r_moment", "right_ankle", 0.999, 0.031),
        ("hip_flexion_l_moment", "left_hip", 0.973, 0.075),
        ("knee_angle_l_moment", "left_knee", 0.841, 0.213),
        ("ankle_angle_l_moment", "left_ankle", 0.997, 0.044),
    ];
    let mut report = String::new();
    for (col, joint, r_measured, rms_measured) in pairs {
        let oc = rl.iter().position(|l| l == col).unwrap();
        let sc = sl
            .iter()
            .position(|l| *l == format!("{joint}.my_Nm_per_kg"))
            .unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        for row in r
            .iter()
            .filter(|row| row[0] >= t0 - 1e-6 && row[0] <= t1 + 1e-6)
        {
            let j = st.partition_point(|&t| t <= row[0]).clamp(1, st.len() - 1);
            let w = (row[0] - st[j - 1]) / (st[j] - st[j - 1]);
            // OpenSim's moment about the joint's +Z is about soma's -y (soma's y is left).
            b.push(-(s[j - 1][sc] * (1.0 - w) + s[j][sc] * w));
            a.push(row[oc] / 72.6);
        }
        let n = a.len() as f64;
        let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
        let cov: f64 = a.iter().zip(&b).map(|(x, y)| (x - ma) * (y - mb)).sum();
        let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
        let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
        let corr = cov / (va * vb).sqrt();
        let rms = (a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / n).sqrt();
        report.push_str(&format!(
            "{col}: r {corr:.3}, RMS {rms:.3} N m/kg over {n} samples\n"
        ));
        assert!(
            corr > r_measured - 0.03 && rms < 1.3 * rms_measured,
            "{col}\n{report}"
        );
    }
    eprintln!("{report}");
    let _ = std::fs::remove_dir_all(&d);
}
