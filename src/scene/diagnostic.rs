//! Error messages a person can act on: the file, line and column of the offending value, the
//! line itself with the value underlined, what was found and what was expected.
//!
//! Two sources of errors meet here. Syntax and schema errors come from the `toml` crate with a
//! byte span. Errors of meaning (an unknown parent, key times that do not increase) are found
//! after deserializing, on the file types, which carry no positions; they name a [`FieldPath`]
//! instead (`objects[2].rotate.keys[1].t`), which [`locate`] resolves to a span in the document
//! parsed once more with spans (`toml::de::DeTable`). Where the path runs past what the text
//! holds (a default that was not written), the nearest written ancestor is underlined.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of a path into the document: a table key or an array index.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Segment {
    Key(String),
    Index(usize),
}

/// A path from the document's root to one value, e.g. `objects[2].rotate.keys[1].t`.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct FieldPath(pub Vec<Segment>);

impl FieldPath {
    pub fn root() -> Self {
        Self(Vec::new())
    }

    /// This path followed by the key `key`.
    pub fn key(&self, key: &str) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Key(key.to_owned()));
        p
    }

    /// This path followed by the index `i`.
    pub fn index(&self, i: usize) -> Self {
        let mut p = self.clone();
        p.0.push(Segment::Index(i));
        p
    }
}

impl fmt::Display for FieldPath {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, s) in self.0.iter().enumerate() {
            match s {
                Segment::Key(k) if i == 0 => write!(f, "{k}")?,
                Segment::Key(k) => write!(f, ".{k}")?,
                Segment::Index(n) => write!(f, "[{n}]")?,
            }
        }
        Ok(())
    }
}

/// The span of the value at `path` in `text`, or of its nearest written ancestor; `None` when
/// the text does not parse or nothing of the path is written.
pub fn locate(text: &str, path: &FieldPath) -> Option<Range<usize>> {
    let root = DeTable::parse(text).ok()?;
    let mut best: Option<Range<usize>> = None;
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    let mut value: Option<&Spanned<DeValue<'_>>> = None;
    for seg in &path.0 {
        let next = match (seg, table, value) {
            (Segment::Key(k), Some(t), _) => t.get(k.as_str()),
            (Segment::Key(k), None, Some(v)) => match v.get_ref() {
                DeValue::Table(t) => t.get(k.as_str()),
                _ => None,
            },
            (Segment::Index(i), _, Some(v)) => match v.get_ref() {
                DeValue::Array(a) => a.get(*i),
                _ => None,
            },
            _ => None,
        };
        let Some(next) = next else { break };
        best = Some(next.span());
        table = None;
        value = Some(next);
    }
    best.filter(|r| r.start < r.end || !text.is_empty())
}

/// An error at a place in a scene file, ready to print.
#[derive(Debug, Clone, PartialEq)]
pub struct Diagnostic {
    pub file: PathBuf,
    /// 1-based line and column (in characters) of the span's start, when the place is known.
    pub line: Option<usize>,
    pub column: Option<usize>,
    /// What is wrong, in one or more sentences.
    pub message: String,
    /// The source line and a run of carets under the span.
    snippet: Option<(usize, String, usize, usize)>,
}

impl Diagnostic {
    /// A diagnostic for the byte range `span` of `text` (the file's contents), or for the whole
    /// file when the span is unknown.
    pub fn new(file: &Path, text: &str, span: Option<Range<usize>>, message: String) -> Self {
        let mut d = Diagnostic {
            file: file.to_path_buf(),
            line: None,
            column: None,
            message,
            snippet: None,
        };
        if let Some(span) = span {
            let start = floor_char_boundary(text, span.start.min(text.len()));
            let end = floor_char_boundary(text, span.end.clamp(start, text.len()));
            let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
            let line_end = text[start..].find('\n').map_or(text.len(), |i| start + i);
            let line_no = text[..start].matches('\n').count() + 1;
            let col = text[line_start..start].chars().count() + 1;
            let line_text = text[line_start..line_end].trim_end_matches('\r').to_owned();
            let width = text[start..end.min(line_end).max(start)]
                .chars()
                .count()
                .max(1);
            d.line = Some(line_no);
            d.column = Some(col);
            d.snippet = Some((line_no, line_text, col, width));
        }
        d
    }
}

fn floor_char_boundary(s: &str, mut i: usize) -> usize {
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

impl fmt::Display for Diagnostic {
    /// ```text
    /// scenes/bad.toml:12:11: unknown field `rotat`; did you mean `rotate`?
    ///    |
    /// 12 | name = 1; rotat = { ... }
    ///    |           ^^^^^
    /// ```
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.line, self.column) {
            (Some(l), Some(c)) => write!(f, "{}:{l}:{c}: {}", self.file.display(), self.message)?,
            _ => write!(f, "{}: {}", self.file.display(), self.message)?,
        }
        if let Some((line_no, text, col, width)) = &self.snippet {
            let gutter = line_no.to_string().len();
            let pad = " ".repeat(gutter);
            // Keep the caret under the right character even when the line has tabs.
            let lead: String = text
                .chars()
                .take(col - 1)
                .map(|c| if c == '\t' { '\t' } else { ' ' })
                .collect();
            write!(
                f,
                "\n{pad} |\n{line_no} | {text}\n{pad} | {lead}{}",
                "^".repeat(*width)
            )?;
        }
        Ok(())
    }
}

/// The candidate closest to `word` by edit distance, if it is close enough to be a likely typo
/// (at most a third of the word's length, and at least one character).
pub fn did_you_mean<'a>(
    word: &str,
    candidates: impl IntoIterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = (word.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .map(|c| (strsim::osa_distance(word, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Adds a "did you mean" to serde's messages about unknown fields and variants (`unknown
/// field `rotat`, expected one of `name`, `rotate`, ...`), and rewords its bare lists.
pub fn improve_serde_message(message: &str) -> String {
    let message = message.trim_end();
    for (prefix, what) in [("unknown field `", "key"), ("unknown variant `", "kind")] {
        let Some(rest) = message.strip_prefix(prefix) else {
            continue;
        };
        let Some(end) = rest.find('`') else { continue };
        let word = &rest[..end];
        let tail = &rest[end + 1..];
        let expected: Vec<&str> = tail
            .split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 1)
            .map(|(_, s)| s)
            .collect();
        let mut out = format!("unknown {what} `{word}`");
        if let Some(m) = did_you_mean(word, expected.iter().copied()) {
            out.push_str(&format!("; did you mean `{m}`?"));
        }
        if !expected.is_empty() {
            let list: Vec<String> = expected.iter().map(|s| format!("`{s}`")).collect();
            out.push_str(&format!(" (expected one of {})", list.join(", ")));
        } else if tail.contains("there are no fields") {
            out.push_str(" (this table takes no keys)");
        }
        return out;
    }
    // toml's own wording for the fields of an enum's struct variant (a shape's table):
    // "unexpected keys in table: radus, zz, available keys: radius".
    if let Some(rest) = message.strip_prefix("unexpected keys in table: ")
        && let Some((unknown, available)) = rest.split_once(", available keys: ")
    {
        let expected: Vec<&str> = available.split(", ").map(str::trim).collect();
        let unknown: Vec<&str> = unknown.split(", ").map(str::trim).collect();
        let quoted = |v: &[&str]| -> Vec<String> { v.iter().map(|s| format!("`{s}`")).collect() };
        let mut out = match unknown.as_slice() {
            [one] => format!("unknown key `{one}`"),
            many => format!("unknown keys {}", quoted(many).join(", ")),
        };
        for word in &unknown {
            if let Some(m) = did_you_mean(word, expected.iter().copied()) {
                if unknown.len() == 1 {
                    out.push_str(&format!("; did you mean `{m}`?"));
                } else {
                    out.push_str(&format!("; `{word}`: did you mean `{m}`?"));
                }
            }
        }
        out.push_str(&format!(
            " (expected one of {})",
            quoted(&expected).join(", ")
        ));
        return out;
    }
    message.to_owned()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn toml_s_unexpected_keys_get_a_did_you_mean_and_the_list() {
        assert_eq!(
            improve_serde_message("unexpected keys in table: radus, available keys: radius"),
            "unknown key `radus`; did you mean `radius`? (expected one of `radius`)"
        );
        assert_eq!(
            improve_serde_message(
                "unexpected keys in table: hieght, zz, available keys: radius, height"
            ),
            "unknown keys `hieght`, `zz`; `hieght`: did you mean `height`? (expected one of `radius`, `height`)"
        );
    }

    #[test]
    fn locate_finds_nested_values_and_falls_back_to_ancestors() {
        let text = "[render]\nfps = 24\n\n[[objects]]\nname = \"a\"\n\n[[objects]]\nname = \"b\"\nrotate = { interpolate = \"slerp\", keys = [ { t = 0.0, quat_wxyz = [1, 0, 0, 0] }, { t = 0.0, quat_wxyz = [1, 0, 0, 0] } ] }\n";
        let p = FieldPath::root()
            .key("objects")
            .index(1)
            .key("rotate")
            .key("keys")
            .index(1)
            .key("t");
        let span = locate(text, &p).unwrap();
        assert_eq!(&text[span.clone()], "0.0");
        // The second key's t, not the first's.
        let first = FieldPath::root()
            .key("objects")
            .index(1)
            .key("rotate")
            .key("keys")
            .index(0)
            .key("t");
        assert!(locate(text, &first).unwrap().start < span.start);
        // A field that is not written falls back to its table: the first `[[objects]]` header.
        let missing = FieldPath::root().key("objects").index(0).key("scale");
        let s = locate(text, &missing).unwrap();
        assert_eq!(&text[s.clone()], "[[objects]]");
        assert_eq!(s.start, text.find("[[objects]]").unwrap());
        assert_eq!(locate("not toml = = ", &p), None);
    }

    #[test]
    fn diagnostic_shows_line_column_and_carets() {
        let text = "a = 1\nbad = [1, 2]\n";
        let start = text.find("[1").unwrap();
        let d = Diagnostic::new(
            Path::new("s.toml"),
            text,
            Some(start..start + 6),
            "wrong".into(),
        );
        assert_eq!((d.line, d.column), (Some(2), Some(7)));
        let shown = d.to_string();
        assert!(shown.starts_with("s.toml:2:7: wrong"), "{shown}");
        assert!(shown.contains("2 | bad = [1, 2]"), "{shown}");
        assert!(shown.ends_with("  |       ^^^^^^"), "{shown:?}");
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        let text = "name = \"é\" ; x = 1";
        let start = text.find('x').unwrap();
        let d = Diagnostic::new(
            Path::new("s.toml"),
            text,
            Some(start..start + 1),
            "m".into(),
        );
        assert_eq!(d.column, Some(text[..start].chars().count() + 1));
    }

    #[test]
    fn suggestions_for_typos_only() {
        let fields = [
            "name",
            "shape",
            "material",
            "parent",
            "translate",
            "rotate",
            "scale",
        ];
        assert_eq!(did_you_mean("rotat", fields), Some("rotate"));
        assert_eq!(did_you_mean("matrial", fields), Some("material"));
        assert_eq!(did_you_mean("colour", fields), None);
        let m = improve_serde_message(
            "unknown field `rotat`, expected one of `name`, `shape`, `rotate`",
        );
        assert_eq!(
            m,
            "unknown key `rotat`; did you mean `rotate`? (expected one of `name`, `shape`, `rotate`)"
        );
        let v = improve_serde_message("unknown variant `sphre`, expected one of `sphere`, `box`");
        assert!(
            v.starts_with("unknown kind `sphre`; did you mean `sphere`?"),
            "{v}"
        );
        assert_eq!(improve_serde_message("invalid type"), "invalid type");
    }
}
