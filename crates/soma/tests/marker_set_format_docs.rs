//! The marker-set format documentation (`docs/marker-sets.md`, `docs/marker-set.schema.json`)
//! against the reader (`soma::io::marker_set::parse_marker_set`): the built-in sets satisfy the
//! schema and load; the schema and the reader accept the same keys (each key the schema
//! declares is accepted by the reader, a key it does not declare is refused by both); the page
//! names every key and every built-in set.

use serde_json::{json, Value};
use soma::io::located::Syntax;
use soma::io::marker_set::{parse_marker_set, BUILTIN_MARKER_SETS};
use std::collections::BTreeSet;

mod common;

fn read(rel: &str) -> String {
    let p = common::root().join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn schema() -> Value {
    serde_json::from_str(&read("docs/marker-set.schema.json")).expect("the schema is JSON")
}

fn model() -> soma::Model {
    soma::load_builtin("huston-male-50").unwrap()
}

/// The reader's verdict on a JSON document (as TOML would give it).
fn reads(doc: &Value) -> Result<(), String> {
    parse_marker_set(&model(), &doc.to_string(), Syntax::Json, "t.json")
        .map(|_| ())
        .map_err(|e| e.to_string())
}

/// A minimal valid file.
fn minimal() -> Value {
    json!({"marker": [{"name": "A", "body": "pelvis", "position": [0.1, 0.0, 0.0]}]})
}

#[test]
fn builtins_satisfy_the_schema_and_load() {
    let s = schema();
    for b in BUILTIN_MARKER_SETS {
        let doc: Value = toml::from_str(b.text).unwrap();
        let errs = common::schema_errors(&s, &doc);
        assert!(errs.is_empty(), "{}: {errs:?}", b.name);
        b.load(&model()).unwrap();
    }
}

#[test]
fn schema_and_reader_accept_the_same_keys() {
    let s = schema();
    let top = s["properties"].as_object().unwrap();
    let item = s["properties"]["marker"]["items"]["properties"]
        .as_object()
        .unwrap();
    let samples_top = json!({"format": "soma-marker-set/1", "description": "d",
        "placed_on": "huston-male-50", "lab_up": "y", "lab_forward": "x"});
    let samples_item = json!({"weight": 2.0, "aliases": ["B"], "note": "n"});
    for k in top.keys().filter(|k| *k != "marker") {
        let mut doc = minimal();
        doc[k] = samples_top[k].clone();
        assert!(!samples_top[k].is_null(), "no sample for top-level key {k}");
        assert!(common::schema_errors(&s, &doc).is_empty(), "{k}");
        reads(&doc).unwrap_or_else(|e| panic!("{k}: {e}"));
    }
    for k in item
        .keys()
        .filter(|k| !["name", "body", "position"].contains(&k.as_str()))
    {
        let mut doc = minimal();
        doc["marker"][0][k] = samples_item[k].clone();
        assert!(!samples_item[k].is_null(), "no sample for marker key {k}");
        assert!(common::schema_errors(&s, &doc).is_empty(), "{k}");
        reads(&doc).unwrap_or_else(|e| panic!("{k}: {e}"));
    }
    // A key neither declares is refused by both, at the top and in a marker.
    let mut doc = minimal();
    doc["colour"] = json!("red");
    assert!(!common::schema_errors(&s, &doc).is_empty());
    assert!(reads(&doc).is_err());
    let mut doc = minimal();
    doc["marker"][0]["colour"] = json!("red");
    assert!(!common::schema_errors(&s, &doc).is_empty());
    assert!(reads(&doc).is_err());
    // The required keys are required by both.
    for k in ["name", "body", "position"] {
        let mut doc = minimal();
        doc["marker"][0].as_object_mut().unwrap().remove(k);
        assert!(!common::schema_errors(&s, &doc).is_empty(), "{k}");
        assert!(reads(&doc).is_err(), "{k}");
    }
    let doc = json!({"description": "none"});
    assert!(!common::schema_errors(&s, &doc).is_empty());
    assert!(reads(&doc).is_err());
}

#[test]
fn the_page_names_every_key_and_builtin() {
    let page = read("docs/marker-sets.md");
    let s = schema();
    let mut keys = BTreeSet::new();
    keys.extend(s["properties"].as_object().unwrap().keys().cloned());
    keys.extend(
        s["properties"]["marker"]["items"]["properties"]
            .as_object()
            .unwrap()
            .keys()
            .cloned(),
    );
    for k in keys {
        assert!(
            page.contains(&format!("`{k}`")),
            "docs/marker-sets.md does not name `{k}`"
        );
    }
    for b in BUILTIN_MARKER_SETS {
        assert!(
            page.contains(&format!("`{}`", b.name)),
            "docs/marker-sets.md does not name `{}`",
            b.name
        );
    }
}
