//! Where a key sits in a TOML document: byte spans to `line:column`, key paths to spans, and
//! spans back to key paths, so that every error can name the key and its line.

use std::ops::Range;
use toml::Spanned;
use toml::de::{DeArray, DeTable, DeValue};

/// A parsed TOML document with the spans of its keys and values.
pub struct Located<'a> {
    text: &'a str,
    root: Option<Spanned<DeTable<'a>>>,
}

/// A key path such as `sweep."model.stiffness.sigma_k".linspace`: segments with dots or other
/// unusual characters are quoted, as TOML would need them.
pub fn display_path<S: AsRef<str>>(segments: &[S]) -> String {
    segments
        .iter()
        .map(|s| {
            let s = s.as_ref();
            let bare = !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
            if bare { s.to_string() } else { format!("{s:?}") }
        })
        .collect::<Vec<_>>()
        .join(".")
}

impl<'a> Located<'a> {
    /// Parses `text` for its spans; a document that does not parse has none (the error comes
    /// from the deserializer instead).
    pub fn new(text: &'a str) -> Self {
        Located { text, root: DeTable::parse(text).ok() }
    }

    /// 1-based line and column (in characters) of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        line_col(self.text, offset)
    }

    /// The span of the key at `path` (of the value, for array elements), or of the nearest
    /// ancestor that is in the document.
    pub fn span_of<S: AsRef<str>>(&self, path: &[S]) -> Option<Range<usize>> {
        let root = self.root.as_ref()?;
        let mut best = None;
        let mut table = Some(root.get_ref());
        let mut array: Option<&DeArray<'_>> = None;
        for seg in path {
            let seg = seg.as_ref();
            let found = match (table, array) {
                (Some(t), _) => {
                    t.iter().find(|(k, _)| k.get_ref().as_ref() == seg).map(|(k, v)| (k.span(), v))
                }
                (None, Some(a)) => seg.parse::<usize>().ok().and_then(|i| a.get(i)).map(|v| (v.span(), v)),
                (None, None) => None,
            };
            let Some((span, v)) = found else { break };
            best = Some(span);
            (table, array) = match v.get_ref() {
                DeValue::Table(t) => (Some(t), None),
                DeValue::Array(a) => (None, Some(a)),
                _ => (None, None),
            };
        }
        best
    }

    /// The line and column of the key at `path` (or its nearest ancestor in the document).
    pub fn position_of<S: AsRef<str>>(&self, path: &[S]) -> Option<(usize, usize)> {
        self.span_of(path).map(|s| self.line_col(s.start))
    }

    /// The path of the innermost key whose key or value contains the byte `offset`.
    pub fn path_at(&self, offset: usize) -> Vec<String> {
        let mut path = Vec::new();
        if let Some(root) = &self.root {
            descend_table(root.get_ref(), offset, &mut path);
        }
        path
    }
}

fn contains(span: &Range<usize>, offset: usize) -> bool {
    span.start <= offset && offset < span.end.max(span.start + 1)
}

fn descend_table(table: &DeTable<'_>, offset: usize, path: &mut Vec<String>) {
    for (k, v) in table.iter() {
        if contains(&k.span(), offset) {
            path.push(k.get_ref().to_string());
            return;
        }
        if contains(&v.span(), offset) || value_contains(v.get_ref(), offset) {
            path.push(k.get_ref().to_string());
            descend_value(v.get_ref(), offset, path);
            return;
        }
    }
}

/// Tables declared with `[header]` sections have spans that do not cover their keys, so look
/// inside them too.
fn value_contains(v: &DeValue<'_>, offset: usize) -> bool {
    match v {
        DeValue::Table(t) => t.iter().any(|(k, v)| {
            contains(&k.span(), offset) || contains(&v.span(), offset) || value_contains(v.get_ref(), offset)
        }),
        _ => false,
    }
}

fn descend_value(v: &DeValue<'_>, offset: usize, path: &mut Vec<String>) {
    match v {
        DeValue::Table(t) => descend_table(t, offset, path),
        DeValue::Array(a) => {
            if let Some(i) = a.iter().position(|e| contains(&e.span(), offset)) {
                path.push(i.to_string());
                descend_value(a[i].get_ref(), offset, path);
            }
        }
        _ => {}
    }
}

/// 1-based line and column (in characters) of a byte offset in `text`.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let col = String::from_utf8_lossy(&before[line_start..]).chars().count() + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "name = \"a\"\n[run]\ntransient = 5\n[sweep]\n\"model.stiffness.sigma_k\" = { linspace = [0.0, 0.4, 3] }\n";

    #[test]
    fn keys_are_found_on_their_lines() {
        let doc = Located::new(DOC);
        assert_eq!(doc.position_of(&["run", "transient"]), Some((3, 1)));
        assert_eq!(doc.position_of(&["sweep", "model.stiffness.sigma_k"]), Some((5, 1)));
        assert_eq!(doc.position_of(&["sweep", "model.stiffness.sigma_k", "linspace", "2"]), Some((5, 53)));
        // A missing key falls back to its parent.
        assert_eq!(doc.position_of(&["run", "record"]), Some((2, 2)));
    }

    #[test]
    fn offsets_map_back_to_key_paths() {
        let doc = Located::new(DOC);
        let offset = DOC.find("15").unwrap_or(DOC.find("5\n").unwrap());
        assert_eq!(doc.path_at(offset), ["run", "transient"]);
        let offset = DOC.find("0.4").unwrap();
        assert_eq!(doc.path_at(offset), ["sweep", "model.stiffness.sigma_k", "linspace", "1"]);
    }

    #[test]
    fn paths_are_quoted_where_toml_needs_it() {
        assert_eq!(
            display_path(&["sweep", "model.stiffness.sigma_k", "list"]),
            "sweep.\"model.stiffness.sigma_k\".list"
        );
    }

    #[test]
    fn columns_count_characters() {
        assert_eq!(line_col("a\nσ = x", 5), (2, 3)); // the `=` after a two-byte σ
    }
}
