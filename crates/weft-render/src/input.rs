//! Reading the files a user names (scenes, meshes, images, checkpoints, parts): only
//! regular files and pipes, each with a size limit, so that a directory, a device
//! (`/dev/zero`, `/dev/urandom`) or a file far larger than any input of its kind is
//! refused by name instead of filling memory or failing with the OS's words.

use std::io::Read;
use std::path::Path;

/// The largest scene file (and each file it includes): 256 MiB. Scenes that big hold
/// inline data; meshes belong in mesh files.
pub const MAX_SCENE_BYTES: u64 = 256 << 20;
/// The largest mesh file (OBJ, PLY): 4 GiB, about 100 million triangles in binary PLY.
pub const MAX_MESH_BYTES: u64 = 4 << 30;
/// The largest checkpoint: 64 GiB, about 600 million pixels at 112 bytes each.
pub const MAX_CHECKPOINT_BYTES: u64 = 64 << 30;
/// The largest EXR part `weft merge` reads: 64 GiB.
pub const MAX_PART_BYTES: u64 = 64 << 30;

/// What is wrong with an input file; its message follows the file's name ("scene.xml
/// is a directory, not a file").
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InputError {
    /// Nothing is at the path.
    #[error("does not exist")]
    Missing,
    /// The path is a folder.
    #[error("is a directory, not a file")]
    Directory,
    /// The path is a device or a socket, which can be endless (`/dev/zero`).
    #[error("is {0}, not a regular file")]
    Special(&'static str),
    /// The file holds more than a file of its kind may.
    #[error("{}", too_large(*.size, *.limit))]
    TooLarge {
        /// Its size; none for a pipe (or a file that grew while read) cut off at the limit.
        size: Option<u64>,
        /// The most it may hold.
        limit: u64,
    },
    /// The OS refused to open or read it; the OS's words without its error number.
    #[error("cannot be read: {0}")]
    Io(String),
}

fn too_large(size: Option<u64>, limit: u64) -> String {
    if let Some(size) = size {
        format!(
            "is {size} bytes, more than the {} a file of its kind may hold",
            bytes(limit)
        )
    } else {
        format!(
            "is a stream longer than the {} a file of its kind may hold",
            bytes(limit)
        )
    }
}

/// `n` bytes in the largest binary unit that divides it (`4 GiB`), else in bytes.
pub fn bytes(n: u64) -> String {
    for (shift, unit) in [(30, "GiB"), (20, "MiB"), (10, "KiB")] {
        if n >= 1 << shift && n % (1 << shift) == 0 {
            return format!("{} {unit}", n >> shift);
        }
    }
    format!("{n} bytes")
}

impl InputError {
    fn from_io(e: &std::io::Error) -> InputError {
        match e.kind() {
            std::io::ErrorKind::NotFound => InputError::Missing,
            std::io::ErrorKind::IsADirectory => InputError::Directory,
            _ => InputError::Io(os_text(e)),
        }
    }
}

/// The text of an OS error without the " (os error N)" the standard library appends.
pub fn os_text(e: &std::io::Error) -> String {
    let text = e.to_string();
    match text.rfind(" (os error ") {
        Some(i) => text[..i].to_owned(),
        None => text,
    }
}

/// An error unless `path` is a regular file or a pipe (a FIFO, `<(gunzip -c ...)`), for
/// readers that open the file themselves (image decoders).
pub fn check_file(path: &Path) -> Result<(), InputError> {
    let meta = std::fs::metadata(path).map_err(|e| InputError::from_io(&e))?;
    check_kind(&meta)
}

fn check_kind(meta: &std::fs::Metadata) -> Result<(), InputError> {
    if meta.is_file() {
        return Ok(());
    }
    if meta.is_dir() {
        return Err(InputError::Directory);
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        let t = meta.file_type();
        if t.is_fifo() {
            return Ok(());
        }
        if t.is_char_device() {
            return Err(InputError::Special("a character device"));
        }
        if t.is_block_device() {
            return Err(InputError::Special("a block device"));
        }
        if t.is_socket() {
            return Err(InputError::Special("a socket"));
        }
    }
    Err(InputError::Special("a special file"))
}

/// The bytes of the file at `path`, which must be a regular file or a pipe of at most
/// `limit` bytes: a larger regular file is refused before it is read, a pipe once it
/// passes the limit.
pub fn read_file(path: &Path, limit: u64) -> Result<Vec<u8>, InputError> {
    let file = std::fs::File::open(path).map_err(|e| InputError::from_io(&e))?;
    let meta = file.metadata().map_err(|e| InputError::from_io(&e))?;
    check_kind(&meta)?;
    if meta.is_file() && meta.len() > limit {
        return Err(InputError::TooLarge {
            size: Some(meta.len()),
            limit,
        });
    }
    // A regular file's size is known: read into a buffer of that size (plus the byte
    // that tells a grown file) instead of one doubled as it fills (33 MB for a 19 MB mesh).
    let expected = if meta.is_file() {
        meta.len() as usize + 1
    } else {
        0
    };
    let mut bytes = Vec::with_capacity(expected);
    // One byte past the limit tells a file that grew, or a pipe, from one that fits.
    file.take(limit.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|e| InputError::from_io(&e))?;
    if bytes.len() as u64 > limit {
        return Err(InputError::TooLarge { size: None, limit });
    }
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_directory_a_device_a_missing_file_and_a_big_one_are_named() {
        let dir = tempfile::tempdir().unwrap();
        assert_eq!(read_file(dir.path(), 10), Err(InputError::Directory));
        assert_eq!(
            read_file(&dir.path().join("nothing"), 10),
            Err(InputError::Missing)
        );
        let file = dir.path().join("f");
        std::fs::write(&file, b"0123456789a").unwrap();
        let err = read_file(&file, 10).unwrap_err();
        assert_eq!(
            err,
            InputError::TooLarge {
                size: Some(11),
                limit: 10
            }
        );
        assert_eq!(
            err.to_string(),
            "is 11 bytes, more than the 10 bytes a file of its kind may hold"
        );
        assert_eq!(read_file(&file, 11).unwrap(), b"0123456789a");
        #[cfg(unix)]
        {
            let zero = Path::new("/dev/zero");
            assert_eq!(
                read_file(zero, 1 << 30),
                Err(InputError::Special("a character device"))
            );
            assert_eq!(
                check_file(zero).unwrap_err().to_string(),
                "is a character device, not a regular file"
            );
        }
        assert_eq!(bytes(4 << 30), "4 GiB");
        assert_eq!(bytes(1000), "1000 bytes");
    }

    #[cfg(unix)]
    #[test]
    fn a_pipe_is_read_up_to_the_limit() {
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success());
        let writer = {
            let fifo = fifo.clone();
            // The reader stops at the limit; the writer's broken pipe is expected.
            std::thread::spawn(move || {
                let _ = std::fs::write(fifo, vec![b'x'; 100]);
            })
        };
        let err = read_file(&fifo, 10).unwrap_err();
        writer.join().unwrap();
        assert_eq!(
            err,
            InputError::TooLarge {
                size: None,
                limit: 10
            }
        );
        assert_eq!(
            err.to_string(),
            "is a stream longer than the 10 bytes a file of its kind may hold"
        );
    }
}
