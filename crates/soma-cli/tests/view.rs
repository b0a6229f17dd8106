//! Golden-file tests of `soma view` and `soma plot`: the messages (snapshots) and the files
//! written (checked here: sizes, contents, decoded pixels), and every bad-input path.
//!
//! Each test works in its own temporary folder holding a copy of the fixture results folder
//! (`tests/fixtures/view-result`: `soma simulate fall --duration 0.3`) as `result/` and a copy
//! of the pose `examples/poses/sitting.toml`, so that the paths in the messages are relative and the same on every machine.

use std::path::{Path, PathBuf};

mod common;
use common::soma_in as soma;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// A fresh working folder with `result/` and `pose.toml`.
fn work(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("soma-view-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("result")).unwrap();
    for e in std::fs::read_dir(fixtures().join("view-result")).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dir.join("result").join(e.file_name())).unwrap();
    }
    let sitting = fixtures().join("../../../../examples/poses/sitting.toml");
    std::fs::copy(sitting, dir.join("pose.toml")).unwrap();
    dir
}

fn decode(path: &Path) -> (u32, u32, Vec<u8>) {
    let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut r = dec.read_info().unwrap();
    let mut buf = vec![0; r.output_buffer_size().unwrap()];
    let info = r.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Bounding box (x0, y0, x1, y1) and count of the warm (body-coloured: red well above blue)
/// pixels of an RGB image.
fn body_box(w: u32, h: u32, rgb: &[u8]) -> (usize, usize, usize, usize, usize) {
    let (mut x0, mut y0, mut x1, mut y1, mut n) = (usize::MAX, usize::MAX, 0, 0, 0);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let p = &rgb[(y * w as usize + x) * 3..][..3];
            if i32::from(p[0]) - i32::from(p[2]) > 40 {
                x0 = x0.min(x);
                x1 = x1.max(x);
                y0 = y0.min(y);
                y1 = y1.max(y);
                n += 1;
            }
        }
    }
    (x0, y0, x1, y1, n)
}

fn no_leftovers(dir: &Path) {
    for e in std::fs::read_dir(dir).unwrap() {
        let n = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!n.contains("soma-tmp"), "temporary file left: {n}");
    }
}

#[test]
fn view_reference_page() {
    let d = work("ref-page");
    insta::assert_snapshot!(soma(&d, &["view"]));
    let page = std::fs::read_to_string(d.join("view.html")).unwrap();
    assert!(page.starts_with("<!DOCTYPE html>"));
    assert!(page.contains("soma view: ready"));
    assert!(page.contains("\"model\":\"huston-male-50\""));
    for bad in ["http://", "https://", "src=\"//", "href=\"//"] {
        assert!(!page.contains(bad), "the page refers to {bad}");
    }
    no_leftovers(&d);
}

#[test]
fn view_reference_png_front() {
    let d = work("ref-png");
    insta::assert_snapshot!(soma(
        &d,
        &["view", "--png", "ref.png", "--width", "400", "--height", "400"]
    ));
    assert!(!d.join("view.html").exists(), "only the PNG was asked");
    let (w, h, rgb) = decode(&d.join("ref.png"));
    assert_eq!((w, h), (400, 400));
    let (x0, y0, x1, y1, n) = body_box(w, h, &rgb);
    assert!(n > 10_000, "{n} body pixels");
    assert!(y1 - y0 > 2 * (x1 - x0), "standing: {}x{}", x1 - x0, y1 - y0);
    // The head: the top tenth of the figure is narrower than a third of its width.
    let top: Vec<usize> = (x0..=x1)
        .filter(|&x| {
            (y0..y0 + (y1 - y0) / 10).any(|y| {
                let p = &rgb[(y * w as usize + x) * 3..][..3];
                i32::from(p[0]) - i32::from(p[2]) > 40
            })
        })
        .collect();
    assert!(
        top.len() * 3 < x1 - x0,
        "top row span {} of {}",
        top.len(),
        x1 - x0
    );
    // Centred on the body's midline.
    let mid = (top[0] + top[top.len() - 1]) / 2;
    assert!((mid as i64 - (x0 + x1) as i64 / 2).abs() < 10);
}

#[test]
fn view_pose_sticks_side_png() {
    let d = work("pose");
    insta::assert_snapshot!(soma(
        &d,
        &[
            "view",
            "--pose",
            "pose.toml",
            "--png",
            "p.png",
            "--style",
            "sticks",
            "--view",
            "side",
            "-o",
            "p.html"
        ]
    ));
    let (w, h, rgb) = decode(&d.join("p.png"));
    assert_eq!((w, h), (800, 600));
    assert!(body_box(w, h, &rgb).4 > 2000);
    let page = std::fs::read_to_string(d.join("p.html")).unwrap();
    assert!(page.contains("\"style\":\"sticks\""));
    assert!(page.contains("\"view\":\"side\""));
}

#[test]
fn view_result_page_and_png() {
    let d = work("result");
    insta::assert_snapshot!(soma(
        &d,
        &[
            "view",
            "--result",
            "result",
            "-o",
            "fall.html",
            "--png",
            "fall.png",
            "--time",
            "0.25",
            "--view",
            "iso"
        ]
    ));
    let page = std::fs::read_to_string(d.join("fall.html")).unwrap();
    // 31 samples, 0 to 0.3 s; the page starts at the frame of 0.25 s.
    assert!(page.contains("\"start_frame\":25"), "start frame");
    assert!(page.contains("\"t\":[0.0,0.01,"));
    let (w, h, rgb) = decode(&d.join("fall.png"));
    assert!(body_box(w, h, &rgb).4 > 5000);
    no_leftovers(&d);
}

#[test]
fn plot_energy_default() {
    let d = work("plot-energy");
    insta::assert_snapshot!(soma(&d, &["plot", "result"]));
    let svg = std::fs::read_to_string(d.join("energy.svg")).unwrap();
    for label in [
        "time (s)",
        "energy (J)",
        "relative value (1)",
        "kinetic",
        "potential",
        "Energy",
    ] {
        assert!(svg.contains(label), "no '{label}' in the plot");
    }
}

#[test]
fn plot_every_quantity_has_its_axis_labels() {
    let d = work("plot-all");
    std::fs::create_dir(d.join("plots")).unwrap();
    for (q, labels) in [
        (
            "joint-angles",
            vec!["angle (deg)", "left_knee.beta", "Bryant angles"],
        ),
        (
            "joint-moments",
            vec!["moment (N m)", "force (N)", "right_hip.mx"],
        ),
        (
            "contact-forces",
            vec!["force (N)", "total.fz", "Vertical ground force"],
        ),
        ("energy", vec!["energy (J)"]),
        (
            "momentum",
            vec!["linear momentum (kg m/s)", "angular momentum (kg m^2/s)"],
        ),
        ("mass-centre", vec!["position (m)", "com.z"]),
    ] {
        let out = soma(&d, &["plot", "result", "--quantity", q, "-O", "plots"]);
        assert!(out.starts_with("exit: 0"), "{out}");
        let svg = std::fs::read_to_string(d.join("plots").join(format!("{q}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{q}");
        assert!(svg.contains("time (s)"), "{q}: no time axis label");
        for l in labels {
            assert!(svg.contains(l), "{q}: no '{l}'");
        }
    }
    no_leftovers(&d.join("plots"));
}

#[test]
fn plot_png() {
    let d = work("plot-png");
    insta::assert_snapshot!(soma(
        &d,
        &[
            "plot",
            "result",
            "--quantity",
            "contact-forces",
            "-o",
            "cf.png"
        ]
    ));
    let (w, h, rgb) = decode(&d.join("cf.png"));
    // Two panels of 420 pixels, 900 wide, like the SVG.
    assert_eq!((w, h), (900, 840));
    let dark = rgb.chunks(3).filter(|p| p.iter().all(|&c| c < 80)).count();
    let white = rgb
        .chunks(3)
        .filter(|p| p.iter().all(|&c| c == 255))
        .count();
    // Axes, ticks and text are dark; most of the picture is white.
    assert!(dark > 5000, "{dark} dark pixels");
    assert!(white > (w * h) as usize / 2, "{white} white pixels");
    // Text was drawn: the top rows hold the title, centred.
    let title_dark = (0..30usize)
        .flat_map(|y| (0..w as usize).map(move |x| (x, y)))
        .filter(|&(x, y)| rgb[(y * w as usize + x) * 3] < 100)
        .count();
    assert!(
        title_dark > 200,
        "{title_dark} dark pixels in the title rows"
    );
    let out = soma(&d, &["plot", "result", "--format", "png", "-O", "."]);
    assert!(out.contains("wrote ./energy.png: PNG plot"), "{out}");
    assert_eq!(decode(&d.join("energy.png")).0, 900);
}

#[test]
fn plot_columns() {
    let d = work("plot-columns");
    insta::assert_snapshot!(soma(
        &d,
        &[
            "plot",
            "result",
            "--columns",
            "left_knee.beta_deg,total.fz_N,right_knee.beta_deg",
            "-o",
            "c.svg"
        ]
    ));
    let svg = std::fs::read_to_string(d.join("c.svg")).unwrap();
    for l in [
        "angle (deg)",
        "force (N)",
        "left_knee.beta",
        "right_knee.beta",
        "total.fz",
        "trajectory.csv",
        "contacts.csv",
    ] {
        assert!(svg.contains(l), "no '{l}'");
    }
}

macro_rules! bad {
    ($name:ident, $setup:expr, $($arg:expr),*) => {
        #[test]
        fn $name() {
            let d = work(stringify!($name));
            #[allow(clippy::redundant_closure_call)]
            ($setup)(&d);
            let out = soma(&d, &[$($arg),*]);
            assert!(!out.starts_with("exit: 0"), "{out}");
            insta::assert_snapshot!(out);
            no_leftovers(&d);
        }
    };
}

fn nothing(_: &Path) {}

bad!(
    error_missing_result_folder,
    nothing,
    "view",
    "--result",
    "no-such-folder"
);
bad!(
    error_result_is_a_file,
    nothing,
    "view",
    "--result",
    "pose.toml"
);
bad!(
    error_result_without_trajectory,
    |d: &Path| std::fs::remove_file(d.join("result/trajectory.csv")).unwrap(),
    "view",
    "--result",
    "result"
);
bad!(
    error_truncated_trajectory,
    |d: &Path| {
        let p = d.join("result/trajectory.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, &t[..t.len() - 300]).unwrap();
    },
    "view",
    "--result",
    "result"
);
bad!(
    error_trajectory_not_a_number,
    |d: &Path| {
        let p = d.join("result/trajectory.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        let mut lines: Vec<String> = t.lines().map(str::to_string).collect();
        let mut f = lines[3].split(',').map(str::to_string).collect::<Vec<_>>();
        f[2] = "abc".into();
        lines[3] = f.join(",");
        std::fs::write(&p, lines.join("\n")).unwrap();
    },
    "view",
    "--result",
    "result"
);
bad!(
    error_trajectory_header_only,
    |d: &Path| {
        let p = d.join("result/trajectory.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, t.lines().next().unwrap()).unwrap();
    },
    "view",
    "--result",
    "result"
);
bad!(
    error_trajectory_missing_column,
    |d: &Path| {
        let p = d.join("result/trajectory.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        std::fs::write(&p, t.replacen("left_elbow.beta_deg", "left_elbow.b_deg", 1)).unwrap();
    },
    "view",
    "--result",
    "result"
);
bad!(
    error_time_not_monotonic,
    |d: &Path| {
        let p = d.join("result/trajectory.csv");
        let t = std::fs::read_to_string(&p).unwrap();
        std::fs::write(
            &p,
            t.replacen("\n0.020000000,", "\n0.005000000,", 1).replacen(
                "\n0.010000000,",
                "\n0.030000000,",
                1,
            ),
        )
        .unwrap();
    },
    "view",
    "--result",
    "result"
);
bad!(
    error_time_out_of_range,
    nothing,
    "view",
    "--result",
    "result",
    "--time",
    "5"
);
bad!(
    error_time_negative,
    nothing,
    "view",
    "--png",
    "x.png",
    "--time",
    "-1"
);
bad!(
    error_time_nan,
    nothing,
    "view",
    "--result",
    "result",
    "--time",
    "nan"
);
bad!(error_time_not_a_number, nothing, "view", "--time", "soon");
bad!(
    error_pose_and_result,
    nothing,
    "view",
    "--pose",
    "pose.toml",
    "--result",
    "result"
);
bad!(
    error_bad_pose,
    nothing,
    "view",
    "--pose",
    "result/summary.json"
);
bad!(
    error_png_zero_width,
    nothing,
    "view",
    "--png",
    "x.png",
    "--width",
    "0"
);
bad!(
    error_output_directory_missing,
    nothing,
    "view",
    "-o",
    "no/such/dir/v.html"
);
bad!(error_unknown_model, nothing, "view", "no-such-model");
bad!(
    error_plot_unknown_quantity,
    nothing,
    "plot",
    "result",
    "--quantity",
    "speed"
);
bad!(
    error_plot_unknown_column,
    nothing,
    "plot",
    "result",
    "--columns",
    "left_knee.beta_deg,knee_rad"
);
bad!(
    error_plot_column_not_in_quantity,
    nothing,
    "plot",
    "result",
    "--quantity",
    "energy",
    "--columns",
    "total.fz_N"
);
bad!(
    error_plot_empty_columns,
    nothing,
    "plot",
    "result",
    "--columns",
    ","
);
bad!(error_plot_missing_folder, nothing, "plot", "nowhere");
bad!(
    error_plot_missing_file,
    |d: &Path| std::fs::remove_file(d.join("result/energy.csv")).unwrap(),
    "plot",
    "result",
    "--quantity",
    "energy"
);
bad!(
    error_plot_bad_summary,
    |d: &Path| std::fs::write(d.join("result/summary.json"), "{ not json").unwrap(),
    "plot",
    "result"
);
bad!(
    error_plot_both_outputs,
    nothing,
    "plot",
    "result",
    "-o",
    "a.svg",
    "-O",
    "."
);

#[test]
fn view_imported_bvh_motion() {
    // The CMU-like BVH fixture (T-pose, inches): arms out sideways, so the figure is wider
    // than in the reference posture, and the page carries its frames.
    let d = work("bvh");
    let bvh = fixtures().join("motion/cmu-like.bvh");
    std::fs::copy(bvh, d.join("walk.bvh")).unwrap();
    insta::assert_snapshot!(soma(
        &d,
        &[
            "view",
            "--motion",
            "walk.bvh",
            "--scale",
            "0.056444",
            "--png",
            "walk.png",
            "-o",
            "walk.html",
            "--width",
            "400",
            "--height",
            "400"
        ]
    ));
    let (w, h, rgb) = decode(&d.join("walk.png"));
    let (x0, y0, x1, y1, n) = body_box(w, h, &rgb);
    assert!(n > 5_000, "{n} body pixels");
    assert!(
        x1 - x0 > (y1 - y0) * 3 / 4,
        "arms out: {}x{}",
        x1 - x0,
        y1 - y0
    );
    let page = std::fs::read_to_string(d.join("walk.html")).unwrap();
    assert!(page.contains("walk.bvh"));
    no_leftovers(&d);
}

#[test]
fn err_view_motion_with_pose() {
    let d = work("motion-pose");
    std::fs::copy(fixtures().join("motion/elbow.mot"), d.join("elbow.mot")).unwrap();
    insta::assert_snapshot!(soma(
        &d,
        &["view", "--motion", "elbow.mot", "--pose", "pose.toml"]
    ));
}

#[test]
fn err_view_motion_truncated() {
    let d = work("motion-bad");
    std::fs::write(
        d.join("bad.mot"),
        "version=1\nnRows=2\nnColumns=2\nendheader\ntime\tx\n0\t1\n0.1",
    )
    .unwrap();
    insta::assert_snapshot!(soma(&d, &["view", "--motion", "bad.mot"]));
    assert!(!d.join("view.html").exists());
}

// ---- Issue 14: the viewer draws the model the run used ----

/// `soma simulate` with an edited copy of `huston-male-50.toml` (same name, a heavier and
/// broader chest) into `result-edited/`, in `d`.
fn run_with_edited_model(d: &Path) -> PathBuf {
    let male = fixtures().join("../../../../data/models/huston-male-50.toml");
    let text = std::fs::read_to_string(male).unwrap();
    let chest = "inertia = [0.0775, 0.05375, 0.0775]";
    assert_eq!(text.matches(chest).count(), 1);
    let edited = d.join("edited.toml");
    std::fs::write(&edited, text.replace(chest, "inertia = [0.6, 0.2, 0.6]")).unwrap();
    std::fs::write(
        d.join("edited-fall.toml"),
        "name = \"edited-fall\"\nmodel = \"edited.toml\"\nduration = 0.1\n",
    )
    .unwrap();
    let out = soma(
        d,
        &[
            "simulate",
            "edited-fall.toml",
            "--quiet",
            "--out",
            "result-edited",
        ],
    );
    assert!(out.starts_with("exit: 0"), "{out}");
    edited
}

#[test]
fn view_result_draws_the_edited_model_the_run_used() {
    let d = work("edited-model");
    let edited = run_with_edited_model(&d);
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(d.join("result-edited/summary.json")).unwrap(),
    )
    .unwrap();
    let abs = std::fs::canonicalize(&edited).unwrap();
    assert_eq!(
        std::fs::canonicalize(summary["run"]["model_source"].as_str().unwrap()).unwrap(),
        abs
    );
    assert!(summary["run"]["model_hash"]
        .as_str()
        .unwrap()
        .starts_with("fnv1a64:"));
    let png = |model: Option<&str>, file: &str| {
        let mut args = vec!["view"];
        args.extend(model);
        args.extend(["--result", "result-edited", "--png", file]);
        let out = soma(&d, &args);
        assert!(out.starts_with("exit: 0"), "{out}");
        std::fs::read(d.join(file)).unwrap()
    };
    let stored = png(None, "stored.png");
    let named = png(Some("edited.toml"), "named.png");
    let builtin = png(Some("huston-male-50"), "builtin.png");
    assert_eq!(stored, named, "drawn with the edited model the run used");
    assert_ne!(stored, builtin, "not with the built-in geometry");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn view_result_refuses_a_model_file_changed_since_the_run() {
    let d = work("changed-model");
    let edited = run_with_edited_model(&d);
    let summary = std::fs::read_to_string(d.join("result-edited/summary.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&summary).unwrap();
    let (source, hash) = (
        v["run"]["model_source"].as_str().unwrap().to_string(),
        v["run"]["model_hash"].as_str().unwrap().to_string(),
    );
    // Edited again after the run.
    let text = std::fs::read_to_string(&edited).unwrap();
    std::fs::write(&edited, text.replace("mass = 18.58", "mass = 20.58")).unwrap();
    let out = soma(&d, &["view", "--result", "result-edited", "--png", "x.png"]);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(out.contains("result-edited/summary.json"), "{out}");
    assert!(out.contains(&source), "names the file: {out}");
    assert!(out.contains(&hash), "names the run's hash: {out}");
    assert!(out.contains("has changed since the run"), "{out}");
    assert_eq!(out.matches("fnv1a64:").count(), 2, "both hashes: {out}");
    assert!(!d.join("x.png").exists());
    // Gone.
    std::fs::remove_file(&edited).unwrap();
    let out = soma(&d, &["view", "--result", "result-edited", "--png", "x.png"]);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(
        out.contains(&source) && out.contains("cannot be read"),
        "{out}"
    );
    assert!(!out.contains("panicked"), "{out}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn view_result_without_a_recorded_model_source_is_refused() {
    // A summary of an older soma (no run.model_source) cannot tell an edited copy from the
    // built-in: refused, unless the model is named.
    let d = work("no-source");
    let p = d.join("result/summary.json");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let run = v["run"].as_object_mut().unwrap();
    run.remove("model_source");
    run.remove("model_hash");
    std::fs::write(&p, serde_json::to_string_pretty(&v).unwrap()).unwrap();
    insta::assert_snapshot!(soma(&d, &["view", "--result", "result", "--png", "x.png"]));
    let named = soma(
        &d,
        &[
            "view",
            "huston-male-50",
            "--result",
            "result",
            "--png",
            "x.png",
        ],
    );
    assert!(named.starts_with("exit: 0"), "{named}");
    let _ = std::fs::remove_dir_all(&d);
}
