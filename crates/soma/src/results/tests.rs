//! The unit tests of the results folder's writer: its atomic files, its lock, its number
//! formats and its envelopes.

use super::format::{push_num, push_time};
use super::*;
use crate::model::{to_opensim, Model};
use crate::simulate::{Recorder, RunSettings, Sample};
use nalgebra::Vector3;
use std::fs::{self, File};
use std::io::BufWriter;
use std::path::{Path, PathBuf};

fn temp_folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-output-{name}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&d);
    d
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// Record `count` samples of the body at rest in the reference posture.
fn record_rest(out: &mut OutputFolder, model: &Model, count: usize) -> Result<(), OutputError> {
    let n = 3 * model.len() + 3;
    let zeros = vec![0.0; n];
    for i in 0..count {
        out.record(&Sample {
            t: i as f64 * 0.01,
            q: &zeros,
            y: &zeros,
            ydot: &[],
            joint_moments: &zeros,
            driver_moments: &[],
            contacts: &[],
            energy: Default::default(),
            mass_center: Vector3::zeros(),
            linear_momentum: Vector3::zeros(),
            angular_momentum: Vector3::zeros(),
            singular: &[],
        })?;
    }
    Ok(())
}

fn male() -> Model {
    crate::anthropometry::load_builtin("huston-male-50")
        .expect("built in")
        .expect("parses")
}

#[test]
fn disk_full_removes_the_partial_files() {
    // An injected write error (the trajectory's writer is a read-only handle of its own
    // partial file, so every flush fails as a full disk's would): the run's error names
    // the file, `finish` refuses, and neither a `.partial` file nor the lock is left.
    let dir = temp_folder("write-error");
    let m = male();
    let mut out = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
    let read_only = File::open(&out.rows.trajectory.partial).expect("open");
    out.rows.trajectory.w = BufWriter::with_capacity(16, read_only);
    let err = record_rest(&mut out, &m, 3).expect_err("the write fails");
    assert!(err.to_string().contains("trajectory.csv.partial"), "{err}");
    let again = record_rest(&mut out, &m, 1).expect_err("broken");
    assert!(matches!(again, OutputError::Incomplete { .. }), "{again}");
    let end = out
        .finish(RunStatus::Completed, &NoPlots)
        .expect_err("incomplete");
    assert!(
        end.to_string().contains("the partial files are removed"),
        "{end}"
    );
    assert_eq!(names(&dir), Vec::<String>::new(), "nothing is left");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_output_folder_dropped_without_finish_removes_its_partial_files() {
    let dir = temp_folder("dropped");
    let m = male();
    let mut out = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
    record_rest(&mut out, &m, 5).expect("recorded");
    let during = names(&dir);
    assert!(during.contains(&LOCK_FILE.to_string()), "{during:?}");
    assert!(during.iter().any(|n| n.ends_with(".partial")), "{during:?}");
    drop(out);
    assert_eq!(names(&dir), Vec::<String>::new());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_second_run_into_a_locked_folder_is_refused() {
    let dir = temp_folder("locked");
    let m = male();
    let mut first = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("created");
    record_rest(&mut first, &m, 4).expect("recorded");
    let err = OutputFolder::create(&dir, &m, &RunInfo::default()).expect_err("locked");
    match &err {
        OutputError::Locked { path, pid, .. } => {
            assert_eq!(path, &dir);
            assert_eq!(*pid, Some(std::process::id()));
        }
        other => panic!("{other}"),
    }
    let text = err.to_string();
    assert!(text.contains(&dir.display().to_string()), "{text}");
    assert!(
        text.contains(&format!("process {}", std::process::id())),
        "{text}"
    );
    // The refused run touched nothing of the first one.
    let s = first
        .finish(RunStatus::Completed, &NoPlots)
        .expect("finished");
    assert_eq!(s.samples, 4);
    let rows = fs::read_to_string(dir.join("trajectory.csv")).expect("csv");
    assert_eq!(rows.lines().count(), 5);
    assert!(!dir.join(LOCK_FILE).exists(), "the lock file is removed");
    // Unlocked: the next run may write.
    let next = OutputFolder::create(&dir, &m, &RunInfo::default()).expect("unlocked");
    next.finish(RunStatus::Completed, &NoPlots)
        .expect("finished");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_empty_output_folder_name_is_refused() {
    let err =
        OutputFolder::create(Path::new(""), &male(), &RunInfo::default()).expect_err("refused");
    assert!(matches!(err, OutputError::Folder { .. }), "{err}");
    assert!(err.to_string().contains("current folder"), "{err}");
}

#[test]
fn digits_17_round_trip_every_f64_exactly() {
    // --digits 17: the text of any f64 (normal, subnormal, extreme, ±0) parses back to
    // the same bits (-0 is written as 0); without --digits the formats are the default.
    let mut r = crate::test_util::Lcg(97);
    let mut values = vec![
        0.0,
        -0.0,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0,
        5e-324,
        -5e-324,
        f64::MAX,
        f64::MIN,
        f64::EPSILON,
        1.0 - f64::EPSILON / 2.0,
        0.1,
        1.0106,
        2.9999999999999996,
        1e22,
        1e23,
    ];
    for _ in 0..200_000 {
        // Random bit patterns: every exponent, subnormals included.
        let bits = ((r.next() + 1.0) * 2f64.powi(31)) as u64
            ^ (((r.next() + 1.0) * 2f64.powi(31)) as u64) << 32;
        let v = f64::from_bits(bits);
        if v.is_finite() {
            values.push(v);
        }
        values.push(r.next() * 10f64.powi((r.next() * 300.0) as i32));
    }
    let mut line = Vec::new();
    for &v in &values {
        for time in [false, true] {
            line.clear();
            if time {
                push_time(&mut line, v, Some(MAX_DIGITS));
            } else {
                push_num(&mut line, b',', v, Some(MAX_DIGITS));
            }
            let text = std::str::from_utf8(&line).unwrap().trim_start_matches(',');
            let back: f64 = text.parse().unwrap();
            assert_eq!(back.to_bits(), (v + 0.0).to_bits(), "{v:e} written {text}");
        }
    }
    let subnormals = values.iter().filter(|v| v.is_subnormal()).count();
    assert!(subnormals > 2, "{subnormals} subnormals");
    // The default formats are those of before.
    for &v in &values[..1000] {
        let (mut a, mut b) = (Vec::new(), Vec::new());
        push_num(&mut a, b',', v, None);
        b.push(b',');
        super::sci::push_sci9(&mut b, v + 0.0);
        assert_eq!(a, b);
    }
    line.clear();
    push_num(&mut line, b',', 1.0106, Some(3));
    push_time(&mut line, 0.07, Some(17));
    assert_eq!(
        std::str::from_utf8(&line).unwrap(),
        ",1.01e07.0000000000000007e-2"
    );
}

#[test]
fn envelope_is_bounded_and_keeps_peaks() {
    let mut e = Envelope::new();
    let n = 1_000_003;
    for i in 0..n {
        let t = i as f64 * 1e-3;
        let v = if i == 777_777 { 50.0 } else { (t).sin() };
        e.push(t, v);
    }
    let pts = e.points();
    assert!(pts.len() <= PLOT_POINTS + 2, "{} points", pts.len());
    assert!(pts.len() > PLOT_POINTS / 4);
    assert!(pts.windows(2).all(|w| w[0].0 <= w[1].0), "time order");
    assert!(pts.iter().any(|p| p.1 == 50.0), "the spike survives");
    assert_eq!(pts.first().map(|p| p.0), Some(0.0));
    assert_eq!(pts.last().map(|p| p.0), Some((n - 1) as f64 * 1e-3));
}

#[test]
fn envelope_keeps_few_points_exactly_and_skips_non_finite() {
    let mut e = Envelope::new();
    for i in 0..10 {
        e.push(i as f64, if i == 3 { f64::NAN } else { i as f64 });
    }
    let pts = e.points();
    assert_eq!(pts.len(), 9);
    assert!(pts.iter().all(|p| p.1.is_finite()));
}

#[test]
fn opensim_axes() {
    // forward stays forward, left becomes -Z (OpenSim Z is right), up becomes Y.
    assert_eq!(
        to_opensim(Vector3::new(1.0, 2.0, 3.0)),
        Vector3::new(1.0, 3.0, -2.0)
    );
}

#[test]
fn the_size_estimate_follows_the_files_written() {
    // A real short run of every built-in scenario: the streamed files' size is within
    // 15% of the estimate, and the rows are those estimated.
    for name in ["fall", "drop", "lift"] {
        let (sc, y0) = crate::test_util::builtin_scenario(name);
        let settings = RunSettings {
            duration: 0.2,
            ..sc.settings
        };
        let row = row_size(&sc.model, sc.setup.contacts.len(), None);
        let e = crate::simulate::estimate_work(&settings, row);
        let dir =
            std::env::temp_dir().join(format!("soma-work-estimate-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut out = OutputFolder::create(&dir, &sc.model, &RunInfo::default()).unwrap();
        crate::simulate::run(
            &sc.model,
            &sc.setup,
            &sc.initial.configuration,
            &y0,
            &settings,
            &mut out,
            &std::sync::atomic::AtomicBool::new(false),
            &mut |_| {},
        )
        .unwrap();
        let s = out.finish(RunStatus::Completed, &NoPlots).unwrap();
        assert_eq!(s.samples as f64, e.rows, "{name}");
        let mut bytes = 0u64;
        let mut numbers = 0usize;
        for file in [
            "trajectory.csv",
            "trajectory.mot",
            "joint_moments.csv",
            "contacts.csv",
            "energy.csv",
            "momentum.csv",
        ] {
            let text = std::fs::read_to_string(dir.join(file)).unwrap();
            let last = text.lines().last().unwrap();
            numbers += last.split([',', '\t']).count();
            bytes += text.len() as u64;
        }
        assert_eq!(numbers, e.numbers_per_row, "{name}");
        let ratio = bytes as f64 / e.bytes;
        assert!(
            (0.85..1.15).contains(&ratio),
            "{name}: {bytes} bytes, {ratio}"
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
