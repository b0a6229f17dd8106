//! Errors located in a user's file, and the source map that locates them.
//!
//! - [`Located<K>`]: one error type for every file reader (model, pose, scenario and
//!   measurement files): the file, the 1-based line and column, the body (number and name) and
//!   the key path where the reader knows them, and `kind: K`, the rule that was broken. The
//!   details are boxed, so that a `Result` stays small (an error is rare). Its message is
//!   `file:line:col: body k (name): key: rule`, each part present only when known.
//! - [`SourceMap`]: built once from a TOML or JSON text, it answers the line and column of a
//!   byte offset and of a key path such as `body[3].mass` or `angles.left_elbow`.

use std::collections::HashMap;
use std::fmt;
use std::path::Path;

/// The syntax of a model or pose file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Syntax {
    /// TOML (the default).
    Toml,
    /// JSON.
    Json,
}

impl Syntax {
    /// From a file name: `.json` is JSON, anything else TOML.
    pub fn from_path(path: &Path) -> Syntax {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("json") => Syntax::Json,
            _ => Syntax::Toml,
        }
    }
}

/// Where in a file an error is, and the rule (`kind`): the details of a [`Located`].
#[derive(Debug, Clone, PartialEq)]
pub struct Place<K> {
    /// The file name, as given (or `builtin:NAME`).
    pub file: Option<String>,
    /// 1-based line, where known.
    pub line: Option<usize>,
    /// 1-based column, where known (shown only with a file and a line).
    pub column: Option<usize>,
    /// The body number concerned (model files).
    pub body: Option<usize>,
    /// Its name.
    pub name: Option<String>,
    /// The key path concerned (`mass`, `units.length`, `angles.left_elbow`, `Ls1L`).
    pub key: Option<String>,
    /// The rule.
    pub kind: K,
}

impl<K> Place<K> {
    /// No location yet: the rule only.
    pub fn new(kind: K) -> Place<K> {
        Place {
            file: None,
            line: None,
            column: None,
            body: None,
            name: None,
            key: None,
            kind,
        }
    }

    /// `file:line:col: `, `file: ` or `line l: `, then `body k (name): ` and `key: `, each where
    /// known (the prefix of the message).
    pub fn location(&self) -> String {
        let mut s = String::new();
        if let Some(f) = &self.file {
            s.push_str(f);
            if let Some(l) = self.line {
                s.push_str(&format!(":{l}"));
                if let Some(c) = self.column {
                    s.push_str(&format!(":{c}"));
                }
            }
            s.push_str(": ");
        } else if let Some(l) = self.line {
            s.push_str(&format!("line {l}: "));
        }
        match (self.body, &self.name) {
            (Some(b), Some(n)) => s.push_str(&format!("body {b} ({n}): ")),
            (Some(b), None) => s.push_str(&format!("body {b}: ")),
            _ => {}
        }
        if let Some(k) = &self.key {
            s.push_str(&format!("{k}: "));
        }
        s
    }
}

/// An error in a user's file: where ([`Place`]) and why (`kind`). Read the details through
/// `Deref`: `err.line`, `err.key`, `err.kind`. Its message is the location then the rule; its
/// [`source`](std::error::Error::source) is the rule's source (the rule's own message is part
/// of this one).
#[derive(Debug, Clone, PartialEq)]
pub struct Located<K>(pub Box<Place<K>>);

impl<K> Located<K> {
    /// The error of rule `kind`, located nowhere yet.
    pub fn new(kind: K) -> Located<K> {
        Located(Box::new(Place::new(kind)))
    }

    /// This error, in file `file` (the name as given).
    pub fn in_file(mut self, file: Option<&str>) -> Located<K> {
        self.0.file = file.map(str::to_string);
        self
    }

    /// This error, at 1-based line `line`.
    pub fn at_line(mut self, line: Option<usize>) -> Located<K> {
        self.0.line = line;
        self
    }

    /// This error, about key path `key`.
    pub fn at_key(mut self, key: Option<&str>) -> Located<K> {
        self.0.key = key.map(str::to_string);
        self
    }

    /// The details, unboxed.
    pub fn into_place(self) -> Place<K> {
        *self.0
    }
}

impl<K> std::ops::Deref for Located<K> {
    type Target = Place<K>;
    fn deref(&self) -> &Place<K> {
        &self.0
    }
}

impl<K> std::ops::DerefMut for Located<K> {
    fn deref_mut(&mut self) -> &mut Place<K> {
        &mut self.0
    }
}

impl<K> From<Place<K>> for Located<K> {
    fn from(p: Place<K>) -> Located<K> {
        Located(Box::new(p))
    }
}

impl<K> From<K> for Located<K> {
    fn from(kind: K) -> Located<K> {
        Located::new(kind)
    }
}

impl<K: fmt::Display> fmt::Display for Located<K> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}{}", self.0.location(), self.0.kind)
    }
}

impl<K: std::error::Error + 'static> std::error::Error for Located<K> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.kind.source()
    }
}

/// The 1-based line of a byte offset in a text (one lookup; for many, a [`SourceMap`]).
pub fn line_of(text: &str, offset: usize) -> usize {
    text[..offset.min(text.len())]
        .bytes()
        .filter(|&b| b == b'\n')
        .count()
        + 1
}

/// The 1-based column (in bytes) of a byte offset in a text.
pub fn column_of(text: &str, offset: usize) -> usize {
    let o = offset.min(text.len());
    o - text[..o].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1
}

/// The lines of a text and the byte offsets of its keys: built once (one pass over the text,
/// one parse for the keys), then each lookup is a binary search or a hash lookup, so that
/// locating every key of a large file stays linear-logarithmic.
///
/// A key path is written as in the messages: table keys joined by `.`, array elements as
/// `[i]` (0-based): `body[1].mass`, `units.length`, `angles.left_elbow`. A key that a JSON
/// object repeats has one offset per occurrence, in file order ([`SourceMap::nth_offset`]).
/// In TOML the offset of a key is that of its value (a table's: where TOML puts its span); in
/// JSON that of the key's opening quote (of an array element: its first character).
#[derive(Debug, Clone, Default)]
pub struct SourceMap {
    /// Byte offsets of the newlines, ascending.
    newlines: Vec<usize>,
    /// The text's length, bytes.
    len: usize,
    /// Key path -> the offsets of its occurrences, in file order.
    keys: HashMap<String, Vec<usize>>,
}

impl SourceMap {
    /// The lines of `text` only: no keys (for a text that is not TOML or JSON, or when only
    /// offsets are looked up).
    pub fn lines(text: &str) -> SourceMap {
        SourceMap {
            newlines: text
                .bytes()
                .enumerate()
                .filter(|(_, b)| *b == b'\n')
                .map(|(i, _)| i)
                .collect(),
            len: text.len(),
            keys: HashMap::new(),
        }
    }

    /// The lines and keys of a TOML or JSON text. A text that does not parse has the keys found
    /// before the syntax error (JSON) or none (TOML).
    pub fn new(text: &str, syntax: Syntax) -> SourceMap {
        let mut map = SourceMap::lines(text);
        match syntax {
            Syntax::Toml => {
                if let Ok(node) = toml::from_str::<Node>(text) {
                    node.collect(&mut String::new(), &mut map.keys);
                }
            }
            Syntax::Json => json_keys(text, &mut map.keys),
        }
        map
    }

    /// The 1-based line of a byte offset.
    pub fn line(&self, offset: usize) -> usize {
        let o = offset.min(self.len);
        self.newlines.partition_point(|&n| n < o) + 1
    }

    /// The 1-based column (in bytes) of a byte offset.
    pub fn column(&self, offset: usize) -> usize {
        let o = offset.min(self.len);
        let line = self.newlines.partition_point(|&n| n < o);
        let start = if line == 0 {
            0
        } else {
            self.newlines[line - 1] + 1
        };
        o - start + 1
    }

    /// The byte offset of the first occurrence of a key path.
    pub fn offset(&self, path: &str) -> Option<usize> {
        self.nth_offset(path, 0)
    }

    /// The byte offset of the `nth` (0-based) occurrence of a key path (JSON may repeat a key).
    pub fn nth_offset(&self, path: &str, nth: usize) -> Option<usize> {
        self.keys.get(path).and_then(|v| v.get(nth)).copied()
    }

    /// The 1-based line of the first occurrence of a key path.
    pub fn key_line(&self, path: &str) -> Option<usize> {
        self.offset(path).map(|o| self.line(o))
    }

    /// The 1-based line of the `nth` (0-based) occurrence of a key path.
    pub fn nth_key_line(&self, path: &str, nth: usize) -> Option<usize> {
        self.nth_offset(path, nth).map(|o| self.line(o))
    }

    /// The 1-based (line, column) of the first occurrence of a key path.
    pub fn key_position(&self, path: &str) -> Option<(usize, usize)> {
        self.offset(path).map(|o| (self.line(o), self.column(o)))
    }
}

/// A TOML value with the spans of its entries (tables and arrays), for [`SourceMap::new`].
enum Node {
    Table(Vec<(String, toml::Spanned<Node>)>),
    Array(Vec<toml::Spanned<Node>>),
    Leaf,
}

impl Node {
    /// Every key path below `prefix`, with the start of its span.
    fn collect(&self, prefix: &mut String, keys: &mut HashMap<String, Vec<usize>>) {
        let len = prefix.len();
        let mut visit = |prefix: &mut String, v: &toml::Spanned<Node>| {
            keys.entry(prefix.clone()).or_default().push(v.span().start);
            v.get_ref().collect(prefix, keys);
            prefix.truncate(len);
        };
        match self {
            Node::Table(entries) => {
                for (k, v) in entries {
                    if len > 0 {
                        prefix.push('.');
                    }
                    prefix.push_str(k);
                    visit(prefix, v);
                }
            }
            Node::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    prefix.push_str(&format!("[{i}]"));
                    visit(prefix, v);
                }
            }
            Node::Leaf => {}
        }
    }
}

impl<'de> serde::Deserialize<'de> for Node {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Node, D::Error> {
        d.deserialize_any(NodeVisitor)
    }
}

struct NodeVisitor;

macro_rules! leaf {
    ($($name:ident: $t:ty),*) => {
        $(fn $name<E: serde::de::Error>(self, _: $t) -> Result<Node, E> {
            Ok(Node::Leaf)
        })*
    };
}

impl<'de> serde::de::Visitor<'de> for NodeVisitor {
    type Value = Node;
    fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a TOML value")
    }
    leaf!(visit_bool: bool, visit_i64: i64, visit_u64: u64, visit_f64: f64, visit_str: &str);
    fn visit_map<A: serde::de::MapAccess<'de>>(self, mut m: A) -> Result<Node, A::Error> {
        let mut v = Vec::new();
        while let Some((k, x)) = m.next_entry::<String, toml::Spanned<Node>>()? {
            v.push((k, x));
        }
        Ok(Node::Table(v))
    }
    fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut s: A) -> Result<Node, A::Error> {
        let mut v = Vec::new();
        while let Some(x) = s.next_element::<toml::Spanned<Node>>()? {
            v.push(x);
        }
        Ok(Node::Array(v))
    }
}

/// The key paths of a JSON text, by one scan (serde_json keeps no spans): each object key at
/// its opening quote, each array element at its first character. Stops at the first
/// character that is not JSON where a value or key is expected.
fn json_keys(text: &str, keys: &mut HashMap<String, Vec<usize>>) {
    /// One open container: an object (the path length before its current key) or an array
    /// (that, and the index of the next element).
    enum Open {
        Object(usize),
        Array(usize, usize),
    }
    let b = text.as_bytes();
    let mut path = String::new();
    let mut stack: Vec<Open> = Vec::new();
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            b'{' => {
                stack.push(Open::Object(path.len()));
                i += 1;
            }
            b'[' => {
                stack.push(Open::Array(path.len(), 0));
                i += 1;
                element(text, &mut i, &mut path, &mut stack, keys);
            }
            b'}' | b']' => {
                if let Some(Open::Object(l) | Open::Array(l, _)) = stack.pop() {
                    path.truncate(l);
                }
                i += 1;
            }
            b',' => {
                i += 1;
                element(text, &mut i, &mut path, &mut stack, keys);
            }
            b'"' => {
                let start = i;
                let end = string_end(b, i);
                let after = text[end..].trim_start();
                if let (true, Some(Open::Object(l))) = (after.starts_with(':'), stack.last()) {
                    path.truncate(*l);
                    if *l > 0 {
                        path.push('.');
                    }
                    path.push_str(&text[start + 1..end - 1]);
                    keys.entry(path.clone()).or_default().push(start);
                }
                i = end;
            }
            _ => i += 1,
        }
    }

    /// After `[` or `,`: in an array, the next element's path and offset.
    fn element(
        text: &str,
        i: &mut usize,
        path: &mut String,
        stack: &mut [Open],
        keys: &mut HashMap<String, Vec<usize>>,
    ) {
        let Some(Open::Array(l, n)) = stack.last_mut() else {
            return;
        };
        let rest = &text[*i..];
        let skip = rest.len() - rest.trim_start().len();
        if rest.trim_start().starts_with(']') {
            return;
        }
        path.truncate(*l);
        path.push_str(&format!("[{n}]"));
        keys.entry(path.clone()).or_default().push(*i + skip);
        *n += 1;
    }
}

/// The offset just after the string that starts with the quote at `start`.
fn string_end(b: &[u8], start: usize) -> usize {
    let mut i = start + 1;
    while i < b.len() {
        match b[i] {
            b'\\' => i += 2,
            b'"' => return i + 1,
            _ => i += 1,
        }
    }
    b.len()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_columns_of_offsets() {
        let text = "ab\ncd\n\nef";
        let m = SourceMap::lines(text);
        for o in 0..=text.len() + 2 {
            assert_eq!(m.line(o), line_of(text, o), "{o}");
            assert_eq!(m.column(o), column_of(text, o), "{o}");
        }
        assert_eq!((m.line(4), m.column(4)), (2, 2));
    }

    #[test]
    fn toml_key_paths() {
        let text = "name = \"x\"\n[units]\nlength = \"cm\"\n\n[[body]]\nnumber = 1\n\
                    [[body]]\nnumber = 2\nmass = 3\norigin = [1, 2, 3]\n";
        let m = SourceMap::new(text, Syntax::Toml);
        assert_eq!(m.key_line("name"), Some(1));
        assert_eq!(m.key_line("units.length"), Some(3));
        assert_eq!(m.key_line("body[1].mass"), Some(9));
        assert_eq!(m.key_line("body[0].number"), Some(6));
        assert_eq!(m.key_position("body[1].origin[2]"), Some((10, 17)));
        assert_eq!(m.key_line("nothing"), None);
    }

    #[test]
    fn json_key_paths_keep_repeats() {
        let text = "{\"name\": \"x\",\n \"angles\": {\"a\": [1, 2],\n \"a\": [3]},\n\
                    \"body\": [{\"number\": 1}, {\"number\": 2,\n \"mass\": \"q\\\"x\"}]}";
        let m = SourceMap::new(text, Syntax::Json);
        assert_eq!(m.key_line("name"), Some(1));
        assert_eq!(m.nth_key_line("angles.a", 0), Some(2));
        assert_eq!(m.nth_key_line("angles.a", 1), Some(3));
        assert_eq!(m.key_line("angles.a[1]"), Some(2));
        assert_eq!(m.key_line("body[1].number"), Some(4));
        assert_eq!(m.key_line("body[1].mass"), Some(5));
        assert_eq!(m.key_line("body[0]"), Some(4));
    }

    #[test]
    fn located_message_and_deref() {
        #[derive(Debug, PartialEq, thiserror::Error)]
        #[error("bad")]
        struct Bad;
        let e = Located::new(Bad).in_file(Some("f.toml")).at_line(Some(3));
        assert_eq!(e.to_string(), "f.toml:3: bad");
        let mut e = e.at_key(Some("mass"));
        e.column = Some(2);
        e.body = Some(4);
        assert_eq!(e.to_string(), "f.toml:3:2: body 4: mass: bad");
        let e = Located::from(Bad).at_line(Some(7));
        assert_eq!(e.to_string(), "line 7: bad");
        assert_eq!(e.kind, Bad);
        assert_eq!(
            std::mem::size_of::<Located<Bad>>(),
            std::mem::size_of::<usize>()
        );
    }
}
