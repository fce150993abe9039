//! What a render leaves on disk: the PNG, the EXR part and the checkpoint. Every write is
//! atomic (the library writes a temporary file and renames it), and the PNG and EXR are
//! written as one.

use std::path::{Path, PathBuf};

use crate::files::Role;
use anyhow::{Context, Result, bail};
use weft_render::{CheckpointRef, Film, Part, PartInfo, PassStats, ToneMap};

/// Where a render's images go, and how the PNG is tone mapped.
pub struct Outputs {
    png: PathBuf,
    exr: Option<PathBuf>,
    exposure: f32,
    tonemap: ToneMap,
}

impl Outputs {
    /// The PNG for `-o out` and, with `exr`, the EXR beside it; the directory must exist.
    /// A device or another special file `out` takes the PNG and gets no EXR.
    /// The PNG gets `exposure` (in stops) and `tonemap`.
    pub fn new(out: &Path, exr: bool, exposure: f32, tonemap: ToneMap) -> Result<Outputs> {
        let ext = |name: &str| {
            out.extension()
                .is_some_and(|e| e.eq_ignore_ascii_case(name))
        };
        let is_exr = ext("exr");
        // A device (`-o /dev/null`) has no extension to go by; any other name must say
        // what it holds, or a viewer would take the PNG bytes for a JPEG or a TGA.
        let special = crate::files::is_special(out);
        if !is_exr && !ext("png") && !special {
            bail!(
                "-o {}: weft writes a PNG and an EXR, so the name must end in .png (the EXR goes beside it) or .exr (the PNG goes beside it)",
                out.display()
            );
        }
        let png = if is_exr && !special {
            out.with_extension("png")
        } else {
            out.to_owned()
        };
        if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                bail!("output directory {} does not exist", dir.display());
            }
        }
        // A device takes the PNG; nothing is written beside it (`-o /dev/null` must not
        // leave a regular `/dev/null.exr`).
        let exr = (exr && !special).then(|| out.with_extension("exr"));
        Ok(Outputs {
            png,
            exr,
            exposure,
            tonemap,
        })
    }

    /// The PNG and the EXR in their roles, for [`crate::files::refuse_clashes`].
    pub fn roles(&self) -> Vec<Role<'_>> {
        let mut roles = vec![Role::new("the PNG", &self.png)];
        if let Some(exr) = &self.exr {
            roles.push(Role::new("the EXR", exr));
        }
        roles
    }

    /// Write the film's image, the PNG and the EXR as one (atomically, see
    /// [`weft_render::write_all_atomic`]: if either cannot be written, both stay as they
    /// were, so a full disk cannot leave a new PNG beside an old EXR); `last` says so on
    /// stderr.
    pub fn write(&self, film: &Film, info: &PartInfo, last: bool) -> Result<()> {
        let png = film
            .image()
            .png_bytes(self.exposure, self.tonemap)
            .with_context(|| format!("encoding {}", self.png.display()))?;
        let mut files = vec![(self.png.as_path(), png.as_slice())];
        let exr_bytes;
        if let Some(exr) = &self.exr {
            exr_bytes = Part::from_film(film, info.clone())
                .to_exr_bytes()
                .with_context(|| format!("encoding {}", exr.display()))?;
            files.push((exr.as_path(), exr_bytes.as_slice()));
        }
        weft_render::write_all_atomic(&files).map_err(|(path, e)| {
            anyhow::Error::new(e).context(format!("writing {}", path.display()))
        })?;
        if last {
            say!("weft: wrote {}", self.png.display());
            if let Some(exr) = &self.exr {
                say!("weft: wrote {}", exr.display());
            }
        }
        Ok(())
    }
}

/// Write the checkpoint `path`: the film and figures so far, the job (as TOML) that
/// continues them, and the scene hash a resume checks.
pub fn write_checkpoint(
    path: &Path,
    scene_hash: [u8; 16],
    job: &str,
    film: &Film,
    stats: &PassStats,
) -> Result<()> {
    CheckpointRef {
        scene_hash,
        job,
        film,
        stats: *stats,
    }
    .write(path)?;
    Ok(())
}
