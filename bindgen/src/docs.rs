//! The `///` comments of the payload structs and their fields, read from
//! `bus/src/payload.rs`, so the bindings carry each field's meaning and unit.
//!
//! Layout never comes from here (that is [`crate::reflect`]); a test checks that every
//! described struct and field found its comment, so a change of the source's shape that this
//! simple reader no longer follows fails loudly instead of dropping the comments.

use std::collections::HashMap;

/// The source read (tracked by cargo: a change rebuilds the generator).
const PAYLOAD_SOURCE: &str = include_str!("../../bus/src/payload.rs");

/// Doc comments by struct name (key `Struct`) and by field (key `Struct.field`).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Docs {
    by_key: HashMap<String, String>,
}

impl Docs {
    /// The comments of `bus/src/payload.rs`.
    pub fn of_payloads() -> Docs {
        Docs::parse(PAYLOAD_SOURCE)
    }

    /// The comments of the structs in `source` (Rust, rustfmt-formatted).
    pub fn parse(source: &str) -> Docs {
        let mut by_key = HashMap::new();
        let mut pending: Vec<&str> = Vec::new();
        let mut current: Option<&str> = None;
        for line in source.lines() {
            let trimmed = line.trim();
            if let Some(doc) = trimmed.strip_prefix("///") {
                pending.push(doc.strip_prefix(' ').unwrap_or(doc));
                continue;
            }
            if trimmed.starts_with("#[") {
                continue; // attributes between a comment and its item
            }
            if let Some(rest) = trimmed.strip_prefix("pub struct ") {
                let name = rest
                    .split(|c: char| !c.is_alphanumeric() && c != '_')
                    .next()
                    .unwrap_or_default();
                if rest.trim_end().ends_with('{') {
                    current = Some(name);
                }
                by_key.insert(name.to_string(), clean(&pending));
            } else if let (Some(st), Some(rest)) = (current, trimmed.strip_prefix("pub ")) {
                if let Some((field, _)) = rest.split_once(':') {
                    by_key.insert(format!("{st}.{}", field.trim()), clean(&pending));
                }
            } else if line.starts_with('}') {
                current = None;
            }
            pending.clear();
        }
        Docs { by_key }
    }

    /// The comment of struct `name`, if it has one.
    pub fn of_struct(&self, name: &str) -> Option<&str> {
        self.by_key
            .get(name)
            .map(String::as_str)
            .filter(|d| !d.is_empty())
    }

    /// The comment of `field` of struct `name`, if it has one.
    pub fn of_field(&self, name: &str, field: &str) -> Option<&str> {
        self.by_key
            .get(&format!("{name}.{field}"))
            .map(String::as_str)
            .filter(|d| !d.is_empty())
    }
}

/// One paragraph from the comment lines: rustdoc links `[`x`](y)` and `[`x`]` become `x`,
/// and anything that would end a C comment or a Python string is defused.
fn clean(lines: &[&str]) -> String {
    let joined = lines.join(" ");
    let mut out = String::with_capacity(joined.len());
    let mut rest = joined.as_str();
    while let Some(open) = rest.find("[`") {
        out.push_str(&rest[..open]);
        let after = &rest[open + 2..];
        match after.find("`]") {
            Some(close) => {
                out.push('`');
                out.push_str(&after[..close]);
                out.push('`');
                rest = &after[close + 2..];
                // Drop an explicit link target `(...)`.
                if rest.starts_with('(')
                    && let Some(end) = rest.find(')')
                {
                    rest = &rest[end + 1..];
                }
            }
            None => {
                out.push_str("[`");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out.replace("*/", "* /")
        .replace("\"\"\"", "'''")
        .replace('\\', "/")
        .trim()
        .to_string()
}

/// `text` wrapped to lines of at most `width` characters (words kept whole).
pub fn wrap(text: &str, width: usize) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if !line.is_empty() && line.chars().count() + 1 + word.chars().count() > width {
            lines.push(std::mem::take(&mut line));
        }
        if !line.is_empty() {
            line.push(' ');
        }
        line.push_str(word);
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_described_struct_and_field_has_its_comment() {
        let docs = Docs::of_payloads();
        let model = crate::payloads::model();
        let mut missing = Vec::new();
        for layout in model.all_layouts() {
            if docs.of_struct(layout.name).is_none() {
                missing.push(layout.name.to_string());
            }
            for f in &layout.fields {
                if docs.of_field(layout.name, f.name).is_none() {
                    missing.push(format!("{}.{}", layout.name, f.name));
                }
            }
        }
        assert!(
            missing.is_empty(),
            "no doc comment read for {missing:?} (bus/src/payload.rs: document it, or the reader \
             in bindgen/src/docs.rs no longer follows the source)"
        );
    }

    #[test]
    fn links_are_unwrapped_and_comment_ends_defused() {
        let docs = Docs::parse(
            "/// A [`Thing`] and [`more`](crate::More).\npub struct S {\n    /// ends */ here\n    pub x: u32,\n}\n",
        );
        assert_eq!(docs.of_struct("S"), Some("A `Thing` and `more`."));
        assert_eq!(docs.of_field("S", "x"), Some("ends * / here"));
    }

    #[test]
    fn wrap_keeps_words_whole() {
        assert_eq!(wrap("aa bb cc", 5), vec!["aa bb", "cc"]);
    }
}
