//! `soma ik` and `soma generate --static` run as a user runs them, on OpenSim's Gait2392 example
//! (tests/data/opensim-models/Gait2392_Simbody), and their bad-input paths.

use std::path::{Path, PathBuf};

mod common;
use common::soma_in;

/// A fresh folder with the example's walk and static trials (each row's trailing tab removed:
/// the TRC reader of this branch counts it as a field).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-ik-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let src = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/opensim-models/Gait2392_Simbody");
    for (from, to) in [
        ("subject01_walk1.trc", "walk.trc"),
        ("subject01_static.trc", "static.trc"),
    ] {
        let text = std::fs::read_to_string(src.join(from)).unwrap();
        let clean: String = text
            .lines()
            .map(|l| format!("{}\n", l.trim_end_matches(['\t', ' '])))
            .collect();
        std::fs::write(d.join(to), clean).unwrap();
    }
    d
}

#[test]
fn ik_writes_a_motion_that_import_reads() {
    let d = scratch("walk");
    let out = soma_in(
        &d,
        &[
            "ik",
            "walk.trc",
            "--marker-set",
            "gait2392",
            "-o",
            "walk.mot",
            "--errors",
            "e.csv",
            "--start",
            "0.5",
            "--end",
            "1.0",
        ],
    );
    assert!(out.starts_with("exit: 0"), "{out}");
    assert!(out.contains("frames fitted: 31"), "{out}");
    assert!(out.contains("41 in the file and fitted"), "{out}");
    assert!(out.contains("worst markers"), "{out}");
    let e = std::fs::read_to_string(d.join("e.csv")).unwrap();
    assert_eq!(e.lines().count(), 32);
    assert!(
        e.starts_with("time_s,markers,rms_m,max_m,worst_marker\n0.500000,41,"),
        "{e}"
    );
    let back = soma_in(&d, &["import", "walk.mot"]);
    assert!(back.starts_with("exit: 0"), "{back}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn generate_static_reports_the_factors() {
    let d = scratch("static");
    let out = soma_in(
        &d,
        &[
            "generate",
            "--static",
            "static.trc",
            "--marker-set",
            "gait2392",
            "--mass",
            "72.6",
            "--start",
            "1",
            "--end",
            "2",
            "-o",
            "subject.toml",
            "--placed-markers",
            "placed.toml",
        ],
    );
    assert!(out.starts_with("exit: 0"), "{out}");
    assert!(out.contains("stature 1.893 m"), "{out}");
    assert!(out.contains("pelvis  1.0706"), "{out}");
    let m = soma_in(&d, &["show", "subject.toml"]);
    assert!(m.starts_with("exit: 0"), "{m}");
    assert!(out.contains("wrote placed.toml"), "{out}");
    let ik = soma_in(
        &d,
        &[
            "ik",
            "walk.trc",
            "--model",
            "subject.toml",
            "--marker-set",
            "placed.toml",
            "--end",
            "0.2",
            "-o",
            "w.mot",
        ],
    );
    assert!(
        ik.starts_with("exit: 0") && ik.contains("frames fitted: 13"),
        "{ik}"
    );
    let bad = soma_in(
        &d,
        &["generate", "--static", "static.trc", "--mass", "72.6"],
    );
    assert!(
        bad.starts_with("exit: 1") && bad.contains("--marker-set"),
        "{bad}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_inputs_are_named() {
    let d = scratch("bad");
    let run = |args: &[&str]| soma_in(&d, args);
    let o = run(&[
        "ik",
        "walk.trc",
        "--marker-set",
        "no-such-set",
        "-o",
        "x.mot",
    ]);
    assert!(o.starts_with("exit: 1") && o.contains("no-such-set"), "{o}");
    std::fs::write(
        d.join("set.toml"),
        "[[marker]]\nname = \"R.ASIS\"\nbody = \"tail\"\nposition = [0, 0, 0]\n",
    )
    .unwrap();
    let o = run(&["ik", "walk.trc", "--marker-set", "set.toml", "-o", "x.mot"]);
    assert!(
        o.starts_with("exit: 1") && o.contains("set.toml:3:") && o.contains("tail"),
        "{o}"
    );
    std::fs::write(
        d.join("other.toml"),
        "[[marker]]\nname = \"NOPE\"\nbody = \"pelvis\"\nposition = [0, 0, 0]\n",
    )
    .unwrap();
    let o = run(&[
        "ik",
        "walk.trc",
        "--marker-set",
        "other.toml",
        "-o",
        "x.mot",
    ]);
    assert!(
        o.starts_with("exit: 1") && o.contains("none of the 1 markers"),
        "{o}"
    );
    std::fs::write(
        d.join("w.toml"),
        "[weights]\n\"R.ASIS\" = 5\n\"R.Nose\" = 1\n",
    )
    .unwrap();
    let o = run(&[
        "ik",
        "walk.trc",
        "--marker-set",
        "gait2392",
        "--weights",
        "w.toml",
        "-o",
        "x.mot",
    ]);
    assert!(
        o.starts_with("exit: 1") && o.contains("w.toml:3:") && o.contains("R.Nose"),
        "{o}"
    );
    let o = run(&[
        "ik",
        "walk.trc",
        "--marker-set",
        "gait2392",
        "--lab-up",
        "y",
        "--lab-forward",
        "y",
        "-o",
        "x.mot",
    ]);
    assert!(o.starts_with("exit: 1") && o.contains("--lab-up"), "{o}");
    let o = run(&[
        "ik",
        "walk.trc",
        "--marker-set",
        "gait2392",
        "--start",
        "9",
        "-o",
        "x.mot",
    ]);
    assert!(o.starts_with("exit: 1") && o.contains("no frame"), "{o}");
    assert!(!d.join("x.mot").exists());
    let _ = std::fs::remove_dir_all(&d);
}
