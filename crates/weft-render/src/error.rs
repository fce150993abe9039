//! Why a render cannot run.

/// Why a render cannot run.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Zero-sized image or zero samples.
    #[error("invalid settings: {0}")]
    Settings(String),
    /// The thread pool could not be created.
    #[error("cannot create the thread pool: {0}")]
    ThreadPool(String),
}
