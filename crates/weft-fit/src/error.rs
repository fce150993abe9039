//! Errors of reading measurements, choosing parameters and fitting.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in this crate.
///
/// Data errors carry the file (or `<input>` for in-memory text) and the 1-based line.
#[derive(Debug, Error)]
pub enum FitError {
    /// A measurement file that cannot be opened, read or written. The OS reason is the
    /// error's source (not repeated in its message).
    #[error("{path}: cannot {action}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What failed, e.g. `read the measurement file`.
        action: &'static str,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A path that is not a file of measurements: a directory, a device, a socket.
    #[error("{path}: is {found}; expected a regular file of measurements (CSV)")]
    NotAFile {
        /// The path.
        path: PathBuf,
        /// What it is, e.g. `a directory`, `a character device`.
        found: &'static str,
    },
    /// A measurement file or stream longer than [`crate::MAX_FILE_BYTES`].
    #[error("{path}: {}", too_large(*.size))]
    TooLarge {
        /// The file, or `<input>`.
        path: PathBuf,
        /// Its size when known (a file); `None` for a stream cut off at the limit.
        size: Option<u64>,
    },
    /// A problem at one line of a measurement file.
    #[error("{path}:{line}: {problem}{}", at(*.field, *.column))]
    Data {
        /// The file, or `<input>`.
        path: PathBuf,
        /// 1-based line number (0 when the file as a whole is at fault).
        line: usize,
        /// 1-based index of the comma-separated field at fault, if one is.
        field: Option<usize>,
        /// 1-based character column where that field starts.
        column: Option<usize>,
        /// What is wrong and what was expected. File content in it is quoted with at
        /// most 60 characters and invisible characters escaped (`\u{feff}`).
        problem: String,
    },
    /// A parameter name in `--free` or `--fix` that does not exist, or one that cannot be fitted.
    #[error("{problem}")]
    Parameter {
        /// What is wrong; for an unknown name this lists the valid names.
        problem: String,
    },
    /// The starting fabric is invalid, or a fitted one failed validation.
    #[error(transparent)]
    Fabric(#[from] weft_bsdf::FabricError),
    /// The fit cannot start (for example: fewer residuals than free parameters).
    #[error("{0}")]
    Setup(String),
    /// Drawing the plot failed.
    #[error("plot {path}: {problem}")]
    Plot {
        /// The output file.
        path: PathBuf,
        /// What failed.
        problem: String,
    },
}

fn too_large(size: Option<u64>) -> String {
    let limit = crate::MAX_FILE_BYTES;
    let mib = limit >> 20;
    match size {
        Some(size) => format!(
            "{size} bytes; a measurement file may hold at most {limit} bytes ({mib} MiB, \
             about 2 million rows)"
        ),
        None => format!(
            "more than {limit} bytes; a measurement file may hold at most {limit} bytes \
             ({mib} MiB, about 2 million rows)"
        ),
    }
}

fn at(field: Option<usize>, column: Option<usize>) -> String {
    match (field, column) {
        (Some(f), Some(c)) => format!(" (field {f}, column {c})"),
        (Some(f), None) => format!(" (field {f})"),
        (None, Some(c)) => format!(" (column {c})"),
        (None, None) => String::new(),
    }
}
