//! Scene-file errors: each names the file, the line and column where the problem is known,
//! and what was expected.

use std::fmt;

/// Positions are counted as in fabric files, which scenes embed.
pub use weft_fabric::Position;

/// Why a scene (or a mesh or texture it names) could not be loaded.
///
/// `Display` reads like a compiler message: `scene.xml:12:5: unknown bsdf type 'difuse'; ...`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}{message}", Prefix(file, position))]
pub struct SceneFileError {
    /// The file the problem is in (as resolved against the scene's folder).
    pub file: String,
    /// Where in the file, when the problem is at a place in it.
    pub position: Option<Position>,
    /// What is wrong and what was expected.
    pub message: String,
}

struct Prefix<'a>(&'a str, &'a Option<Position>);

impl fmt::Display for Prefix<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.1 {
            Some(p) => write!(f, "{}:{}:{}: ", self.0, p.line, p.column),
            None => write!(f, "{}: ", self.0),
        }
    }
}

impl SceneFileError {
    /// An error at a place in a file.
    pub fn at(file: &str, position: Position, message: impl Into<String>) -> SceneFileError {
        SceneFileError {
            file: file.to_owned(),
            position: Some(position),
            message: message.into(),
        }
    }

    /// An error about a whole file.
    pub fn file(file: &str, message: impl Into<String>) -> SceneFileError {
        SceneFileError {
            file: file.to_owned(),
            position: None,
            message: message.into(),
        }
    }

    /// The line of the problem, if known.
    pub fn line(&self) -> Option<usize> {
        self.position.map(|p| p.line)
    }

    /// The column of the problem, if known.
    pub fn column(&self) -> Option<usize> {
        self.position.map(|p| p.column)
    }

    /// The same error with a note appended (e.g. where a file was referenced from).
    pub fn note(mut self, note: impl fmt::Display) -> SceneFileError {
        self.message = format!("{} ({note})", self.message);
        self
    }
}

/// The candidate nearest to `word` by edit distance, if close enough to be a typo
/// (the same rule as fabric files use).
pub(crate) fn nearest<'c>(word: &str, candidates: &[&'c str]) -> Option<&'c str> {
    weft_fabric::nearest_name(word, candidates)
}

/// `; expected one of: a, b, c; did you mean 'b'?`
pub(crate) fn expected_names(word: &str, candidates: &[&str]) -> String {
    let mut s = if candidates.is_empty() {
        String::from("; this element takes none")
    } else {
        format!("; expected one of: {}", candidates.join(", "))
    };
    if let Some(n) = nearest(word, candidates) {
        s.push_str(&format!("; did you mean '{n}'?"));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_lines_and_characters() {
        let t = "ab\ncdé f";
        assert_eq!(Position::of_offset(t, 0), Position { line: 1, column: 1 });
        assert_eq!(Position::of_offset(t, 3), Position { line: 2, column: 1 });
        // 'é' is two bytes: the space after it is the 4th character.
        assert_eq!(Position::of_offset(t, 7), Position { line: 2, column: 4 });
    }

    #[test]
    fn suggestions_are_close_names_only() {
        assert_eq!(
            nearest("difuse", &["diffuse", "dielectric"]),
            Some("diffuse")
        );
        assert_eq!(nearest("xyz", &["diffuse", "dielectric"]), None);
    }
}
