//! Quoting file content in error messages: bounded, and with what cannot be seen escaped.
//!
//! A measurement file can hold anything (a 100 MB line, a byte order mark in the middle,
//! a zero-width space in a column name), and an error that echoes it either floods the
//! terminal or shows two strings that look the same. Everything quoted from a file goes
//! through [`quote`].

/// At most this many characters of a value are quoted; the rest is counted in bytes.
pub const EXCERPT_CHARS: usize = 60;

/// Whether `c` would be invisible (or look like a plain space) in a terminal: control
/// characters, whitespace other than the ASCII space, and Unicode format characters
/// (zero-width spaces and joiners, direction marks, the byte order mark, soft hyphen).
pub fn is_invisible(c: char) -> bool {
    c.is_control()
        || (c.is_whitespace() && c != ' ')
        || matches!(
            c,
            '\u{ad}'
                | '\u{34f}'
                | '\u{61c}'
                | '\u{180e}'
                | '\u{200b}'..='\u{200f}'
                | '\u{202a}'..='\u{202e}'
                | '\u{2060}'..='\u{2064}'
                | '\u{2066}'..='\u{206f}'
                | '\u{feff}'
                | '\u{fff9}'..='\u{fffb}'
        )
}

/// Whether `text` holds a character that [`quote`] escapes.
pub fn has_invisible(text: &str) -> bool {
    text.chars().any(is_invisible)
}

/// `text` in single quotes for an error message: invisible characters escaped as
/// `\t` or `\u{feff}`, and when it is longer than [`EXCERPT_CHARS`] characters, the
/// first of them followed by `... (N bytes)` with N the full length.
pub fn quote(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4 * EXCERPT_CHARS) + 24);
    out.push('\'');
    let mut end = text.len();
    for (k, (at, c)) in text.char_indices().enumerate() {
        if k == EXCERPT_CHARS {
            end = at;
            break;
        }
        match c {
            '\t' => out.push_str("\\t"),
            c if is_invisible(c) => out.push_str(&format!("\\u{{{:x}}}", u32::from(c))),
            c => out.push(c),
        }
    }
    if end < text.len() {
        out.push_str(&format!("... ({} bytes)", text.len()));
    }
    out.push('\'');
    out
}

/// A number for an error message: as Rust writes it when that is short (`0.05`, `95`),
/// in scientific notation otherwise (`1e308` rather than 309 digits).
pub fn number(x: f64) -> String {
    let plain = x.to_string();
    if plain.len() <= 24 {
        plain
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short() {
        assert_eq!(number(0.05), "0.05");
        assert_eq!(number(-95.0), "-95");
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(-1e-300), "-1e-300");
        assert_eq!(number(f64::NAN), "NaN");
        assert_eq!(number(f64::NEG_INFINITY), "-inf");
    }

    #[test]
    fn short_visible_text_is_quoted_as_is() {
        assert_eq!(quote("theta_i,phi_i"), "'theta_i,phi_i'");
        assert_eq!(quote(""), "''");
        assert_eq!(quote("caf\u{e9} 1"), "'caf\u{e9} 1'");
    }

    #[test]
    fn invisible_characters_are_escaped() {
        assert_eq!(
            quote("\u{feff}a\tb\u{200b}\u{0}"),
            "'\\u{feff}a\\tb\\u{200b}\\u{0}'"
        );
        assert_eq!(quote("a\u{a0}b\r"), "'a\\u{a0}b\\u{d}'");
        assert!(has_invisible("x\u{2060}") && !has_invisible("x y"));
    }

    #[test]
    fn long_text_is_cut_at_a_character_and_counted_in_bytes() {
        let exact = "y".repeat(EXCERPT_CHARS);
        assert_eq!(quote(&exact), format!("'{exact}'"));
        let q = quote(&"\u{e9}".repeat(EXCERPT_CHARS + 1));
        assert_eq!(
            q,
            format!("'{}... (122 bytes)'", "\u{e9}".repeat(EXCERPT_CHARS))
        );
        let q = quote(&"\u{0}".repeat(1 << 20));
        assert!(
            q.len() < 8 * EXCERPT_CHARS && q.ends_with("... (1048576 bytes)'"),
            "{q}"
        );
    }
}
