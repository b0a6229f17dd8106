//! The structure ARCHITECTURE.md describes, checked on the source tree: layers that only point
//! down, no two sibling modules that import each other, no source file over 700 lines and no
//! function over 120 lines outside tests and data tables.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};

/// The library's top-level modules, lowest first: each may use only those before it.
const LAYERS: &[&str] = &[
    "units",
    "fast_math",
    "rotation",
    "inertia",
    "spatial",
    "topology",
    "signal",
    "model",
    "whole_body",
    "check",
    "kinematics",
    "dynamics",
    "pose",
    "motion",
    "markers",
    "ground_reaction",
    "inverse_motion",
    "ik",
    "simulate",
    "io",
    "anthropometry",
    "results",
    "view",
    "study",
];

/// Modules that only document (their `crate::` links are in doc comments) or serve tests.
const OUTSIDE_LAYERS: &[&str] = &["lib", "notation", "test_util"];

/// Files that are data, not logic.
const DATA_TABLES: &[&str] = &["anthropometry/tables.rs"];

const MAX_FILE_LINES: usize = 700;
const MAX_FN_LINES: usize = 120;

fn src(krate: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(krate)
        .join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    let mut entries: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    entries.sort();
    for p in entries {
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

/// A file that holds only tests (`tests.rs`, `*_tests.rs`, files under a `tests/` folder).
fn is_test_file(rel: &str) -> bool {
    rel.ends_with("tests.rs") || rel.contains("/tests/") || rel == "test_util.rs"
}

/// The lines of a source file before its `#[cfg(test)] mod tests` block, without comments.
fn code_lines(text: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut lines = text.lines().peekable();
    while let Some(l) = lines.next() {
        let t = l.trim_start();
        if t.starts_with("#[cfg(test)]") {
            if let Some(next) = lines.peek() {
                let n = next.trim_start();
                if n.starts_with("mod ") && n.ends_with('{') {
                    break;
                }
            }
        }
        if t.starts_with("//") {
            continue;
        }
        out.push(l);
    }
    out
}

fn library_files() -> Vec<(String, String)> {
    let root = src("soma");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files
        .into_iter()
        .map(|p| {
            let rel = p
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            (rel, fs::read_to_string(&p).unwrap())
        })
        .collect()
}

fn top_module(rel: &str) -> &str {
    rel.split('/').next().unwrap().trim_end_matches(".rs")
}

/// The top-level modules a file names as `crate::<module>`.
fn crate_references(code: &[&str]) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for l in code {
        let mut rest = *l;
        while let Some(i) = rest.find("crate::") {
            rest = &rest[i + "crate::".len()..];
            let name: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() {
                out.insert(name);
            }
        }
    }
    out
}

#[test]
fn layers_only_point_down() {
    let rank: BTreeMap<&str, usize> = LAYERS.iter().enumerate().map(|(i, m)| (*m, i)).collect();
    let mut wrong = Vec::new();
    for (rel, text) in library_files() {
        if is_test_file(&rel) {
            continue;
        }
        let from = top_module(&rel);
        if OUTSIDE_LAYERS.contains(&from) {
            continue;
        }
        let Some(&r) = rank.get(from) else {
            wrong.push(format!(
                "{rel}: module '{from}' is in no layer (add it to LAYERS)"
            ));
            continue;
        };
        for to in crate_references(&code_lines(&text)) {
            if to == from || OUTSIDE_LAYERS.contains(&to.as_str()) {
                continue;
            }
            match rank.get(to.as_str()) {
                Some(&t) if t < r => {}
                Some(_) => wrong.push(format!("{rel}: {from} uses {to}, a layer above it")),
                None => wrong.push(format!("{rel}: uses crate::{to}, in no layer")),
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Sibling module `b` of the file at `rel` that the line uses (`super::b`, `crate::top::b`).
fn sibling_references(rel: &str, code: &[&str]) -> BTreeSet<String> {
    let parent = match rel.rsplit_once('/') {
        Some((p, _)) => p.to_string(),
        None => return BTreeSet::new(),
    };
    let file_is_mod = rel.ends_with("/mod.rs");
    let mut prefixes = vec![format!("crate::{}::", parent.replace('/', "::"))];
    if !file_is_mod {
        prefixes.push("super::".to_string());
    }
    let mut out = BTreeSet::new();
    for l in code {
        for p in &prefixes {
            let mut rest = *l;
            while let Some(i) = rest.find(p.as_str()) {
                rest = &rest[i + p.len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if !name.is_empty() {
                    out.insert(format!("{parent}/{name}"));
                }
            }
        }
    }
    out
}

#[test]
fn no_two_modules_import_each_other() {
    let mut uses: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (rel, text) in library_files() {
        if is_test_file(&rel) || rel.ends_with("/mod.rs") {
            continue;
        }
        let me = rel.trim_end_matches(".rs").to_string();
        uses.insert(me, sibling_references(&rel, &code_lines(&text)));
    }
    // Submodules folded into their folder: `a/b/c.rs` using `a/d` counts as `a/b` using `a/d`.
    let mut pairs = Vec::new();
    for (a, used) in &uses {
        for b in used {
            if b != a && uses.get(b).is_some_and(|u| u.contains(a)) && a < b {
                pairs.push(format!("{a} <-> {b}"));
            }
        }
    }
    let tops: BTreeMap<&str, BTreeSet<String>> = library_files()
        .iter()
        .filter(|(rel, _)| !is_test_file(rel))
        .fold(BTreeMap::new(), |mut m, (rel, text)| {
            m.entry(top_module(rel))
                .or_insert_with(BTreeSet::new)
                .extend(
                    crate_references(&code_lines(text))
                        .into_iter()
                        .filter(|t| t != top_module(rel)),
                );
            m
        })
        .into_iter()
        .map(|(k, v)| {
            (
                LAYERS
                    .iter()
                    .chain(OUTSIDE_LAYERS)
                    .find(|m| **m == k)
                    .copied()
                    .unwrap_or("?"),
                v,
            )
        })
        .collect();
    for (a, used) in &tops {
        for b in used {
            if tops.get(b.as_str()).is_some_and(|u| u.contains(*a)) && *a < b.as_str() {
                pairs.push(format!("{a} <-> {b}"));
            }
        }
    }
    assert!(
        pairs.is_empty(),
        "modules that import each other:\n{}",
        pairs.join("\n")
    );
}

/// Every source file of the three crates (the library, the CLI and the Python package in
/// `python/`): (crate-relative path, text).
fn all_source_files() -> Vec<(String, String)> {
    let mut out = Vec::new();
    for krate in ["soma", "soma-cli", "../python"] {
        let root = src(krate);
        let mut files = Vec::new();
        rust_files(&root, &mut files);
        for p in files {
            let rel = p
                .strip_prefix(&root)
                .unwrap()
                .to_string_lossy()
                .replace('\\', "/");
            out.push((format!("{krate}/{rel}"), fs::read_to_string(&p).unwrap()));
        }
    }
    out
}

#[test]
fn no_source_file_is_over_700_lines() {
    let mut long = Vec::new();
    for (rel, text) in all_source_files() {
        let inner = rel.split_once('/').unwrap().1;
        if is_test_file(inner) || DATA_TABLES.contains(&inner) {
            continue;
        }
        let n = code_lines(&text).len();
        if n > MAX_FILE_LINES {
            long.push(format!("{rel}: {n} lines (without comments and tests)"));
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}

/// (name, first line, length) of each `fn` whose body opens on its signature's last line and
/// closes at the same indentation.
fn functions(text: &str) -> Vec<(String, usize, usize)> {
    let lines: Vec<&str> = text.lines().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let l = lines[i];
        let t = l.trim_start();
        let indent = l.len() - t.len();
        let is_fn = [
            "fn ",
            "pub fn ",
            "pub(crate) fn ",
            "pub(super) fn ",
            "const fn ",
            "pub const fn ",
        ]
        .iter()
        .any(|p| t.starts_with(p));
        if is_fn {
            let name: String = t[t.find("fn ").unwrap() + 3..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            // A signature without a body (a trait's required method) ends with `;`.
            let opens =
                (i..lines.len()).find(|&j| lines[j].contains('{') || lines[j].ends_with(';'));
            if opens.is_none_or(|j| !lines[j].contains('{')) {
                i += 1;
                continue;
            }
            let close = format!("{}}}", " ".repeat(indent));
            let one_line = t.trim_end().ends_with('}');
            let end = if one_line {
                Some(i)
            } else {
                (i + 1..lines.len()).find(|&j| lines[j] == close)
            };
            if let Some(e) = end {
                out.push((name, i + 1, e - i + 1));
                i = e + 1;
                continue;
            }
        }
        i += 1;
    }
    out
}

#[test]
fn no_function_is_over_120_lines() {
    let mut long = Vec::new();
    for (rel, text) in all_source_files() {
        let inner = rel.split_once('/').unwrap().1;
        if is_test_file(inner) || DATA_TABLES.contains(&inner) {
            continue;
        }
        let code: String = code_lines(&text).join("\n");
        for (name, line, len) in functions(&code) {
            if len > MAX_FN_LINES {
                long.push(format!("{rel}: fn {name} (code line {line}): {len} lines"));
            }
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}

#[test]
fn the_checks_see_what_they_check() {
    // The function finder measures a known shape, and the layer list names real modules.
    let text = "fn a() {\n    x();\n}\n\npub fn b(\n    y: u8,\n) {\n    z();\n    w();\n}\n";
    assert_eq!(
        functions(text),
        vec![("a".to_string(), 1, 3), ("b".to_string(), 5, 6)]
    );
    let files = library_files();
    for m in LAYERS {
        assert!(
            files.iter().any(|(rel, _)| top_module(rel) == *m),
            "layer module {m} has no file"
        );
    }
    let refs = crate_references(&["use crate::model::Model; crate::io::read(x)"]);
    assert_eq!(
        refs,
        ["io", "model"].iter().map(|s| s.to_string()).collect()
    );
}
