//! Shared by the key-coverage tests (`crates/ocp/tests/doc_keys.rs`,
//! `crates/planners/tests/doc_keys.rs`): the keys serde accepts for a type, read from the
//! type itself, and the check that `docs/src/problem-files.md` has a row for each of them.
//!
//! The keys come from a [`Probe`] deserializer: a struct asks it for `deserialize_struct(name,
//! fields, ..)` and the probe answers with an error carrying `fields`; an enum asks for
//! `deserialize_enum(name, variants, ..)`; an internally tagged enum (`kind = "..."`) asks
//! for `deserialize_any` and the probe hands it a table whose unknown tag (or unknown key,
//! under a known tag) makes serde call `unknown_variant` (`unknown_field`) with the whole
//! list of variants (fields).

#![allow(dead_code)]

use std::fmt;

use serde::de::{self, Deserialize, Deserializer, Visitor, value::MapDeserializer};

/// The chapter the tests check, relative to the workspace root.
pub const CHAPTER: &str = "docs/src/problem-files.md";

/// What a probe learnt about a type.
#[derive(Debug, Clone, PartialEq)]
pub enum Caught {
    /// A struct's (or a struct variant's) field names.
    Fields(Vec<&'static str>),
    /// An enum's variant names (as written in files).
    Variants(Vec<&'static str>),
    /// Any other error.
    Other(String),
}

/// The probe's error: what it caught.
#[derive(Debug, Clone, PartialEq)]
pub struct Catch(pub Caught);

impl fmt::Display for Catch {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

impl std::error::Error for Catch {}

impl de::Error for Catch {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        Catch(Caught::Other(msg.to_string()))
    }

    fn unknown_field(_field: &str, expected: &'static [&'static str]) -> Self {
        Catch(Caught::Fields(expected.to_vec()))
    }

    fn unknown_variant(_variant: &str, expected: &'static [&'static str]) -> Self {
        Catch(Caught::Variants(expected.to_vec()))
    }
}

/// A key no spec has, for the probe's table.
const NO_SUCH: &str = "\u{1}no such key";

/// A deserializer that records what the type asks of it and never yields a value.
pub struct Probe {
    /// The table handed to `deserialize_any` (a tagged enum's tag and an unknown key).
    entries: Vec<(&'static str, &'static str)>,
}

impl<'de> Deserializer<'de> for Probe {
    type Error = Catch;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Catch> {
        visitor.visit_map(MapDeserializer::new(self.entries.into_iter()))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Catch> {
        Err(Catch(Caught::Fields(fields.to_vec())))
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        variants: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Catch> {
        Err(Catch(Caught::Variants(variants.to_vec())))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map identifier
        ignored_any
    }
}

fn probe<'de, T: Deserialize<'de>>(entries: Vec<(&'static str, &'static str)>) -> Caught {
    match T::deserialize(Probe { entries }) {
        Ok(_) => Caught::Other("the probe produced a value".into()),
        Err(Catch(c)) => c,
    }
}

/// The keys of the struct `T` (its serde field names, as written in files).
pub fn keys_of<'de, T: Deserialize<'de>>() -> Vec<&'static str> {
    match probe::<T>(vec![(NO_SUCH, "")]) {
        Caught::Fields(f) => f,
        other => panic!("{} is not a struct: {other:?}", std::any::type_name::<T>()),
    }
}

/// The values of the enum `T` of unit variants (e.g. `"x0"`, `"uniform"`).
pub fn values_of<'de, T: Deserialize<'de>>() -> Vec<&'static str> {
    match probe::<T>(vec![(NO_SUCH, "")]) {
        Caught::Variants(v) => v,
        other => panic!("{} is not an enum: {other:?}", std::any::type_name::<T>()),
    }
}

/// The values of the tag `tag` of the internally tagged enum `T` (e.g. `kind`).
pub fn tags_of<'de, T: Deserialize<'de>>(tag: &'static str) -> Vec<&'static str> {
    match probe::<T>(vec![(tag, NO_SUCH)]) {
        Caught::Variants(v) => v,
        other => panic!(
            "{} is not tagged by `{tag}`: {other:?}",
            std::any::type_name::<T>()
        ),
    }
}

/// The keys (besides the tag) of the variant `tag = value` of the internally tagged enum
/// `T`. The variant must deny unknown keys (every table of the problem file does).
pub fn tagged_keys_of<'de, T: Deserialize<'de>>(
    tag: &'static str,
    value: &'static str,
) -> Vec<&'static str> {
    match probe::<T>(vec![(tag, value), (NO_SUCH, "")]) {
        Caught::Fields(f) => f,
        other => panic!(
            "{} with {tag} = {value:?} does not deny an unknown key: {other:?}",
            std::any::type_name::<T>()
        ),
    }
}

/// One TOML table the chapter must document.
#[derive(Debug, Clone)]
pub struct TableKeys {
    /// The label of its heading: the heading's first code span (e.g. `[collision]`,
    /// `[system] kind = "oscillator"`), or the heading's text when it has none.
    pub heading: String,
    /// Every key the code accepts: each needs a row whose first cell is the key in
    /// backticks, and no other row may name a key of this table.
    pub keys: Vec<String>,
    /// Values of enumerated keys (e.g. the metrics): each must appear in backticks in the
    /// section, bare (`success_rate`) or quoted (`"x0"`).
    pub values: Vec<String>,
}

impl TableKeys {
    /// A table `heading` with `keys` and no enumerated values.
    pub fn new(heading: impl Into<String>, keys: &[&str]) -> Self {
        Self {
            heading: heading.into(),
            keys: keys.iter().map(|k| k.to_string()).collect(),
            values: Vec::new(),
        }
    }

    /// The same table, also naming `values`.
    pub fn with_values(mut self, values: &[&str]) -> Self {
        self.values.extend(values.iter().map(|v| v.to_string()));
        self
    }
}

/// One section of the chapter: a heading's label, its key rows and its text.
#[derive(Debug, Clone, Default)]
pub struct Section {
    /// The heading's label (see [`TableKeys::heading`]).
    pub label: String,
    /// First cells of the section's table rows that are one code span, with the row's
    /// number of cells.
    pub rows: Vec<(String, usize)>,
    /// The section's text, headings excluded.
    pub text: String,
}

/// The sections of a markdown chapter, one per heading (fenced code blocks are skipped when
/// looking for headings and rows, so a `# comment` in a TOML example is no heading).
pub fn sections(md: &str) -> Vec<Section> {
    let mut out: Vec<Section> = Vec::new();
    let mut fence: Option<&str> = None;
    for line in md.lines() {
        let trimmed = line.trim_start();
        if let Some(f) = fence {
            if trimmed.starts_with(f) {
                fence = None;
            }
            if let Some(s) = out.last_mut() {
                s.text.push_str(line);
                s.text.push('\n');
            }
            continue;
        }
        if trimmed.starts_with("```") || trimmed.starts_with("~~~") {
            fence = Some(&trimmed[..3]);
        } else if trimmed.starts_with('#') {
            let text = trimmed.trim_start_matches('#').trim();
            out.push(Section {
                label: first_code_span(text).unwrap_or(text).to_string(),
                ..Section::default()
            });
            continue;
        } else if trimmed.starts_with('|') {
            let cells = split_row(trimmed);
            if let Some(first) = cells.first()
                && let Some(key) = only_code_span(first)
                && let Some(s) = out.last_mut()
            {
                s.rows.push((key.to_string(), cells.len()));
            }
        }
        if let Some(s) = out.last_mut() {
            s.text.push_str(line);
            s.text.push('\n');
        }
    }
    out
}

/// The cells of a markdown table row (`\|` is a literal bar, not a separator).
fn split_row(line: &str) -> Vec<String> {
    let inner = line.trim().trim_start_matches('|');
    let inner = inner.strip_suffix('|').unwrap_or(inner);
    let mut cells = vec![String::new()];
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '\\' if chars.peek() == Some(&'|') => {
                chars.next();
                cells.last_mut().expect("a cell").push('|');
            }
            '|' => cells.push(String::new()),
            c => cells.last_mut().expect("a cell").push(c),
        }
    }
    cells.into_iter().map(|c| c.trim().to_string()).collect()
}

fn first_code_span(text: &str) -> Option<&str> {
    let start = text.find('`')? + 1;
    let len = text[start..].find('`')?;
    Some(&text[start..start + len])
}

fn only_code_span(cell: &str) -> Option<&str> {
    let inner = cell.strip_prefix('`')?.strip_suffix('`')?;
    (!inner.is_empty() && !inner.contains('`')).then_some(inner)
}

/// The number of columns of a key row: key | type | default | limits | error on a bad value.
pub const COLUMNS: usize = 5;

/// What the chapter `md` lacks for `tables`: one message per missing heading, key row or
/// value, and per row that names a key the code does not accept. Empty when complete.
pub fn problems(md: &str, tables: &[TableKeys]) -> Vec<String> {
    let sections = sections(md);
    let mut out = Vec::new();
    for table in tables {
        let found: Vec<&Section> = sections
            .iter()
            .filter(|s| s.label == table.heading)
            .collect();
        let section = match found[..] {
            [] => {
                out.push(format!(
                    "{CHAPTER}: no heading for the table `{}` (write a heading whose first \
                     code span is `{}`, then one row per key: {})",
                    table.heading,
                    table.heading,
                    table
                        .keys
                        .iter()
                        .map(|k| format!("`{k}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ));
                continue;
            }
            [one] => one,
            _ => {
                out.push(format!(
                    "{CHAPTER}: {} headings for the table `{}`; one is expected",
                    found.len(),
                    table.heading
                ));
                continue;
            }
        };
        for key in &table.keys {
            match section.rows.iter().find(|(k, _)| k == key) {
                None => out.push(format!(
                    "{CHAPTER}: key `{key}` of the table `{}` has no row (add `| `{key}` | \
                     type | default | limits | error on a bad value |` under its heading)",
                    table.heading
                )),
                Some((_, n)) if *n != COLUMNS => out.push(format!(
                    "{CHAPTER}: the row of key `{key}` of the table `{}` has {n} cells, not \
                     {COLUMNS} (key | type | default | limits | error on a bad value)",
                    table.heading
                )),
                Some(_) => {}
            }
        }
        for (k, n) in &section.rows {
            if *n == COLUMNS && !table.keys.contains(k) {
                out.push(format!(
                    "{CHAPTER}: the table `{}` documents a key `{k}` that the code does not \
                     accept (its keys: {})",
                    table.heading,
                    table.keys.join(", ")
                ));
            }
        }
        for v in &table.values {
            let (bare, quoted) = (format!("`{v}`"), format!("`\"{v}\"`"));
            if !section.text.contains(&bare) && !section.text.contains(&quoted) {
                out.push(format!(
                    "{CHAPTER}: the value `{v}` of the table `{}` is not named in its section \
                     (write it in backticks, `{v}` or `\"{v}\"`)",
                    table.heading
                ));
            }
        }
    }
    out
}

/// The chapter's text, read from the workspace root `root`.
pub fn chapter(root: &std::path::Path) -> String {
    let path = root.join(CHAPTER);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Panics with every problem of `md` for `tables`, one per line.
pub fn assert_documented(md: &str, tables: &[TableKeys]) {
    let found = problems(md, tables);
    assert!(
        found.is_empty(),
        "{} problem(s) with the problem-file chapter:\n{}",
        found.len(),
        found.join("\n")
    );
}

/// `md` without the row of `key` in the section labelled `heading` (for the tests that show
/// the check fails).
pub fn without_row(md: &str, heading: &str, key: &str) -> String {
    let mut out = String::new();
    let mut current = String::new();
    let row = format!("`{key}`");
    let mut removed = false;
    let mut fence: Option<String> = None;
    for line in md.lines() {
        let t = line.trim_start();
        if let Some(f) = &fence {
            if t.starts_with(f.as_str()) {
                fence = None;
            }
        } else if t.starts_with("```") || t.starts_with("~~~") {
            fence = Some(t[..3].to_string());
        } else if t.starts_with('#') {
            let text = t.trim_start_matches('#').trim();
            current = first_code_span(text).unwrap_or(text).to_string();
        }
        if !removed
            && fence.is_none()
            && current == heading
            && t.starts_with('|')
            && split_row(t).first().map(String::as_str) == Some(row.as_str())
        {
            removed = true;
            continue;
        }
        out.push_str(line);
        out.push('\n');
    }
    assert!(removed, "no row `{key}` under `{heading}` to remove");
    out
}
