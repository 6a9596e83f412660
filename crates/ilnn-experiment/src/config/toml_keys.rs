//! Which key of a TOML text an error is about: the one-line `file:line: invalid `key`: reason` messages.

use std::path::Path;

use crate::config::file::ExperimentConfig;
use crate::error::{InputError, InputKind};

/// The dotted key defined on line `line` (1-based) of a TOML text: the `key = ...` there, inside the last
/// `[table]` header above it.
fn key_at(text: &str, line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let here = lines.get(line.checked_sub(1)?)?.trim();
    let key = here
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let table = lines[..line - 1].iter().rev().find_map(|l| {
        let l = l.trim();
        (l.starts_with('[') && !l.starts_with("[["))
            .then(|| l.trim_matches(|c| c == '[' || c == ']').trim().to_string())
    });
    match (table, key) {
        (Some(t), Some(k)) => Some(format!("{t}.{k}")),
        (None, Some(k)) => Some(k),
        (Some(t), None) if here.starts_with('[') => {
            Some(here.trim_matches(|c| c == '[' || c == ']').trim().to_string()).or(Some(t))
        }
        _ => None,
    }
}

/// When an error points at a table header (serde reports errors inside tagged tables there), the key of
/// that table whose value fails: the one whose removal turns the error into "missing field `key`".
fn key_in_table(text: &str, header_line: usize) -> Option<String> {
    let lines: Vec<&str> = text.lines().collect();
    let table =
        lines.get(header_line.checked_sub(1)?)?.trim().trim_matches(|c| c == '[' || c == ']').trim().to_string();
    key_in_path(text, &table)
}

/// The key of the table at dotted `table` (a `[header]` table or an inline one) whose value fails: the
/// one whose removal turns the error into "missing field `key`".
fn key_in_path(text: &str, table: &str) -> Option<String> {
    let doc: toml::Table = toml::from_str(text).ok()?;
    let path: Vec<&str> = table.split('.').collect();
    let find = |d: &toml::Table| -> Option<toml::Table> {
        let mut t = d;
        for p in &path {
            t = t.get(*p)?.as_table()?;
        }
        Some(t.clone())
    };
    // The tag `kind` last: removing it always fails as "missing field `kind`".
    let mut keys: Vec<String> = find(&doc)?.keys().cloned().collect();
    keys.sort_by_key(|k| k == "kind");
    keys.into_iter()
        .find(|k| {
            let mut d = doc.clone();
            let mut t = &mut d;
            for p in &path {
                t = t.get_mut(*p).and_then(|v| v.as_table_mut()).expect("table exists");
            }
            t.remove(k);
            match toml::Value::Table(d).try_into::<ExperimentConfig>() {
                Err(e) => e.message().contains(&format!("missing field `{k}`")),
                Ok(_) => true,
            }
        })
        .map(|k| format!("{table}.{k}"))
}

/// A TOML error as bad input: one line with its line number and the key defined there, which it also
/// carries.
pub(crate) fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> InputError {
    let message = toml_error_text(path, text, e);
    let mut err = InputError::new(InputKind::Config, message.clone()).in_file(path);
    // `path:line: invalid `key`: ...`, as written below.
    let rest = message.strip_prefix(&format!("{}:", path.display())).unwrap_or("");
    if let Some((line, after)) = rest.split_once(':')
        && let Ok(line) = line.parse()
    {
        err = err.on_line(line);
        if let Some(key) = after.strip_prefix(" invalid `").and_then(|k| k.split('`').next()) {
            err = err.at_key(key);
        }
    }
    err
}

/// The character that opens an inline table, written so that a brace counter that reads no literals sees
/// its braces balanced.
const INLINE_TABLE: char = '\u{7b}';

/// One-line description of a TOML error with its line number and the key defined there.
fn toml_error_text(path: &Path, text: &str, e: &toml::de::Error) -> String {
    let msg = crate::config::plain_terms::plain_terms(&e.message().split_whitespace().collect::<Vec<_>>().join(" "));
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            let header = text.lines().nth(line - 1).is_some_and(|l| l.trim_start().starts_with('['));
            let inline = text.get(span.start..span.end).is_some_and(|s| s.trim_start().starts_with(INLINE_TABLE));
            if inline
                && let Some(table) = key_at(text, line)
                && let Some(key) = key_in_path(text, &table)
            {
                // Point at the key's own line inside the inline table (which may span lines).
                let last = key.rsplit('.').next().unwrap_or(&key);
                let inner = text[span.start..span.end.min(text.len())]
                    .lines()
                    .position(|l| l.contains(&format!("{last} =")) || l.contains(&format!("{last}=")))
                    .map_or(line, |i| line + i);
                return format!("{}:{inner}: invalid `{key}`: {msg}", path.display());
            }
            let key = if header { key_in_table(text, line).or_else(|| key_at(text, line)) } else { key_at(text, line) };
            // An error reported at a table's header: point at the key's own line in that table.
            let line = match (&key, header) {
                (Some(k), true) => line_in_table(text, line, k.rsplit('.').next().unwrap_or(k)).unwrap_or(line),
                _ => line,
            };
            match key {
                Some(key) => keyed_text(path, text, line, &key, &msg),
                None => format!("{}:{line}: {msg}", path.display()),
            }
        }
        None => format!("{}: {msg}", path.display()),
    }
}

/// `path:line: invalid `key`: msg`, where an unknown field reported at `key` is named as its own key at its
/// own line in its table ([`unknown_field`]).
fn keyed_text(path: &Path, text: &str, line: usize, key: &str, msg: &str) -> String {
    match unknown_field(key, msg) {
        Some((field_key, msg)) => {
            let (table, name) = field_key.rsplit_once('.').unwrap_or(("", &field_key));
            let line = header_line(text, table).and_then(|h| line_in_table(text, h, name)).unwrap_or(line);
            format!("{}:{line}: invalid `{field_key}`: {msg}", path.display())
        }
        None => format!("{}:{line}: invalid `{key}`: {msg}", path.display()),
    }
}

/// For a serde message `unknown field `x`, expected one of `a`, `b`, ...` reported at `key` (the unknown
/// field itself, its table, or a sibling of it: the `kind` tag of an internally tagged table such as
/// `[reference]`), the dotted key of the unknown field and the message with the expected field closest to it
/// suggested (by Damerau–Levenshtein distance, where a swap of two neighbours counts once, within a third of
/// its length); `None` for any other message.
pub(crate) fn unknown_field(key: &str, message: &str) -> Option<(String, String)> {
    let field = message.strip_prefix("unknown field `")?.split('`').next()?;
    let last = key.rsplit('.').next().unwrap_or(key);
    let key = match key.rsplit_once('.') {
        _ if key.is_empty() || key == "." => field.to_string(),
        _ if last == field => key.to_string(),
        Some((table, "kind")) => format!("{table}.{field}"),
        None if key == "kind" => field.to_string(),
        _ => format!("{key}.{field}"),
    };
    let expected = message.split_once("expected one of ").map_or("", |(_, e)| e);
    let closest = expected
        .split(", ")
        .map(|e| e.trim().trim_matches('`'))
        .filter(|e| !e.is_empty())
        .min_by_key(|e| strsim::damerau_levenshtein(e, field));
    let message = match closest {
        Some(c) if strsim::damerau_levenshtein(c, field) <= (field.chars().count() / 3).max(1) => {
            format!("{message}; did you mean `{c}`?")
        }
        _ => message.to_string(),
    };
    Some((key, message))
}

/// The line (1-based) of the header `[table]` of the dotted `table`, if the text has one.
fn header_line(text: &str, table: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            l.trim().trim_start_matches('[').trim_end_matches(']').trim() == table && l.trim().starts_with('[')
        })
        .map(|i| i + 1)
}

/// The line (1-based) defining `key` in the table whose header is on line `header_line`: before the next
/// header.
fn line_in_table(text: &str, header_line: usize, key: &str) -> Option<usize> {
    text.lines()
        .enumerate()
        .skip(header_line)
        .take_while(|(_, l)| !l.trim_start().starts_with('['))
        .find(|(_, l)| l.split_once('=').is_some_and(|(k, _)| k.trim().trim_matches('"') == key))
        .map(|(i, _)| i + 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unknown_field_is_named_as_its_own_key_with_the_closest_expected_one() {
        let m = "unknown field `duraton`, expected one of `duration`, `start`, `goal`";
        let (key, said) = unknown_field("reference.kind", m).unwrap();
        assert_eq!((key.as_str(), said.ends_with("; did you mean `duration`?")), ("reference.duraton", true));
        let m = "unknown field `gama`, expected one of `deadzone`, `gamma`, `gamma_f`";
        assert_eq!(unknown_field("controller.gama", m).unwrap().0, "controller.gama");
        assert_eq!(unknown_field("controller", m).unwrap().0, "controller.gama");
        assert!(unknown_field("controller", m).unwrap().1.ends_with("did you mean `gamma`?"));
        assert_eq!(unknown_field(".", "unknown field `trails`, expected one of `trials`").unwrap().0, "trails");
        // Nothing close: no suggestion.
        let far = unknown_field("plant", "unknown field `zzzzzz`, expected one of `model`, `joints`").unwrap().1;
        assert!(!far.contains("did you mean"), "{far}");
        assert_eq!(unknown_field("reference", "invalid type: string, expected f64"), None);
    }
}
