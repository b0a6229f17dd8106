use super::*;
use crate::anthropometry::load_builtin;
use crate::kinematics::Configuration;
use crate::rotation::bryant_matrix;
use nalgebra::Vector3;
use std::f64::consts::PI;

fn male() -> Model {
    load_builtin("huston-male-50").unwrap()
}

const D: f64 = PI / 180.0;

/// The posture rule a pose error breaks.
fn posture(e: &PoseError) -> &PostureError {
    match &e.kind {
        PoseErrorKind::Posture(p) => p,
        other => panic!("not a posture error: {other}"),
    }
}

fn json(text: &str) -> Result<Pose, PoseError> {
    parse_pose(&male(), text, Syntax::Json, Some("p.json"))
}

fn toml(text: &str) -> Result<Pose, PoseError> {
    parse_pose(&male(), text, Syntax::Toml, Some("p.toml"))
}

#[test]
fn minimal_json_form_verbatim() {
    let p = json(r#"{"units": "deg", "root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "lower left arm": [-30, 0, 0]}, "root_velocity": [0, 0, 0], "speeds": {"1": [0, 0, 1.5]}}"#).unwrap();
    assert_eq!(p.q.len(), 54);
    assert_eq!(&p.q[..3], &[0.0, 0.0, 1.0]);
    assert!((p.q[5] - PI / 2.0).abs() < 1e-15);
    assert!((p.q[15] + 30.0 * D).abs() < 1e-15);
    assert_eq!(p.configuration.p_OO1_0, Vector3::new(0.0, 0.0, 1.0));
    assert!((p.configuration.S_JK[0] - bryant_matrix(0.0, 0.0, PI / 2.0)).norm() < 1e-15);
    assert!((p.configuration.S_JK[4] - bryant_matrix(-30.0 * D, 0.0, 0.0)).norm() < 1e-15);
    let y = p.speeds.unwrap();
    assert_eq!(y.len(), 54);
    assert_eq!(y[5], 1.5);
    assert_eq!(y.iter().filter(|v| **v != 0.0).count(), 1);
}

#[test]
fn toml_form_matches_json_form() {
    let t = toml(
        r#"
units = "deg"
root_position = [0, 0, 1.0]
root_velocity = [0, 0, 0]
[angles]
1 = [0, 0, 90]
"Lower Left Arm" = [-30, 0, 0]
[speeds]
pelvis = [0, 0, 1.5]
"#,
    )
    .unwrap();
    let j = json(r#"{"root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "left_elbow": [-30, 0, 0]}, "speeds": {"1": [0, 0, 1.5]}}"#).unwrap();
    assert_eq!(t, j);
}

#[test]
fn defaults_are_the_reference_configuration_at_rest() {
    let m = male();
    let p = parse_pose(&m, "", Syntax::Toml, None).unwrap();
    assert_eq!(p.configuration, Configuration::reference(&m));
    assert_eq!(p.speeds, None);
    let p = json("{}").unwrap();
    assert_eq!(p.configuration, Configuration::reference(&m));
    // root_velocity alone gives speeds.
    let p = json(r#"{"root_velocity": [1, 0, 0]}"#).unwrap();
    assert_eq!(p.speeds.unwrap()[0], 1.0);
}

#[test]
fn radians_lengths_and_named_coordinates() {
    let p = toml(
        r#"
format = "soma-pose/1"
units = "rad"
length_unit = "ft"
root_position = [1, 2, 3]
root_velocity = [1, 0, 0]
coordinates = { "left_elbow.beta" = 0.5, "root.z" = 1.0, "upper left arm.alpha" = 0.25 }
"#,
    )
    .err()
    .unwrap();
    // root.z and root_position both set O1's z.
    assert!(
        matches!(posture(&p), PostureError::Duplicate { first, .. } if first == "root_position"),
        "{p}"
    );
    let p = toml(
        r#"
units = "rad"
length_unit = "ft"
root_velocity = [1, 0, 0]
speeds = { 5 = [0, 2, 0] }
coordinates = { "left_elbow.beta" = 0.5, "root.z" = 1.0, "upper left arm.alpha" = 0.25, "Root.x" = -2 }
"#,
    )
    .unwrap();
    assert_eq!(p.q[2], 0.3048);
    assert_eq!(p.q[0], -2.0 * 0.3048);
    assert_eq!(p.q[1], 0.0);
    assert_eq!(p.q[16], 0.5);
    assert_eq!(p.q[12], 0.25);
    let y = p.speeds.unwrap();
    assert_eq!(y[0], 0.3048);
    assert_eq!(y[16], 2.0); // speeds are rad/s whatever `units` says
    let p = toml("coordinates = { \"left_elbow.beta\" = 30 }").unwrap();
    assert!((p.q[16] - 30.0 * D).abs() < 1e-15);
    // A coordinate next to the angles of another body.
    let p =
        toml("angles = { 4 = [90, 0, 0] }\ncoordinates = { \"left_elbow.beta\" = 30 }").unwrap();
    assert!((p.q[12] - PI / 2.0).abs() < 1e-15);
}

fn err_json(text: &str) -> PoseError {
    json(text).unwrap_err()
}

fn err_toml(text: &str) -> PoseError {
    toml(text).unwrap_err()
}

/// 100 000 keys: the first unknown one is reported at its line. (A reader that scanned the
/// text once per key took over 20 s here; keys are now located through one `SourceMap`
/// built per parse. Speed is not timed in tests: this checks the answer on a large file.)
#[test]
fn pose_with_100000_keys_reports_its_first_key_at_its_line() {
    let n = 100_000;
    let mut toml_text = String::from("[angles]\na_nobody = [0, 0, 0]\n");
    let mut json_text = String::from("{\"angles\": {\"a_nobody\": [0, 0, 0]");
    for i in 0..n {
        toml_text.push_str(&format!("k{i} = [0, 0, 0]\n"));
        json_text.push_str(&format!(",\n\"k{i}\": [0, 0, 0]"));
    }
    json_text.push_str("}}");
    for (text, syntax) in [(&toml_text, Syntax::Toml), (&json_text, Syntax::Json)] {
        let e = parse_pose(&male(), text, syntax, Some("big")).unwrap_err();
        assert!(
            matches!(posture(&e), PostureError::UnknownBody { key, .. } if key == "a_nobody"),
            "{e}"
        );
        assert_eq!(
            e.line,
            Some(if syntax == Syntax::Toml { 2 } else { 1 }),
            "{e}"
        );
    }
}

#[test]
fn root_position_1e300_is_an_error() {
    let e = err_toml("root_position = [1e300, 0, 0]\n");
    assert_eq!(e.key.as_deref(), Some("root_position"));
    assert_eq!(e.line, Some(1));
    assert!(
        e.to_string()
            .contains("1e300 m is beyond the bound of 1e6 m"),
        "{e}"
    );
    assert!(toml("root_position = [1e5, 0, 0]\n").is_ok());
    let e = err_toml("[coordinates]\n\"root.y\" = -2e6\n");
    assert_eq!(e.key.as_deref(), Some("coordinates.\"root.y\""), "{e}");
}

#[test]
fn joint_moment_frame_sideways_is_an_error_without_joint_moments() {
    let e = err_toml("joint_moment_frame = \"sideways\"\n");
    assert!(
        matches!(posture(&e), PostureError::Frame { name, .. } if name == "sideways"),
        "{e}"
    );
    assert_eq!(e.key.as_deref(), Some("joint_moment_frame"));
    assert_eq!(e.line, Some(1));
    assert!(toml("joint_moment_frame = \"body\"\n").is_ok());
}

#[test]
fn unknown_body_or_joint_names_valid_ones() {
    let e = err_toml("[angles]\n\"lower left legg\" = [1, 2, 3]\n");
    assert!(matches!(posture(&e), PostureError::UnknownBody { .. }));
    assert_eq!(e.line, Some(2));
    assert_eq!(e.key.as_deref(), Some("angles.\"lower left legg\""));
    let s = e.to_string();
    assert!(s.starts_with("p.toml:2: angles.\"lower left legg\": unknown body or joint 'lower left legg' (did you mean 'lower left leg'?); model 'huston-male-50' has bodies 1 to 17, named 'lower torso (pelvis)'"), "{s}");
    assert!(
        s.contains("with joints 'pelvis', 'lumbar', 'thoracic', ..."),
        "{s}"
    );
    let e =
        err_json("{\n  \"speeds\": {\n    \"1\": [0, 0, 1],\n    \"left_elbw\": [0, 1, 0]\n  }\n}");
    assert_eq!(e.line, Some(4));
    assert!(e.to_string().contains("did you mean 'left_elbow'"), "{e}");
    let e = err_json(r#"{"angles": {"18": [0, 0, 0]}}"#);
    assert!(e.to_string().contains("bodies 1 to 17"), "{e}");
    let e = err_json(r#"{"angles": {"0": [0, 0, 0]}}"#);
    assert!(matches!(posture(&e), PostureError::UnknownBody { .. }));
    let e = err_toml("coordinates = { \"left_knuckle.beta\" = 3 }");
    assert!(
        matches!(posture(&e), PostureError::UnknownBody { .. }),
        "{e}"
    );
}

#[test]
fn lines_in_toml_tables_whatever_the_key_order() {
    let e = err_toml("[speeds]\nleft_shoulder = [0, 0, 1]\nleft_elbw = [0, 1, 0]\n");
    assert_eq!(e.line, Some(3));
    let e = err_json("{\"angles\": {\"5\": [1, 2, 3],\n\"5\": [1, 2]}}");
    assert_eq!(e.line, Some(2));
}

#[test]
fn unknown_coordinate() {
    for key in ["left_elbow.delta", "root.w", "left_elbow"] {
        let e = err_toml(&format!("coordinates = {{ \"{key}\" = 3 }}"));
        assert!(
            matches!(posture(&e), PostureError::UnknownCoordinate { .. }),
            "{e}"
        );
        assert_eq!(e.line, Some(1));
    }
}

#[test]
fn wrong_number_of_angles() {
    let e = err_json("{\"angles\": {\n\"5\": [10, 20]}}");
    assert_eq!(
        *posture(&e),
        PostureError::WrongCount {
            what: "Bryant angles alpha, beta, gamma",
            expected: 3,
            found: 2
        }
    );
    assert_eq!(e.line, Some(2));
    assert_eq!(
        e.to_string(),
        "p.json:2: angles.\"5\": expected 3 numbers (Bryant angles alpha, beta, gamma), found 2"
    );
    let e = err_toml("root_position = [0, 1]");
    assert!(matches!(
        posture(&e),
        PostureError::WrongCount { found: 2, .. }
    ));
    assert_eq!(e.key.as_deref(), Some("root_position"));
    let e = err_toml("root_velocity = [0, 1, 2, 3]");
    assert!(matches!(
        posture(&e),
        PostureError::WrongCount { found: 4, .. }
    ));
    let e = err_toml("speeds = { 3 = [] }");
    assert!(matches!(
        posture(&e),
        PostureError::WrongCount { found: 0, .. }
    ));
}

#[test]
fn nan_and_infinity_are_rejected() {
    let e = err_toml("\n[angles]\n5 = [0, nan, 0]\n");
    assert!(matches!(
        posture(&e),
        PostureError::NotFinite { index: 1, .. }
    ));
    assert_eq!(e.line, Some(3));
    assert!(e.to_string().contains("NaN is not a finite number"), "{e}");
    let e = err_toml("root_position = [0, 0, inf]");
    assert!(matches!(
        posture(&e),
        PostureError::NotFinite { index: 2, .. }
    ));
    let e = err_toml("coordinates = { \"root.x\" = -inf }");
    assert!(matches!(posture(&e), PostureError::NotFinite { .. }));
    let e = err_toml("speeds = { 1 = [nan, 0, 0] }");
    assert!(matches!(posture(&e), PostureError::NotFinite { .. }));
    // JSON has no NaN: a syntax error; an overflowing number too.
    let e = err_json(r#"{"angles": {"5": [NaN, 0, 0]}}"#);
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
    let e = err_json(r#"{"angles": {"5": [1e999, 0, 0]}}"#);
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)), "{e}");
}

#[test]
fn unknown_units() {
    let e = err_toml("\nunits = \"grad\"");
    assert!(matches!(e.kind, PoseErrorKind::Unit(_)));
    assert_eq!(e.line, Some(2));
    assert_eq!(
        e.to_string(),
        "p.toml:2: units: unknown angle unit 'grad' (known: deg, rad)"
    );
    let e = err_json("{\"length_unit\": \"furlong\"}");
    assert!(e
        .to_string()
        .starts_with("p.json:1: length_unit: unknown length unit 'furlong'"));
    let e = err_json("{\"format\": \"soma-pose/9\"}");
    assert!(matches!(e.kind, PoseErrorKind::Format(_)));
}

#[test]
fn a_body_given_twice() {
    let e = err_json("{\"angles\": {\n  \"5\": [1, 2, 3],\n  \"lower left arm\": [0, 0, 0]\n}}");
    assert_eq!(
        e.to_string(),
        "p.json:3: angles.\"lower left arm\": body 5 (lower left arm) is given twice: also as angles.\"5\""
    );
    // The same key twice in JSON.
    let e = err_json(r#"{"speeds": {"5": [1, 2, 3], "5": [0, 0, 0]}}"#);
    assert!(matches!(posture(&e), PostureError::Duplicate { .. }));
    // By joint name and by name, in TOML.
    let e = err_toml("[angles]\nleft_elbow = [1, 2, 3]\n\"LOWER LEFT ARM\" = [0, 0, 0]\n");
    assert!(matches!(posture(&e), PostureError::Duplicate { .. }));
    // In angles and in coordinates.
    let e = err_toml("angles = { 5 = [1, 2, 3] }\ncoordinates = { \"left_elbow.gamma\" = 3 }");
    assert_eq!(
        *posture(&e),
        PostureError::Duplicate {
            what: "coordinate left_elbow.gamma".into(),
            first: "angles.\"5\"".into()
        }
    );
    assert_eq!(e.line, Some(2));
    // The same key twice in TOML is a syntax error.
    let e = err_toml("[angles]\n5 = [1, 2, 3]\n5 = [1, 2, 3]\n");
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
    assert_eq!(e.line, Some(3));
}

#[test]
fn syntax_errors_and_unknown_keys() {
    let e = err_toml("angles = { 5 = [1, 2, 3] \n");
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
    assert!(e.line.is_some());
    let e = err_json("{\"angles\": {\"5\": [1, 2, 3]}");
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
    assert!(!e.to_string().contains(" at line "), "{e}");
    let e = err_toml("\nangle = { 5 = [1, 2, 3] }");
    assert!(
        e.to_string()
            .starts_with("p.toml:2:1: unknown field `angle`, expected one of"),
        "{e}"
    );
    let e = err_json("{\"speed\": {}}");
    assert!(e.to_string().contains("unknown field `speed`"), "{e}");
    let e = err_toml("angles = { 5 = \"up\" }");
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)), "{e}");
    let e = err_toml("angles = [1, 2, 3]");
    assert!(
        e.to_string().contains("a table keyed by body number"),
        "{e}"
    );
    let e = err_toml("units = 3");
    assert!(matches!(e.kind, PoseErrorKind::Syntax(_)));
}

#[test]
fn load_from_disk_and_missing_files() {
    let m = male();
    let dir = std::env::temp_dir().join(format!("soma-pose-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let f = dir.join("p.json");
    std::fs::write(&f, r#"{"angles": {"4": [90, 0, 0]}}"#).unwrap();
    let p = load_pose(&m, &f).unwrap();
    assert!((p.q[12] - PI / 2.0).abs() < 1e-15);
    let f = dir.join("p.toml");
    std::fs::write(&f, "angles = { 4 = [90, 0, 0] }").unwrap();
    assert_eq!(load_pose(&m, &f).unwrap(), p);
    let e = load_pose(&m, &dir.join("nope.toml")).unwrap_err();
    assert!(matches!(e.kind, PoseErrorKind::Io(_)));
    assert!(e.to_string().contains("nope.toml: cannot read the file"));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn examples_load_with_the_default_model() {
    let m = male();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/poses");
    let mut count = 0;
    for e in std::fs::read_dir(&dir).unwrap() {
        let p = e.unwrap().path();
        load_pose(&m, &p).unwrap_or_else(|e| panic!("{e}"));
        count += 1;
    }
    assert!(count >= 3);
    let s = load_pose(&m, &dir.join("spinning.json")).unwrap();
    assert!(s.speeds.is_some());
}

#[test]
fn json_null_is_absent() {
    let p = json(r#"{"format": null, "units": null, "length_unit": null, "root_position": null, "angles": null, "coordinates": null, "root_velocity": null, "speeds": null}"#).unwrap();
    assert_eq!(p, json("{}").unwrap());
}

/// The keys of the reader, the schema and the documentation agree.
#[test]
fn schema_and_doc_name_every_key() {
    const KEYS: [&str; 16] = [
        "format",
        "units",
        "length_unit",
        "root_position",
        "angles",
        "coordinates",
        "root_velocity",
        "speeds",
        "root_acceleration",
        "speed_rates",
        "root_force",
        "root_moment",
        "joint_moments",
        "joint_moment_frame",
        "external_forces",
        "gravity",
    ];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
    let schema: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("pose.schema.json")).unwrap())
            .unwrap();
    let mut props: Vec<&str> = schema["properties"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    props.sort();
    let mut keys = KEYS.to_vec();
    keys.sort();
    assert_eq!(props, keys);
    assert_eq!(schema["additionalProperties"], false);
    assert_eq!(schema["properties"]["format"]["enum"][0], FORMAT_TAG);
    // The reader knows exactly these keys: its unknown-key message lists them.
    let e = err_toml("nope = 1");
    for k in KEYS {
        assert!(e.to_string().contains(&format!("`{k}`")), "{e}");
    }
    let doc = std::fs::read_to_string(root.join("pose-format.md")).unwrap();
    for k in KEYS {
        assert!(doc.contains(&format!("| `{k}` |")), "pose-format.md: {k}");
    }
    // The doc's minimal example is the one every reader accepts.
    let start = doc.find("```json\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    json(&doc[start..end]).unwrap();
    let start = doc.find("```toml\n").unwrap() + 8;
    let end = start + doc[start..].find("```").unwrap();
    let minimal = r#"{"units": "deg", "root_position": [0, 0, 1.0], "angles": {"1": [0, 0, 90], "lower left arm": [-30, 0, 0]}, "root_velocity": [0, 0, 0], "speeds": {"1": [0, 0, 1.5]}}"#;
    assert_eq!(toml(&doc[start..end]).unwrap(), json(minimal).unwrap());
}

#[test]
fn result_is_small() {
    assert!(std::mem::size_of::<PoseError>() <= 16);
}

#[test]
fn state_file_keys() {
    let t = r#"{"angles": {"left_shoulder": [90, 0, 0]},
        "speeds": {"5": [0, 1, 0]},
        "root_acceleration": [0, 0, 1],
        "speed_rates": {"left_elbow": [0, 2, 0]},
        "root_force": [0, 0, 800],
        "joint_moments": {"left_elbow": [1, 2, 3]},
        "external_forces": [{"body": "right foot", "point": [0.1, 0, -0.05], "force": [0, 0, 400], "frame": "inertial"}],
        "gravity": [0, 0, -9.81]}"#;
    let p = json(t).unwrap();
    let yd = p.speed_rates.unwrap();
    assert_eq!(yd[2], 1.0);
    assert_eq!(yd[16], 2.0);
    let tau = p.tau.unwrap();
    assert_eq!(tau[2], 800.0);
    assert_eq!(&tau[15..18], &[1.0, 2.0, 3.0]);
    assert_eq!(p.external.len(), 1);
    assert_eq!(p.external[0].body, 14);
    assert_eq!(p.gravity.z, -9.81);
    // In the body's frame: the upper arm is turned 90° about X, so a moment about the
    // forearm's... the elbow joint (body 5, lower body 4) is not rotated; use the shoulder.
    let t = r#"{"angles": {"left_shoulder": [90, 0, 0]}, "joint_moment_frame": "body",
        "joint_moments": {"left_shoulder": [0, 1, 0]}}"#;
    let tau = json(t).unwrap().tau.unwrap();
    // S_JK = Rx(90°): the body's y axis is the chest's z axis.
    assert!(
        (tau[12] - 0.0).abs() < 1e-12 && (tau[13]).abs() < 1e-12 && (tau[14] - 1.0).abs() < 1e-12,
        "{tau:?}"
    );
    let e = err_json(r#"{"joint_moment_frame": "sideways", "joint_moments": {"5": [0, 0, 0]}}"#);
    assert!(e.to_string().contains("unknown frame 'sideways'"), "{e}");
    let e = err_json(r#"{"external_forces": [{"body": "tail", "force": [0, 0, 1]}]}"#);
    assert!(e.to_string().contains("external_forces[0]"), "{e}");
    let e = err_json(r#"{"speed_rates": {"5": [0, 0]}}"#);
    assert!(e.to_string().contains("expected 3 numbers"), "{e}");
    let e = err_json(r#"{"gravity": [0, 0]}"#);
    assert!(e.to_string().contains("gravity"), "{e}");
}
