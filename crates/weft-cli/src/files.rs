//! The files a command reads and writes, checked against each other before any work: an
//! output that is one of the inputs (or another output) would destroy it.

use std::path::{Path, PathBuf};

use anyhow::{Result, bail};

/// A file a command reads or writes, and the role it plays, for messages ("the scene",
/// "the PNG").
pub struct Role<'a> {
    /// What the file is to the command.
    pub role: String,
    /// The path as given.
    pub path: &'a Path,
}

impl<'a> Role<'a> {
    /// The file `path` in the role `role`.
    pub fn new(role: impl Into<String>, path: &'a Path) -> Role<'a> {
        Role {
            role: role.into(),
            path,
        }
    }
}

/// An error naming both roles when an output is one of the inputs or when two outputs are
/// the same file. Files that exist are compared by identity (device and inode: a hard link
/// or another spelling is the same file); files that do not, by their path made absolute
/// with the folder's symbolic links resolved.
pub fn refuse_clashes(inputs: &[Role<'_>], outputs: &[Role<'_>]) -> Result<()> {
    for (i, out) in outputs.iter().enumerate() {
        let others = inputs.iter().chain(&outputs[..i]);
        if let Some(other) = others.into_iter().find(|o| same_file(o.path, out.path)) {
            bail!(
                "{} {} is also {} {}: writing it would destroy it; choose another path",
                out.role,
                out.path.display(),
                other.role,
                other.path.display()
            );
        }
    }
    Ok(())
}

/// An error when an output is an input or another output, or cannot be written.
pub fn check_outputs(inputs: &[Role<'_>], outputs: &[Role<'_>]) -> Result<()> {
    refuse_clashes(inputs, outputs)?;
    for out in outputs {
        check_writable(&out.role, out.path)?;
    }
    Ok(())
}

/// An error unless a file can be written at `path` (in the role `role`): its folder must
/// exist and take new files, and `path` must not be a folder. Checked before the work, so
/// that a bad path is not found only when the result is written. A device or another
/// special file that exists is written through and not probed.
pub fn check_writable(role: &str, path: &Path) -> Result<()> {
    match std::fs::metadata(path) {
        Ok(m) if m.is_dir() => bail!("{role} {} is a directory, not a file", path.display()),
        Ok(m) if !m.is_file() => return Ok(()),
        _ => {}
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        let what = if dir.exists() {
            "is not a directory"
        } else {
            "does not exist"
        };
        bail!(
            "{role} {}: its directory {} {what}",
            path.display(),
            dir.display()
        );
    }
    // Permissions alone do not tell (root passes them; a read-only mount does not show in
    // them): create and remove a temporary file where the result will go, as the atomic
    // write will.
    let probe = dir.join(format!(".weft-probe.{}.tmp", std::process::id()));
    let created = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe);
    if let Err(e) = created {
        if e.kind() == std::io::ErrorKind::AlreadyExists {
            return Ok(());
        }
        bail!(
            "{role} {} cannot be written: its directory {} takes no new files ({})",
            path.display(),
            dir.display(),
            weft_render::input::os_text(&e)
        );
    }
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Whether `path` exists and is neither a regular file nor a folder: a device, a FIFO or a
/// socket, which an output is written through.
pub fn is_special(path: &Path) -> bool {
    std::fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// An error unless `path` is a regular file or a pipe (in the role `role`), saying what
/// it is instead: missing, a directory, or a device or other special file.
pub fn check_readable(role: &str, path: &Path) -> Result<()> {
    match weft_render::input::check_file(path) {
        Ok(()) => Ok(()),
        Err(e) => bail!("{role} {} {e}", path.display()),
    }
}

/// Whether `a` and `b` name the same file.
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(ma), Ok(mb)) => identity(&ma) == identity(&mb),
        (Err(_), Err(_)) => resolved(a) == resolved(b),
        _ => false,
    }
}

#[cfg(unix)]
fn identity(m: &std::fs::Metadata) -> (u64, u64) {
    use std::os::unix::fs::MetadataExt;
    (m.dev(), m.ino())
}

#[cfg(not(unix))]
fn identity(m: &std::fs::Metadata) -> (u64, u64) {
    (m.len(), 0)
}

/// A path that does not exist, absolute, its folder's links resolved where it exists.
fn resolved(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    match (abs.parent(), abs.file_name()) {
        (Some(dir), Some(name)) => dir
            .canonicalize()
            .map_or_else(|_| abs.clone(), |d| d.join(name)),
        _ => abs,
    }
}

/// Whether `path` is a file that begins as a weft checkpoint does.
pub fn is_checkpoint(path: &Path) -> bool {
    use std::io::Read;
    let mut magic = [0u8; 8];
    path.is_file()
        && std::fs::File::open(path)
            .and_then(|mut f| f.read_exact(&mut magic))
            .is_ok_and(|()| magic == weft_render::CHECKPOINT_MAGIC)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_under_two_spellings_is_one_file() {
        let dir = std::env::temp_dir().join(format!("weft-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.xml");
        std::fs::write(&a, "x").unwrap();
        assert!(same_file(&a, &dir.join(".").join("a.xml")));
        assert!(!same_file(&a, &dir.join("b.xml")));
        assert!(same_file(&dir.join("c.png"), &dir.join(".").join("c.png")));
        assert!(!is_checkpoint(&a));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
