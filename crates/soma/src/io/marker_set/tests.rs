use super::*;
use crate::io::model_file::load_builtin;

fn male() -> Model {
    load_builtin("huston-male-50").unwrap()
}

const GOOD: &str = r#"description = "test"
[[marker]]
name = "R.ASIS"
body = "pelvis"
position = [0.09, -0.12, 0.08]
weight = 10
aliases = ["RASI"]

[[marker]]
name = "KNEE"
body = "upper right leg"
position = [0.0, -0.05, -0.46]
"#;

fn err(text: &str) -> MarkerSetError {
    parse_marker_set(&male(), text, Syntax::Toml, "t.toml").unwrap_err()
}

#[test]
fn a_good_file_reads() {
    let s = parse_marker_set(&male(), GOOD, Syntax::Toml, "t.toml").unwrap();
    assert_eq!(s.markers.len(), 2);
    assert_eq!(s.markers[0].body, 1);
    assert_eq!(s.markers[0].weight, 10.0);
    assert_eq!(s.markers[1].body, 12);
    assert_eq!(s.markers[1].weight, 1.0);
    assert_eq!(s.find("rasi").map(|m| m.name.as_str()), Some("R.ASIS"));
    assert_eq!(s.description, "test");
    assert!(s.lab_axes.is_none());
}

#[test]
fn bad_files_name_the_line_and_rule() {
    let e = err(&GOOD.replace("\"upper right leg\"", "\"tail\""));
    assert!(
        matches!(e.kind, MarkerSetErrorKind::UnknownBody { .. }),
        "{e}"
    );
    assert_eq!(e.line, Some(11), "{e}");
    let e = err(&GOOD.replace("-0.46]", "-0.46, 1]"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Position { .. }), "{e}");
    let e = err(&GOOD.replace("-0.46]", "nan]"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Position { .. }), "{e}");
    assert_eq!(e.line, Some(12), "{e}");
    let e = err(&GOOD.replace("-0.46]", "inf]"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Position { .. }), "{e}");
    let e = err(&GOOD.replace("-0.46]", "-460]"));
    assert!(matches!(e.kind, MarkerSetErrorKind::TooFar { .. }), "{e}");
    let e = err(&GOOD.replace("\"KNEE\"", "\"r.asis\""));
    assert!(
        matches!(e.kind, MarkerSetErrorKind::Duplicate { .. }),
        "{e}"
    );
    assert_eq!(e.line, Some(10), "{e}");
    let e = err(&GOOD.replace("\"KNEE\"", "\"RASI\""));
    assert!(
        matches!(e.kind, MarkerSetErrorKind::Duplicate { .. }),
        "{e}"
    );
    let e = err(&GOOD.replace("weight = 10", "weight = -1"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Weight { .. }), "{e}");
    let e = err(&GOOD.replace("weight = 10", "weight = nan"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Weight { .. }), "{e}");
    let e = err(&GOOD.replace("weight = 10", "colour = 10"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Syntax(_)), "{e}");
    assert_eq!(e.line, Some(6), "{e}");
    let e = err(&GOOD.replace("\"KNEE\"", "\"\""));
    assert!(matches!(e.kind, MarkerSetErrorKind::BadName(_)), "{e}");
    let e = err("description = \"none\"\n");
    assert_eq!(e.kind, MarkerSetErrorKind::Empty);
    let e = err(&format!("lab_up = \"y\"\nlab_forward = \"-y\"\n{GOOD}"));
    assert!(matches!(e.kind, MarkerSetErrorKind::LabAxes { .. }), "{e}");
    assert_eq!(e.line, Some(1));
    let e = err(&format!("placed_on = \"nobody\"\n{GOOD}"));
    assert!(matches!(e.kind, MarkerSetErrorKind::PlacedOn { .. }), "{e}");
    let e = err(&format!("format = \"soma-marker-set/9\"\n{GOOD}"));
    assert!(matches!(e.kind, MarkerSetErrorKind::Format(_)), "{e}");
    let e = err(&GOOD[..40]);
    assert!(matches!(e.kind, MarkerSetErrorKind::Syntax(_)), "{e}");
    assert!(e.to_string().starts_with("t.toml:"), "{e}");
    let e = parse_marker_set(
        &male(),
        "{\"marker\": [{\"name\": 3}]}",
        Syntax::Json,
        "t.json",
    )
    .unwrap_err();
    assert!(matches!(e.kind, MarkerSetErrorKind::Syntax(_)), "{e}");
}

#[test]
fn body_by_number_and_json() {
    let s = parse_marker_set(
        &male(),
        r#"{"marker": [{"name": "A", "body": 14, "position": [0.1, 0, -0.1]}]}"#,
        Syntax::Json,
        "t.json",
    )
    .unwrap();
    assert_eq!(s.markers[0].body, 14);
}

#[test]
fn builtins_load_and_scale_with_the_model() {
    let m = male();
    for b in BUILTIN_MARKER_SETS {
        let s = b.load(&m).unwrap();
        assert!(s.markers.len() >= 17, "{}", b.name);
        assert!(s.markers.iter().all(|x| x.note.is_some()), "{}", b.name);
    }
    assert_eq!(load_marker_set(&m, "gait2392").unwrap().markers.len(), 49);
    assert!(load_marker_set(&m, "builtin:nothing").is_err());
    // A model scaled to 1.1 times the stature carries every marker 1.1 times as far.
    let big = crate::anthropometry::scaling::scale_model(
        &m,
        crate::anthropometry::scaling::Subject {
            stature: 1.1 * crate::anthropometry::scaling::reference_stature(&m).unwrap(),
            mass: 80.0,
        },
        "big",
        None,
    )
    .unwrap()
    .model;
    let a = load_marker_set(&m, "gait2392").unwrap();
    let b = load_marker_set(&big, "gait2392").unwrap();
    for (x, y) in a.markers.iter().zip(&b.markers) {
        assert!((y.p_OkM_K - 1.1 * x.p_OkM_K).norm() < 1e-12, "{}", x.name);
    }
}

#[test]
fn weights_files() {
    let mut s = parse_marker_set(&male(), GOOD, Syntax::Toml, "t.toml").unwrap();
    let w = parse_weights(
        "[weights]\n\"KNEE\" = 3\nRASI = 0.5\n",
        Syntax::Toml,
        "w.toml",
    )
    .unwrap();
    apply_weights(&mut s, &w, "w.toml").unwrap();
    assert_eq!(s.markers[0].weight, 0.5);
    assert_eq!(s.markers[1].weight, 3.0);
    let w = parse_weights(
        "[weights]\n\"KNEE\" = 3\n\"TOE\" = 1\n",
        Syntax::Toml,
        "w.toml",
    )
    .unwrap();
    let e = apply_weights(&mut s, &w, "w.toml").unwrap_err();
    assert!(
        matches!(e.kind, MarkerSetErrorKind::UnknownMarker { .. }),
        "{e}"
    );
    assert_eq!(e.line, Some(3), "{e}");
    for bad in [
        "[weights]\nKNEE = -2\n",
        "[weights]\nKNEE = nan\n",
        "[weights]\nKNEE = \"x\"\n",
    ] {
        let e = parse_weights(bad, Syntax::Toml, "w.toml").unwrap_err();
        assert!(matches!(e.kind, MarkerSetErrorKind::Weight { .. }), "{e}");
        assert_eq!(e.line, Some(2), "{e}");
    }
    let e = parse_weights("weights = 3\n", Syntax::Toml, "w.toml").unwrap_err();
    assert!(matches!(e.kind, MarkerSetErrorKind::Syntax(_)), "{e}");
}
