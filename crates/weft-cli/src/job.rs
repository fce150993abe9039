//! A render job: what `weft render` was asked to do, as recorded in a checkpoint so that
//! `--resume` can set up exactly the same render, and the hash of the scene it renders.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use weft_render::{Region, RenderSettings};

/// The flags of a render that decide its pixels, its extent and its goal.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    /// The weft version that started it.
    pub version: String,
    /// The scene file (absolute), or none for the built-in default scene.
    pub scene: Option<PathBuf>,
    /// `-D` parameters, in the order given.
    pub defines: Vec<(String, String)>,
    /// `--resolution`.
    pub resolution: Option<(u32, u32)>,
    /// `--max-depth`.
    pub max_depth: Option<u32>,
    /// `--seed`.
    pub seed: Option<u64>,
    /// `--seed-offset`.
    pub seed_offset: u64,
    /// `--output-kind`, by name.
    pub output_kind: Option<String>,
    /// `--strategy`, by name.
    pub strategy: Option<String>,
    /// The pixels rendered (from `--crop` or `--tile`, else the whole image).
    pub region: (u32, u32, u32, u32),
    /// The sample target; none: until the time budget is spent.
    pub spp: Option<u32>,
    /// The time budget in milliseconds, over all sessions of the job.
    pub time_budget_ms: Option<u64>,
    /// Where the images go.
    pub output: PathBuf,
}

impl Job {
    /// The region as a [`Region`].
    pub fn region(&self) -> Region {
        let (x0, y0, x1, y1) = self.region;
        Region { x0, y0, x1, y1 }
    }

    /// The job as TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a job serialises")
    }

    /// A job from TOML text (read from the checkpoint `path`).
    pub fn from_toml(text: &str, path: &Path) -> Result<Job> {
        toml::from_str(text).with_context(|| {
            format!(
                "checkpoint {}: its job description cannot be read",
                path.display()
            )
        })
    }
}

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
    fn jobs_round_trip_through_toml() {
        let job = Job {
            version: "0.1.0".into(),
            scene: Some("/a/b.xml".into()),
            defines: vec![("fov".into(), "40".into())],
            resolution: Some((64, 48)),
            seed: Some(u64::MAX),
            seed_offset: 3,
            output_kind: Some("albedo".into()),
            region: (0, 16, 64, 32),
            spp: Some(128),
            time_budget_ms: Some(90_000),
            output: "out/x.exr".into(),
            ..Default::default()
        };
        let back = Job::from_toml(&job.to_toml(), Path::new("x.ckpt")).unwrap();
        assert_eq!(back, job);
    }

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
