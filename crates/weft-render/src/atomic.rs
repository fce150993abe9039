//! Atomic file writes: readers see the old file or the new one, never a part of either.

use std::io::Write;
use std::path::{Path, PathBuf};

/// Write `bytes` to `path` atomically: into a temporary file in the same directory, which
/// is flushed to disk (fsync) and then renamed over `path`; the directory is synced too, so
/// the rename survives a crash. On error the temporary file is removed and `path` is
/// untouched.
///
/// A `path` that exists and is not a regular file is never replaced: a device, a FIFO or a
/// socket (`-o /dev/null`) is written through, not renamed over (as root, a rename would
/// turn `/dev/null` into a regular file), and a directory is an error.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    write_all_atomic(&[(path, bytes)]).map_err(|(_, e)| e)
}

/// Write several files as one: every regular file is first written to a temporary file
/// beside it and synced, then every device is written through, and only then are the
/// temporaries renamed over their files. A failure before the renames (a full disk, say)
/// leaves every regular file as it was, so a PNG and the EXR beside it stay a pair; the
/// error names the file it happened at.
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<(), (PathBuf, std::io::Error)> {
    let at = |path: &Path| {
        let path = path.to_owned();
        move |e| (path, e)
    };
    let mut staged = Vec::new();
    let mut through = Vec::new();
    for &(path, bytes) in files {
        match std::fs::metadata(path) {
            Ok(meta) if meta.is_dir() => {
                let e =
                    std::io::Error::other(format!("{} is a directory, not a file", path.display()));
                return Err((path.to_owned(), e));
            }
            // A special file: written through; it cannot be replaced atomically anyway.
            Ok(meta) if !meta.is_file() => through.push((path, bytes)),
            _ => staged.push((path, stage(path, bytes).map_err(at(path))?)),
        }
    }
    for (path, bytes) in through {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(at(path))?;
        f.write_all(bytes)
            .and_then(|()| f.flush())
            .map_err(at(path))?;
    }
    for (path, tmp) in staged {
        tmp.persist(path).map_err(|e| (path.to_owned(), e.error))?;
        let dir = folder(path);
        // Make the rename itself durable. Not every platform can open a directory.
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        remove_stale_in(dir, &file_name(path));
    }
    Ok(())
}

fn folder(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// `bytes` in a synced temporary file beside `path`, to be renamed over it.
fn stage(path: &Path, bytes: &[u8]) -> std::io::Result<tempfile::NamedTempFile> {
    // The writer's pid in the name: a temporary left by a killed writer (SIGKILL, a power
    // cut) is recognised and removed by the next write of the same file.
    let prefix = format!(".{}.{}.", file_name(path), std::process::id());
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    // A temporary file is private (0600); the result should be an ordinary file, 0666
    // less the umask, like any file the user's programs create.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut tmp = builder.tempfile_in(folder(path))?;
    tmp.write_all(bytes)?;
    tmp.as_file().sync_all()?;
    Ok(tmp)
}

/// Remove the temporaries `.{name}.{pid}.XXXXXX.tmp` beside `path` (named `name`) whose
/// writer is no longer running (on systems with `/proc`; elsewhere nothing is removed).
/// Hidden files of that exact pattern are ours; a running writer's (another process writing
/// the same file) are left alone. Every atomic write does this after its rename; a file
/// that is not written again (a finished render's checkpoint) needs it called.
pub fn remove_stale_temporaries(path: &Path) {
    remove_stale_in(folder(path), &file_name(path));
}

/// [`remove_stale_temporaries`] of the file `name` in `dir`.
fn remove_stale_in(dir: &Path, name: &str) {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file = entry.file_name();
        let Some(rest) = file
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|r| r.strip_suffix(".tmp"))
        else {
            continue;
        };
        let Some((pid, random)) = rest.split_once('.') else {
            continue;
        };
        let ours = pid.bytes().all(|b| b.is_ascii_digit())
            && !pid.is_empty()
            && random.len() == 6
            && random.bytes().all(|b| b.is_ascii_alphanumeric());
        let alive = proc.join(pid).exists();
        if ours && !alive && entry.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(entry.path());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_the_file_and_leaves_no_temporary_behind() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.bin");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1);
    }

    #[cfg(unix)]
    #[test]
    fn a_special_file_is_written_through_not_replaced() {
        use std::os::unix::fs::FileTypeExt;
        let dir = tempfile::tempdir().unwrap();
        let fifo = dir.path().join("pipe");
        let made = std::process::Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap();
        assert!(made.success(), "mkfifo failed");
        let reader = {
            let fifo = fifo.clone();
            std::thread::spawn(move || std::fs::read(fifo).unwrap())
        };
        write_atomic(&fifo, b"through").unwrap();
        // Checked before the reader is joined: a replaced FIFO would leave it waiting.
        let kind = std::fs::symlink_metadata(&fifo).unwrap().file_type();
        assert!(kind.is_fifo(), "the FIFO was replaced by {kind:?}");
        assert_eq!(reader.join().unwrap(), b"through");
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_killed_writers_temporary_is_removed_by_the_next_write() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.png");
        // Above any pid Linux hands out (pid_max is at most 2^22): a dead writer.
        let dead = dir.path().join(".out.png.99999999.a1B2c3.tmp");
        // pid 1 is always running: another writer still at work.
        let running = dir.path().join(".out.png.1.a1B2c3.tmp");
        // Not ours: another file's temporary, and a user's file of a similar name.
        let other = dir.path().join(".other.png.99999999.a1B2c3.tmp");
        let users = dir.path().join(".out.png.notes.tmp");
        for p in [&dead, &running, &other, &users] {
            std::fs::write(p, b"partial").unwrap();
        }
        write_atomic(&path, b"whole").unwrap();
        assert!(!dead.exists(), "the dead writer's temporary stayed");
        for p in [&running, &other, &users] {
            assert!(p.exists(), "{} was removed", p.display());
        }
    }

    #[test]
    fn a_pair_whose_second_file_fails_leaves_the_first_as_it_was() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("a.png");
        write_atomic(&png, b"old").unwrap();
        let exr = dir.path().join("no/such/dir/a.exr");
        let (at, _) = write_all_atomic(&[(&png, b"new"), (&exr, b"new")]).unwrap_err();
        assert_eq!(at, exr);
        assert_eq!(
            std::fs::read(&png).unwrap(),
            b"old",
            "the first file was replaced"
        );
        let names: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
        assert_eq!(names.len(), 1, "a temporary was left behind: {names:?}");
    }

    #[test]
    fn a_directory_is_an_error_and_stays() {
        let dir = tempfile::tempdir().unwrap();
        assert!(write_atomic(dir.path(), b"x").is_err());
        assert!(dir.path().is_dir());
    }

    #[test]
    fn a_missing_directory_is_an_error_and_writes_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("no/such/dir/a.bin");
        assert!(write_atomic(&path, b"x").is_err());
        assert!(!path.exists());
    }
}
