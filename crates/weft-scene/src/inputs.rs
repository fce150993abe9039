//! The record of the files a load reads, for [`crate::LoadedScene::inputs`].

use std::collections::HashSet;
use std::path::{Path, PathBuf};

/// Every file a load reads, in the order first read, each once. All the loader's reads of
/// the disk go through [`Inputs::read`], so the list cannot miss one.
#[derive(Debug, Default)]
pub(crate) struct Inputs {
    /// The paths as opened, in first-read order.
    paths: Vec<PathBuf>,
    /// The canonical form of each path of `paths`: a file opened twice under different
    /// spellings (`a/./b.obj`, `a/b.obj`) is listed once.
    seen: HashSet<PathBuf>,
}

impl Inputs {
    /// Read the file at `path` with `read`, recording the path first (so a file whose
    /// read fails is listed too; the load then fails anyway).
    pub fn read<'p, T>(&mut self, path: &'p Path, read: impl FnOnce(&'p Path) -> T) -> T {
        let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if self.seen.insert(canonical) {
            self.paths.push(path.to_path_buf());
        }
        read(path)
    }

    /// The paths as opened, in first-read order.
    pub fn into_paths(self) -> Vec<PathBuf> {
        self.paths
    }
}
