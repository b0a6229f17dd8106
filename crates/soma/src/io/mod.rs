//! Model files, motion files, exporters and importers.
//!
//! - [`atomic`]: files written completely or not at all (a temporary file, synced, renamed).
//! - [`export`]: a model to URDF, MJCF (MuJoCo), OpenSim 4.x `.osim` and biorbd `.bioMod`
//!   (docs/export.md).
//! - [`read`]: reading a user's file (regular files only, with a size cap) and the rule that
//!   resolves a built-in or file name (`builtin:NAME`).
//! - [`located`]: the one located-error type ([`located::Located`]: file, line, column, key)
//!   and the TOML/JSON source map that finds the line of a key path.
//! - [`model_file`]: the soma model file (TOML or JSON; docs/model-format.md), and the one rule
//!   that resolves a model argument ([`model_file::load_named`]: a file or `builtin:NAME`).
//! - [`import`]: motions from OpenSim `.mot`/`.sto`, BVH and C3D markers
//!   (docs/motion-import.md).

pub mod atomic;
pub mod export;
pub mod import;
pub mod located;
pub mod marker_set;
pub mod model_file;
pub mod read;

use std::borrow::Cow;

/// A text field (a name, a label) for a CSV file: quoted as RFC 4180 says when it holds a
/// comma, a double quote, CR or LF (its double quotes doubled), and, when it starts with
/// `=`, `+`, `-`, `@`, a tab or CR, which a spreadsheet would take for a formula, prefixed
/// with a single quote `'` (OWASP, "CSV injection"). Numbers are not text fields: write them
/// as they are.
pub fn csv_text_field(text: &str) -> Cow<'_, str> {
    let formula = text.starts_with(['=', '+', '-', '@', '\t', '\r']);
    let quote = text.contains([',', '"', '\r', '\n']);
    if !formula && !quote {
        return Cow::Borrowed(text);
    }
    let mut s = String::with_capacity(text.len() + 3);
    if quote {
        s.push('"');
    }
    if formula {
        s.push('\'');
    }
    for c in text.chars() {
        if c == '"' {
            s.push('"');
        }
        s.push(c);
    }
    if quote {
        s.push('"');
    }
    Cow::Owned(s)
}

/// A text field (a marker name, a file name) for a tab-separated file such as a `.trc`,
/// which has no quoting: every control character (tab, CR, LF and the rest) becomes `_`.
pub fn tsv_text_field(text: &str) -> Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return Cow::Borrowed(text);
    }
    Cow::Owned(
        text.chars()
            .map(|c| if c.is_control() { '_' } else { c })
            .collect(),
    )
}

#[cfg(test)]
mod field_tests {
    use super::{csv_text_field, tsv_text_field};

    #[test]
    fn csv_text_fields_are_quoted_and_neutralized() {
        for (raw, out) in [
            ("RASI", "RASI"),
            ("a,b", "\"a,b\""),
            ("say \"hi\"", "\"say \"\"hi\"\"\""),
            ("two\nlines", "\"two\nlines\""),
            ("cr\rhere", "\"cr\rhere\""),
            ("=cmd|x", "'=cmd|x"),
            ("+1", "'+1"),
            ("-2", "'-2"),
            ("@SUM(A1)", "'@SUM(A1)"),
            ("\tx", "'\tx"),
            ("=a,b", "\"'=a,b\""),
            ("x=1", "x=1"),
            ("", ""),
        ] {
            assert_eq!(csv_text_field(raw), out, "{raw:?}");
        }
    }

    #[test]
    fn tsv_text_fields_have_no_control_characters() {
        assert_eq!(tsv_text_field("RASI"), "RASI");
        assert_eq!(tsv_text_field("a\tb\nc\rd\u{1b}e"), "a_b_c_d_e");
        assert_eq!(tsv_text_field("a,\"b\" c"), "a,\"b\" c");
    }
}

// Pose and scenario formats (issue 15: out of the engine).
pub mod pose_file;
pub mod scenario;
