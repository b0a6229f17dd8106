//! Helpers shared by the integration tests (each test file includes this module with
//! `mod common;` and uses what it needs).

// Not every test file uses every helper.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

/// The project's root folder.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The peer check's Python (`python_with`), or `None` when there is none and the peers are not
/// required: the test then says "skipped" and passes. With `SOMA_REQUIRE_PEERS` set (as
/// `scripts/test.sh` sets it) a missing peer is a failure.
pub fn peer_python(module: &str, what: &str) -> Option<PathBuf> {
    match python_with(module, what) {
        Ok(p) => Some(p),
        Err(why) => {
            if std::env::var_os("SOMA_REQUIRE_PEERS").is_some() {
                panic!("peer required: {why}");
            }
            eprintln!("skipped: {why}");
            None
        }
    }
}

/// The peer checks' Python: `SOMA_PYTHON`, else the project's `.venv`, the first that can
/// `import module`; or why there is none (`what` names it in the message).
pub fn python_with(module: &str, what: &str) -> Result<PathBuf, String> {
    let candidates: Vec<PathBuf> = std::env::var_os("SOMA_PYTHON")
        .map(PathBuf::from)
        .into_iter()
        .chain([root().join(".venv/bin/python")])
        .collect();
    for p in candidates {
        let ok = Command::new(&p)
            .args(["-c", &format!("import {module}")])
            .output()
            .map(|o| o.status.success())
            .unwrap_or(false);
        if ok {
            return Ok(p);
        }
    }
    Err(format!(
        "no Python with {what} (run scripts/test.sh, which installs peers/requirements.txt into .venv)"
    ))
}

mod lcg;
#[allow(unused_imports)] // Not every test file uses it.
pub use lcg::Lcg;

// ---- A checker for the part of JSON Schema 2020-12 that the format schemas use ----
// (docs/model.schema.json, docs/scenario.schema.json; one copy for both format-doc tests).

/// Keywords that only annotate.
pub const SCHEMA_ANNOTATIONS: [&str; 7] = [
    "$schema",
    "$id",
    "$comment",
    "$defs",
    "title",
    "description",
    "default",
];

/// Keywords the checker evaluates.
pub const SCHEMA_ASSERTIONS: [&str; 13] = [
    "$ref",
    "type",
    "enum",
    "const",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "minItems",
    "maxItems",
    "minimum",
    "exclusiveMinimum",
    "oneOf",
];

/// Whether the checker knows keyword `k` (an annotation or an assertion).
pub fn schema_keyword_known(k: &str) -> bool {
    SCHEMA_ANNOTATIONS.contains(&k) || SCHEMA_ASSERTIONS.contains(&k)
}

/// Every way `doc` fails the schema `schema`, each as "PATH: what" (PATH as `a.b[3].c`); empty
/// if it satisfies it.
pub fn schema_errors(schema: &serde_json::Value, doc: &serde_json::Value) -> Vec<String> {
    let mut errs = Vec::new();
    schema_check(schema, schema, doc, "", &mut errs);
    errs
}

fn schema_type_matches(name: &str, v: &serde_json::Value) -> bool {
    match name {
        "object" => v.is_object(),
        "array" => v.is_array(),
        "string" => v.is_string(),
        "number" => v.is_number(),
        // serde reads an integer only from an integer literal (not 1.0): stricter than the spec.
        "integer" => v.is_i64() || v.is_u64(),
        "boolean" => v.is_boolean(),
        "null" => v.is_null(),
        other => panic!("the schema names an unknown type '{other}'"),
    }
}

/// Check `v` against the subschema `s` of `root`; each failure is pushed as "PATH: what".
fn schema_check(
    root: &serde_json::Value,
    s: &serde_json::Value,
    v: &serde_json::Value,
    at: &str,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    let s = match s {
        Value::Bool(true) => return,
        Value::Bool(false) => {
            out.push(format!("{at}: not allowed"));
            return;
        }
        Value::Object(s) => s,
        other => panic!("a schema must be an object or a boolean, not {other}"),
    };
    for k in s.keys() {
        assert!(
            schema_keyword_known(k),
            "the checker does not know the keyword '{k}'"
        );
    }
    if let Some(r) = s.get("$ref") {
        let r = r.as_str().expect("$ref is a string");
        let pointer = r
            .strip_prefix('#')
            .unwrap_or_else(|| panic!("only local references are supported, not {r}"));
        let target = root
            .pointer(pointer)
            .unwrap_or_else(|| panic!("dangling reference {r}"));
        schema_check(root, target, v, at, out);
    }
    if let Some(t) = s.get("type") {
        let ok = match t {
            Value::String(name) => schema_type_matches(name, v),
            Value::Array(names) => names
                .iter()
                .any(|n| schema_type_matches(n.as_str().unwrap(), v)),
            other => panic!("bad type {other}"),
        };
        if !ok {
            out.push(format!("{at}: expected type {t}, found {v}"));
            return;
        }
    }
    schema_check_values(s, v, at, out);
    if let Value::Array(items) = v {
        schema_check_array(root, s, items, at, out);
    }
    if let Value::Object(map) = v {
        schema_check_object(root, s, map, at, out);
    }
    if let Some(Value::Array(alternatives)) = s.get("oneOf") {
        let passing = alternatives
            .iter()
            .filter(|alt| {
                let mut e = Vec::new();
                schema_check(root, alt, v, at, &mut e);
                e.is_empty()
            })
            .count();
        if passing != 1 {
            out.push(format!(
                "{at}: matches {passing} of the {} alternatives of oneOf, not exactly 1",
                alternatives.len()
            ));
        }
    }
}

/// `enum`, `const`, `minimum`, `exclusiveMinimum`.
fn schema_check_values(
    s: &serde_json::Map<String, serde_json::Value>,
    v: &serde_json::Value,
    at: &str,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    if let Some(Value::Array(allowed)) = s.get("enum") {
        if !allowed.contains(v) {
            let allowed = Value::Array(allowed.clone());
            out.push(format!("{at}: {v} is not one of {allowed}"));
        }
    }
    if let Some(c) = s.get("const") {
        if c != v {
            out.push(format!("{at}: {v} is not {c}"));
        }
    }
    if let Some(x) = v.as_f64() {
        if let Some(m) = s.get("minimum").and_then(Value::as_f64) {
            if x < m {
                out.push(format!("{at}: {x} is less than {m}"));
            }
        }
        if let Some(m) = s.get("exclusiveMinimum").and_then(Value::as_f64) {
            if x <= m {
                out.push(format!("{at}: {x} is not greater than {m}"));
            }
        }
    }
}

/// `minItems`, `maxItems`, `items`.
fn schema_check_array(
    root: &serde_json::Value,
    s: &serde_json::Map<String, serde_json::Value>,
    items: &[serde_json::Value],
    at: &str,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    if let Some(n) = s.get("minItems").and_then(Value::as_u64) {
        if (items.len() as u64) < n {
            out.push(format!("{at}: {} items, fewer than {n}", items.len()));
        }
    }
    if let Some(n) = s.get("maxItems").and_then(Value::as_u64) {
        if (items.len() as u64) > n {
            out.push(format!("{at}: {} items, more than {n}", items.len()));
        }
    }
    if let Some(item) = s.get("items") {
        for (i, x) in items.iter().enumerate() {
            schema_check(root, item, x, &format!("{at}[{i}]"), out);
        }
    }
}

/// `required`, `properties`, `additionalProperties`.
fn schema_check_object(
    root: &serde_json::Value,
    s: &serde_json::Map<String, serde_json::Value>,
    map: &serde_json::Map<String, serde_json::Value>,
    at: &str,
    out: &mut Vec<String>,
) {
    use serde_json::Value;
    if let Some(Value::Array(req)) = s.get("required") {
        for r in req {
            let r = r.as_str().unwrap();
            if !map.contains_key(r) {
                out.push(format!("{at}: the key `{r}` is required"));
            }
        }
    }
    let props = s.get("properties").and_then(Value::as_object);
    for (k, x) in map {
        let here = if at.is_empty() {
            k.clone()
        } else {
            format!("{at}.{k}")
        };
        match props.and_then(|p| p.get(k)) {
            Some(p) => schema_check(root, p, x, &here, out),
            None => match s.get("additionalProperties") {
                Some(Value::Bool(false)) => out.push(format!("{here}: unknown key `{k}`")),
                Some(extra) => schema_check(root, extra, x, &here, out),
                None => {}
            },
        }
    }
}
