//! Tests of Yeadon's model as a whole: sums, placements, mass centres inside their segments,
//! density scaling, symmetry, and every bad-input path with its file, line and measurement.

use super::measurements::*;
use super::yeadon::*;
use crate::anthropometry::geometric::{parse_measurements, MeasurementSyntax};
use crate::inertia::MassProperties;
use crate::io::model_file::{parse_model, to_toml, Syntax};
use crate::whole_body::WholeBody;
use approx::assert_relative_eq;

const EXAMPLE: &str = include_str!("../../../../../examples/measurements/example-male.toml");

fn example() -> Measurements {
    parse_measurements(EXAMPLE, MeasurementSyntax::Toml, Some("example-male.toml")).unwrap()
}

fn built(text: &str) -> Result<YeadonModel, MeasurementError> {
    let m = parse_measurements(text, MeasurementSyntax::Toml, Some("m.toml"))?;
    yeadon_model(&m)
}

#[test]
fn forty_solids_seventeen_bodies_and_the_sums() {
    let y = yeadon_model(&example()).unwrap();
    assert_eq!(y.solids.len(), 40);
    assert_eq!(y.model.len(), 17);
    let total: f64 = y.solids.iter().map(|s| s.own.mass).sum();
    assert_relative_eq!(y.model.total_mass(), total, max_relative = 1e-14);
    for b in y.model.bodies() {
        let m: f64 = y
            .solids
            .iter()
            .filter(|s| s.body == b.number)
            .map(|s| s.own.mass)
            .sum();
        assert_relative_eq!(b.mass, m, max_relative = 1e-14);
    }
    // The whole body from the model (Huston's chain) and straight from the 40 solids agree.
    let w = WholeBody::reference(&y.model).unwrap();
    let parts: Vec<MassProperties> = y.solids.iter().map(|s| s.properties).collect();
    let direct = MassProperties::combine(&parts).unwrap();
    assert_relative_eq!(
        w.properties.mass_center,
        direct.mass_center,
        epsilon = 1e-12
    );
    assert_relative_eq!(
        w.properties.inertia_about_mass_center.matrix,
        direct.inertia_about_mass_center.matrix,
        epsilon = 1e-12
    );
    // A plausible adult: 60-80 kg, mass centre a little above the hips.
    assert!(total > 55.0 && total < 85.0, "{total}");
    assert!(direct.mass_center.z > 0.0 && direct.mass_center.z < 0.2);
    assert!(direct.mass_center.y.abs() < 0.01);
}

#[test]
fn mass_centres_lie_inside_their_segments() {
    let y = yeadon_model(&example()).unwrap();
    let origins = y.model.reference_origins();
    for s in &y.solids {
        // Along its axis, between its two faces; across, at the axis.
        let d = s.properties.mass_center - s.bottom;
        let along = d.dot(&s.axes.column(2).into_owned());
        assert!(along > 0.0 && along < s.own.mass_center_height * 2.0 + 1e-12);
        assert!((d - s.axes.column(2) * along).norm() < 1e-12, "{}", s.label);
    }
    for b in y.model.bodies() {
        let g = origins[b.number - 1] + b.p_OkGk_K;
        let pts: Vec<_> = y
            .solids
            .iter()
            .filter(|s| s.body == b.number)
            .flat_map(|s| {
                [
                    s.bottom,
                    s.bottom + s.axes.column(2) * (2.0 * s.own.mass_center_height.max(0.0)),
                ]
            })
            .collect();
        let lo = pts.iter().fold(f64::INFINITY, |a, p| a.min(p.z));
        let hi = pts.iter().fold(f64::NEG_INFINITY, |a, p| a.max(p.z));
        assert!(
            g.z >= lo - 1e-9 && g.z <= hi + 0.3,
            "body {}: {g:?}",
            b.number
        );
    }
    // Limb mass centres between their joints.
    for (k, distal) in [
        (4, 5),
        (5, 6),
        (12, 13),
        (13, 14),
        (15, 16),
        (16, 17),
        (9, 10),
        (10, 11),
    ] {
        let b = y.model.body(k).unwrap();
        let end = y.model.body(distal).unwrap().p_OjOk_J;
        let f = b.p_OkGk_K.z / end.z;
        assert!(f > 0.3 && f < 0.6, "body {k}: {f}");
        assert!(b.p_OkGk_K.x.abs() < 1e-12 && b.p_OkGk_K.y.abs() < 1e-12);
    }
    // The feet point forward.
    for k in [14, 17] {
        let b = y.model.body(k).unwrap();
        assert!(
            b.p_OkGk_K.x > 0.03 && b.p_OkGk_K.z.abs() < 1e-12,
            "{:?}",
            b.p_OkGk_K
        );
    }
}

#[test]
fn placement_follows_the_measurements() {
    let m = example();
    let y = yeadon_model(&m).unwrap();
    let b = |k: usize| y.model.body(k).unwrap().p_OjOk_J;
    assert_relative_eq!(b(2).z, m.get("Ls1L"));
    assert_relative_eq!(b(3).z, m.get("Ls2L") - m.get("Ls1L"));
    assert_relative_eq!(b(7).z, m.get("Ls5L") - m.get("Ls2L"), epsilon = 1e-15);
    assert_relative_eq!(b(8).z, m.get("Ls6L"));
    assert_relative_eq!(b(4).y, m.get("Ls4w") / 2.0);
    assert_relative_eq!(b(9).y, -m.get("Ls4w") / 2.0);
    assert_relative_eq!(b(5).z, -m.get("La2L"));
    assert_relative_eq!(b(11).z, -(m.get("Lb4L") - m.get("Lb2L")), epsilon = 1e-15);
    assert_relative_eq!(b(15).y, m.get("Ls0w") / 4.0);
    assert_relative_eq!(b(13).z, -m.get("Lk3L"));
    assert_relative_eq!(b(17).z, -(m.get("Lj5L") - m.get("Lj3L")), epsilon = 1e-15);
    let top = y.model.landmark("head_top").unwrap();
    assert_relative_eq!(
        top.p_OkP_K.z,
        m.get("Ls8L") - m.get("Ls6L"),
        epsilon = 1e-15
    );
}

#[test]
fn measured_mass_scales_the_densities() {
    let text = EXAMPLE.replace("# mass = 70.0", "mass = 70.0");
    let y = built(&text).unwrap();
    assert_relative_eq!(y.model.total_mass(), 70.0, max_relative = 1e-13);
    let plain = yeadon_model(&example()).unwrap();
    assert_relative_eq!(
        y.density_scale,
        70.0 / plain.model.total_mass(),
        max_relative = 1e-14
    );
    // Shape unchanged: every mass centre the same.
    for (a, b) in y.model.bodies().iter().zip(plain.model.bodies()) {
        assert_relative_eq!(a.p_OkGk_K, b.p_OkGk_K, epsilon = 1e-14);
    }
}

#[test]
fn density_sets_and_symmetry() {
    let c = built(&EXAMPLE.replace("density = \"dempster\"", "density = \"chandler\"")).unwrap();
    let d = yeadon_model(&example()).unwrap();
    // Chandler's torso is lighter (853 against 920-1040 kg/m^3).
    assert!(c.model.body(3).unwrap().mass < d.model.body(3).unwrap().mass);
    let s = built(&EXAMPLE.replace("# symmetric = true", "symmetric = true")).unwrap();
    for (l, r) in [(4, 9), (5, 10), (6, 11), (15, 12), (16, 13), (17, 14)] {
        let (l, r) = (s.model.body(l).unwrap(), s.model.body(r).unwrap());
        assert_relative_eq!(l.mass, r.mass, max_relative = 1e-14);
        assert_relative_eq!(l.p_OkGk_K, r.p_OkGk_K, epsilon = 1e-15);
    }
    // As measured, the two arms differ.
    assert!((d.model.body(4).unwrap().mass - d.model.body(9).unwrap().mass).abs() > 1e-3);
}

#[test]
fn the_model_file_round_trips() {
    let y = yeadon_model(&example()).unwrap();
    let text = to_toml(&y.model);
    let back = parse_model(&text, Syntax::Toml, Some("out.toml")).unwrap();
    assert_eq!(back.len(), 17);
    assert_relative_eq!(
        back.total_mass(),
        y.model.total_mass(),
        max_relative = 1e-12
    );
    assert!(back
        .provenance()
        .source
        .as_deref()
        .unwrap()
        .contains("Yeadon"));
}

fn err(text: &str) -> MeasurementError {
    built(text).unwrap_err()
}

fn line_of_key(text: &str, key: &str) -> usize {
    text.lines()
        .position(|l| l.starts_with(&format!("{key} =")))
        .unwrap()
        + 1
}

#[test]
fn impossible_measurements_are_errors_naming_line_and_measurement() {
    use super::solids::SolidError::*;
    let cases: [(&str, &str, &str); 9] = [
        ("Ls0p = 90.0", "Ls0p = 60.0", "Ls0p"),  // p <= 2w
        ("Ls0p = 90.0", "Ls0p = 120.0", "Ls0p"), // p > pi w
        ("La6p = 22.0", "La6p = 18.0", "La6p"),
        ("Lj6p = 32.0", "Lj6p = 40.0", "Lj6p"), // heel: p > pi d
        ("Ls4d = 16.0", "Ls4d = 33.0", "Ls4d"), // depth > width
        ("Ls3L = 33.0", "Ls3L = 15.0", "Ls3L"), // out of order
        ("Ls8L = 30.0", "Ls8L = 19.5", "Ls8L"), // zero height
        ("La7L = 18.0", "La7L = 8.0", "La7L"),
        ("Lk9L = 22.5", "Lk9L = 15.5", "Lk9L"),
    ];
    for (from, to, name) in cases {
        let text = EXAMPLE.replace(from, to);
        let e = err(&text);
        assert_eq!(e.key.as_deref(), Some(name), "{e}");
        assert_eq!(e.line, Some(line_of_key(&text, name)), "{e}");
        assert!(
            e.to_string()
                .starts_with(&format!("m.toml:{}: {name}: ", e.line.unwrap())),
            "{e}"
        );
        assert!(
            matches!(
                e.kind,
                MeasurementRule::Order { .. }
                    | MeasurementRule::Stadium(
                        PerimeterTooSmall { .. }
                            | PerimeterTooLarge { .. }
                            | DepthExceedsWidth { .. }
                    )
            ),
            "{e}"
        );
    }
    // Negative, zero and NaN values are caught by the reader.
    for bad in ["-6.0", "0", "nan", "inf"] {
        let e = err(&EXAMPLE.replace("Ls1L = 6.0", &format!("Ls1L = {bad}")));
        assert!(matches!(e.kind, MeasurementRule::NotPositive { .. }), "{e}");
        assert_eq!(e.key.as_deref(), Some("Ls1L"));
    }
}

#[test]
fn the_documented_example_parses_and_builds() {
    let doc = include_str!("../../../../../docs/measurements.md");
    let block = doc
        .split("```toml\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("docs/measurements.md has a toml block");
    let m = parse_measurements(block, MeasurementSyntax::Toml, Some("docs")).unwrap();
    let y = yeadon_model(&m).unwrap();
    assert_eq!(y.model.len(), 17);
}

#[test]
fn the_schema_lists_the_95_names_and_the_keys() {
    let schema: serde_json::Value =
        serde_json::from_str(include_str!("../../../../../docs/measurements.schema.json")).unwrap();
    let req: Vec<&str> = schema["properties"]["measurements"]["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_str().unwrap())
        .collect();
    assert_eq!(req, NAMES.to_vec());
    let keys: Vec<&String> = schema["properties"].as_object().unwrap().keys().collect();
    for k in [
        "format",
        "name",
        "description",
        "units",
        "density",
        "mass",
        "symmetric",
        "measurements",
    ] {
        assert!(keys.iter().any(|x| x.as_str() == k), "{k}");
    }
    assert_eq!(keys.len(), 8);
}
