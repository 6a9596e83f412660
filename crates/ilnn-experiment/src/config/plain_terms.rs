//! serde's error messages in the terms of someone writing an experiment file, not of the Rust types behind
//! it: `expected usize` becomes `expected a whole number (0 or more)`, `a sequence` a list.

/// `message` with serde's Rust type names said in plain words (and a JSON position, meaningless to the
/// reader of a file or a dict, dropped).
///
/// ```
/// use ilnn_experiment::plumbing::plain_terms;
/// assert_eq!(
///     plain_terms("invalid type: string \"a\", expected usize at line 1 column 12"),
///     "invalid type: string \"a\", expected a whole number (0 or more)"
/// );
/// assert_eq!(plain_terms("invalid type: map, expected a sequence"), "invalid type: table, expected a list");
/// ```
pub fn plain_terms(message: &str) -> String {
    let mut text = match message.rfind(" at line ") {
        Some(at)
            if message[at + 9..].split(" column ").all(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit())) =>
        {
            message[..at].to_string()
        }
        _ => message.to_string(),
    };
    for (rust, plain) in [
        ("usize", "a whole number (0 or more)"),
        ("u64", "a whole number (0 or more)"),
        ("u32", "a whole number (0 or more)"),
        ("u16", "a whole number (0 or more)"),
        ("u8", "a whole number (0 or more)"),
        ("i64", "a whole number"),
        ("i32", "a whole number"),
        ("f64", "a number"),
        ("f32", "a number"),
        ("a sequence", "a list"),
        ("a map", "a table"),
    ] {
        text = text.replace(&format!("expected {rust}"), &format!("expected {plain}"));
    }
    text.replace("invalid type: map,", "invalid type: table,").replace("invalid type: sequence,", "invalid type: list,")
}

#[cfg(test)]
mod tests {
    use super::plain_terms;

    #[test]
    fn rust_types_become_words_and_json_positions_go() {
        assert_eq!(
            plain_terms("invalid value: integer `-1`, expected u32"),
            "invalid value: integer `-1`, expected a whole number (0 or more)"
        );
        assert_eq!(
            plain_terms("invalid type: string \"x\", expected f64 at line 3 column 7"),
            "invalid type: string \"x\", expected a number"
        );
        // Text that merely contains the words is kept.
        assert_eq!(plain_terms("value at line end"), "value at line end");
        assert_eq!(plain_terms("unknown field `usize_x`"), "unknown field `usize_x`");
    }
}
