//! Golden-file tests of `soma generate`: models from published segment tables, and every
//! bad-input path. Snapshots live in `tests/snapshots/generate__*.snap`.

use std::path::PathBuf;

mod common;
use common::soma_in;

/// A fresh empty folder for one test.
fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("soma-generate-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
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

#[test]
fn generate_deleva_male_to_file() {
    let d = scratch("deleva_male");
    let run = soma_in(
        &d,
        &[
            "generate",
            "--stature",
            "1.80",
            "--mass",
            "80",
            "--sex",
            "male",
            "-o",
            "body.toml",
        ],
    );
    insta::assert_snapshot!(run);
    // Only the model file is left (no temporary), and it loads: the segment table of it.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, vec!["body.toml".to_string()]);
    insta::assert_snapshot!(
        "generate_deleva_male_show",
        soma_in(&d, &["show", "body.toml"])
    );
    insta::assert_snapshot!(
        "generate_deleva_male_inertia",
        soma_in(&d, &["inertia", "body.toml"])
    );
}

golden!(
    generate_dumas_female_stdout,
    "generate",
    "--stature",
    "1.65",
    "--mass",
    "60",
    "--sex",
    "female",
    "--table",
    "dumas"
);
golden!(
    generate_huston_scaled,
    "generate",
    "--stature",
    "1.75",
    "--mass",
    "75",
    "--sex",
    "m",
    "--table",
    "huston",
    "-o",
    "h.toml"
);
golden!(
    generate_warns_outside_range,
    "generate",
    "--stature",
    "2.05",
    "--mass",
    "120",
    "--sex",
    "male",
    "-o",
    "tall.toml"
);
golden!(
    err_generate_negative_stature,
    "generate",
    "--stature",
    "-1.8",
    "--mass",
    "80",
    "--sex",
    "male"
);
golden!(
    err_generate_zero_mass,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "0",
    "--sex",
    "male"
);
golden!(
    err_generate_stature_in_cm,
    "generate",
    "--stature",
    "180",
    "--mass",
    "80",
    "--sex",
    "male"
);
golden!(
    err_generate_impossible_mass,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "900",
    "--sex",
    "female"
);
golden!(
    err_generate_not_a_number,
    "generate",
    "--stature",
    "tall",
    "--mass",
    "80",
    "--sex",
    "male"
);
golden!(
    err_generate_nan,
    "generate",
    "--stature",
    "NaN",
    "--mass",
    "80",
    "--sex",
    "male"
);
golden!(
    err_generate_unknown_sex,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "80",
    "--sex",
    "x"
);
golden!(
    err_generate_unknown_table,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "80",
    "--sex",
    "male",
    "--table",
    "dempster"
);
golden!(
    err_generate_no_such_folder,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "80",
    "--sex",
    "male",
    "-o",
    "missing/body.toml"
);
golden!(
    err_generate_missing_sex,
    "generate",
    "--stature",
    "1.8",
    "--mass",
    "80"
);
