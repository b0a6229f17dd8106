//! Hostile input to the model, pose and scenario readers and the CLI's messages (issue 14): each
//! case ends in one clean message (file, line or key, rule) and exit status 1, with no panic
//! text, quickly.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A fresh folder for one test.
fn folder(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-hostile-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(dir: &Path, args: &[&str]) -> (Output, Duration) {
    let start = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run soma");
    (out, start.elapsed())
}

/// Run soma, expect a clean failure; returns stderr.
fn fails(dir: &Path, args: &[&str]) -> String {
    let (out, took) = run(dir, args);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    assert!(err.starts_with("soma: error: "), "{err}");
    assert_eq!(err.lines().count(), 1, "one message: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(
        !err.chars().any(|c| c.is_control() && c != '\n'),
        "raw control characters: {err:?}"
    );
    assert!(took < Duration::from_secs(20), "{args:?} took {took:?}");
    err
}

fn succeeds(dir: &Path, args: &[&str]) -> String {
    let (out, _) = run(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// A two-body model file in kg and m.
const MODEL: &str = r#"name = "two"
[[body]]
number = 1
name = "trunk"
lower_body = 0
mass = 10.0
origin = [0, 0, 1]
mass_center = [0, 0, 0.2]
inertia = [0.1, 0.1, 0.05]
[[body]]
number = 2
name = "leg"
lower_body = 1
mass = 5.0
origin = [0, 0, -0.1]
mass_center = [0, 0, -0.3]
inertia = [0.05, 0.05, 0.01]
"#;

fn model_with(dir: &Path, file: &str, text: &str) {
    std::fs::write(dir.join(file), text).unwrap();
}

#[test]
fn model_vector_with_four_entries_is_an_error() {
    let d = folder("four");
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("origin = [0, 0, -0.1]", "origin = [0, 0, -0.1, 5]"),
    );
    let e = fails(&d, &["show", "m.toml"]);
    assert!(
        e.contains("m.toml:15:") && e.contains("expected 3 numbers [x, y, z], found 4"),
        "{e}"
    );
    let json = r#"{"name": "one", "body": [{"number": 1, "name": "b", "lower_body": 0,
        "mass": 2.0, "origin": [0,0,0], "mass_center": [0,0,0,0,0,0], "inertia": [1,1,1]}]}"#;
    model_with(&d, "m.json", json);
    let e = fails(&d, &["show", "m.json"]);
    assert!(e.contains("m.json:2:") && e.contains("found 6"), "{e}");
}

#[test]
fn inertia_rounding_inf_is_an_error() {
    let d = folder("rounding");
    for h in ["inf", "nan", "1e300"] {
        model_with(
            &d,
            "m.toml",
            &MODEL
                .replace(
                    "[[body]]\nnumber = 1",
                    &format!("[tolerance]\ninertia_rounding = {h}\n[[body]]\nnumber = 1"),
                )
                .replace(
                    "inertia = [0.05, 0.05, 0.01]",
                    "inertia = [0.05, 0.05, -0.01]",
                ),
        );
        let e = fails(&d, &["show", "m.toml"]);
        assert!(
            e.contains("m.toml:3: tolerance.inertia_rounding:")
                && e.contains("from 0 to 1e-3 kg m^2"),
            "{h}: {e}"
        );
    }
}

#[test]
fn joint_named_root_is_an_error() {
    let d = folder("root");
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("name = \"leg\"", "name = \"leg\"\njoint = \"root\""),
    );
    let e = fails(&d, &["show", "m.toml"]);
    assert!(
        e.contains("m.toml:13: body 2 (leg): joint: joint name 'root' is reserved"),
        "{e}"
    );
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("name = \"leg\"", "name = \"leg\"\njoint = \"hip.beta\""),
    );
    let e = fails(&d, &["show", "m.toml"]);
    assert!(e.contains("joint name 'hip.beta' contains '.'"), "{e}");
}

#[test]
fn joint_moment_frame_sideways_is_an_error() {
    let d = folder("frame");
    std::fs::write(d.join("s.toml"), "joint_moment_frame = \"sideways\"\n").unwrap();
    let e = fails(&d, &["dynamics", "--state", "s.toml"]);
    assert!(
        e.contains("s.toml:1: joint_moment_frame: unknown frame 'sideways'"),
        "{e}"
    );
}

#[test]
fn duplicate_contact_sphere_names_are_an_error() {
    let d = folder("spheres");
    let sphere = |body: &str| {
        format!("[[contact.sphere]]\nname = \"heel\"\nbody = \"{body}\"\ncenter = [0, 0, 0]\nradius = 0.05\n")
    };
    std::fs::write(
        d.join("s.toml"),
        format!(
            "name = \"s\"\nduration = 0.01\n[contact]\n{}{}",
            sphere("1"),
            sphere("2")
        ),
    )
    .unwrap();
    let e = fails(&d, &["simulate", "s.toml", "--out", "out", "--quiet"]);
    assert!(
        e.contains("s.toml:")
            && e.contains("contact.sphere[1]: the sphere name 'heel' is used twice"),
        "{e}"
    );
    assert!(!d.join("out").exists(), "nothing written");
}

#[test]
fn principal_1e308_is_an_error() {
    let d = folder("principal");
    let e = fails(
        &d,
        &["principal", "1e308", "1e308", "1e308", "1e308", "0", "0"],
    );
    assert!(
        e.contains("matrix elements I11 1e308") && e.contains("principal moments are not finite"),
        "{e}"
    );
    assert!(!e.contains("NaN") && !e.contains("physical"), "{e}");
}

#[test]
fn inverse_state_gravity_1e308_is_an_error() {
    let d = folder("gravity");
    std::fs::write(d.join("g.toml"), "gravity = [1e308, 0, 0]\n").unwrap();
    for cmd in ["inverse", "dynamics"] {
        let e = fails(&d, &[cmd, "--state", "g.toml"]);
        assert!(
            e.contains("state g.toml:") && e.contains("the largest is gravity [1e308, 0, 0] m/s^2"),
            "{cmd}: {e}"
        );
        assert!(!e.contains("singular"), "{e}");
    }
}

#[test]
fn mass_1e308_is_an_error() {
    let d = folder("mass");
    model_with(&d, "m.toml", &MODEL.replace("mass = 5.0", "mass = 1e308"));
    let e = fails(&d, &["inertia", "m.toml"]);
    assert!(
        e.contains("m.toml:14: body 2 (leg): mass: mass 1e308 kg is beyond the bound of 1e6 kg"),
        "{e}"
    );
    assert!(!e.contains("zero mass"), "{e}");
}

#[test]
fn origin_1e308_is_an_error() {
    let d = folder("origin");
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("origin = [0, 0, -0.1]", "origin = [1e308, 0, -0.1]"),
    );
    let e = fails(&d, &["inertia", "m.toml"]);
    assert!(
        e.contains(
            "m.toml:15: body 2 (leg): origin: origin x 1e308 m is beyond the bound of 1e3 m"
        ),
        "{e}"
    );
}

#[test]
fn pose_with_100000_keys_is_an_error_within_seconds() {
    let d = folder("keys");
    let mut text = String::from("[angles]\na_nobody = [0, 0, 0]\n");
    for i in 0..100_000 {
        text.push_str(&format!("k{i} = [0, 0, 0]\n"));
    }
    std::fs::write(d.join("p.toml"), text).unwrap();
    let start = Instant::now();
    let e = fails(&d, &["kinematics", "--pose", "p.toml"]);
    assert!(
        start.elapsed() < Duration::from_secs(10),
        "{:?}",
        start.elapsed()
    );
    assert!(
        e.contains("p.toml:2: angles.\"a_nobody\": unknown body or joint"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn show_dev_zero_is_an_error() {
    let d = folder("devzero");
    let e = fails(&d, &["show", "/dev/zero"]);
    assert!(
        e.contains("/dev/zero: cannot read the file: a device, not a regular file"),
        "{e}"
    );
}

#[test]
fn show_file_over_64_mib_names_the_cap() {
    let d = folder("cap");
    // A sparse file: no disk space, but its size is over the cap.
    let f = std::fs::File::create(d.join("big.toml")).unwrap();
    f.set_len(64 * 1024 * 1024 + 1).unwrap();
    let e = fails(&d, &["show", "big.toml"]);
    assert!(
        e.contains("big.toml: cannot read the file: the file is larger than the 64 MiB cap"),
        "{e}"
    );
    let e = fails(&d, &["kinematics", "--pose", "big.toml"]);
    assert!(e.contains("64 MiB cap"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}

#[cfg(unix)]
#[test]
fn symlink_loop_is_not_no_such_file() {
    let d = folder("loop");
    std::os::unix::fs::symlink("b.toml", d.join("a.toml")).unwrap();
    std::os::unix::fs::symlink("a.toml", d.join("b.toml")).unwrap();
    for args in [
        vec!["show", "a.toml"],
        vec!["kinematics", "--pose", "a.toml"],
        vec!["simulate", "a.toml", "--out", "out"],
    ] {
        let e = fails(&d, &args);
        assert!(
            e.contains("a.toml: cannot read the file: a symbolic link loop"),
            "{args:?}: {e}"
        );
        assert!(!e.contains("no such file"), "{e}");
    }
}

#[test]
fn folder_named_fall_does_not_shadow_the_builtin_scenario() {
    let d = folder("fall");
    std::fs::create_dir_all(d.join("fall")).unwrap();
    succeeds(
        &d,
        &[
            "simulate",
            "fall",
            "--duration",
            "0.01",
            "--out",
            "out",
            "--quiet",
        ],
    );
    assert!(d.join("out").is_dir());
    // A folder of another name is reported as what it is.
    std::fs::create_dir_all(d.join("mine")).unwrap();
    let e = fails(&d, &["simulate", "mine", "--out", "out2"]);
    assert!(
        e.contains("mine: cannot read the file: a directory, not a regular file"),
        "{e}"
    );
}

#[test]
fn builtin_prefix_is_accepted() {
    let d = folder("prefix");
    // A file of the built-in's name shadows a bare name, never the builtin: spelling.
    std::fs::write(d.join("huston-male-50"), MODEL).unwrap();
    let bare = succeeds(&d, &["show", "huston-male-50"]);
    let builtin = succeeds(&d, &["show", "builtin:huston-male-50"]);
    assert_ne!(bare, builtin);
    assert_eq!(
        builtin,
        succeeds(&folder("prefix-plain"), &["show", "huston-male-50"])
    );
    succeeds(
        &d,
        &[
            "simulate",
            "builtin:fall",
            "--duration",
            "0.01",
            "--out",
            "out",
            "--quiet",
        ],
    );
    let e = fails(&d, &["show", "builtin:nobody"]);
    assert!(
        e.contains("builtin:nobody: not a built-in model (built-ins: huston-male-50"),
        "{e}"
    );
}

#[test]
fn nul_and_esc_in_names_are_escaped() {
    let d = folder("escape");
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("name = \"leg\"", "name = \"le\\u001b[2Jg\""),
    );
    let e = fails(&d, &["show", "m.toml"]);
    assert!(e.contains("control character"), "{e}");
    assert!(e.contains(r"\u{1b}[2J"), "{e}");
    model_with(
        &d,
        "m.toml",
        &MODEL.replace("name = \"leg\"", "name = \"leg\"\njoint = \"h\\u0000ip\""),
    );
    let e = fails(&d, &["show", "m.toml"]);
    assert!(
        e.contains(r"joint name 'h\0ip' contains a control character"),
        "{e}"
    );
    let e = fails(&d, &["show", "no\u{1b}[2Jfile\u{7}.toml"]);
    assert!(
        e.contains(r"no\u{1b}[2Jfile\u{7}.toml: no such file"),
        "{e}"
    );
}

#[test]
fn pose_root_position_1e300_is_an_error() {
    let d = folder("rootpos");
    std::fs::write(d.join("p.toml"), "root_position = [1e300, 0, 0]\n").unwrap();
    let e = fails(&d, &["inertia", "--pose", "p.toml", "--about", "origin"]);
    assert!(
        e.contains("p.toml:1: root_position: 1e300 m is beyond the bound of 1e6 m"),
        "{e}"
    );
    assert!(!e.contains("not a finite number"), "{e}");
}

#[cfg(unix)]
#[test]
fn import_dev_zero_is_an_error() {
    // Motion and marker files go through the same reader, with its 2 GiB cap on recorded data.
    let d = folder("import-devzero");
    for ext in ["bvh", "mot", "c3d", "trc"] {
        let link = d.join(format!("zero.{ext}"));
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink("/dev/zero", &link).unwrap();
        let name = format!("zero.{ext}");
        let e = fails(&d, &["import", &name]);
        assert!(e.contains("a device, not a regular file"), "{ext}: {e}");
    }
    let e = fails(&d, &["view", "--motion", "zero.bvh"]);
    assert!(e.contains("not a regular file"), "{e}");
    let _ = std::fs::remove_dir_all(&d);
}
