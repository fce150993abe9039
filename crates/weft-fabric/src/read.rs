//! Reading a fabric file: a regular file (or a pipe) of at most [`MAX_FILE_BYTES`], so a
//! directory or a device (`/dev/zero`) is named as such instead of filling memory.
//! weft-render has the same rule for the renderer's inputs; this crate depends on no
//! renderer, so it keeps its own few lines.

use std::io::Read;
use std::path::Path;

/// The largest fabric file: 16 MiB. A fabric file is a few hundred bytes; the room is for
/// long comment blocks and tangent curves.
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// The text of the fabric file at `path`, or what is wrong with it, worded to follow
/// "the fabric file" ("is a directory, not a file").
pub(crate) fn read_text(path: &Path) -> Result<String, String> {
    let bytes = read_bytes(path, MAX_FILE_BYTES, "a fabric file")?;
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

/// The bytes of the regular file (or pipe) at `path`, at most `limit` of them, or what is
/// wrong with it, worded to follow the file's role ("is a directory, not a file");
/// `kind` names the role in the size message ("a WIF draft").
pub fn read_bytes(path: &Path, limit: u64, kind: &str) -> Result<Vec<u8>, String> {
    let os = |e: std::io::Error| match e.kind() {
        std::io::ErrorKind::NotFound => "does not exist".to_owned(),
        std::io::ErrorKind::IsADirectory => "is a directory, not a file".to_owned(),
        _ => {
            let text = e.to_string();
            let text = text.rfind(" (os error ").map_or(&text[..], |i| &text[..i]);
            format!("cannot be read: {text}")
        }
    };
    let file = std::fs::File::open(path).map_err(os)?;
    let meta = file.metadata().map_err(os)?;
    if meta.is_dir() {
        return Err("is a directory, not a file".to_owned());
    }
    if !meta.is_file() && !is_fifo(&meta) {
        return Err("is a device or another special file, not a regular file".to_owned());
    }
    let too_large = || format!("is larger than the {} MiB {kind} may hold", limit >> 20);
    if meta.len() > limit {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    file.take(limit + 1).read_to_end(&mut bytes).map_err(os)?;
    if bytes.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(bytes)
}

#[cfg(unix)]
fn is_fifo(meta: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::FileTypeExt;
    meta.file_type().is_fifo()
}

#[cfg(not(unix))]
fn is_fifo(_: &std::fs::Metadata) -> bool {
    false
}
