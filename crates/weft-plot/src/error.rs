//! Errors raised by the plots.

use thiserror::Error;

/// A plot that cannot be made: bad options, or a failure of the drawing or encoding.
#[derive(Debug, Error)]
pub enum PlotError {
    /// An option is out of range; `option` names it as the command line does.
    #[error("{option}: {problem}")]
    Invalid {
        /// The option, e.g. `size` or `resolution`.
        option: String,
        /// What is wrong and what was expected.
        problem: String,
    },
    /// The drawing backend failed.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The PNG encoder failed.
    #[error("PNG encoding failed: {0}")]
    Encode(#[from] image::ImageError),
    /// Writing the output file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
}

impl PlotError {
    pub(crate) fn invalid(option: impl Into<String>, problem: impl Into<String>) -> PlotError {
        PlotError::Invalid {
            option: option.into(),
            problem: problem.into(),
        }
    }

    /// Wraps a plotters drawing error.
    pub(crate) fn draw<E: std::fmt::Display>(e: E) -> PlotError {
        PlotError::Draw(e.to_string())
    }
}
