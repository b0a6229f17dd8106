//! The output folder of a simulation, fed with synthetic samples for `huston-male-50`: every
//! file exists and parses, files appear only on `finish` (atomic), statuses reach the summary,
//! and the same samples give byte-identical files.

use nalgebra::Vector3;
use soma::anthropometry::load_builtin;
use soma::model::Model;
use soma::simulate::output::{
    OutputError, OutputFolder, RunInfo, RunStatus, FILES, LOCK_FILE, PLOT_POINTS,
};
use soma::simulate::{ContactSample, EnergySample, Recorder, Sample};
use std::fs;
use std::path::{Path, PathBuf};

fn model() -> Model {
    load_builtin("huston-male-50").expect("parses")
}

fn info() -> RunInfo {
    RunInfo {
        scenario: "drop".into(),
        model: "huston-male-50".into(),
        model_source: "builtin:huston-male-50".into(),
        model_hash: "fnv1a64:0123456789abcdef".into(),
        description: "synthetic samples: a body dropped from 1 m".into(),
        gravity: Vector3::new(0.0, 0.0, -9.81),
        integrator: "rk4 h=1e-3".into(),
        output_rate: 100.0,
        duration: 2.0,
    }
}

fn fresh_dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sim_output_{name}"));
    let _ = fs::remove_dir_all(&d);
    d
}

const CONTACTS: [(&str, usize); 3] = [("right_heel", 13), ("left_heel", 16), ("head", 8)];

/// Owned data of one synthetic sample: a body falling from 1 m, landing at t = 0.45 s and
/// bouncing on compliant contacts, with some joint motion.
struct Owned {
    t: f64,
    q: Vec<f64>,
    y: Vec<f64>,
    ydot: Vec<f64>,
    tau: Vec<f64>,
    driver: Vec<f64>,
    contacts: Vec<ContactSample>,
    energy: EnergySample,
    com: Vector3<f64>,
    p: Vector3<f64>,
    h: Vector3<f64>,
    singular: Vec<usize>,
}

fn synthetic(n: usize, i: usize) -> Owned {
    let t = i as f64 * 0.01;
    let g = 9.81;
    let m = 74.4;
    let t_land = 0.45;
    let (z, vz) = if t < t_land {
        (1.0 - 0.5 * g * t * t, -g * t)
    } else {
        let s = t - t_land;
        let a = 0.0076 * (-3.0 * s).exp();
        (
            0.0067 - a * (25.0 * s).sin().abs(),
            -g * t_land * (-3.0 * s).exp(),
        )
    };
    let depth = if t < t_land {
        0.0
    } else {
        (0.0067 - z).max(0.0)
    };
    let mut q = vec![0.0; n];
    let mut y = vec![0.0; n];
    q[0] = 0.1 * t;
    q[1] = -0.02 * t;
    q[2] = z;
    y[0] = 0.1;
    y[1] = -0.02;
    y[2] = vz;
    for k in 3..n {
        q[k] = 0.3 * (t * (k as f64) * 0.2).sin();
        y[k] = 0.06 * (k as f64) * (t * (k as f64) * 0.2).cos();
    }
    let ydot: Vec<f64> = (0..n).map(|k| (k as f64 * t).cos()).collect();
    let mut tau: Vec<f64> = (0..n)
        .map(|k| (k as f64 + 1.0) * (3.0 * t + k as f64).sin())
        .collect();
    tau[3 * 2] += 120.0 * (-(t - 0.5) * (t - 0.5) * 50.0).exp(); // lumbar
    let mut driver = vec![0.0; n];
    driver[3 * 4 + 4] = 5.0 * (2.0 * t).sin(); // left elbow
    let contacts = CONTACTS
        .iter()
        .enumerate()
        .map(|(c, &(name, body))| {
            let share = if c == 2 { 0.0 } else { 0.5 };
            let fz = share * 1.2e5 * depth + share * if t > t_land { m * g } else { 0.0 };
            ContactSample {
                name: name.into(),
                body,
                point: Vector3::new(q[0], 0.1 - 0.2 * c as f64, z.min(0.0)),
                force: Vector3::new(-0.1 * fz, 0.0, fz),
                depth: if c == 2 { 0.0 } else { depth },
            }
        })
        .collect();
    let com = Vector3::new(q[0], q[1], z + 0.9);
    let kinetic = 0.5 * m * vz * vz;
    let potential = m * g * z;
    Owned {
        t,
        q,
        y,
        ydot,
        tau,
        driver,
        contacts,
        energy: EnergySample {
            kinetic,
            potential,
            elastic: 0.0,
            total: kinetic + potential + 1e-9 * t,
            ..Default::default()
        },
        com,
        p: Vector3::new(m * 0.1, -m * 0.02, m * vz),
        h: Vector3::new(1e-12 * t, 0.0, 0.0),
        singular: if i == 7 { vec![3] } else { vec![] },
    }
}

fn sample(o: &Owned) -> Sample<'_> {
    Sample {
        t: o.t,
        q: &o.q,
        y: &o.y,
        ydot: &o.ydot,
        joint_moments: &o.tau,
        driver_moments: &o.driver,
        contacts: &o.contacts,
        energy: o.energy,
        mass_center: o.com,
        linear_momentum: o.p,
        angular_momentum: o.h,
        singular: &o.singular,
    }
}

fn record_n(out: &mut OutputFolder, n_coords: usize, samples: usize) {
    for i in 0..samples {
        let o = synthetic(n_coords, i);
        out.record(&sample(&o)).expect("recorded");
    }
}

fn run(dir: &Path, samples: usize, status: RunStatus) -> soma::simulate::output::Summary {
    let m = model();
    let mut out = OutputFolder::create(dir, &m, &info()).expect("created");
    record_n(&mut out, 3 * m.len() + 3, samples);
    out.finish(status).expect("finished")
}

fn names_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .expect("folder")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Rows of a CSV file: the header and the numeric rows, each with the header's column count.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = fs::read_to_string(path).expect("readable");
    assert!(
        text.ends_with('\n'),
        "{} ends with a newline",
        path.display()
    );
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(String::from)
        .collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let r: Vec<f64> = l
                .split(',')
                .map(|f| f.parse::<f64>().unwrap_or_else(|_| panic!("number: {f}")))
                .collect();
            assert_eq!(r.len(), header.len(), "{}: {l}", path.display());
            r
        })
        .collect();
    (header, rows)
}

#[test]
fn every_file_is_written_and_parses() {
    let dir = fresh_dir("every_file");
    let m = model();
    let n = 3 * m.len() + 3;
    let samples = 201;
    let summary = run(&dir, samples, RunStatus::Completed);

    let mut expected: Vec<String> = FILES.iter().map(|f| f.0.to_string()).collect();
    expected.sort();
    assert_eq!(
        names_in(&dir),
        expected,
        "exactly the final files, no .partial"
    );

    let (h, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(rows.len(), samples);
    assert_eq!(h.len(), 1 + 2 * n);
    assert_eq!(h[0], "time_s");
    assert_eq!(h[3], "root.z_m");
    assert!(h.contains(&"left_elbow.beta_deg".to_string()));
    assert!(h.contains(&"left_elbow.wy_radps".to_string()));
    assert_eq!(h[1 + n], "root.vx_mps");
    let last = synthetic(n, samples - 1);
    let r = &rows[samples - 1];
    assert!((r[0] - last.t).abs() < 1e-9);
    assert!((r[3] - last.q[2]).abs() < 1e-9 * last.q[2].abs().max(1.0));
    assert!((r[10] - last.q[9].to_degrees()).abs() < 1e-8, "degrees");

    let (h, rows) = read_csv(&dir.join("joint_moments.csv"));
    assert_eq!((h.len(), rows.len()), (1 + 2 * n, samples));
    assert_eq!(h[1], "root.fx_N");
    assert!(h.contains(&"lumbar.mx_Nm".to_string()));
    assert!(h.contains(&"left_elbow.my_driver_Nm".to_string()));

    let (h, rows) = read_csv(&dir.join("contacts.csv"));
    assert_eq!((h.len(), rows.len()), (1 + 7 * CONTACTS.len() + 3, samples));
    assert_eq!(h[3], "right_heel.fz_N");
    assert_eq!(h[7], "right_heel.depth_m");
    assert_eq!(h[h.len() - 1], "total.fz_N");

    let (h, rows) = read_csv(&dir.join("energy.csv"));
    assert_eq!(
        h,
        [
            "time_s",
            "kinetic_J",
            "potential_J",
            "elastic_J",
            "total_J",
            "drift_rel",
            "contact_J",
            "limit_J",
            "dissipated_J",
            "balance_rel"
        ]
    );
    assert_eq!(rows.len(), samples);
    assert_eq!(rows[0][5], 0.0, "no drift at the first sample");
    assert_eq!(
        (rows[0][8], rows[0][9]),
        (0.0, 0.0),
        "no work, no balance yet"
    );
    for w in rows.windows(2) {
        assert!(w[1][8] >= w[0][8], "the dissipated work never decreases");
    }

    let (h, rows) = read_csv(&dir.join("momentum.csv"));
    assert_eq!((h.len(), rows.len()), (11, samples));
    assert_eq!(h[10], "h.norm_kgm2ps");

    // trajectory.mot: the Storage header, then nRows tab-separated rows of nColumns.
    let mot = fs::read_to_string(dir.join("trajectory.mot")).expect("mot");
    let lines: Vec<&str> = mot.lines().collect();
    assert_eq!(lines[0], "drop");
    assert_eq!(lines[1], "version=1");
    let end = lines
        .iter()
        .position(|l| *l == "endheader")
        .expect("endheader");
    let key = |k: &str| -> usize {
        lines[..end]
            .iter()
            .find_map(|l| l.strip_prefix(k))
            .expect(k)
            .parse()
            .expect("count")
    };
    assert!(lines[..end].contains(&"inDegrees=yes"));
    assert!(lines[..end]
        .iter()
        .any(|l| l.contains("(x, y, z) -> (x, z, -y)")));
    let (rows, cols) = (key("nRows="), key("nColumns="));
    assert_eq!(rows, samples);
    assert_eq!(cols, 1 + n);
    let labels: Vec<&str> = lines[end + 1].split('\t').collect();
    assert_eq!(labels.len(), cols);
    assert_eq!(&labels[..4], ["time", "root_tx", "root_ty", "root_tz"]);
    assert!(labels.contains(&"left_elbow_beta"));
    let data = &lines[end + 2..];
    assert_eq!(data.len(), rows);
    let row: Vec<f64> = data[rows - 1]
        .split('\t')
        .map(|f| f.parse().expect("number"))
        .collect();
    assert_eq!(row.len(), cols);
    // OpenSim Y up = soma Z; OpenSim Z right = -(soma Y left).
    assert!((row[2] - last.q[2]).abs() < 1e-9);
    assert!((row[3] + last.q[1]).abs() < 1e-9);

    // summary.json
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).expect("json"))
            .expect("parses");
    for k in [
        "format",
        "run",
        "status",
        "samples",
        "start_time_s",
        "final_time_s",
        "energy",
        "momentum",
        "contacts",
        "root_force_peak_N",
        "joints",
        "mass_center_start_m",
        "mass_center_end_m",
        "singular",
        "files",
    ] {
        assert!(json.get(k).is_some(), "summary.json has {k}");
    }
    assert_eq!(json["status"]["state"], "completed");
    assert_eq!(json["samples"], samples as u64);
    assert_eq!(json["run"]["scenario"], "drop");
    assert_eq!(json["run"]["model_source"], "builtin:huston-male-50");
    assert_eq!(json["run"]["model_hash"], "fnv1a64:0123456789abcdef");
    assert_eq!(json["run"]["gravity_mps2"][2], -9.81);
    assert_eq!(json["files"].as_array().map(Vec::len), Some(FILES.len()));
    assert_eq!(json["singular"][0]["joint"], "thoracic");
    assert!(
        json["energy"]["drift_max_rel"]["value"]
            .as_f64()
            .expect("drift")
            > 0.0
    );
    assert_eq!(
        json["contacts"]["each"].as_array().map(Vec::len),
        Some(CONTACTS.len())
    );
    assert_eq!(json["contacts"]["each"][2]["peak_force_N"]["value"], 0.0);
    assert_eq!(json["joints"].as_array().map(Vec::len), Some(m.len()));

    // The returned summary agrees with the files.
    assert_eq!(summary.samples, samples as u64);
    assert!((summary.final_time_s.expect("t") - last.t).abs() < 1e-12);
    let lumbar = summary
        .joints
        .iter()
        .find(|j| j.joint == "lumbar")
        .expect("lumbar");
    assert!(lumbar.peak_moment.value > 100.0);
    let elbow = summary
        .joints
        .iter()
        .find(|j| j.joint == "left_elbow")
        .expect("elbow");
    assert!((elbow.peak_driver_moment.value - 5.0).abs() < 0.01);
    assert!(summary.contacts.peak_total_force.value > 74.4 * 9.81);
    assert!((summary.mass_center_start.expect("com").z - 1.9).abs() < 1e-12);

    let txt = fs::read_to_string(dir.join("summary.txt")).expect("txt");
    for s in [
        "status:      completed",
        "right_heel",
        "lumbar",
        "trajectory.mot",
    ] {
        assert!(txt.contains(s), "summary.txt has {s}");
    }

    // Plots: SVG with labelled axes and a legend.
    for (name, must) in [
        ("energy.svg", ["energy (J)", "potential"]),
        ("momentum.svg", ["|H| (kg m^2/s)", "p.z"]),
        ("contacts.svg", ["Fz (N)", "right_heel"]),
        ("joint_moments.svg", ["|M| (N m)", "lumbar"]),
        ("mass_center.svg", ["z (m)", "x (forward)"]),
    ] {
        let svg = fs::read_to_string(dir.join(name)).expect("svg");
        assert!(svg.starts_with("<svg"), "{name}");
        assert!(svg.trim_end().ends_with("</svg>"), "{name}");
        assert!(svg.contains("time (s)"), "{name} has the time axis");
        for s in must {
            assert!(svg.contains(s), "{name} has {s}");
        }
    }
    let contacts_svg = fs::read_to_string(dir.join("contacts.svg")).expect("svg");
    assert!(
        !contacts_svg.contains(">\nhead\n<"),
        "a contact that never touched is left out of the plot"
    );
}

#[test]
fn files_appear_only_on_finish() {
    let dir = fresh_dir("atomic");
    let m = model();
    let mut out = OutputFolder::create(&dir, &m, &info()).expect("created");
    record_n(&mut out, 3 * m.len() + 3, 50);
    let before = names_in(&dir);
    assert!(!before.is_empty());
    assert!(
        before
            .iter()
            .all(|f| f.ends_with(".partial") || f == LOCK_FILE),
        "before finish only .partial files and the lock: {before:?}"
    );
    for (name, _) in FILES {
        assert!(!dir.join(name).exists(), "{name} before finish");
    }
    // Rows are streamed: the partial trajectory already holds the header and the rows.
    let partial = fs::read_to_string(dir.join("trajectory.csv.partial")).unwrap_or_default();
    assert!(partial.lines().count() <= 51);
    out.finish(RunStatus::Completed).expect("finished");
    let after = names_in(&dir);
    assert!(after.iter().all(|f| !f.ends_with(".partial")), "{after:?}");
    assert_eq!(after.len(), FILES.len());
}

#[test]
fn a_process_that_dies_leaves_only_partial_files() {
    let dir = fresh_dir("dies");
    let m = model();
    let mut out = OutputFolder::create(&dir, &m, &info()).expect("created");
    record_n(&mut out, 3 * m.len() + 3, 20);
    // Dropping without finish (an error path) removes the partial files and the lock.
    drop(out);
    assert_eq!(names_in(&dir), Vec::<String>::new());

    // A killed process leaves partial files and its lock file, no longer locked: the next
    // run takes the folder and clears them.
    fs::write(dir.join("trajectory.csv.partial"), "time_s,root.x_m\n0.0,1").expect("write");
    fs::write(dir.join(LOCK_FILE), "4194305\n").expect("write");
    let out = OutputFolder::create(&dir, &m, &info()).expect("a stale lock is taken");
    // The partial file now is the new run's own.
    let partial = fs::read_to_string(dir.join("trajectory.csv.partial")).expect("the new one");
    assert!(!partial.contains("0.0,1"), "{partial}");
    out.finish(RunStatus::Completed).expect("finished");
    assert!(!dir.join(LOCK_FILE).exists());

    // A new run in the same folder clears them, and an earlier run's final files too.
    run(&dir, 5, RunStatus::Completed);
    let mut out = OutputFolder::create(&dir, &m, &info()).expect("created again");
    assert!(!dir.join("summary.json").exists(), "no stale summary");
    assert!(!dir.join("trajectory.csv").exists(), "no stale trajectory");
    record_n(&mut out, 3 * m.len() + 3, 3);
    let s = out.finish(RunStatus::Completed).expect("finished");
    assert_eq!(s.samples, 3);
    let (_, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(rows.len(), 3);
}

#[test]
fn interrupted_and_failed_runs_are_reported() {
    let dir = fresh_dir("interrupted");
    let s = run(&dir, 30, RunStatus::Interrupted { at: 0.29 });
    assert_eq!(s.status, RunStatus::Interrupted { at: 0.29 });
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).expect("json"))
            .expect("parses");
    assert_eq!(json["status"]["state"], "interrupted");
    assert_eq!(json["status"]["at_s"], 0.29);
    let txt = fs::read_to_string(dir.join("summary.txt")).expect("txt");
    assert!(txt.contains("interrupted (Ctrl-C) at t = 0.29 s"), "{txt}");
    let (_, rows) = read_csv(&dir.join("trajectory.csv"));
    assert_eq!(rows.len(), 30, "the valid part is kept");

    let dir = fresh_dir("failed");
    let message = "the state became NaN at t = 0.123 s (body 5)".to_string();
    run(
        &dir,
        12,
        RunStatus::Failed {
            at: 0.123,
            message: message.clone(),
        },
    );
    let json: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("summary.json")).expect("json"))
            .expect("parses");
    assert_eq!(json["status"]["state"], "failed");
    assert_eq!(json["status"]["at_s"], 0.123);
    assert_eq!(json["status"]["message"], message.as_str());
    let txt = fs::read_to_string(dir.join("summary.txt")).expect("txt");
    assert!(txt.contains(&format!("failed at t = 0.123 s: {message}")));
    let mot = fs::read_to_string(dir.join("trajectory.mot")).expect("mot");
    assert!(mot.contains("\nnRows=12\n"));
}

#[test]
fn no_samples_still_gives_a_valid_folder() {
    let dir = fresh_dir("empty");
    let s = run(
        &dir,
        0,
        RunStatus::Failed {
            at: 0.0,
            message: "the initial posture is singular".into(),
        },
    );
    assert_eq!(s.samples, 0);
    assert_eq!(s.final_time_s, None);
    assert_eq!(names_in(&dir).len(), FILES.len());
    let mot = fs::read_to_string(dir.join("trajectory.mot")).expect("mot");
    assert!(mot.contains("\nnRows=0\n"));
    let (h, rows) = read_csv(&dir.join("contacts.csv"));
    assert_eq!(h, ["time_s", "total.fx_N", "total.fy_N", "total.fz_N"]);
    assert!(rows.is_empty());
}

#[test]
fn the_same_samples_give_byte_identical_files() {
    let a = fresh_dir("repro_a");
    let b = fresh_dir("repro_b");
    run(&a, 120, RunStatus::Completed);
    run(&b, 120, RunStatus::Completed);
    for (name, _) in FILES {
        let x = fs::read(a.join(name)).expect("a");
        let y = fs::read(b.join(name)).expect("b");
        assert!(x == y, "{name} differs between two identical runs");
    }
}

#[test]
fn samples_that_do_not_fit_are_refused_without_writing() {
    let dir = fresh_dir("bad");
    let m = model();
    let n = 3 * m.len() + 3;
    let mut out = OutputFolder::create(&dir, &m, &info()).expect("created");
    record_n(&mut out, n, 2);

    let short = synthetic(n - 3, 2);
    let mut o = synthetic(n, 2);
    o.q = short.q;
    let e = out.record(&sample(&o)).expect_err("short q");
    match &e {
        OutputError::Sample { path, problem } => {
            assert!(path.ends_with("trajectory.csv"));
            assert!(problem.contains("q has 51 values"), "{problem}");
        }
        other => panic!("{other}"),
    }

    let mut o = synthetic(n, 2);
    o.contacts.pop();
    let e = out.record(&sample(&o)).expect_err("other contacts");
    assert!(e.to_string().contains("contacts.csv"), "{e}");

    let mut o = synthetic(n, 2);
    o.singular = vec![99];
    assert!(out.record(&sample(&o)).is_err());

    // No drivers at all is allowed (an empty slice).
    let mut o = synthetic(n, 2);
    o.driver.clear();
    out.record(&sample(&o)).expect("no drivers");
    let s = out.finish(RunStatus::Completed).expect("finished");
    assert_eq!(s.samples, 3);
    let (_, rows) = read_csv(&dir.join("joint_moments.csv"));
    assert_eq!(rows.len(), 3, "the refused samples wrote nothing");
}

#[test]
fn plots_stay_small_for_long_runs() {
    let dir = fresh_dir("long");
    let m = model();
    let n = 3 * m.len() + 3;
    let samples = 12_000;
    run(&dir, samples, RunStatus::Completed);
    let (_, rows) = read_csv(&dir.join("energy.csv"));
    assert_eq!(rows.len(), samples, "every sample is in the CSV");
    let svg = fs::read_to_string(dir.join("energy.svg")).expect("svg");
    let mut lines = 0;
    for poly in svg.split("<polyline").skip(1) {
        let points = poly
            .split("points=\"")
            .nth(1)
            .and_then(|p| p.split('"').next())
            .expect("points");
        assert!(points.split_whitespace().count() <= PLOT_POINTS + 2);
        lines += 1;
    }
    assert!(lines >= 5, "{lines} series drawn");
    let _ = n;
}
