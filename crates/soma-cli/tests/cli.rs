//! Golden-file tests of the `soma` command: real output for every command and every error case.
//! Snapshots live in `tests/snapshots/`; review changes with `cargo insta review`.

use std::path::PathBuf;
use std::process::Command;

mod common;
use common::soma_in;

fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures")
}

/// Run `soma` in the fixtures folder; returns "exit: N", stdout and stderr.
fn soma(args: &[&str]) -> String {
    soma_in(&fixtures(), args)
}

macro_rules! golden {
    ($name:ident, $($arg:expr),*) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(soma(&[$($arg),*]));
        }
    };
}

golden!(models, "models");
golden!(models_json, "models", "--format", "json");
golden!(show_male, "show", "huston-male-50");
golden!(show_female_us, "show", "huston-female-50", "--units", "us");
golden!(show_file_json, "show", "good.toml", "--format", "json");
golden!(arrays_male, "arrays", "huston-male-50");
golden!(
    arrays_json,
    "arrays",
    "huston-female-50",
    "--format",
    "json"
);
golden!(inertia_default, "inertia");
golden!(
    inertia_female_us,
    "inertia",
    "huston-female-50",
    "--units",
    "us"
);
golden!(inertia_json, "inertia", "--format", "json");
golden!(
    inertia_json_us,
    "inertia",
    "huston-male-50",
    "--format",
    "json",
    "--units",
    "us"
);
golden!(
    inertia_about_origin,
    "inertia",
    "huston-male-50",
    "--about",
    "origin"
);
golden!(
    inertia_about_point,
    "inertia",
    "good.toml",
    "--about",
    "0,0,-0.3"
);
golden!(
    principal_book_example,
    "principal",
    "30",
    "41",
    "41",
    "-2.449490",
    "-2.449490",
    "-15"
);
golden!(
    principal_json,
    "principal",
    "30",
    "41",
    "41",
    "-2.449490",
    "-2.449490",
    "-15",
    "--format",
    "json"
);
golden!(
    principal_repeated,
    "principal",
    "5",
    "5",
    "1",
    "0",
    "0",
    "0"
);
golden!(
    principal_impossible,
    "principal",
    "1",
    "1",
    "5",
    "0",
    "0",
    "0"
);
golden!(check_female, "check", "huston-female-50");
golden!(
    check_male_json,
    "check",
    "huston-male-50",
    "--format",
    "json"
);
golden!(check_good_file, "check", "good.toml");

// Every bad-input path: a message naming the file, the line, the body and the rule; exit 1.
golden!(err_syntax, "check", "syntax.toml");
golden!(err_missing_field, "check", "missing-field.toml");
golden!(err_unknown_unit, "check", "unknown-unit.toml");
golden!(err_negative_mass, "check", "negative-mass.toml");
golden!(err_zero_mass, "show", "zero-mass.toml");
golden!(err_nan_mass, "inertia", "nan-mass.toml");
golden!(err_inf_origin, "inertia", "inf-origin.toml");
golden!(err_nonsymmetric, "check", "nonsymmetric.toml");
golden!(err_triangle, "check", "triangle.toml");
golden!(err_negative_inertia, "check", "negative-inertia.toml");
golden!(err_self_lower, "arrays", "self-lower.toml");
golden!(err_unknown_lower, "arrays", "unknown-lower.toml");
golden!(err_not_lower, "arrays", "not-lower.toml");
golden!(err_cycle, "arrays", "cycle.toml");
golden!(err_duplicate_name, "check", "duplicate-name.toml");
golden!(err_wrong_type, "check", "wrong-type.toml");
golden!(err_unknown_field, "check", "unknown-field.toml");
golden!(err_json_negative_mass, "check", "negative-mass.json");
golden!(err_json_truncated, "check", "truncated.json");
golden!(err_no_such_model, "inertia", "huston-giant-99");
golden!(err_missing_file, "show", "no/such/file.toml");
golden!(err_bad_about, "inertia", "--about", "1,2");
golden!(
    err_principal_nan,
    "principal",
    "1",
    "1",
    "NaN",
    "0",
    "0",
    "0"
);
golden!(err_usage, "principal", "1", "2");

#[test]
fn builtin_files_load_like_user_files() {
    // The shipped model file, loaded from disk, gives the same report as the built-in name.
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../data/models/huston-male-50.toml");
    let from_file = soma(&["inertia", path.to_str().unwrap(), "--format", "json"]);
    let builtin = soma(&["inertia", "huston-male-50", "--format", "json"]);
    assert_eq!(from_file, builtin);
}

// ---- Poses: kinematics, partials, inertia in a posture (fixtures in tests/fixtures/poses/) ----

golden!(
    kinematics_arm_raised,
    "kinematics",
    "--pose",
    "poses/arm-raised.json"
);
golden!(
    kinematics_moving,
    "kinematics",
    "huston-male-50",
    "--pose",
    "poses/moving.toml"
);
golden!(
    kinematics_moving_us,
    "kinematics",
    "--pose",
    "poses/moving.toml",
    "--units",
    "us"
);
golden!(
    kinematics_moving_json,
    "kinematics",
    "--pose",
    "poses/moving.toml",
    "--format",
    "json"
);
golden!(
    kinematics_arm_json,
    "kinematics",
    "good.toml",
    "--pose",
    "poses/arm-bent.toml",
    "--format",
    "json"
);
golden!(
    kinematics_arm_json_us,
    "kinematics",
    "good.toml",
    "--pose",
    "poses/arm-bent.toml",
    "--format",
    "json",
    "--units",
    "us"
);
golden!(partials_moving, "partials", "--pose", "poses/moving.toml");
golden!(
    partials_arm_json,
    "partials",
    "good.toml",
    "--pose",
    "poses/arm-bent.toml",
    "--format",
    "json"
);
golden!(inertia_pose, "inertia", "--pose", "poses/moving.toml");
golden!(
    inertia_pose_json,
    "inertia",
    "good.toml",
    "--pose",
    "poses/arm-bent.toml",
    "--format",
    "json"
);
golden!(
    inertia_pose_about_us,
    "inertia",
    "--pose",
    "poses/arm-raised.json",
    "--about",
    "origin",
    "--units",
    "us"
);

// Every bad-pose path: the file, the line, the key and the rule; exit 1.
golden!(
    err_pose_unknown_body,
    "kinematics",
    "--pose",
    "poses/unknown-body.json"
);
golden!(
    err_pose_unknown_joint,
    "kinematics",
    "--pose",
    "poses/unknown-joint.toml"
);
golden!(
    err_pose_unknown_coordinate,
    "partials",
    "--pose",
    "poses/unknown-coordinate.toml"
);
golden!(
    err_pose_wrong_count,
    "kinematics",
    "--pose",
    "poses/wrong-count.json"
);
golden!(err_pose_nan, "inertia", "--pose", "poses/nan.toml");
golden!(
    err_pose_unknown_unit,
    "kinematics",
    "--pose",
    "poses/unknown-unit.toml"
);
golden!(
    err_pose_unknown_length_unit,
    "kinematics",
    "--pose",
    "poses/unknown-length-unit.json"
);
golden!(
    err_pose_duplicate_body,
    "kinematics",
    "--pose",
    "poses/duplicate-body.json"
);
golden!(err_pose_syntax, "kinematics", "--pose", "poses/syntax.toml");
golden!(
    err_pose_syntax_json,
    "partials",
    "--pose",
    "poses/syntax.json"
);
golden!(
    err_pose_unknown_key,
    "kinematics",
    "--pose",
    "poses/unknown-key.toml"
);
golden!(
    err_pose_missing_file,
    "kinematics",
    "--pose",
    "poses/no-such-pose.json"
);
golden!(
    err_pose_for_another_model,
    "kinematics",
    "good.toml",
    "--pose",
    "poses/arm-raised.json"
);
golden!(err_pose_required, "kinematics");

/// Run `soma` and parse its JSON output (exit 0 required).
fn soma_json(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(args)
        .current_dir(fixtures())
        .output()
        .expect("run soma");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON output")
}

fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("object").keys().cloned().collect();
    k.sort();
    k
}

fn sorted(list: &[&str]) -> Vec<String> {
    let mut v: Vec<String> = list.iter().map(|s| s.to_string()).collect();
    v.sort();
    v
}

fn cli_json_doc() -> String {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli-json.md");
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn kinematics_json_keys_are_the_documented_ones() {
    const TOP: [&str; 13] = [
        "model",
        "pose",
        "units",
        "total_mass",
        "q",
        "speeds",
        "bodies",
        "mass_center",
        "mass_center_velocity",
        "linear_momentum",
        "angular_momentum",
        "kinetic_energy",
        "landmarks",
    ];
    const BODY: [&str; 7] = [
        "number",
        "name",
        "S_0K",
        "origin",
        "mass_center",
        "angular_velocity",
        "mass_center_velocity",
    ];
    const UNITS: [&str; 8] = [
        "length",
        "mass",
        "angle",
        "velocity",
        "angular_velocity",
        "linear_momentum",
        "angular_momentum",
        "kinetic_energy",
    ];
    const LANDMARK: [&str; 3] = ["name", "body", "position"];
    let doc = cli_json_doc();
    for pose in ["poses/moving.toml", "poses/arm-raised.json"] {
        let v = soma_json(&["kinematics", "--pose", pose, "--format", "json"]);
        assert_eq!(keys(&v), sorted(&TOP));
        assert_eq!(keys(&v["units"]), sorted(&UNITS));
        let bodies = v["bodies"].as_array().unwrap();
        assert_eq!(bodies.len(), 17);
        for b in bodies {
            assert_eq!(keys(b), sorted(&BODY));
        }
        let lms = v["landmarks"].as_array().unwrap();
        assert!(!lms.is_empty());
        for l in lms {
            assert_eq!(keys(l), sorted(&LANDMARK));
        }
    }
    // At rest the velocity keys are null; with speeds, numbers.
    let rest = soma_json(&[
        "kinematics",
        "--pose",
        "poses/arm-raised.json",
        "--format",
        "json",
    ]);
    assert!(rest["kinetic_energy"].is_null());
    assert!(rest["bodies"][3]["angular_velocity"].is_null());
    let moving = soma_json(&[
        "kinematics",
        "--pose",
        "poses/moving.toml",
        "--format",
        "json",
    ]);
    assert!(moving["kinetic_energy"].as_f64().unwrap() > 0.0);
    // The page documents every key, in its section of `soma kinematics`.
    let start = doc
        .find("## `soma kinematics")
        .expect("a section on soma kinematics");
    let end = doc[start + 3..]
        .find("\n## ")
        .map(|i| start + 3 + i)
        .unwrap_or(doc.len());
    let section = &doc[start..end];
    let documented = |k: String| {
        assert!(
            section.contains(&format!("`{k}`")),
            "docs/cli-json.md does not document `{k}` of soma kinematics"
        );
    };
    for k in TOP.iter().chain(&UNITS) {
        documented(k.to_string());
    }
    for k in BODY {
        documented(format!("bodies[].{k}"));
    }
    for k in LANDMARK {
        documented(format!("landmarks[].{k}"));
    }
}

#[test]
fn cli_json_doc_covers_every_command() {
    let doc = cli_json_doc();
    for cmd in [
        "models",
        "show",
        "arrays",
        "inertia",
        "principal",
        "check",
        "kinematics",
        "partials",
    ] {
        assert!(
            doc.contains(&format!("## `soma {cmd}")),
            "no section on soma {cmd}"
        );
    }
    // Every top-level key of each command's JSON is named on the page.
    let runs: [&[&str]; 8] = [
        &["models", "--format", "json"],
        &["show", "good.toml", "--format", "json"],
        &["arrays", "good.toml", "--format", "json"],
        &["inertia", "--about", "com", "--format", "json"],
        &["inertia", "--pose", "poses/zero.toml", "--format", "json"],
        &[
            "principal",
            "1",
            "2",
            "3",
            "0",
            "0",
            "0",
            "--format",
            "json",
        ],
        &["check", "good.toml", "--format", "json"],
        &[
            "partials",
            "good.toml",
            "--pose",
            "poses/arm-bent.toml",
            "--format",
            "json",
        ],
    ];
    for args in runs {
        let v = soma_json(args);
        for k in keys(&v) {
            assert!(
                doc.contains(&format!("`{k}`")),
                "{args:?}: `{k}` undocumented"
            );
        }
    }
}

#[test]
fn left_arm_raised_sideways_puts_the_hand_out_to_the_left() {
    // Upper left arm α = 90° about X relative to the chest: the arm points along +Y. The left
    // hand's mass centre is the shoulder plus (0, 0.975 + 0.975 + 0.283, 0) ft, the shoulder at
    // (0, 0.696, 0.3375 + 0.675 + 0.483) ft (huston-male-50, Tables 10.5 and 10.6).
    let ft = 0.3048;
    let v = soma_json(&[
        "kinematics",
        "--pose",
        "poses/arm-raised.json",
        "--format",
        "json",
    ]);
    let vec = |x: &serde_json::Value| -> [f64; 3] {
        let a = x.as_array().unwrap();
        [0, 1, 2].map(|i| a[i].as_f64().unwrap())
    };
    let shoulder = [0.0, 0.696 * ft, (0.3375 + 0.675 + 0.483) * ft];
    let hand = vec(&v["bodies"][5]["mass_center"]);
    assert_eq!(v["bodies"][5]["name"], "left hand");
    let expected = [
        shoulder[0],
        shoulder[1] + (0.975 + 0.975 + 0.283) * ft,
        shoulder[2],
    ];
    for i in 0..3 {
        assert!(
            (hand[i] - expected[i]).abs() < 1e-12,
            "{hand:?} vs {expected:?}"
        );
    }
    let o4 = vec(&v["bodies"][3]["origin"]);
    for i in 0..3 {
        assert!((o4[i] - shoulder[i]).abs() < 1e-12);
    }
    // The same in feet with --units us.
    let us = soma_json(&[
        "kinematics",
        "--pose",
        "poses/arm-raised.json",
        "--format",
        "json",
        "--units",
        "us",
    ]);
    let hand = vec(&us["bodies"][5]["mass_center"]);
    let expected = [0.0, 0.696 + 0.975 + 0.975 + 0.283, 0.3375 + 0.675 + 0.483];
    for i in 0..3 {
        assert!((hand[i] - expected[i]).abs() < 1e-12, "{hand:?}");
    }
}

#[test]
fn inertia_in_the_reference_pose_equals_the_reference_report() {
    let reference = soma_json(&["inertia", "--format", "json"]);
    let mut posed = soma_json(&["inertia", "--pose", "poses/zero.toml", "--format", "json"]);
    assert_eq!(posed["configuration"], "pose");
    assert_eq!(posed["pose"], "poses/zero.toml");
    let o = posed.as_object_mut().unwrap();
    o.remove("pose");
    o.insert("configuration".into(), "reference".into());
    assert_eq!(posed, reference);
}

#[test]
fn example_poses_load_with_the_default_model() {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/poses");
    let mut n = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        let v = soma_json(&[
            "kinematics",
            "--pose",
            p.to_str().unwrap(),
            "--format",
            "json",
        ]);
        assert_eq!(v["bodies"].as_array().unwrap().len(), 17);
        n += 1;
    }
    assert!(n >= 3);
}

// ---- Dynamics (issue 4) ----

golden!(
    dynamics_rest_json,
    "dynamics",
    "--state",
    "states/rest.json",
    "--format",
    "json"
);
golden!(
    dynamics_push_off,
    "dynamics",
    "--state",
    "../../../../examples/states/push-off.toml"
);
golden!(
    inverse_arm_held_out,
    "inverse",
    "--state",
    "../../../../examples/states/arm-held-out.json"
);
golden!(
    inverse_arm_held_out_json,
    "inverse",
    "huston-male-50",
    "--state",
    "../../../../examples/states/arm-held-out.json",
    "--format",
    "json"
);
golden!(
    err_state_frame,
    "dynamics",
    "--state",
    "states/bad-frame.json"
);
golden!(
    err_state_load_body,
    "dynamics",
    "--state",
    "states/bad-load-body.json"
);
golden!(
    err_state_rates,
    "inverse",
    "--state",
    "states/bad-rates.json"
);
golden!(
    err_state_gravity,
    "dynamics",
    "--state",
    "states/bad-gravity.toml"
);
golden!(err_state_key, "dynamics", "--state", "states/bad-key.json");
golden!(
    err_state_singular,
    "dynamics",
    "states/zero-inertia-model.toml",
    "--state",
    "states/rest.json"
);
golden!(err_state_missing, "dynamics");

#[test]
fn dynamics_json_keys_and_static_balance() {
    // At rest under gravity with free joints, every body falls with g: ẏ root.z = -g and the
    // mass matrix is symmetric.
    let out = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args([
            "dynamics",
            "--state",
            "states/rest.json",
            "--format",
            "json",
        ])
        .current_dir(fixtures())
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for key in ["mass_matrix", "forces", "accelerations", "bodies"] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    let acc = v["accelerations"].as_array().unwrap();
    assert_eq!(acc.len(), 54);
    assert!((acc[2].as_f64().unwrap() + 9.80665).abs() < 1e-9);
    for b in v["bodies"].as_array().unwrap() {
        for key in [
            "number",
            "name",
            "angular_acceleration",
            "mass_center_acceleration",
        ] {
            assert!(b.get(key).is_some(), "missing bodies[].{key}");
        }
        let a = b["mass_center_acceleration"].as_array().unwrap();
        assert!((a[2].as_f64().unwrap() + 9.80665).abs() < 1e-9);
    }
    let m = v["mass_matrix"].as_array().unwrap();
    for (r, row) in m.iter().enumerate() {
        for (c, x) in row.as_array().unwrap().iter().enumerate() {
            assert_eq!(*x, m[c][r]);
        }
    }
    let docs = std::fs::read_to_string(
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs/cli-json.md"),
    )
    .unwrap();
    for key in [
        "mass_matrix",
        "forces",
        "accelerations",
        "angular_acceleration",
        "mass_center_acceleration",
        "root_force",
        "root_moment",
        "joints",
    ] {
        assert!(
            docs.contains(&format!("`{key}`")),
            "docs/cli-json.md does not document `{key}`"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// soma export (docs/export.md)
// ---------------------------------------------------------------------------------------------

golden!(export_urdf, "export", "huston-male-50", "--to", "urdf");
golden!(export_mjcf, "export", "huston-male-50", "--to", "mjcf");
golden!(export_osim, "export", "huston-male-50", "--to", "osim");
golden!(export_biomod, "export", "huston-male-50", "--to", "biomod");
golden!(
    err_export_unknown_format,
    "export",
    "huston-male-50",
    "--to",
    "sdf"
);
golden!(
    err_export_missing_directory,
    "export",
    "huston-male-50",
    "--to",
    "urdf",
    "-o",
    "no-such-directory/male.urdf"
);
golden!(
    err_export_parent_is_a_file,
    "export",
    "huston-male-50",
    "--to",
    "mjcf",
    "-o",
    "good.toml/male.xml"
);
golden!(
    err_export_output_is_a_directory,
    "export",
    "huston-male-50",
    "--to",
    "osim",
    "-o",
    "poses"
);
golden!(err_export_unknown_model, "export", "nobody", "--to", "urdf");

#[test]
fn export_to_a_file_writes_what_stdout_shows_and_leaves_no_temporary_file() {
    let dir = std::env::temp_dir().join(format!("soma-cli-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for to in ["urdf", "mjcf", "osim", "biomod"] {
        let path = dir.join(format!("male.{to}"));
        // An old file of that name is replaced whole.
        std::fs::write(&path, "old").unwrap();
        let out = soma(&[
            "export",
            "huston-male-50",
            "--to",
            to,
            "-o",
            path.to_str().unwrap(),
        ]);
        assert_eq!(out, "exit: 0\n--- stdout\n--- stderr\n", "{to}");
        let stdout = Command::new(env!("CARGO_BIN_EXE_soma"))
            .args(["export", "huston-male-50", "--to", to])
            .output()
            .unwrap()
            .stdout;
        assert_eq!(std::fs::read(&path).unwrap(), stdout, "{to}");
    }
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 4, "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn failed_export_writes_nothing() {
    let fixtures = fixtures();
    let before: Vec<_> = std::fs::read_dir(&fixtures).unwrap().collect();
    soma(&["export", "huston-male-50", "--to", "urdf", "-o", "poses"]);
    soma(&["export", "nobody", "--to", "urdf", "-o", "nobody.urdf"]);
    assert!(!fixtures.join("nobody.urdf").exists());
    let after: Vec<_> = std::fs::read_dir(&fixtures).unwrap().collect();
    assert_eq!(before.len(), after.len());
}

// ---- Simulation (issue 5) ----

/// `soma simulate` output without the lines that depend on the machine (computing time) or on
/// the temporary folder.
fn simulate_golden(args: &[&str]) -> String {
    let dir = std::env::temp_dir().join(format!(
        "soma-sim-{}-{}",
        std::process::id(),
        args.join("-").replace(['/', '.'], "_")
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let mut full: Vec<&str> = vec!["simulate"];
    full.extend_from_slice(args);
    let d = dir.to_string_lossy().to_string();
    full.extend_from_slice(&["--out", &d, "--quiet"]);
    let out = soma(&full);
    let files: Vec<String> = std::fs::read_dir(&dir)
        .map(|r| {
            let mut v: Vec<String> = r
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().to_string())
                .collect();
            v.sort();
            v
        })
        .unwrap_or_default();
    let _ = std::fs::remove_dir_all(&dir);
    let kept: Vec<&str> = out
        .lines()
        .filter(|l| !l.starts_with("completed:") && !l.starts_with("results in"))
        .collect();
    format!(
        "{}\n--- files\n{}\n",
        kept.join("\n").replace(&d, "OUT"),
        files.join("\n")
    )
}

macro_rules! golden_sim {
    ($name:ident, $($arg:expr),*) => {
        #[test]
        fn $name() {
            insta::assert_snapshot!(simulate_golden(&[$($arg),*]));
        }
    };
}

golden_sim!(simulate_fall_short, "fall", "--duration", "0.3");
golden_sim!(simulate_drop_short, "drop", "--duration", "0.5");
golden_sim!(
    simulate_self_rotation_short,
    "self-rotation",
    "--duration",
    "1"
);
golden_sim!(simulate_lift, "lift");
golden!(simulate_list, "simulate", "--list");
golden!(
    err_scenario_key,
    "simulate",
    "scenarios/bad-key.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_duration,
    "simulate",
    "scenarios/bad-duration.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_function,
    "simulate",
    "scenarios/bad-function.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_joint,
    "simulate",
    "scenarios/bad-joint.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_limit_sequence,
    "simulate",
    "scenarios/bad-limit-sequence.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_integrator,
    "simulate",
    "scenarios/bad-integrator.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_step_bounds,
    "simulate",
    "scenarios/bad-step-bounds.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_scenario_unknown,
    "simulate",
    "no-such-scenario",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_simulate_duration,
    "simulate",
    "drop",
    "--duration",
    "-2",
    "--out",
    "/tmp/soma-never"
);
golden_sim!(simulate_diverges_keeps_results, "scenarios/diverges.toml");
golden_sim!(simulate_runs_away_keeps_results, "scenarios/runaway.toml");

#[test]
fn simulation_is_reproducible() {
    let a = simulate_golden(&["drop", "--duration", "0.2"]);
    let b = simulate_golden(&["drop", "--duration", "0.2"]);
    assert_eq!(a, b);
}

/// Start a long `self-rotation` run into `dir` (allowed past the default output limit) and wait
/// until it holds the folder's lock.
fn start_long_run(dir: &std::path::Path) -> std::process::Child {
    let child = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args([
            "simulate",
            "self-rotation",
            "--duration",
            "100000",
            "--max-output-gb",
            "inf",
            "--quiet",
            "--out",
        ])
        .arg(dir)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let lock = dir.join(".soma-simulate.lock");
    let started = std::time::Instant::now();
    while !std::fs::read_to_string(&lock).is_ok_and(|t| t.ends_with('\n')) {
        assert!(
            started.elapsed().as_secs() < 30,
            "the run never locked its folder"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    child
}

fn signal(child: &std::process::Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

/// The files of `dir`, sorted.
fn files_of(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| {
            r.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default();
    v.sort();
    v
}

/// The folder holds one coherent run: the summary's samples are the rows of every CSV file and
/// the .mot's nRows and rows; no .partial file and no lock are left.
fn assert_one_coherent_run(dir: &std::path::Path) -> serde_json::Value {
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let samples = summary["samples"].as_u64().unwrap() as usize;
    assert!(samples > 3, "{samples} samples");
    for csv in [
        "trajectory.csv",
        "joint_moments.csv",
        "contacts.csv",
        "energy.csv",
        "momentum.csv",
    ] {
        let rows = std::fs::read_to_string(dir.join(csv))
            .unwrap()
            .lines()
            .count();
        assert_eq!(rows, samples + 1, "{csv}");
    }
    let mot = std::fs::read_to_string(dir.join("trajectory.mot")).unwrap();
    let (head, body) = mot.split_once("endheader\n").unwrap();
    assert!(head.contains(&format!("nRows={samples}\n")), "{head}");
    assert_eq!(body.lines().count(), samples + 1, "header line and rows");
    let left: Vec<String> = files_of(dir)
        .into_iter()
        .filter(|f| f.ends_with(".partial") || f.ends_with(".lock"))
        .collect();
    assert!(left.is_empty(), "left: {left:?}");
    summary
}

/// Interrupt a long run with `sig` the way a terminal or a service manager does: exit 130,
/// the files up to then complete, no .partial left.
fn interrupted_run_keeps_a_valid_result(sig: &str) {
    let dir = std::env::temp_dir().join(format!("soma-{sig}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let child = start_long_run(&dir);
    std::thread::sleep(std::time::Duration::from_millis(300));
    signal(&child, sig);
    let out = child.wait_with_output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(130),
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let summary = assert_one_coherent_run(&dir);
    assert_eq!(summary["status"]["state"], "interrupted", "{summary}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn ctrl_c_keeps_a_valid_result() {
    interrupted_run_keeps_a_valid_result("INT");
}

#[test]
fn sigterm_keeps_a_valid_result() {
    interrupted_run_keeps_a_valid_result("TERM");
}

#[test]
fn two_runs_into_one_out_folder_the_second_is_refused() {
    // A run holds the folder; a second one started meanwhile is refused at once, naming the
    // folder and the first run's process id, and the folder keeps one coherent run.
    let dir = std::env::temp_dir().join(format!("soma-two-runs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let first = start_long_run(&dir);
    let started = std::time::Instant::now();
    let second = Command::new(env!("CARGO_BIN_EXE_soma"))
        .args(["simulate", "fall", "--duration", "3", "--quiet", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let waited = started.elapsed();
    let err = String::from_utf8_lossy(&second.stderr);
    assert_eq!(second.status.code(), Some(1), "{err}");
    assert!(waited.as_secs_f64() < 2.0, "refused within {waited:?}");
    assert!(err.contains(&dir.display().to_string()), "{err}");
    assert!(err.contains(&format!("process {}", first.id())), "{err}");
    assert!(
        err.contains("one run writes into a folder at a time"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(!err.contains("panicked"), "{err}");
    signal(&first, "TERM");
    let out = first.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130));
    let summary = assert_one_coherent_run(&dir);
    assert_eq!(summary["run"]["scenario"], "self-rotation");
    // Unlocked: the next run may write, and replaces the folder's run by its own.
    let third = soma(&[
        "simulate",
        "fall",
        "--duration",
        "0.1",
        "--quiet",
        "--out",
        &dir.display().to_string(),
    ]);
    assert!(third.starts_with("exit: 0"), "{third}");
    let summary = assert_one_coherent_run(&dir);
    assert_eq!(summary["samples"], 11);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn disk_full_leaves_no_partial_files() {
    // A 200 kB tmpfs: the fall's files (about 2 MB) cannot fit. Needs the right to mount.
    let base = std::env::temp_dir().join(format!("soma-disk-full-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&base);
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=200k", "tmpfs"])
        .arg(&base)
        .stderr(std::process::Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if !mounted {
        eprintln!("skipped: cannot mount a tmpfs here (not root?); the library test disk_full_removes_the_partial_files covers the cleanup");
        let _ = std::fs::remove_dir_all(&base);
        return;
    }
    let out_dir = base.join("out");
    let out = soma(&[
        "simulate",
        "fall",
        "--duration",
        "3",
        "--quiet",
        "--out",
        &out_dir.display().to_string(),
    ]);
    let files = files_of(&out_dir);
    let free = Command::new("df")
        .arg(&base)
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned());
    let _ = Command::new("umount").arg(&base).status();
    let _ = std::fs::remove_dir_all(&base);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert!(out.contains("No space left on device"), "{out}");
    assert!(!out.contains("panicked"), "{out}");
    assert_eq!(
        out.lines()
            .filter(|l| l.starts_with("soma: error:"))
            .count(),
        1,
        "{out}"
    );
    assert!(
        files
            .iter()
            .all(|f| !f.ends_with(".partial") && !f.ends_with(".lock")),
        "{files:?} ({free:?})"
    );
}

golden!(err_simulate_empty_out, "simulate", "drop", "--out", "");
golden!(
    err_simulate_output_rate_1e12,
    "simulate",
    "scenarios/output-rate-1e12.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_simulate_duration_1e12,
    "simulate",
    "drop",
    "--duration",
    "1e12",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_simulate_rk4_step_1e_12,
    "simulate",
    "scenarios/rk4-step-1e-12.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_simulate_steps_1e_300,
    "simulate",
    "scenarios/steps-1e-300.toml",
    "--out",
    "/tmp/soma-never"
);
golden!(
    err_simulate_min_step_1e_300,
    "simulate",
    "scenarios/min-step-1e-300.toml",
    "--out",
    "/tmp/soma-never"
);

#[test]
fn empty_out_writes_nothing_into_the_current_folder() {
    let fixtures = fixtures();
    let before = files_of(&fixtures);
    let out = soma(&["simulate", "drop", "--duration", "0.1", "--out", ""]);
    assert!(out.starts_with("exit: 1"), "{out}");
    assert_eq!(files_of(&fixtures), before);
}

#[test]
fn work_limits_can_be_raised_explicitly() {
    let dir = std::env::temp_dir().join(format!("soma-limits-{}", std::process::id()));
    let d = dir.display().to_string();
    let _ = std::fs::remove_dir_all(&dir);
    // 2000 RK4 steps of 1e-12 s: over --max-steps 1000, within 1e4.
    let args = [
        "simulate",
        "scenarios/rk4-step-1e-12.toml",
        "--duration",
        "2e-9",
        "--quiet",
        "--out",
        &d,
    ];
    let refused = soma(&[&args[..], &["--max-steps", "1000"]].concat());
    assert!(refused.starts_with("exit: 1"), "{refused}");
    assert!(
        refused.contains(
            "2.0000e3 integration steps, more than the limit of 1e3; allow it with --max-steps N"
        ),
        "{refused}"
    );
    assert!(!dir.exists(), "a refused run creates no folder");
    let allowed = soma(&[&args[..], &["--max-steps", "1e4"]].concat());
    assert!(allowed.starts_with("exit: 0"), "{allowed}");
    // The size limit likewise: a 0.5 s drop writes about 0.35 MB.
    let small = [
        "simulate",
        "drop",
        "--duration",
        "0.5",
        "--quiet",
        "--out",
        &d,
    ];
    let refused = soma(&[&small[..], &["--max-output-gb", "1e-4"]].concat());
    assert!(refused.starts_with("exit: 1"), "{refused}");
    assert!(
        refused.contains("more than the limit of 0.0001 GB; allow it with --max-output-gb GB"),
        "{refused}"
    );
    let allowed = soma(&[&small[..], &["--max-output-gb", "1e-3"]].concat());
    assert!(allowed.starts_with("exit: 0"), "{allowed}");
    let bad = soma(&[&small[..], &["--max-steps", "nan"]].concat());
    assert!(
        bad.contains("--max-steps NaN: must be a positive number"),
        "{bad}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

// ---- Full-precision results (issue 14) ----

#[test]
fn simulate_digits_17_writes_values_that_round_trip() {
    // With --digits 17 every number of every CSV file and of trajectory.mot is the correctly
    // rounded 17-digit text of an f64 (`{:.16e}`): parsing it gives that f64 back exactly.
    let dir = std::env::temp_dir().join(format!("soma-digits-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_string_lossy().to_string();
    let out = soma(&[
        "simulate",
        "fall",
        "--duration",
        "0.05",
        "--digits",
        "17",
        "--out",
        &d,
        "--quiet",
    ]);
    assert!(out.starts_with("exit: 0"), "{out}");
    let mut checked = 0;
    for name in [
        "trajectory.csv",
        "joint_moments.csv",
        "contacts.csv",
        "energy.csv",
        "momentum.csv",
        "trajectory.mot",
    ] {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        // The .mot's data follow its `endheader` and column-name lines.
        let rows: Vec<&str> = match text.split_once("endheader\n") {
            Some((_, data)) => data.lines().skip(1).collect(),
            None => text.lines().skip(1).collect(),
        };
        assert!(rows.len() >= 5, "{name}: {} rows", rows.len());
        for row in rows {
            for field in row.split([',', '\t']) {
                let v: f64 = field.parse().unwrap_or_else(|_| panic!("{name}: {field}"));
                assert_eq!(format!("{v:.16e}"), field, "{name}");
                checked += 1;
            }
        }
    }
    assert!(checked > 1000, "{checked}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn simulate_digits_out_of_range_is_an_error() {
    let dir = std::env::temp_dir().join(format!("soma-digits-bad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let d = dir.to_string_lossy().to_string();
    for n in ["0", "18"] {
        let out = soma(&["simulate", "--digits", n, "--out", &d, "--quiet"]);
        assert!(out.starts_with("exit: 1"), "{out}");
        assert!(
            out.contains(&format!(
                "--digits {n}: must be a whole number of significant digits from 1 to 17"
            )),
            "{out}"
        );
        assert!(!out.contains("panicked"), "{out}");
        assert!(!dir.exists(), "no folder is made");
    }
}
