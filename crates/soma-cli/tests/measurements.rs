//! Golden-file tests of `soma generate --measurements`: Yeadon's geometric model from a
//! measurement file (docs/measurements.md), and every bad-input path. Snapshots live in
//! `tests/snapshots/measurements__*.snap`.

use std::path::PathBuf;

mod common;
use common::soma_in;

const EXAMPLE: &str = include_str!("../../../examples/measurements/example-male.toml");

/// A fresh folder for one test holding `body.toml`: the example with `(from, to)` replaced.
fn scratch(name: &str, edits: &[(&str, &str)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-measurements-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    let mut text = EXAMPLE.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "{from}");
        text = text.replace(from, to);
    }
    std::fs::write(d.join("body.toml"), text).unwrap();
    d
}

/// A bad measurement file: the example with edits, run with `generate --measurements`.
macro_rules! bad_file {
    ($name:ident, $( ($from:expr, $to:expr) ),*) => {
        #[test]
        fn $name() {
            let d = scratch(stringify!($name), &[$(($from, $to)),*]);
            let run = soma_in(&d, &["generate", "--measurements", "body.toml", "-o", "model.toml"]);
            assert!(run.starts_with("exit: 1\n"), "{run}");
            assert!(!d.join("model.toml").exists());
            insta::assert_snapshot!(run);
        }
    };
}

#[test]
fn measurements_to_file() {
    let d = scratch("to_file", &[]);
    let run = soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "body.toml",
            "-o",
            "model.toml",
        ],
    );
    insta::assert_snapshot!(run);
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        vec!["body.toml".to_string(), "model.toml".to_string()]
    );
    insta::assert_snapshot!(
        "measurements_inertia",
        soma_in(&d, &["inertia", "model.toml"])
    );
    insta::assert_snapshot!("measurements_check", soma_in(&d, &["check", "model.toml"]));
}

#[test]
fn measurements_to_stdout_is_the_model_file() {
    let d = scratch("stdout", &[]);
    let run = soma_in(&d, &["generate", "--measurements", "body.toml"]);
    assert!(
        run.starts_with("exit: 0\n--- stdout\nformat = \"soma-model/1\"\n"),
        "{run}"
    );
    soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "body.toml",
            "-o",
            "model.toml",
        ],
    );
    let file = std::fs::read_to_string(d.join("model.toml")).unwrap();
    assert!(run.contains(&file));
}

#[test]
fn measured_mass_scales_the_densities() {
    let d = scratch("mass", &[]);
    insta::assert_snapshot!(soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "body.toml",
            "--mass",
            "70",
            "-o",
            "model.toml"
        ]
    ));
    let d = scratch(
        "mass_in_file",
        &[
            ("# mass = 70.0", "mass = 70.0"),
            ("density = \"dempster\"", "density = \"clauser\""),
        ],
    );
    insta::assert_snapshot!(soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "body.toml",
            "-o",
            "model.toml"
        ]
    ));
}

#[test]
fn the_yeadon_package_text_format_gives_the_same_model() {
    let d = scratch("yeadon_text", &[]);
    // The example in the yeadon package's format, in mm.
    let mut txt =
        String::from("# yeadon package measurement file\nmeasurementconversionfactor: 0.001\n");
    for line in EXAMPLE.lines() {
        if let Some((k, v)) = line.split_once(" = ") {
            if k.starts_with('L') {
                let x: f64 = v.split('#').next().unwrap().trim().parse().unwrap();
                txt.push_str(&format!("{k}: {}\n", x * 10.0));
            }
        }
    }
    std::fs::write(d.join("example-male.txt"), txt).unwrap();
    let a = soma_in(
        &d,
        &["generate", "--measurements", "body.toml", "-o", "a.toml"],
    );
    let b = soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "example-male.txt",
            "-o",
            "b.toml",
        ],
    );
    assert!(
        a.starts_with("exit: 0") && b.starts_with("exit: 0"),
        "{a}{b}"
    );
    insta::assert_snapshot!(b);
    let inertia = |f: &str| soma_in(&d, &["inertia", f, "--format", "json"]);
    let (ia, ib) = (inertia("a.toml"), inertia("b.toml"));
    // Same body: the same numbers to rounding (cm x 0.01 against mm x 0.001).
    let numbers = |s: &str| -> Vec<f64> {
        s.split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-' || c == 'e'))
            .filter(|t| t.contains('.'))
            .map(|t| t.parse().unwrap())
            .collect()
    };
    let (na, nb) = (numbers(&ia), numbers(&ib));
    assert_eq!(na.len(), nb.len());
    assert!(na.len() > 100);
    for (x, y) in na.iter().zip(&nb) {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} {y}");
    }
}

#[test]
fn a_bad_file_leaves_the_old_output() {
    let d = scratch("keeps_old", &[("Ls0p = 90.0", "Ls0p = 50.0")]);
    std::fs::write(d.join("model.toml"), "old").unwrap();
    let run = soma_in(
        &d,
        &[
            "generate",
            "--measurements",
            "body.toml",
            "-o",
            "model.toml",
        ],
    );
    assert!(run.starts_with("exit: 1"));
    assert_eq!(
        std::fs::read_to_string(d.join("model.toml")).unwrap(),
        "old"
    );
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
}

bad_file!(bad_negative, ("Ls3L = 33.0", "Ls3L = -33.0"));
bad_file!(bad_zero, ("La5p = 22.0", "La5p = 0"));
bad_file!(bad_nan, ("Lj4p = 36.5", "Lj4p = nan"));
bad_file!(bad_not_a_number, ("Lj4p = 36.5", "Lj4p = \"wide\""));
bad_file!(bad_perimeter_too_small, ("Ls1p = 78.0", "Ls1p = 55.0"));
bad_file!(bad_perimeter_too_large, ("La7p = 11.0", "La7p = 16.0"));
bad_file!(bad_heel_perimeter, ("Lk6p = 32.5", "Lk6p = 20.0"));
bad_file!(bad_depth_exceeds_width, ("Ls4d = 16.0", "Ls4d = 32.0"));
bad_file!(
    bad_torso_lengths_out_of_order,
    ("Ls4L = 46.0", "Ls4L = 52.0")
);
bad_file!(
    bad_head_lengths_out_of_order,
    ("Ls7L = 19.5", "Ls7L = 14.0")
);
bad_file!(bad_arm_lengths_out_of_order, ("Lb3L = 34.5", "Lb3L = 28.5"));
bad_file!(bad_leg_lengths_out_of_order, ("Lj5L = 84.0", "Lj5L = 50.0"));
bad_file!(
    bad_foot_lengths_out_of_order,
    ("Lk8L = 15.5", "Lk8L = 25.0")
);
bad_file!(bad_unknown_measurement, ("Lj8w = 9.0", "Lj8W = 9.0"));
bad_file!(bad_missing_measurement, ("Lk9w = 8.7\n", ""));
bad_file!(bad_unknown_unit, ("units = \"cm\"", "units = \"cubit\""));
bad_file!(bad_no_units, ("units = \"cm\"\n", ""));
bad_file!(
    bad_unknown_density,
    ("density = \"dempster\"", "density = \"balsa\"")
);
bad_file!(bad_negative_mass, ("# mass = 70.0", "mass = -70.0"));
bad_file!(bad_format, ("soma-measurements/1", "soma-measurements/2"));
bad_file!(bad_unknown_key, ("# symmetric = true", "symetric = true"));
bad_file!(bad_toml_syntax, ("Ls1L = 6.0", "Ls1L = = 6.0"));

macro_rules! bad_args {
    ($name:ident, $($arg:expr),*) => {
        #[test]
        fn $name() {
            let d = scratch(stringify!($name), &[]);
            let run = soma_in(&d, &[$($arg),*]);
            assert!(run.starts_with("exit: 1\n") || run.starts_with("exit: 2\n"), "{run}");
            insta::assert_snapshot!(run);
        }
    };
}

bad_args!(
    args_no_such_file,
    "generate",
    "--measurements",
    "nobody.toml"
);
bad_args!(
    args_sex_with_measurements,
    "generate",
    "--measurements",
    "body.toml",
    "--sex",
    "male"
);
bad_args!(
    args_stature_with_measurements,
    "generate",
    "--measurements",
    "body.toml",
    "--stature",
    "1.8"
);
bad_args!(
    args_table_with_measurements,
    "generate",
    "--measurements",
    "body.toml",
    "--table",
    "dumas"
);
bad_args!(
    args_bad_mass_with_measurements,
    "generate",
    "--measurements",
    "body.toml",
    "--mass",
    "-5"
);
bad_args!(args_nothing, "generate");
bad_args!(
    args_table_without_sex,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "80"
);
bad_args!(
    args_output_is_a_folder,
    "generate",
    "--measurements",
    "body.toml",
    "-o",
    "."
);
#[test]
fn args_yeadon_text_without_factor() {
    let d = scratch("yeadon_text_without_factor", &[]);
    std::fs::write(d.join("bad.txt"), "# no factor\nLs1L: 4.9\n").unwrap();
    insta::assert_snapshot!(soma_in(&d, &["generate", "--measurements", "bad.txt"]));
}

#[test]
fn args_yeadon_text_bad_line() {
    let d = scratch("yeadon_text_bad_line", &[]);
    std::fs::write(
        d.join("bad.txt"),
        "measurementconversionfactor: 0.01\nLs1L 4.9\n",
    )
    .unwrap();
    insta::assert_snapshot!(soma_in(&d, &["generate", "--measurements", "bad.txt"]));
}
