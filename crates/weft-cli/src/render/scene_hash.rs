//! The scene hash: what a checkpoint and a part are checked against before a resume or
//! a merge mixes their samples.

use std::path::PathBuf;

use anyhow::{Context, Result};
use weft_render::RenderSettings;

/// A hash of everything a render's pixels depend on, except the seeds: the weft version,
/// the content of every file the scene reads (not their paths, so the scene may move), the
/// `-D` values, and the settings that change pixels (resolution, depths, strategy, output,
/// filter). Tiles rendered on different machines share it; a changed scene does not.
pub fn scene_hash(
    inputs: Option<&[PathBuf]>,
    defines: &[(String, String)],
    settings: &RenderSettings,
) -> Result<[u8; 16]> {
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    let mut field = |bytes: &[u8]| {
        h.update(&(bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    field(b"weft scene hash 1");
    field(env!("CARGO_PKG_VERSION").as_bytes());
    match inputs {
        None => field(b"the built-in default scene"),
        Some(files) => {
            for path in files {
                let bytes = std::fs::read(path)
                    .with_context(|| format!("reading {} to hash the scene", path.display()))?;
                field(&bytes);
            }
        }
    }
    for (name, value) in defines {
        field(format!("{name}={value}").as_bytes());
    }
    let s = settings;
    let pixels = format!(
        "{:?} {} {} {:?} {:?} {:?}",
        s.resolution, s.max_depth, s.rr_depth, s.strategy, s.output, s.filter
    );
    field(pixels.as_bytes());
    Ok(h.digest128().to_le_bytes())
}

/// A hash as lowercase hex.
pub fn hex(hash: &[u8; 16]) -> String {
    hash.iter().map(|b| format!("{b:02x}")).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_hash_changes_with_what_changes_pixels_only() {
        let dir = std::env::temp_dir().join(format!("weft-job-hash-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("scene.xml");
        std::fs::write(&file, "<scene/>").unwrap();
        let files = vec![file.clone()];
        let settings = RenderSettings::default();
        let base = scene_hash(Some(&files), &[], &settings).unwrap();
        // Seeds, sample counts and threads do not change the hash.
        let same = RenderSettings {
            seed: 9,
            seed_offset: 2,
            spp: 1000,
            threads: Some(1),
            ..settings.clone()
        };
        assert_eq!(scene_hash(Some(&files), &[], &same).unwrap(), base);
        let deeper = RenderSettings {
            max_depth: 3,
            ..settings.clone()
        };
        assert_ne!(scene_hash(Some(&files), &[], &deeper).unwrap(), base);
        let defines = [("a".to_owned(), "1".to_owned())];
        assert_ne!(scene_hash(Some(&files), &defines, &settings).unwrap(), base);
        assert_ne!(scene_hash(None, &[], &settings).unwrap(), base);
        std::fs::write(&file, "<scene />").unwrap();
        assert_ne!(scene_hash(Some(&files), &[], &settings).unwrap(), base);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
