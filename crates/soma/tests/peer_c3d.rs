//! Peer check: soma's C3D reader against ezc3d on every C3D file of ezc3d's test set
//! (tests/data/ezc3d-testFiles/) and the c3d.org sample: frame, marker and analog counts
//! exact, the labels, the first frame's markers and the first analog sample to the file's
//! precision, and the force platforms' force, centre of pressure and free moment at loaded
//! samples.
//!
//! ezc3d runs in Python (`peers/c3d_peer.py`, PyPI `ezc3d`, pinned in
//! `peers/requirements.txt`). `scripts/test.sh` installs it into `.venv` and sets
//! `SOMA_PYTHON` and `SOMA_REQUIRE_PEERS=1`; then a missing peer is a failure. Run on its own
//! (plain `cargo test`) without a Python that has `ezc3d`, the test says so and passes.

use serde_json::Value;
use soma::io::import::{load_c3d_file, C3dFile};
use std::path::PathBuf;
use std::process::Command;

mod common;
use common::{peer_python, root};

/// The C3D files compared.
fn files() -> Vec<PathBuf> {
    let dir = root().join("tests/data/ezc3d-testFiles");
    let mut f: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "c3d"))
        .collect();
    f.sort();
    f.push(root().join("crates/soma/tests/fixtures/c3d-org-sample02-pc_int.c3d"));
    f
}

fn nums(v: &Value) -> Vec<Option<f64>> {
    v.as_array().unwrap().iter().map(|x| x.as_f64()).collect()
}

/// The largest difference between the first frame's markers (file units), where both have
/// the marker, and whether both miss the same markers.
fn first_frame_difference(c: &C3dFile, peer: &Value) -> f64 {
    let mut worst = 0.0f64;
    let row = &c.markers.positions[0];
    for (m, theirs) in peer["first_frame"].as_array().unwrap().iter().enumerate() {
        let theirs = nums(theirs);
        match (row[m], theirs[0].is_some()) {
            (Some(v), true) => {
                for k in 0..3 {
                    let ours = v[k] / c.metres_per_unit;
                    worst = worst.max((ours - theirs[k].unwrap()).abs());
                }
            }
            (None, false) => {}
            (ours, _) => panic!(
                "{}: marker {m} seen by one reader only (soma {ours:?}, ezc3d {theirs:?})",
                c.file
            ),
        }
    }
    worst
}

/// The worst relative differences, over the platforms' loaded samples, of the force, the
/// centre of pressure (against the plate's size) and the free moment (against |F| × the
/// plate's size).
fn platform_differences(c: &C3dFile, peer: &Value) -> (f64, f64, f64, usize) {
    let (mut df, mut dp, mut dt, mut n) = (0.0f64, 0.0f64, 0.0f64, 0);
    let u = c.metres_per_unit;
    for (i, theirs) in peer["platforms"].as_array().unwrap().iter().enumerate() {
        let Some(k) = c.platforms.iter().position(|p| p.number == i + 1) else {
            // soma refuses a platform whose corners are garbage (FP_Type1's 2 to 4: numbers
            // such as 1e-38 and 5e10), where ezc3d computes from them.
            let why = c
                .warnings
                .iter()
                .find(|w| w.starts_with(&format!("force platform {}:", i + 1)));
            eprintln!("{}: platform {} not read by soma: {why:?}", c.file, i + 1);
            assert!(why.is_some());
            continue;
        };
        let p = &c.platforms[k];
        let i = k;
        assert_eq!(u64::from(p.plate_type), theirs["type"].as_u64().unwrap());
        let loads = c.platform_loads(i).unwrap();
        let size = (p.corners[0] - p.corners[2]).norm() / u;
        for s in theirs["samples"].as_array().unwrap() {
            let k = s["index"].as_u64().unwrap() as usize;
            let (f, cop, tz) = (nums(&s["force"]), nums(&s["cop"]), nums(&s["tz"]));
            let fmag = (0..3).map(|j| f[j].unwrap().powi(2)).sum::<f64>().sqrt();
            for j in 0..3 {
                df = df.max((loads.force[k][j] - f[j].unwrap()).abs() / fmag);
                dp = dp.max((loads.cop[k][j] / u - cop[j].unwrap()).abs() / size);
                dt = dt.max((loads.free_moment[k][j] / u - tz[j].unwrap()).abs() / (fmag * size));
            }
            n += 1;
        }
    }
    (df, dp, dt, n)
}

#[test]
fn ezc3d_agrees_on_every_test_file() {
    let Some(py) = peer_python("ezc3d", "ezc3d") else {
        return;
    };
    let files = files();
    assert!(files.len() >= 10, "{}", files.len());
    let out = Command::new(&py)
        .arg(root().join("peers/c3d_peer.py"))
        .args(&files)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let peer: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mut compared_platforms = 0;
    for f in &files {
        let name = f.file_name().unwrap().to_string_lossy().into_owned();
        let theirs = &peer[f.to_string_lossy().as_ref()];
        assert!(theirs.get("error").is_none(), "{name}: ezc3d: {theirs}");
        let c = load_c3d_file(f).unwrap_or_else(|e| panic!("{e}"));
        let m = &c.markers;
        assert_eq!(
            m.positions.len() as u64,
            theirs["frames"].as_u64().unwrap(),
            "{name}: frames"
        );
        assert_eq!(
            m.labels.len() as u64,
            theirs["markers"].as_u64().unwrap(),
            "{name}: markers"
        );
        let labels: Vec<&str> = theirs["labels"]
            .as_array()
            .unwrap()
            .iter()
            .map(|l| l.as_str().unwrap())
            .collect();
        for (ours, t) in m.labels.iter().zip(&labels) {
            if !t.is_empty() {
                assert_eq!(ours, t, "{name}: labels");
            }
        }
        assert_eq!(
            c.analogs.channels.len() as u64,
            theirs["analogs"].as_u64().unwrap(),
            "{name}: analog channels"
        );
        assert_eq!(
            c.analogs.len() as u64,
            theirs["analog_samples"].as_u64().unwrap(),
            "{name}: analog samples"
        );
        if let Some(r) = theirs["analog_rate"].as_f64().filter(|r| *r > 0.0) {
            assert!(
                (c.analogs.rate_hz - r).abs() < 1e-6 * r,
                "{name}: {} vs {r}",
                c.analogs.rate_hz
            );
        }
        // Markers: the same f32, or int16 times scale, in f64: equal but for the rounding of
        // the unit conversion (2.3e-13 file units measured at worst).
        if !m.positions.is_empty() {
            let d = first_frame_difference(&c, theirs);
            assert!(
                d < 1e-9,
                "{name}: first-frame markers differ by {d:e} file units"
            );
            eprintln!("{name}: first frame's markers within {d:.1e} file units");
        }
        let a = nums(&theirs["first_analog"]);
        for (ch, t) in c.analogs.channels.iter().zip(&a) {
            let (ours, t) = (ch.values[0], t.unwrap());
            assert!(
                (ours - t).abs() <= 1e-5 * t.abs().max(1.0),
                "{name}: analog {}: {ours} vs {t}",
                ch.label
            );
        }
        if theirs["platforms_read"].as_bool() == Some(true) {
            let n = theirs["platforms"].as_array().unwrap().len();
            assert_eq!(c.platform_fault, None, "{name}");
            let (df, dp, dt, k) = platform_differences(&c, theirs);
            eprintln!(
                "{name}: {n} platforms, {k} loaded samples: force {df:.1e}, COP {dp:.1e}, free moment {dt:.1e} (relative)"
            );
            // Measured at worst 4.1e-16, 6.6e-16 and 1.0e-16: the same formulas in f64.
            assert!(
                df < 1e-12 && dp < 1e-12 && dt < 1e-12,
                "{name}: {df:e} {dp:e} {dt:e}"
            );
            compared_platforms += c.platforms.len();
        }
    }
    assert!(compared_platforms >= 10, "{compared_platforms}");
}
