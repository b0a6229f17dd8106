//! The model format documentation (`docs/model-format.md`, `docs/model.schema.json`) against the
//! parser (`soma::io::model_file`): the examples load and agree, the schema accepts every example
//! and shipped model and rejects what the parser rejects, and the page names every key.

use serde_json::{json, Value};
use soma::io::model_file::{load_model, parse_model, Syntax};
use soma::units;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn read(rel: &str) -> String {
    let p = root().join(rel);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

const TOML_EXAMPLE: &str = "examples/models/three-link.toml";
const JSON_EXAMPLE: &str = "examples/models/three-link.json";
const BUILTIN: [&str; 2] = [
    "data/models/huston-male-50.toml",
    "data/models/huston-female-50.toml",
];
const DOC: &str = "docs/model-format.md";
const SCHEMA: &str = "docs/model.schema.json";

fn toml_to_json(text: &str) -> Value {
    toml::from_str::<Value>(text).expect("TOML converts to JSON")
}

fn schema() -> Value {
    serde_json::from_str(&read(SCHEMA)).expect("the schema is valid JSON")
}

// ---- A small checker for the subset of JSON Schema (draft 2020-12) that the schema uses. ----

/// Keywords that only annotate.
const ANNOTATIONS: [&str; 7] = [
    "$schema",
    "$id",
    "$comment",
    "$defs",
    "title",
    "description",
    "default",
];
/// Keywords the checker evaluates.
const ASSERTIONS: [&str; 13] = [
    "$ref",
    "type",
    "enum",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "minItems",
    "maxItems",
    "oneOf",
    "minimum",
    "exclusiveMinimum",
    "const",
];

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "number" => v.is_number(),
        // serde reads a usize only from an integer literal (not 1.0): stricter than the spec.
        "integer" => v.is_i64() || v.is_u64(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        other => panic!("unknown type '{other}' in the schema"),
    }
}

/// Validate `v` against `s` (a subschema of `root`); errors are pushed as "path: what".
fn check(root: &Value, s: &Value, v: &Value, path: &str, errs: &mut Vec<String>) {
    let Some(s) = s.as_object() else {
        assert!(s.is_boolean(), "{path}: a schema is an object or a boolean");
        if s == &Value::Bool(false) {
            errs.push(format!("{path}: not allowed"));
        }
        return;
    };
    for k in s.keys() {
        assert!(
            ANNOTATIONS.contains(&k.as_str()) || ASSERTIONS.contains(&k.as_str()),
            "the checker does not implement keyword '{k}'"
        );
    }
    if let Some(r) = s.get("$ref") {
        let r = r
            .as_str()
            .and_then(|r| r.strip_prefix('#'))
            .expect("local $ref");
        let target = root
            .pointer(r)
            .unwrap_or_else(|| panic!("$ref {r} not found"));
        check(root, target, v, path, errs);
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(t) => type_matches(t, v),
            Value::Array(ts) => ts.iter().any(|t| type_matches(t.as_str().unwrap(), v)),
            _ => panic!("bad type"),
        };
        if !ok {
            errs.push(format!("{path}: {v} is not of type {t}"));
            return;
        }
    }
    if let Some(e) = s.get("enum") {
        if !e.as_array().unwrap().contains(v) {
            errs.push(format!("{path}: {v} is not one of {e}"));
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            errs.push(format!("{path}: {v} is not {c}"));
        }
    }
    if let Some(x) = v.as_f64() {
        if let Some(m) = s.get("minimum").and_then(Value::as_f64) {
            if x < m {
                errs.push(format!("{path}: {x} < {m}"));
            }
        }
        if let Some(m) = s.get("exclusiveMinimum").and_then(Value::as_f64) {
            if x <= m {
                errs.push(format!("{path}: {x} <= {m}"));
            }
        }
    }
    if let Some(o) = v.as_object() {
        let props = s.get("properties").and_then(Value::as_object);
        for r in s
            .get("required")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let r = r.as_str().unwrap();
            if !o.contains_key(r) {
                errs.push(format!("{path}: missing required key '{r}'"));
            }
        }
        for (k, x) in o {
            let p = format!("{path}/{k}");
            match props.and_then(|p| p.get(k)) {
                Some(ps) => check(root, ps, x, &p, errs),
                None => {
                    if let Some(a) = s.get("additionalProperties") {
                        if a == &Value::Bool(false) {
                            errs.push(format!("{path}: unknown key '{k}'"));
                        } else {
                            check(root, a, x, &p, errs);
                        }
                    }
                }
            }
        }
    }
    if let Some(a) = v.as_array() {
        if let Some(n) = s.get("minItems").and_then(Value::as_u64) {
            if (a.len() as u64) < n {
                errs.push(format!("{path}: {} items, fewer than {n}", a.len()));
            }
        }
        if let Some(n) = s.get("maxItems").and_then(Value::as_u64) {
            if (a.len() as u64) > n {
                errs.push(format!("{path}: {} items, more than {n}", a.len()));
            }
        }
        if let Some(is) = s.get("items") {
            for (i, x) in a.iter().enumerate() {
                check(root, is, x, &format!("{path}/{i}"), errs);
            }
        }
    }
    if let Some(alts) = s.get("oneOf").and_then(Value::as_array) {
        let matching = alts
            .iter()
            .filter(|alt| {
                let mut e = Vec::new();
                check(root, alt, v, path, &mut e);
                e.is_empty()
            })
            .count();
        if matching != 1 {
            errs.push(format!(
                "{path}: matches {matching} of the oneOf alternatives, not exactly 1"
            ));
        }
    }
}

fn validate(v: &Value) -> Vec<String> {
    let s = schema();
    let mut errs = Vec::new();
    check(&s, &s, v, "", &mut errs);
    errs
}

/// Every key of every object in `v` (the keys of `printed` included).
fn keys(v: &Value, out: &mut std::collections::BTreeSet<String>) {
    match v {
        Value::Object(o) => {
            for (k, x) in o {
                out.insert(k.clone());
                keys(x, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|x| keys(x, out)),
        _ => {}
    }
}

// ---- (a) The examples load and give the same model. ----

#[test]
fn toml_and_json_examples_load_to_the_same_model() {
    let t = load_model(&root().join(TOML_EXAMPLE)).unwrap_or_else(|e| panic!("{e}"));
    let j = load_model(&root().join(JSON_EXAMPLE)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(t, j);
    // The same content, key for key, as JSON values.
    assert_eq!(
        toml_to_json(&read(TOML_EXAMPLE)),
        serde_json::from_str::<Value>(&read(JSON_EXAMPLE)).unwrap()
    );

    // The example's units (cm, kg, kg cm^2) converted to SI.
    assert_eq!(t.len(), 3);
    assert_eq!(t.name(), "three-link");
    assert!(t.warnings().is_empty(), "{:?}", t.warnings());
    assert!((t.total_mass() - 42.1).abs() < 1e-12);
    let lower: Vec<usize> = t.bodies().iter().map(|b| b.lower).collect();
    assert_eq!(lower, [0, 1, 2]);
    assert_eq!(t.body(2).unwrap().p_OjOk_J.y, -0.2); // as the page says
    let b1 = t.body(1).unwrap();
    assert!((b1.p_OjOk_J.z - 1.0).abs() < 1e-15);
    assert!((b1.I_Gk_K.matrix[(0, 0)] - 1.4).abs() < 1e-12);
    assert_eq!(b1.printed, vec![("weight_lb".to_string(), 83.78)]);
    let b2 = t.body(2).unwrap();
    assert!((b2.I_Gk_K.matrix[(0, 2)] + 2.0e-4).abs() < 1e-16);
    let b3 = t.body(3).unwrap();
    assert!((b3.p_OkGk_K.z + 0.18).abs() < 1e-15);
    assert!((b3.I_Gk_K.matrix[(0, 2)] - 1.5e-4).abs() < 1e-16);
    assert!((b3.I_Gk_K.matrix[(2, 0)] - 1.5e-4).abs() < 1e-16);
    assert_eq!(b3.I_Gk_K.matrix[(1, 2)], 0.0); // yz left out: 0
    assert_eq!(t.errata().len(), 1);
    assert_eq!(t.errata()[0].used, Some(12.0)); // not converted
}

// ---- (b) The schema. ----

#[test]
fn schema_is_json_schema_2020_12_in_the_checked_subset() {
    let s = schema();
    assert_eq!(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
    // Walking the schema against an empty object visits the top level; walk every subschema
    // for keywords the checker does not know.
    fn walk(s: &Value) {
        if let Some(o) = s.as_object() {
            for (k, x) in o {
                assert!(
                    ANNOTATIONS.contains(&k.as_str()) || ASSERTIONS.contains(&k.as_str()),
                    "the checker does not implement keyword '{k}'"
                );
                match k.as_str() {
                    "properties" | "$defs" => x.as_object().unwrap().values().for_each(walk),
                    "items" | "additionalProperties" => walk(x),
                    "oneOf" => x.as_array().unwrap().iter().for_each(walk),
                    _ => {}
                }
            }
        }
    }
    walk(&s);
    // The top level, every [[body]] and the three inertia forms deny unknown keys.
    assert_eq!(s["additionalProperties"], false);
    assert_eq!(s["$defs"]["body"]["additionalProperties"], false);
    assert_eq!(s["$defs"]["erratum"]["additionalProperties"], false);
    assert_eq!(
        s["$defs"]["body"]["properties"]["inertia"]["oneOf"]
            .as_array()
            .unwrap()
            .len(),
        3
    );
    assert_eq!(s["required"], json!(["name", "body"]));
}

#[test]
fn schema_accepts_the_examples_and_the_shipped_models() {
    let mut docs = vec![(
        JSON_EXAMPLE.to_string(),
        serde_json::from_str::<Value>(&read(JSON_EXAMPLE)).unwrap(),
    )];
    for f in [TOML_EXAMPLE].iter().chain(BUILTIN.iter()) {
        docs.push((f.to_string(), toml_to_json(&read(f))));
        load_model(&root().join(f)).unwrap_or_else(|e| panic!("{e}"));
    }
    for (f, v) in &docs {
        let errs = validate(v);
        assert!(errs.is_empty(), "{f}: {errs:#?}");
    }
}

/// The JSON example, changed by `f`.
fn mutated(f: impl FnOnce(&mut Value)) -> Value {
    let mut v: Value = serde_json::from_str(&read(JSON_EXAMPLE)).unwrap();
    f(&mut v);
    v
}

fn parses(v: &Value) -> Result<(), String> {
    parse_model(&v.to_string(), Syntax::Json, Some("m.json"))
        .map(|_| ())
        .map_err(|e| e.to_string())
}

#[test]
fn schema_and_parser_reject_the_same_structural_mistakes() {
    type Change = fn(&mut Value);
    let cases: Vec<(&str, Change)> = vec![
        ("unknown top-level key", |v| {
            v["descripton"] = json!("typo");
        }),
        ("misspelled body key", |v| {
            let b = v["body"][0].as_object_mut().unwrap();
            let x = b.remove("mass_center").unwrap();
            b.insert("mass_centre".into(), x);
        }),
        ("unknown key in provenance", |v| {
            v["provenance"]["year"] = json!("2009")
        }),
        ("unknown key in units", |v| {
            v["units"]["angle"] = json!("deg")
        }),
        ("unknown key in tolerance", |v| {
            v["tolerance"]["mass"] = json!(0.01)
        }),
        ("unknown key in erratum", |v| {
            v["erratum"][0]["page"] = json!("12")
        }),
        ("unknown key in inertia elements", |v| {
            v["body"][2]["inertia"]["zx"] = json!(1.5)
        }),
        ("missing name", |v| {
            v.as_object_mut().unwrap().remove("name");
        }),
        ("missing body", |v| {
            v.as_object_mut().unwrap().remove("body");
        }),
        ("no bodies", |v| v["body"] = json!([])),
        ("missing mass", |v| {
            v["body"][1].as_object_mut().unwrap().remove("mass");
        }),
        ("missing inertia", |v| {
            v["body"][1].as_object_mut().unwrap().remove("inertia");
        }),
        ("missing erratum reason", |v| {
            v["erratum"][0].as_object_mut().unwrap().remove("reason");
        }),
        ("inertia elements without zz", |v| {
            v["body"][2]["inertia"]
                .as_object_mut()
                .unwrap()
                .remove("zz");
        }),
        ("two inertia moments", |v| {
            v["body"][0]["inertia"] = json!([1.0, 2.0])
        }),
        ("2x3 inertia matrix", |v| {
            v["body"][0]["inertia"] = json!([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
        }),
        ("inertia as a string", |v| {
            v["body"][0]["inertia"] = json!("1 1 1")
        }),
        ("origin with 2 entries", |v| {
            v["body"][1]["origin"] = json!([0.0, 1.0])
        }),
        ("mass_center with a string", |v| {
            v["body"][1]["mass_center"] = json!([0.0, "0", 1.0])
        }),
        ("printed with a string", |v| {
            v["body"][0]["printed"]["weight_lb"] = json!("83.78")
        }),
        ("mass as a string", |v| v["body"][0]["mass"] = json!("38")),
        ("number written 1.0", |v| {
            v["body"][0]["number"] = json!(1.0)
        }),
        ("negative lower body", |v| {
            v["body"][1]["lower_body"] = json!(-1)
        }),
        ("zero mass", |v| v["body"][1]["mass"] = json!(0.0)),
        ("negative mass", |v| v["body"][1]["mass"] = json!(-2.2)),
        ("body number 0", |v| v["body"][0]["number"] = json!(0)),
        ("other format", |v| v["format"] = json!("soma-model/2")),
        ("null description", |v| v["description"] = json!(null)),
        ("null printed", |v| v["body"][0]["printed"] = json!(null)),
        ("null units", |v| v["units"] = json!(null)),
        ("body as a table", |v| v["body"] = v["body"][0].clone()),
        ("joint as a number", |v| v["body"][1]["joint"] = json!(2)),
        (
            "unknown key in landmark",
            |v| {
                v["landmark"] =
                    json!([{"name": "tip", "body": 3, "position": [0, 0, -40], "frame": "K"}])
            },
        ),
        ("landmark without position", |v| {
            v["landmark"] = json!([{"name": "tip", "body": 3}])
        }),
        (
            "landmark on body 0",
            |v| v["landmark"] = json!([{"name": "tip", "body": 0, "position": [0, 0, -40]}]),
        ),
        (
            "landmark as a table",
            |v| v["landmark"] = json!({"name": "tip", "body": 3, "position": [0, 0, -40]}),
        ),
    ];
    for (what, change) in cases {
        let v = mutated(change);
        assert!(parses(&v).is_err(), "{what}: the parser accepts it");
        assert!(!validate(&v).is_empty(), "{what}: the schema accepts it");
    }
    // Values rules the schema cannot state (a cross-reference, a number sequence): the parser
    // rejects them; the schema only checks the structure.
    let cases: Vec<(&str, Change)> = vec![
        ("own lower body", |v| v["body"][2]["lower_body"] = json!(3)),
        ("numbers out of order", |v| {
            v["body"][2]["number"] = json!(4)
        }),
        ("names alike", |v| v["body"][2]["name"] = json!("TRUNK")),
        ("joints named alike", |v| {
            v["body"][1]["joint"] = json!("shoulder");
            v["body"][2]["joint"] = json!("shoulder");
        }),
        ("unknown unit", |v| v["units"]["length"] = json!("furlong")),
        ("impossible inertia", |v| {
            v["body"][0]["inertia"] = json!([1.0, 1.0, 3.0])
        }),
    ];
    for (what, change) in cases {
        let v = mutated(change);
        assert!(parses(&v).is_err(), "{what}: the parser accepts it");
        assert_eq!(validate(&v), Vec::<String>::new(), "{what}");
    }
    // Tables written as arrays of their values: the schema rejects them, as the page says. (The
    // parser, through serde, currently reads `[xx, yy, zz, xy]` as the elements form.)
    for inertia in [
        json!([1.0, 1.0, 1.0, 0.0]),
        json!([1.0, 1.0, 1.0, 0.0, 0.0, 0.0]),
    ] {
        let v = mutated(|v| v["body"][0]["inertia"] = inertia);
        assert!(!validate(&v).is_empty(), "{v}");
    }
}

#[test]
fn schema_and_parser_accept_the_same_variations() {
    type Change = fn(&mut Value);
    let cases: Vec<(&str, Change)> = vec![
        ("as written", |_| {}),
        ("integers for numbers", |v| {
            v["body"][0]["mass"] = json!(38);
            v["body"][0]["origin"] = json!([0, 0, 100]);
            v["body"][1]["inertia"] = json!([[130, 0, -2], [0, 128, 0], [-2, 0, 22]]);
        }),
        ("inertia elements with only the moments", |v| {
            v["body"][2]["inertia"] = json!({"xx": 120, "yy": 118, "zz": 12})
        }),
        ("all optional keys left out", |v| {
            let o = v.as_object_mut().unwrap();
            for k in [
                "format",
                "description",
                "provenance",
                "units",
                "tolerance",
                "erratum",
            ] {
                o.remove(k);
            }
            for b in v["body"].as_array_mut().unwrap() {
                let b = b.as_object_mut().unwrap();
                b.remove("source");
                b.remove("printed");
            }
        }),
        ("empty tables", |v| {
            v["provenance"] = json!({});
            v["units"] = json!({});
            v["tolerance"] = json!({});
            v["erratum"] = json!([]);
            v["body"][0]["printed"] = json!({});
        }),
        ("null for every optional value", |v| {
            v["format"] = json!(null);
            for k in ["source", "tables", "pages", "notes"] {
                v["provenance"][k] = json!(null);
            }
            for k in ["length", "mass", "inertia"] {
                v["units"][k] = json!(null);
            }
            v["tolerance"]["inertia_rounding"] = json!(null);
            for b in v["body"].as_array_mut().unwrap() {
                b["source"] = json!(null);
                b["joint"] = json!(null);
            }
            for k in ["table", "body", "printed", "used"] {
                v["erratum"][0][k] = json!(null);
            }
        }),
        (
            "minimal erratum",
            |v| v["erratum"] = json!([{"cell": "Izz", "decision": "kept", "reason": "r"}]),
        ),
        ("joints named", |v| {
            v["body"][0]["joint"] = json!("waist");
            v["body"][1]["joint"] = json!("right_shoulder");
            v["body"][2]["joint"] = json!("");
        }),
        ("landmarks", |v| {
            v["landmark"] = json!([
                {"name": "fingertip", "body": 3, "position": [0.0, 0.0, -40.0], "note": "x"},
                {"name": "head_top", "body": 1, "position": [0, 0, 90], "note": null}
            ])
        }),
        ("any printed key", |v| {
            v["body"][2]["printed"] = json!({"mass_slug": 0.13, "Izz (slug ft^2)": 0.0009})
        }),
    ];
    for (what, change) in cases {
        let v = mutated(change);
        assert_eq!(parses(&v), Ok(()), "{what}: the parser rejects it");
        assert_eq!(validate(&v), Vec::<String>::new(), "{what}");
    }
}

#[test]
fn a_misspelled_key_in_the_toml_example_fails_both() {
    let text = read(TOML_EXAMPLE).replace("mass_center =", "mass_centre =");
    let e = parse_model(&text, Syntax::Toml, Some("three-link.toml")).unwrap_err();
    assert!(e.to_string().contains("unknown field `mass_centre`"), "{e}");
    let errs = validate(&toml_to_json(&text));
    assert!(
        errs.iter().any(|e| e.contains("unknown key 'mass_centre'")),
        "{errs:?}"
    );
    assert!(errs.iter().any(|e| e.contains("'mass_center'")), "{errs:?}");

    let text = read(TOML_EXAMPLE).replace("[tolerance]", "[tolerances]");
    assert!(parse_model(&text, Syntax::Toml, None).is_err());
    assert!(!validate(&toml_to_json(&text)).is_empty());
}

// ---- (c) The page names every key, shows the example files and quotes real messages. ----

#[test]
fn the_page_names_every_key() {
    let doc = read(DOC);
    let mut all = std::collections::BTreeSet::new();
    for f in [TOML_EXAMPLE].iter().chain(BUILTIN.iter()) {
        keys(&toml_to_json(&read(f)), &mut all);
    }
    // Every key the schema knows, too.
    fn schema_keys(s: &Value, out: &mut std::collections::BTreeSet<String>) {
        if let Some(o) = s.as_object() {
            if let Some(p) = o.get("properties").and_then(Value::as_object) {
                out.extend(p.keys().cloned());
            }
            o.values().for_each(|x| schema_keys(x, out));
        } else if let Some(a) = s.as_array() {
            a.iter().for_each(|x| schema_keys(x, out));
        }
    }
    schema_keys(&schema(), &mut all);
    assert!(all.len() > 30, "{all:?}");
    let missing: Vec<&String> = all
        .iter()
        .filter(|k| !doc.contains(&format!("`{k}`")) && !doc.contains(&format!("{k} =")))
        .collect();
    assert!(
        missing.is_empty(),
        "docs/model-format.md does not name {missing:?}"
    );
    // The key tables name each key in code font at the start of a row.
    for k in [
        "format",
        "name",
        "description",
        "provenance",
        "units",
        "tolerance",
        "body",
        "erratum",
        "number",
        "lower_body",
        "mass",
        "origin",
        "mass_center",
        "inertia",
        "source",
        "printed",
        "tables",
        "pages",
        "notes",
        "length",
        "inertia_rounding",
        "table",
        "cell",
        "used",
        "decision",
        "reason",
        "joint",
        "landmark",
        "position",
        "note",
    ] {
        assert!(
            doc.contains(&format!("\n| `{k}` |")),
            "no table row for `{k}`"
        );
    }
}

#[test]
fn the_page_shows_the_example_files() {
    let doc = read(DOC);
    for (f, lang) in [(TOML_EXAMPLE, "toml"), (JSON_EXAMPLE, "json")] {
        let block = format!("```{lang}\n{}```", read(f));
        assert!(
            doc.contains(&block),
            "docs/model-format.md does not show {f} verbatim"
        );
    }
}

#[test]
fn the_page_lists_the_units_with_their_factors() {
    let doc = read(DOC);
    let lengths = [
        ("m", 1.0),
        ("metre", 1.0),
        ("meter", 1.0),
        ("metres", 1.0),
        ("meters", 1.0),
        ("cm", 0.01),
        ("mm", 0.001),
        ("ft", 0.3048),
        ("foot", 0.3048),
        ("feet", 0.3048),
        ("in", 0.0254),
        ("inch", 0.0254),
        ("inches", 0.0254),
    ];
    for (n, f) in lengths {
        assert_eq!(units::length_factor(n), Ok(f), "{n}");
        assert!(doc.contains(&format!("`{n}`")), "{n}");
    }
    let masses = [
        ("kg", 1.0),
        ("g", 0.001),
        ("lb", 0.45359237),
        ("lbm", 0.45359237),
        ("slug", units::SLUG),
    ];
    for (n, f) in masses {
        assert_eq!(units::mass_factor(n), Ok(f), "{n}");
        assert!(doc.contains(&format!("`{n}`")), "{n}");
    }
    assert!(doc.contains("14.593902937206"));
    assert!((units::SLUG - 8896443230521.0 / 609600000000.0).abs() < 1e-14);
    let inertias = [
        ("kg m^2", 1.0),
        ("kg cm^2", 1e-4),
        ("kg*mm^2", 1e-6),
        ("g cm^2", 1e-7),
        ("slug ft^2", 1.3558179483),
        ("lb in^2", 0.45359237 * 0.0254 * 0.0254),
        ("lbm ft2", 0.45359237 * 0.3048 * 0.3048),
        ("slug·ft²", 1.3558179483),
    ];
    for (n, f) in inertias {
        let got = units::inertia_factor(n).unwrap_or_else(|e| panic!("{e}"));
        assert!((got - f).abs() < 1e-10 * f.max(1e-4), "{n}: {got}");
        assert!(doc.contains(&format!("`{n}`")), "{n}");
    }
    for n in ["kg.m^2", "kg m", "N m s^2"] {
        assert!(units::inertia_factor(n).is_err(), "{n}");
        assert!(doc.contains(&format!("`{n}`")), "{n}");
    }
    // The default inertia unit is the mass unit times the length unit squared.
    let text = read(TOML_EXAMPLE).replace("inertia = \"kg cm^2\"\n", "");
    let m = parse_model(&text, Syntax::Toml, None).unwrap();
    assert_eq!(m, load_model(&root().join(TOML_EXAMPLE)).unwrap());
}

#[test]
fn the_page_quotes_real_error_messages() {
    let doc = read(DOC);
    let base = read(TOML_EXAMPLE);
    for (from, to) in [
        ("mass = 2.2", "mass = -2.2"),
        ("name = \"right upper arm\"", "name = \"Trunk\""),
        ("lower_body = 2", "lower_body = 3"),
        ("yy = 118.0", "yy = 90.0"),
        (
            "mass_center = [0.0, 0.0, 30.0]",
            "mass_centre = [0.0, 0.0, 30.0]",
        ),
        ("length = \"cm\"", "length = \"furlong\""),
        ("lower_body = 2", "lower_body = 9"),
        ("origin = [0.0, -20.0, 50.0]", "origin = [0.0, -20.0]"),
        ("inertia = \"kg cm^2\"", "inertia = \"kg cm\""),
        (
            "[[erratum]]",
            "[[landmark]]\nname = \"fingertip\"\nbody = 4\nposition = [0.0, 0.0, -40.0]\n\n[[erratum]]",
        ),
    ] {
        assert!(base.contains(from), "{from}");
        let text = base.replace(from, to);
        let e = parse_model(&text, Syntax::Toml, Some("three-link.toml")).unwrap_err();
        let msg = e.to_string();
        assert!(
            doc.contains(&format!("\n{msg}\n")),
            "the page does not quote: {msg}"
        );
    }
    // The form FILE:LINE: body K (name): field: rule, in JSON too (the line of "number").
    let text = read(JSON_EXAMPLE).replace("\"mass\": 2.2", "\"mass\": -2.2");
    let e = parse_model(&text, Syntax::Json, Some("three-link.json")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("three-link.json:32: body 2 (right upper arm): mass: "),
        "{e}"
    );
    assert!(doc.contains("FILE:LINE: body K (name): field: rule"));
}

#[test]
fn tolerance_is_three_half_units_warning_within_error_beyond() {
    let base = read(TOML_EXAMPLE);
    let from = "[[130.0, 0.0, -2.0], [0.0, 128.0, 0.0], [-2.0, 0.0, 22.0]]";
    assert!(base.contains(from));
    // inertia_rounding 0.05 kg cm^2: the band is 0.15 kg cm^2.
    let asym = |d: &str, tol: &str| {
        let m = format!("[[130.0, 0.0, -2.0], [0.0, 128.0, 0.0], [{d}, 0.0, 22.0]]");
        let text = base
            .replace(from, &m)
            .replace("inertia_rounding = 0.05", tol);
        parse_model(&text, Syntax::Toml, None)
    };
    let m = asym("-2.1", "inertia_rounding = 0.05").unwrap();
    assert_eq!(m.warnings().len(), 1);
    assert_eq!(m.warnings()[0].body, 2);
    let m = asym("-2.14", "inertia_rounding = 0.05").unwrap();
    assert_eq!(m.warnings().len(), 1);
    assert!(asym("-2.16", "inertia_rounding = 0.05").is_err());
    assert!(asym("-2.1", "").is_err()); // exact data: no rounding tolerated
}
