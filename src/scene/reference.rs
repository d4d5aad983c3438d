//! `docs/scene-format.md`, the users' reference of the scene file and the golden manifest, read
//! as data: its key tables, context by context, so that the JSON Schema ([`super::schema`])
//! takes every key's description from the one text users read, and the drift tests compare the
//! reference's keys with the loader's and the schema's.
//!
//! The convention (written at the top of the doc, in an HTML comment): a heading whose text
//! holds a backtick span names a *context* by its first span (`` ### `[render]` `` is
//! `[render]`); under it, every table row whose first cell is in backticks documents one key or
//! one name of a list. Key tables have six columns (key, type, unit, default, limits and notes,
//! example); name lists have two or three (name, meaning, and an example). Code blocks are
//! skipped.

use std::collections::BTreeMap;

use thiserror::Error;

/// The text of `docs/scene-format.md`, as compiled in.
pub const SCENE_FORMAT: &str = include_str!("../../docs/scene-format.md");

/// One documented key (or name): its first cell without the backticks, then its other cells,
/// trimmed, as written (markdown).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Row {
    pub key: String,
    pub cells: Vec<String>,
}

impl Row {
    /// The description of a key row (six columns): its notes, then its type, unit, default and
    /// example, as one markdown paragraph; of a name row, its other cells joined by " (" ")".
    pub fn description(&self) -> String {
        match self.cells.as_slice() {
            [ty, unit, default, notes, example] => {
                let mut out = String::new();
                if !notes.is_empty() {
                    out.push_str(&capitalise(notes));
                    out.push_str(". ");
                }
                out.push_str(&format!("Type: {ty}."));
                if !unit.is_empty() {
                    out.push_str(&format!(" Unit: {unit}."));
                }
                if !default.is_empty() {
                    out.push_str(&format!(" Default: {default}."));
                }
                if !example.is_empty() {
                    out.push_str(&format!(" Example: {example}"));
                }
                out
            }
            [meaning] => capitalise(meaning),
            [meaning, rest @ ..] => format!("{} ({})", capitalise(meaning), rest.join("; ")),
            [] => String::new(),
        }
    }

    /// The default cell of a key row (`None` for a name row).
    pub fn default_cell(&self) -> Option<&str> {
        (self.cells.len() == 5).then(|| self.cells[2].as_str())
    }
}

/// The first letter in upper case.
fn capitalise(s: &str) -> String {
    let mut chars = s.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// The doc does not follow its own convention.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum ReferenceError {
    #[error("docs/scene-format.md:{line}: two headings name `{context}`")]
    DuplicateContext { line: usize, context: String },
    #[error("docs/scene-format.md:{line}: `{context}` documents `{key}` twice")]
    DuplicateKey {
        line: usize,
        context: String,
        key: String,
    },
    #[error("docs/scene-format.md:{line}: an unterminated backtick span in a table row")]
    BadRow { line: usize },
}

/// The contexts of the reference, each with its rows in the doc's order.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Reference {
    contexts: BTreeMap<String, Vec<Row>>,
}

impl Reference {
    /// Reads a reference written to the convention of the module.
    ///
    /// # Errors
    ///
    /// [`ReferenceError`]: a context named twice, a key documented twice in one context, or a
    /// row whose first cell does not close its backticks.
    pub fn parse(text: &str) -> Result<Reference, ReferenceError> {
        let mut contexts: BTreeMap<String, Vec<Row>> = BTreeMap::new();
        let mut context: Option<String> = None;
        let mut in_fence = false;
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            if line.trim_start().starts_with("```") {
                in_fence = !in_fence;
                continue;
            }
            if in_fence {
                continue;
            }
            if line.starts_with('#') {
                context = line.split('`').nth(1).map(str::to_owned);
                if let Some(c) = &context {
                    if contexts.contains_key(c) {
                        return Err(ReferenceError::DuplicateContext {
                            line: line_no,
                            context: c.clone(),
                        });
                    }
                    contexts.insert(c.clone(), Vec::new());
                }
                continue;
            }
            let (Some(c), Some(rest)) = (&context, line.strip_prefix("| `")) else {
                continue;
            };
            let Some((key, rest)) = rest.split_once('`') else {
                return Err(ReferenceError::BadRow { line: line_no });
            };
            let rest = rest.trim_start();
            let rest = rest.strip_prefix('|').unwrap_or(rest);
            let rest = rest.trim_end();
            let rest = rest.strip_suffix('|').unwrap_or(rest);
            let cells = split_cells(rest);
            let rows = contexts.get_mut(c).expect("inserted at its heading");
            if rows.iter().any(|r| r.key == key) {
                return Err(ReferenceError::DuplicateKey {
                    line: line_no,
                    context: c.clone(),
                    key: key.to_owned(),
                });
            }
            rows.push(Row {
                key: key.to_owned(),
                cells,
            });
        }
        Ok(Reference { contexts })
    }

    /// The shipped reference, `docs/scene-format.md`.
    ///
    /// # Errors
    ///
    /// As [`Reference::parse`] (the shipped doc's own tests prove it parses).
    pub fn scene_format() -> Result<Reference, ReferenceError> {
        Reference::parse(SCENE_FORMAT)
    }

    /// The rows of a context (empty when the doc has no such heading).
    pub fn rows(&self, context: &str) -> &[Row] {
        self.contexts.get(context).map_or(&[], Vec::as_slice)
    }

    /// The row of `key` in `context`.
    pub fn row(&self, context: &str, key: &str) -> Option<&Row> {
        self.rows(context).iter().find(|r| r.key == key)
    }

    /// Every context, with its rows.
    pub fn contexts(&self) -> impl Iterator<Item = (&str, &[Row])> {
        self.contexts
            .iter()
            .map(|(c, rows)| (c.as_str(), rows.as_slice()))
    }
}

/// The cells of a table row between its outer pipes: split at pipes outside backtick spans
/// (a `|` inside code, as in `` `a | b` ``, belongs to its cell), each trimmed.
fn split_cells(row: &str) -> Vec<String> {
    let mut cells = Vec::new();
    let mut cell = String::new();
    let mut in_code = false;
    for ch in row.chars() {
        match ch {
            '`' => {
                in_code = !in_code;
                cell.push(ch);
            }
            '|' if !in_code => cells.push(std::mem::take(&mut cell).trim().to_owned()),
            _ => cell.push(ch),
        }
    }
    cells.push(cell.trim().to_owned());
    cells
}

#[cfg(test)]
mod tests {
    use super::*;

    const DOC: &str = "\
# The file

| `not_read` | a row before any context |

## `[render]`

| Key | Type | Unit | Default | Limits and notes | Example |
| --- | --- | --- | --- | --- | --- |
| `fps` | number | frames per second | `24` | above 0 | `fps = 30` |
| `seed` | integer | | `0` | | |

```toml
| `in_code` | not a row |
```

### `easing` names

| Name | Meaning |
| --- | --- |
| `in-out` | `a | b` smoothstep |
";

    #[test]
    fn rows_are_read_per_context_with_their_cells() {
        let r = Reference::parse(DOC).unwrap();
        let contexts: Vec<&str> = r.contexts().map(|(c, _)| c).collect();
        assert_eq!(contexts, ["[render]", "easing"]);
        let fps = r.row("[render]", "fps").unwrap();
        assert_eq!(
            fps.cells,
            [
                "number",
                "frames per second",
                "`24`",
                "above 0",
                "`fps = 30`"
            ]
        );
        assert_eq!(fps.default_cell(), Some("`24`"));
        assert_eq!(
            fps.description(),
            "Above 0. Type: number. Unit: frames per second. Default: `24`. Example: `fps = 30`"
        );
        assert_eq!(
            r.row("[render]", "seed").unwrap().description(),
            "Type: integer. Default: `0`."
        );
        let in_out = r.row("easing", "in-out").unwrap();
        assert_eq!(in_out.cells, ["`a | b` smoothstep"]);
        assert_eq!(in_out.default_cell(), None);
        assert!(r.row("[render]", "in_code").is_none());
        assert!(r.rows("nowhere").is_empty());
    }

    #[test]
    fn a_context_or_key_named_twice_is_an_error() {
        let twice = "## `a`\n\n## `a`\n";
        assert_eq!(
            Reference::parse(twice),
            Err(ReferenceError::DuplicateContext {
                line: 3,
                context: "a".into()
            })
        );
        let key_twice = "## `a`\n| `k` | x |\n| `k` | y |\n";
        assert!(matches!(
            Reference::parse(key_twice),
            Err(ReferenceError::DuplicateKey { line: 3, .. })
        ));
        assert_eq!(
            Reference::parse("## `a`\n| `k | x |\n"),
            Err(ReferenceError::BadRow { line: 2 })
        );
    }

    #[test]
    fn the_shipped_reference_parses() {
        let r = Reference::scene_format().unwrap();
        assert!(r.row("[render]", "samples").is_some());
        for (context, rows) in r.contexts() {
            for row in rows {
                assert!(
                    matches!(row.cells.len(), 1 | 2 | 5),
                    "`{context}` `{}` has {} cells after its key: {:?}",
                    row.key,
                    row.cells.len(),
                    row.cells
                );
            }
        }
    }
}
