//! Printing to standard output with the write's error returned, never a panic
//! (`println!` panics when stdout is closed or full). A reader that went away
//! (`weft bsdf presets | head -1`) is a clean exit, as for other Unix tools: `main` checks
//! [`is_broken_pipe`] on the error a command returns.

use std::io::{self, Write};

use anyhow::{Context, Result};

/// Write `text` to standard output and flush it.
pub fn print(text: &str) -> Result<()> {
    let mut out = io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .context("writing to standard output")
}

/// Whether `error` (or one of its causes) is a write to a pipe whose reader is gone.
pub fn is_broken_pipe(error: &anyhow::Error) -> bool {
    error
        .chain()
        .filter_map(|cause| cause.downcast_ref::<io::Error>())
        .any(|e| e.kind() == io::ErrorKind::BrokenPipe)
}
