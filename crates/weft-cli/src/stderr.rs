//! Messages on standard error that never panic: `eprintln!` panics when stderr is a pipe
//! whose reader is gone or a full device, which would end a render before it writes its
//! images. Every message of the CLI goes through [`say!`](crate::say); a message that
//! cannot be written is lost, never the run.

use std::io::Write;

/// Write `text` and a line end to standard error, ignoring failure.
pub fn line(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(text.as_bytes());
    let _ = err.write_all(b"\n");
    let _ = err.flush();
}

/// The message of `error` and its causes, as `{:#}` writes it, but with each cause whose
/// text the message already holds left out, and without the "(os error N)" the standard
/// library appends: many errors show their cause in their own message and also return it
/// as their source, which printed the OS's words twice.
pub fn report(error: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in error.chain() {
        let part = strip_os_number(&cause.to_string());
        if text.contains(&part) {
            continue;
        }
        if !text.is_empty() {
            text.push_str(": ");
        }
        text.push_str(&part);
    }
    text
}

/// `text` without every " (os error N)".
fn strip_os_number(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(" (os error ") {
        out.push_str(&rest[..i]);
        let after = &rest[i + " (os error ".len()..];
        match after.find(')') {
            Some(j) if after[..j].bytes().all(|b| b.is_ascii_digit()) => rest = &after[j + 1..],
            _ => {
                out.push_str(" (os error ");
                rest = after;
            }
        }
    }
    out.push_str(rest);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cause_already_in_the_message_is_not_repeated() {
        let os = std::io::Error::from_raw_os_error(28);
        let os_text = os.to_string();
        assert!(os_text.contains("(os error 28)"), "{os_text}");
        /// An error that shows its cause and also returns it as its source.
        #[derive(Debug)]
        struct Write {
            source: std::io::Error,
        }
        impl std::fmt::Display for Write {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                write!(f, "cannot write PNG x.png: {}", self.source)
            }
        }
        impl std::error::Error for Write {
            fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
                Some(&self.source)
            }
        }
        let e = anyhow::Error::new(Write { source: os }).context("writing x.png");
        let shown = report(&e);
        let words = os_text.trim_end_matches(" (os error 28)");
        assert_eq!(
            shown,
            format!("writing x.png: cannot write PNG x.png: {words}")
        );
        assert_eq!(strip_os_number("a (os error x) b"), "a (os error x) b");
    }
}
