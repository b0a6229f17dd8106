//! Golden-file and round-trip tests of `soma import` and `soma inverse --motion`: the
//! simulation round trip (a simulated lift's trajectory.mot, read back and run through
//! inverse dynamics, against the simulation's own joint moments), summaries of each format,
//! and every bad-input path. Snapshots live in `tests/snapshots/import__*.snap`.

use std::path::{Path, PathBuf};

mod common;
use common::soma_in;

const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/motion");

/// A fresh folder for one test, with the motion fixtures copied in (so that messages name
/// short relative paths).
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-import-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for e in std::fs::read_dir(FIXTURES).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), d.join(e.file_name())).unwrap();
    }
    let c3d = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../soma/tests/fixtures/c3d-org-sample02-pc_int.c3d");
    std::fs::copy(c3d, d.join("pc_int.c3d")).unwrap();
    d
}

/// Write `text` into `dir/name` (a bad file made from a good one).
fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

/// A CSV's header and rows.
fn csv(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let h = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (h, rows)
}

/// The numbers of a .mot file's rows after its labels.
fn mot_numbers(text: &str) -> Vec<Vec<f64>> {
    let body = text.split("endheader\n").nth(1).unwrap();
    body.lines()
        .skip(1)
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect()
}

#[test]
fn lift_round_trip_through_import_and_inverse_dynamics() {
    let d = scratch("lift");
    let sim = soma_in(&d, &["simulate", "lift", "--out", "lift-out", "--quiet"]);
    assert!(sim.starts_with("exit: 0"), "{sim}");
    // 1. The simulation's trajectory.mot reads back to the same motion (to print precision):
    //    written again by `soma import -o`, every number agrees to 10 significant digits.
    let imp = soma_in(&d, &["import", "lift-out/trajectory.mot", "-o", "back.mot"]);
    assert!(imp.starts_with("exit: 0"), "{imp}");
    let a = mot_numbers(&read(&d, "lift-out/trajectory.mot"));
    let b = mot_numbers(&read(&d, "back.mot"));
    assert_eq!(a.len(), 301);
    assert_eq!(a.len(), b.len());
    let mut worst = 0.0f64;
    for (ra, rb) in a.iter().zip(&b) {
        assert_eq!(ra.len(), rb.len());
        for (x, y) in ra.iter().zip(rb) {
            worst = worst.max((x - y).abs() / (1e-9 + x.abs()));
        }
    }
    assert!(worst < 2e-9, "relative difference {worst}");
    // 2. Inverse dynamics of the imported motion, with the scenario's loads (the 10 kg box
    //    from 0.8 s) and gravity, reproduces the simulation's joint moments.
    let sim_m = csv(&read(&d, "lift-out/joint_moments.csv"));
    for (args, tol_all, tol_interior, what) in [
        (vec![], 3.0, 3.0, "filtered at 6 Hz"),
        (vec!["--no-filter"], 2.5, 0.8, "raw differences"),
    ] {
        let mut cmd = vec![
            "inverse",
            "--motion",
            "lift-out/trajectory.mot",
            "--loads-from",
            "lift",
            "-o",
            "inv.csv",
        ];
        cmd.extend(args);
        let r = soma_in(&d, &cmd);
        assert!(r.starts_with("exit: 0"), "{r}");
        let inv = csv(&read(&d, "inv.csv"));
        let n = inv.0.len();
        assert_eq!(
            inv.0[..],
            sim_m.0[..n],
            "the same columns as joint_moments.csv"
        );
        assert_eq!(inv.1.len(), 301);
        let (mut all, mut interior, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for (i, (s, v)) in sim_m.1.iter().zip(&inv.1).enumerate() {
            assert!((s[0] - v[0]).abs() < 1e-9);
            for j in 4..n {
                let e = (s[j] - v[j]).abs();
                all = all.max(e);
                if i >= 20 {
                    interior = interior.max(e);
                }
                peak = peak.max(s[j].abs());
            }
        }
        // Measured: filtered 2.51 N m everywhere (1.9 % of the 133.4 N m peak: the 6 Hz
        // filter rounds the acceleration at the driver splines' knots); raw differences
        // 2.07 N m at the first sample (one-sided difference), 0.54 N m from 0.2 s on.
        assert!(
            all < tol_all && interior < tol_interior,
            "{what}: {all} {interior} of {peak}"
        );
    }
}

macro_rules! golden {
    ($name:ident, $($arg:expr),*) => {
        #[test]
        fn $name() {
            let d = scratch(stringify!($name));
            insta::assert_snapshot!(soma_in(&d, &[$($arg),*]));
        }
    };
}

golden!(import_soma_mot, "import", "elbow.mot");
golden!(import_gait2392_simm_header, "import", "gait2392.mot");
golden!(
    import_cmu_bvh,
    "import",
    "cmu-like.bvh",
    "--scale",
    "0.056444"
);
golden!(import_c3d_markers, "import", "pc_int.c3d");
golden!(
    inverse_motion_elbow,
    "inverse",
    "--motion",
    "elbow.mot",
    "-o",
    "m.csv"
);
golden!(
    inverse_motion_elbow_json,
    "inverse",
    "--motion",
    "elbow.mot",
    "--cutoff",
    "4",
    "--format",
    "json"
);

#[test]
fn import_writes_files_atomically() {
    let d = scratch("writes");
    let r = soma_in(&d, &["import", "pc_int.c3d", "-o", "m.trc"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    let trc = read(&d, "m.trc");
    assert!(trc.starts_with("PathFileType\t4\t(X/Y/Z)\tm.trc\n"));
    let r = soma_in(&d, &["import", "pc_int.c3d", "-o", "m.csv"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    assert_eq!(read(&d, "m.csv").lines().count(), 90);
    // BVH to a soma .mot, which imports again to the same ranges.
    let r1 = soma_in(
        &d,
        &[
            "import",
            "cmu-like.bvh",
            "--scale",
            "0.056444",
            "-o",
            "c.mot",
        ],
    );
    assert!(r1.starts_with("exit: 0"), "{r1}");
    let r2 = soma_in(&d, &["import", "c.mot"]);
    let ranges = |s: &str| -> String {
        s.lines()
            .skip_while(|l| !l.starts_with("range"))
            .take(18)
            .collect::<Vec<_>>()
            .join("\n")
    };
    assert_eq!(ranges(&r1), ranges(&r2));
    // A failed write leaves nothing behind.
    let r = soma_in(
        &d,
        &[
            "inverse",
            "--motion",
            "elbow.mot",
            "-o",
            "no/such/dir/m.csv",
        ],
    );
    assert!(
        r.starts_with("exit: 1") && r.contains("does not exist"),
        "{r}"
    );
    let r = soma_in(&d, &["import", "pc_int.c3d", "-o", "m.txt"]);
    assert!(
        r.starts_with("exit: 1") && r.contains(".csv or .trc"),
        "{r}"
    );
    let stray: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains("soma-tmp"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

/// A bad variant of a fixture: `name` written from `from` with `old` replaced by `new`, then
/// `args` run on it.
fn bad(test: &str, from: &str, old: &str, new: &str, name: &str, args: &[&str]) -> String {
    let d = scratch(test);
    let text = read(&d, from);
    assert!(text.contains(old), "{old:?} not in {from}");
    write(&d, name, &text.replacen(old, new, 1));
    soma_in(&d, args)
}

macro_rules! bad_golden {
    ($name:ident, $from:expr, $old:expr, $new:expr, $file:expr, $($arg:expr),*) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(bad(stringify!($name), $from, $old, $new, $file, &[$($arg),*]));
        }
    };
}

// .mot: truncated, wrong counts, NaN, time going back, bad header, unknown columns.
bad_golden!(
    err_mot_truncated_row,
    "elbow.mot",
    "\n0.600000000\t",
    "\n0.600000000",
    "t.mot",
    "import",
    "t.mot"
);
// A row count that disagrees with the (complete) rows: a warning.
bad_golden!(
    mot_fewer_rows_than_header_warns,
    "elbow.mot",
    "nRows=61",
    "nRows=62",
    "t.mot",
    "import",
    "t.mot"
);
bad_golden!(
    err_mot_nan,
    "elbow.mot",
    "0.100000000\t0.000000000e+00",
    "0.100000000\tNaN",
    "t.mot",
    "inverse",
    "--motion",
    "t.mot"
);
bad_golden!(
    err_mot_time_goes_back,
    "elbow.mot",
    "0.200000000\t",
    "0.180000000\t",
    "t.mot",
    "import",
    "t.mot"
);
bad_golden!(
    err_mot_no_endheader,
    "elbow.mot",
    "endheader\n",
    "",
    "t.mot",
    "import",
    "t.mot"
);
bad_golden!(
    err_mot_bad_in_degrees,
    "elbow.mot",
    "inDegrees=yes",
    "inDegrees=maybe",
    "t.mot",
    "import",
    "t.mot"
);
bad_golden!(
    err_mot_unknown_columns,
    "gait2392.mot",
    "pelvis_tilt",
    "pelvis_tlt",
    "t.mot",
    "import",
    "t.mot"
);
// A coordinate the mapping needs but the file lacks: 0, with a warning naming it.
bad_golden!(
    mot_missing_opensim_column_warns,
    "gait2392.mot",
    "knee_angle_r",
    "knee_r",
    "t.mot",
    "import",
    "t.mot"
);
// BVH: channel counts, truncation, NaN, unknown channel, bad frame time.
bad_golden!(
    err_bvh_wrong_channel_count,
    "cmu-like.bvh",
    "CHANNELS 3 Zrotation Yrotation Xrotation",
    "CHANNELS 2 Zrotation Yrotation",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    err_bvh_frames_short,
    "cmu-like.bvh",
    "Frames: 3",
    "Frames: 4",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    err_bvh_nan,
    "cmu-like.bvh",
    "0.1 17.7 0.3",
    "0.1 nan 0.3",
    "t.bvh",
    "inverse",
    "--motion",
    "t.bvh"
);
bad_golden!(
    err_bvh_unknown_channel,
    "cmu-like.bvh",
    "Xposition Yposition",
    "Xposition Wposition",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    err_bvh_frame_time,
    "cmu-like.bvh",
    "Frame Time: 0.008333",
    "Frame Time: 0",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    err_bvh_not_cmu,
    "cmu-like.bvh",
    "JOINT Spine1",
    "JOINT Chest",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    err_c3d_garbage,
    "elbow.mot",
    "elbow",
    "elbow",
    "x.c3d",
    "import",
    "x.c3d"
);
// Mapping files.
bad_golden!(
    err_mapping_unknown_joint,
    "gait2392.mot",
    "walk_ik.mot",
    "walk_ik.mot",
    "t.mot",
    "import",
    "t.mot",
    "--mapping",
    "map-unknown-joint.toml"
);
bad_golden!(
    err_inverse_cutoff_above_nyquist,
    "elbow.mot",
    "elbow",
    "elbow",
    "t.mot",
    "inverse",
    "--motion",
    "t.mot",
    "--cutoff",
    "45"
);

golden!(err_inverse_needs_state_or_motion, "inverse");
golden!(
    err_inverse_state_and_motion,
    "inverse",
    "--state",
    "s.json",
    "--motion",
    "elbow.mot"
);
golden!(
    err_inverse_unknown_format,
    "inverse",
    "--motion",
    "gait2392.txt"
);
golden!(
    err_inverse_bad_scale,
    "inverse",
    "--motion",
    "cmu-like.bvh",
    "--scale",
    "-1"
);
golden!(
    err_inverse_bad_axes,
    "inverse",
    "--motion",
    "cmu-like.bvh",
    "--bvh-up",
    "y",
    "--bvh-forward",
    "-y"
);
golden!(
    err_inverse_cutoff_and_no_filter,
    "inverse",
    "--motion",
    "elbow.mot",
    "--cutoff",
    "5",
    "--no-filter"
);
golden!(err_inverse_missing_file, "inverse", "--motion", "nope.mot");
golden!(
    err_inverse_c3d_is_markers,
    "inverse",
    "--motion",
    "pc_int.c3d"
);
golden!(
    err_inverse_state_with_motion_options,
    "inverse",
    "--state",
    "s.json",
    "-o",
    "m.csv"
);

// Hostile motion and marker files (issue 14): each a clean error, one line naming the file,
// exit 1, no panic text (also under RUST_BACKTRACE), within a second or two.

// BVH header counts: never allocated from.
bad_golden!(
    bvh_frames_count_overflow_is_an_error,
    "cmu-like.bvh",
    "Frames: 3",
    "Frames: 18446744073709551615",
    "t.bvh",
    "import",
    "t.bvh"
);
bad_golden!(
    bvh_frames_count_four_billion_is_an_error,
    "cmu-like.bvh",
    "Frames: 3",
    "Frames: 4000000000",
    "t.bvh",
    "import",
    "t.bvh"
);

/// Run `soma args` in `dir` with `RUST_BACKTRACE` set to `backtrace`: (exit status, stdout,
/// stderr, seconds taken).
fn soma_env(dir: &Path, args: &[&str], backtrace: &str) -> (i32, String, String, f64) {
    let start = std::time::Instant::now();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(args)
        .current_dir(dir)
        .env("RUST_BACKTRACE", backtrace)
        .output()
        .expect("run soma");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
        start.elapsed().as_secs_f64(),
    )
}

/// `soma import NAME` on `bytes` written to NAME fails cleanly, with and without
/// RUST_BACKTRACE: exit 1, nothing on stdout, one line on stderr naming the file and holding
/// `what`, no panic text, within `seconds`. Returns that line.
fn refused(test: &str, name: &str, bytes: &[u8], what: &str, seconds: f64) -> String {
    let d = scratch(test);
    std::fs::write(d.join(name), bytes).unwrap();
    let mut line = String::new();
    for bt in ["0", "1", "full"] {
        let (code, out, err, took) = soma_env(&d, &["import", name], bt);
        assert_eq!(code, 1, "RUST_BACKTRACE={bt}: {err}");
        assert!(out.is_empty(), "{out}");
        assert_eq!(err.lines().count(), 1, "RUST_BACKTRACE={bt}: {err}");
        assert!(err.contains(name) && err.contains(what), "{err}");
        for panic_text in [
            "panicked",
            "backtrace",
            "stack",
            "RUST_BACKTRACE",
            "overflow",
        ] {
            assert!(!err.contains(panic_text), "RUST_BACKTRACE={bt}: {err}");
        }
        assert!(took < seconds, "{took} s");
        line = err;
    }
    line
}

#[test]
fn bvh_30000_joints_deep_is_an_error() {
    let depth = 30_000;
    let mut s = String::from("HIERARCHY\nROOT J0\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\n");
    for i in 1..depth {
        s.push_str(&format!(
            "JOINT J{i}\n{{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n"
        ));
    }
    s.push_str(&"}\n".repeat(depth));
    s.push_str("MOTION\nFrames: 1\nFrame Time: 0.01\n");
    s.push_str(&"0 ".repeat(depth));
    s.push('\n');
    let line = refused(
        "deep",
        "deep.bvh",
        s.as_bytes(),
        "nested more than 256 deep",
        2.0,
    );
    assert!(line.contains("deep.bvh:1026:"), "{line}");
}

/// The C3D fixture with `patch` applied at byte offsets.
fn c3d_with(patch: &[(usize, &[u8])]) -> Vec<u8> {
    let mut b = std::fs::read(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../soma/tests/fixtures/c3d-org-sample02-pc_int.c3d"),
    )
    .unwrap();
    for (at, bytes) in patch {
        b[*at..*at + bytes.len()].copy_from_slice(bytes);
    }
    b
}

#[test]
fn c3d_parameter_block_0_is_an_error() {
    let line = refused(
        "c3d-param0",
        "p0.c3d",
        &c3d_with(&[(0, &[0])]),
        "the parameter section starts at block 0; it must be block 2 or later",
        2.0,
    );
    insta::assert_snapshot!(line);
}

#[test]
fn c3d_data_block_0_is_an_error() {
    let line = refused(
        "c3d-data0",
        "d0.c3d",
        &c3d_with(&[(16, &[0, 0])]),
        "the data section starts at block 0, before the end of the parameter section",
        2.0,
    );
    insta::assert_snapshot!(line);
}

#[test]
fn c3d_header_frames_beyond_the_data_are_an_error() {
    refused(
        "c3d-frames",
        "f.c3d",
        // The header's marker count and last frame, and POINT:USED and POINT:FRAMES (which
        // the reader takes over the header's words).
        &c3d_with(&[
            (2, &[0xff, 0xff]),
            (8, &[0xff, 0xff]),
            (5018, &[0xff, 0xff]),
            (5056, &[0xff, 0xff]),
        ]),
        "frames 1 to 65535 (65535 frames of 524408 bytes), but the data section holds 37376 bytes",
        2.0,
    );
}

#[test]
fn c3d_actual_end_field_past_65535_reads() {
    // A TRIAL group appended to the parameter section whose ACTUAL_END_FIELD high word is 2
    // (field 131072; the c3dio crate soma used before overflowed its 16-bit product there and
    // panicked): the file reads, its 89 frames.
    let mut rec: Vec<u8> = vec![5, (-6i8) as u8];
    rec.extend(b"TRIAL");
    rec.extend([3, 0, 0]);
    for (name, v) in [
        ("ACTUAL_START_FIELD", [1i16, 0]),
        ("ACTUAL_END_FIELD", [0, 2]),
    ] {
        rec.extend([name.len() as u8, 6]);
        rec.extend(name.as_bytes());
        rec.extend([10, 0, 2, 1, 2]);
        rec.extend(v[0].to_le_bytes());
        rec.extend(v[1].to_le_bytes());
        rec.push(0);
    }
    let d = scratch("c3d-trial");
    std::fs::write(d.join("t.c3d"), c3d_with(&[(5748, &rec)])).unwrap();
    let r = soma_in(&d, &["import", "t.c3d"]);
    assert!(
        r.starts_with("exit: 0") && r.contains("frames:  89 at 50 Hz, frame 1 to 89,"),
        "{r}"
    );
}

#[test]
fn c3d_labels_with_comma_quote_tab_or_formula_are_written_safely() {
    let d = scratch("c3d-labels");
    let b = c3d_with(&[(5260, b"a,\"b"), (5264, b"t\tab"), (5268, b"=c|x")]);
    std::fs::write(d.join("l.c3d"), b).unwrap();
    let r = soma_in(&d, &["import", "l.c3d", "-o", "l.csv"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    // The summary shows the tab as an escape, each marker on its own line.
    assert!(r.contains("\n  t\\tab "), "{r}");
    assert_eq!(r.lines().filter(|l| l.contains(" seen in ")).count(), 36);
    let csv = read(&d, "l.csv");
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with(
            "frame,time_s,\"a,\"\"b.x_m\",\"a,\"\"b.y_m\",\"a,\"\"b.z_m\",t\tab.x_m,t\tab.y_m,t\tab.z_m,'=c|x.x_m,"
        ),
        "{header}"
    );
    let r = soma_in(&d, &["import", "l.c3d", "-o", "l.trc"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    let trc = read(&d, "l.trc");
    let names = trc.lines().nth(3).unwrap();
    assert!(
        names.starts_with("Frame#\tTime\ta,\"b\t\t\tt_ab\t\t\t=c|x\t\t\t"),
        "{names}"
    );
    assert_eq!(names.split('\t').count(), 2 + 3 * 36);
}

#[test]
fn import_trc_reads_back_the_trc_soma_writes() {
    let d = scratch("trc-round-trip");
    let r = soma_in(&d, &["import", "pc_int.c3d", "-o", "m.trc"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    let c3d = soma_in(&d, &["import", "pc_int.c3d", "-o", "a.csv"]);
    let trc = soma_in(&d, &["import", "m.trc", "-o", "b.csv"]);
    assert!(trc.starts_with("exit: 0"), "{trc}");
    // The same markers, frames and visibility; units now m (and the C3D's analog
    // channels, platforms and events, which a TRC file does not hold, left out).
    let body = |s: &str| {
        let mut extras = false;
        s.lines()
            .filter(|l| {
                extras = (extras || l.starts_with("analog:")) && !l.starts_with("written:");
                !extras
            })
            .filter(|l| !l.starts_with("C3D") && !l.starts_with("TRC") && !l.starts_with("units"))
            .map(|l| l.replace("a.csv", "b.csv"))
            .collect::<Vec<_>>()
    };
    assert_eq!(body(&c3d), body(&trc));
    assert!(trc.contains("TRC markers: m.trc\n") && trc.contains("units:   m (written in m)"));
    // Its CSV is the C3D's: both from the same numbers, written with 6 decimals.
    assert_eq!(read(&d, "a.csv"), read(&d, "b.csv"));
    // TRC to TRC.
    let r = soma_in(&d, &["import", "m.trc", "-o", "n.trc"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    assert_eq!(
        read(&d, "m.trc").replacen("m.trc", "n.trc", 1),
        read(&d, "n.trc")
    );
}

#[test]
fn trc_frames_count_overflow_is_an_error() {
    let d = scratch("trc-bad");
    let r = soma_in(&d, &["import", "pc_int.c3d", "-o", "m.trc"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    let text = read(&d, "m.trc").replacen("\t89\t36\t", "\t18446744073709551615\t36\t", 1);
    let line = refused(
        "trc-bad",
        "t.trc",
        text.as_bytes(),
        "89 frames, but NumFrames (line 3) says 18446744073709551615 (truncated file?)",
        2.0,
    );
    insta::assert_snapshot!(line);
}

golden!(err_inverse_trc_is_markers, "inverse", "--motion", "x.trc");

// ------------------------------------------------------------------------------------------
// Real files (tests/data), time windows, BVH options, built-in mappings, angles past 90°
// ------------------------------------------------------------------------------------------

/// A scratch folder with the fixtures and these files of the repository's tests/data.
fn scratch_with(name: &str, files: &[&str]) -> PathBuf {
    let d = scratch(name);
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data");
    for f in files {
        let p = data.join(f);
        std::fs::copy(&p, d.join(p.file_name().unwrap())).unwrap();
    }
    d
}

macro_rules! real_golden {
    ($name:ident, [$($file:expr),*], $($arg:expr),*) => {
        #[test]
        fn $name() {
            let d = scratch_with(stringify!($name), &[$($file),*]);
            insta::assert_snapshot!(soma_in(&d, &[$($arg),*]));
        }
    };
}

real_golden!(
    import_gait10dof_planar_window,
    ["opensim-models/Gait10dof18musc/subject01_walk_IK.mot"],
    "import",
    "subject01_walk_IK.mot",
    "--start",
    "0.4",
    "--end",
    "1.0"
);
real_golden!(
    import_tutorial_normal_mot,
    ["opensim-models/Intro_to_Musculoskeletal_Modeling/normal.mot"],
    "import",
    "normal.mot"
);
real_golden!(
    import_opensim_walk_trc,
    ["opensim-models/Gait2392_Simbody/subject01_walk1.trc"],
    "import",
    "subject01_walk1.trc"
);
real_golden!(
    import_mixamo_bvh_prefix,
    ["bvh/mixamo-freebvh-cut.bvh"],
    "import",
    "mixamo-freebvh-cut.bvh",
    "--mapping",
    "mixamo-bvh",
    "--bvh-prefix",
    "mixamorig:",
    "--scale",
    "0.01"
);
real_golden!(
    import_cmu_bvh_drop_tpose,
    ["bvh/cmu-12_01-walk-cut.bvh"],
    "import",
    "cmu-12_01-walk-cut.bvh",
    "--scale",
    "0.056444",
    "--drop-tpose"
);
real_golden!(
    import_cmu_bvh_unit_hint,
    ["bvh/cmu-12_01-walk-cut.bvh"],
    "import",
    "cmu-12_01-walk-cut.bvh"
);
real_golden!(
    import_humanik_bvh_root_offset,
    ["bvh/humanik-walk01-cut.bvh"],
    "import",
    "humanik-walk01-cut.bvh",
    "--mapping",
    "humanik-bvh",
    "--scale",
    "0.01",
    "--bvh-ignore-root-offset"
);
real_golden!(
    import_3dsmax_bvh,
    ["bvh/cmu-3dsmax-mocapbank-cut.bvh"],
    "import",
    "cmu-3dsmax-mocapbank-cut.bvh",
    "--mapping",
    "cmu-3dsmax-bvh",
    "--scale",
    "0.01"
);
golden!(
    inverse_motion_elbow_window,
    "inverse",
    "--motion",
    "elbow.mot",
    "--start",
    "0.1",
    "--end",
    "0.5"
);
// Bad inputs of the new paths: a window after the end, a start after the end, a prefix that
// matches nothing, a mapping name that does not exist.
golden!(err_window_empty, "import", "elbow.mot", "--start", "5");
golden!(
    err_window_start_after_end,
    "inverse",
    "--motion",
    "elbow.mot",
    "--start",
    "0.5",
    "--end",
    "0.1"
);
golden!(
    err_bvh_prefix_matches_nothing,
    "import",
    "cmu-like.bvh",
    "--bvh-prefix",
    "mixamorig:"
);
golden!(
    err_mapping_name_unknown,
    "import",
    "cmu-like.bvh",
    "--mapping",
    "no-such-bvh"
);

/// The joints of huston-male-50, in body order.
const JOINTS: [&str; 17] = [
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

#[test]
fn a_knee_flexed_112_degrees_converts_to_112_with_no_jumps() {
    // An old soma .mot (Bryant angles, no sequence line): a knee flexed 112° about y can only
    // be written there as alpha 180, beta 68, gamma 180 (Rx(π) Ry(68°) Rz(π) = Ry(112°)),
    // and one flexed 80° as 0, 80, 0.
    let d = scratch("knee112");
    let mut s =
        String::from("old\nversion=1\ninDegrees=yes\nendheader\ntime\troot_tx\troot_ty\troot_tz");
    for j in JOINTS {
        s.push_str(&format!("\t{j}_alpha\t{j}_beta\t{j}_gamma"));
    }
    s.push('\n');
    for (i, knee) in [[0.0, 80.0, 0.0], [180.0, 68.0, 180.0], [0.0, 80.0, 0.0]]
        .iter()
        .enumerate()
    {
        s.push_str(&format!("{}\t0\t1\t0", i as f64 * 0.01));
        for j in JOINTS {
            let a = if j == "right_knee" { *knee } else { [0.0; 3] };
            s.push_str(&format!("\t{}\t{}\t{}", a[0], a[1], a[2]));
        }
        s.push('\n');
    }
    write(&d, "old.mot", &s);
    let r = soma_in(&d, &["import", "old.mot", "-o", "new.mot"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    assert!(
        r.contains("right_knee (yxz)       alpha     0.00 ..    0.00  beta    80.00 ..  112.00  gamma     0.00 ..    0.00"),
        "{r}"
    );
    let new = read(&d, "new.mot");
    assert!(new.contains("right_knee:yxz"));
    let rows = mot_numbers(&new);
    let k = 4 + 3 * 12; // time, root (3), then right_knee (body 13) alpha, beta, gamma
    let knee: Vec<[f64; 3]> = rows.iter().map(|r| [r[k], r[k + 1], r[k + 2]]).collect();
    for (got, want) in knee
        .iter()
        .zip([[0.0, 80.0, 0.0], [0.0, 112.0, 0.0], [0.0, 80.0, 0.0]])
    {
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{knee:?}");
        }
    }
    // The converted file reads back to the same summary.
    let back = soma_in(&d, &["import", "new.mot"]);
    assert!(back.contains("beta    80.00 ..  112.00"), "{back}");
}

#[test]
fn view_takes_a_motion_window() {
    let d = scratch("view-window");
    let r = soma_in(
        &d,
        &[
            "view",
            "--motion",
            "elbow.mot",
            "--start",
            "0.2",
            "--end",
            "0.4",
            "-o",
            "v.html",
        ],
    );
    assert!(r.starts_with("exit: 0"), "{r}");
    let bad = soma_in(
        &d,
        &[
            "view",
            "--motion",
            "elbow.mot",
            "--start",
            "9",
            "-o",
            "w.html",
        ],
    );
    assert!(bad.contains("time window: no sample from 9 s"), "{bad}");
}

#[test]
fn import_c3d_reports_analogs_platforms_events_and_the_time_origin() {
    // ezc3d's Qualisys.c3d: frames 705 to 1044 at 200 Hz, 69 analog channels at 2000 Hz, two
    // type 2 platforms, 7 gait events.
    let d = scratch("c3d-qualisys");
    let src =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/data/ezc3d-testFiles/Qualisys.c3d");
    std::fs::copy(src, d.join("q.c3d")).unwrap();
    let r = soma_in(&d, &["import", "q.c3d"]);
    assert!(r.starts_with("exit: 0"), "{r}");
    for line in [
        "frames:  340 at 200 Hz, frame 705 to 1044, 3.520000 s to 5.215000 s (duration 1.695000 s)\n",
        "analog:  69 channels at 2000 Hz (10 samples per frame), units V, N, Nmm\n",
        "force platforms: 2\n",
        "  1: type 2, analog channels 58 59 60 61 62 63, centre (0.2540, 0.2320, 0.0000) m\n",
        "events:  7\n",
        "  LHS at 3.590000 s\n",
        "  RHS at 5.030000 s\n",
    ] {
        assert!(r.contains(line), "`{line}` in {r}");
    }
}
