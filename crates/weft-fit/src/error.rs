//! Errors of reading measurements, choosing parameters and fitting.

use std::path::PathBuf;
use thiserror::Error;

/// Everything that can go wrong in this crate.
///
/// Data errors carry the file (or `<input>` for in-memory text) and the 1-based line.
#[derive(Debug, Error)]
pub enum FitError {
    /// A measurement file that cannot be read at all.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A problem at one line of a measurement file.
    #[error("{path}:{line}: {problem}")]
    Data {
        /// The file, or `<input>`.
        path: PathBuf,
        /// 1-based line number (0 when the file as a whole is at fault).
        line: usize,
        /// What is wrong and what was expected.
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
