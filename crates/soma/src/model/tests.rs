//! Unit tests of the model's build rules.

use super::*;

pub(crate) fn body(k: usize, lower: usize, mass: f64) -> Body {
    Body {
        number: k,
        name: format!("b{k}"),
        lower,
        p_OjOk_J: Vector3::new(0.0, 0.0, -1.0),
        mass,
        p_OkGk_K: Vector3::new(0.0, 0.0, -0.5),
        I_Gk_K: Inertia::from_diagonal(1.0, 1.0, 0.1),
        source: None,
        printed: vec![],
        joint: String::new(),
    }
}

#[test]
fn builds_and_finds() {
    let m = Model::new(ModelInfo::default(), vec![body(1, 0, 1.0), body(2, 1, 2.0)]).unwrap();
    assert_eq!(m.total_mass(), 3.0);
    assert_eq!(m.find_body("2").unwrap().name, "b2");
    assert_eq!(m.find_body("B1").unwrap().number, 1);
    assert_eq!(m.reference_origins()[1], Vector3::new(0.0, 0.0, -2.0));
}

#[test]
fn rejects_bad_bodies_naming_them() {
    let bad = |bodies: Vec<Body>| Model::new(ModelInfo::default(), bodies).unwrap_err();
    let e = bad(vec![body(1, 0, 1.0), body(2, 1, -1.0)]);
    assert_eq!(e.body, Some(2));
    assert!(matches!(e.rule, ModelRule::Mass(_)));
    assert!(e.to_string().starts_with("body 2 (b2): mass -1"), "{e}");
    let e = bad(vec![body(1, 0, 1.0), body(2, 1, f64::NAN)]);
    assert!(matches!(e.rule, ModelRule::Mass(_)));
    let mut b = body(2, 1, 1.0);
    b.p_OjOk_J.x = f64::INFINITY;
    let e = bad(vec![body(1, 0, 1.0), b]);
    assert!(matches!(e.rule, ModelRule::NotFinite { .. }));
    let mut b = body(2, 1, 1.0);
    b.name = "B1".into();
    let e = bad(vec![body(1, 0, 1.0), b]);
    assert!(matches!(e.rule, ModelRule::DuplicateName { first: 1, .. }));
    let e = bad(vec![body(1, 0, 1.0), body(2, 3, 1.0), body(3, 2, 1.0)]);
    assert!(matches!(
        e.rule,
        ModelRule::Topology(TopologyError::Cycle { .. })
    ));
    let e = bad(vec![body(1, 0, 1.0), body(2, 5, 1.0)]);
    assert!(matches!(
        e.rule,
        ModelRule::Topology(TopologyError::UnknownLower { .. })
    ));
    let mut b = body(2, 1, 1.0);
    b.I_Gk_K = Inertia::from_diagonal(0.1, 0.1, 1.0);
    let e = bad(vec![body(1, 0, 1.0), b]);
    assert!(matches!(
        e.rule,
        ModelRule::Inertia(InertiaError::Triangle { .. })
    ));
    let e = bad(vec![body(1, 0, 1.0), body(3, 1, 1.0)]);
    assert!(matches!(e.rule, ModelRule::Numbering { .. }));
}
