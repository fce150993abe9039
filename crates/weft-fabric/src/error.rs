//! Errors of the fabric file format: each names the file, the line and column where the
//! parser knows them, the key, and what was expected.

use std::fmt;
use thiserror::Error;

/// A 1-based line and column (column counted in characters) in a fabric file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Position {
    /// Line, from 1.
    pub line: usize,
    /// Column in characters, from 1.
    pub column: usize,
}

impl Position {
    /// The position of byte `offset` in `text` (clamped to the end of the text).
    pub fn of_offset(text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let before = &text[..offset];
        let line_start = before.rfind('\n').map_or(0, |i| i + 1);
        Position {
            line: before.matches('\n').count() + 1,
            column: before[line_start..].chars().count() + 1,
        }
    }
}

impl fmt::Display for Position {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

/// Why a fabric file (or a `KEY|FILE.toml` argument) was rejected.
///
/// `Display` reads like a compiler message:
/// `fabric.toml:7:1: unknown key 'gama_s' in [warp]; expected one of: eta, ...; did you mean 'gamma_s'?`
#[derive(Debug, Error)]
#[error("{}{kind}", Prefix(file, position))]
pub struct FabricFileError {
    /// The file the text came from, as given by the caller (empty for a command-line argument).
    pub file: String,
    /// Where in the file, when the problem is at a place in it.
    pub position: Option<Position>,
    /// What is wrong (boxed to keep `Result`s small).
    pub kind: Box<ErrorKind>,
}

/// Formats `file:line:column: `, `file: ` or nothing.
struct Prefix<'a>(&'a str, &'a Option<Position>);

impl fmt::Display for Prefix<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.0.is_empty(), self.1) {
            (true, _) => Ok(()),
            (false, Some(p)) => write!(f, "{}:{}:{}: ", self.0, p.line, p.column),
            (false, None) => write!(f, "{}: ", self.0),
        }
    }
}

/// The kinds of problem a fabric file can have.
#[derive(Debug, Error)]
pub enum ErrorKind {
    /// The file could not be read.
    #[error("the fabric file {problem}")]
    Read {
        /// What it is instead ("does not exist", "is a directory, not a file", "is a
        /// device or another special file, not a regular file", too large, not UTF-8).
        problem: String,
    },
    /// The text is not valid TOML.
    #[error("invalid TOML: {message}")]
    Syntax {
        /// The TOML parser's message.
        message: String,
    },
    /// A key the format does not have.
    #[error(
        "unknown key '{key}' in {table}; expected one of: {}{}",
        expected.join(", "),
        Suggestion(suggestion)
    )]
    UnknownKey {
        /// The key as written.
        key: String,
        /// `[warp]`, `[weft]` or `the top level`.
        table: String,
        /// The keys allowed there.
        expected: &'static [&'static str],
        /// The allowed key nearest to `key`, if one is close.
        suggestion: Option<&'static str>,
    },
    /// A value of the wrong TOML type or shape.
    #[error("'{key}' must be {expected}, found {found}")]
    WrongType {
        /// Dotted path of the key, e.g. `warp.albedo`.
        key: String,
        /// What the format expects, e.g. `a number`.
        expected: String,
        /// What the file has, e.g. `a string`.
        found: String,
    },
    /// A thread parameter missing from a file without a preset.
    #[error(
        "missing '{key}': without a preset, every thread parameter except 'lengths' must be given (or set `preset = \"KEY\"` at the top)"
    )]
    Missing {
        /// Dotted path of the missing key, e.g. `warp.eta`, or `warp` for a missing table.
        key: String,
    },
    /// `preset = "..."` names no preset.
    #[error(
        "unknown preset '{key}'; expected one of: {}{}",
        weft_bsdf::PRESET_KEYS.join(", "),
        Suggestion(suggestion)
    )]
    UnknownPreset {
        /// The key as written.
        key: String,
        /// The preset key nearest to `key`, if one is close.
        suggestion: Option<&'static str>,
    },
    /// A value of the right type that the model rejects (from [`weft_bsdf::FabricError`]),
    /// or an option value outside its choices.
    #[error("invalid value for '{field}': {problem}{}", Note(note))]
    Invalid {
        /// Dotted path of the parameter, e.g. `warp.eta` or `weft.lengths[2]`.
        field: String,
        /// What is wrong and what was expected.
        problem: String,
        /// Where the value came from when the file does not set it (e.g. from the preset).
        note: Option<String>,
    },
    /// A problem with a weave key (`[weave]`, `transmission`, a WIF draft); the message
    /// names the key.
    #[error("{message}")]
    Weave {
        /// Dotted path of the key, e.g. `weave.harness`.
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A `KEY|FILE.toml` argument that is neither a preset key nor a `.toml` path.
    #[error(
        "unknown fabric '{arg}': expected a preset key ({}) or a fabric file ending in .toml{}",
        weft_bsdf::PRESET_KEYS.join(", "),
        Suggestion(suggestion)
    )]
    UnknownFabric {
        /// The argument as given.
        arg: String,
        /// The preset key nearest to `arg`, if one is close.
        suggestion: Option<&'static str>,
    },
}

/// `; did you mean 'x'?`, or nothing without a suggestion.
pub(crate) struct Suggestion<'a>(pub(crate) &'a Option<&'static str>);

impl fmt::Display for Suggestion<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(s) => write!(f, "; did you mean '{s}'?"),
            None => Ok(()),
        }
    }
}

struct Note<'a>(&'a Option<String>);

impl fmt::Display for Note<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(s) => write!(f, " ({s})"),
            None => Ok(()),
        }
    }
}

impl FabricFileError {
    /// The line of the problem, if it is at a place in the file.
    pub fn line(&self) -> Option<usize> {
        self.position.map(|p| p.line)
    }

    /// The column of the problem, if it is at a place in the file.
    pub fn column(&self) -> Option<usize> {
        self.position.map(|p| p.column)
    }

    /// The dotted key or parameter path the problem is about, if it is about one.
    pub fn key(&self) -> Option<&str> {
        match &*self.kind {
            ErrorKind::UnknownKey { key, .. }
            | ErrorKind::WrongType { key, .. }
            | ErrorKind::Missing { key } => Some(key),
            ErrorKind::Invalid { field, .. } => Some(field),
            ErrorKind::Weave { key, .. } => Some(key),
            ErrorKind::UnknownPreset { .. } => Some("preset"),
            ErrorKind::Read { .. } | ErrorKind::Syntax { .. } | ErrorKind::UnknownFabric { .. } => {
                None
            }
        }
    }
}
