//! A render job: what `weft render` was asked to render and how far, as recorded in a
//! checkpoint so that `--resume` can set up exactly the same render.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use weft_render::{PartInfo, Region};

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
    /// `--sampler`, by name (none in checkpoints of weft before samplers: the scene's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampler: Option<String>,
    /// The pixels rendered (from `--crop` or `--tile`, else the whole image).
    pub region: (u32, u32, u32, u32),
    /// The region the render's parts belong to, which holds `region`: the whole image for
    /// a tile or a full render, the crop for a crop. The EXR records it so that `weft merge`
    /// knows which pixels the parts must cover. None in checkpoints of weft before it was
    /// recorded (their parts do not record it either).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whole: Option<(u32, u32, u32, u32)>,
    /// `--tile I/N` as `(I, N)`: `region` is band I of N of `whole`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tile: Option<(u32, u32)>,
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

    /// The region the render's parts belong to ([`Job::whole`]) as a [`Region`].
    pub fn whole(&self) -> Option<Region> {
        self.whole.map(|(x0, y0, x1, y1)| Region { x0, y0, x1, y1 })
    }

    /// What the render's images are a part of: `info` (the scene's) with the region the
    /// job covers and, for a tile, which tile it is.
    pub fn part_info(&self, info: PartInfo) -> PartInfo {
        PartInfo {
            whole: self.whole(),
            tile: self.tile,
            ..info
        }
    }

    /// An error unless `whole` fits the image of `resolution` and holds `region`, and a
    /// tile's region is its band of `whole` (a checkpoint could say otherwise).
    pub fn check_whole(&self, resolution: (u32, u32)) -> Result<(), String> {
        let region = self.region();
        let Some(whole) = self.whole() else {
            return match self.tile {
                Some(_) => Err("it names a tile but not the region it is a tile of".into()),
                None => Ok(()),
            };
        };
        if !whole.fits(resolution) || !whole.contains(&region) {
            return Err(format!(
                "its whole {whole} does not hold its region {region} inside the {}x{} image",
                resolution.0, resolution.1
            ));
        }
        if let Some((i, n)) = self.tile {
            if whole.band(i, n) != Some(region) {
                return Err(format!(
                    "its region {region} is not tile {i}/{n} of {whole}"
                ));
            }
        }
        Ok(())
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

#[cfg(test)]
mod tests {
    use super::*;
    use weft_render::{Output, Strategy};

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
            whole: Some((0, 0, 64, 48)),
            tile: Some((1, 3)),
            spp: Some(128),
            time_budget_ms: Some(90_000),
            output: "out/x.exr".into(),
            ..Default::default()
        };
        let back = Job::from_toml(&job.to_toml(), Path::new("x.ckpt")).unwrap();
        assert_eq!(back, job);
        assert_eq!(job.check_whole((64, 48)), Ok(()));
        // A job of a weft that did not record the whole reads as none.
        let older: String = job
            .to_toml()
            .lines()
            .filter(|l| !l.starts_with("whole") && !l.starts_with("tile"))
            .map(|l| format!("{l}\n"))
            .collect();
        let back = Job::from_toml(&older, Path::new("x.ckpt")).unwrap();
        assert_eq!((back.whole, back.tile), (None, None));
    }

    #[test]
    fn a_whole_that_does_not_fit_the_region_is_refused() {
        let job = |whole, tile| Job {
            region: (0, 16, 64, 32),
            whole,
            tile,
            ..Default::default()
        };
        assert_eq!(
            job(Some((0, 0, 64, 20)), None).check_whole((64, 48)),
            Err(
                "its whole 0,0,64,20 does not hold its region 0,16,64,32 inside the 64x48 image"
                    .into()
            )
        );
        assert!(
            job(Some((0, 0, 64, 48)), None)
                .check_whole((64, 40))
                .is_err()
        );
        assert_eq!(
            job(Some((0, 0, 64, 48)), Some((2, 3))).check_whole((64, 48)),
            Err("its region 0,16,64,32 is not tile 2/3 of 0,0,64,48".into())
        );
        assert!(job(None, Some((1, 3))).check_whole((64, 48)).is_err());
        assert_eq!(job(None, None).check_whole((64, 48)), Ok(()));
    }

    #[test]
    // Checkpoints written so far hold these names: they must read back.
    fn jobs_record_outputs_and_strategies_by_these_names() {
        let outputs = [
            (Output::Radiance, "radiance"),
            (Output::Albedo, "albedo"),
            (Output::Normal, "normal"),
            (Output::ThreadDirection, "thread"),
            (Output::Uv, "uv"),
        ];
        for (output, name) in outputs {
            assert_eq!(output.to_string(), name);
            assert_eq!(name.parse::<Output>(), Ok(output));
        }
        let strategies = [
            (Strategy::Mis, "mis"),
            (Strategy::BsdfOnly, "bsdf"),
            (Strategy::LightOnly, "light"),
        ];
        for (strategy, name) in strategies {
            assert_eq!(strategy.to_string(), name);
            assert_eq!(name.parse::<Strategy>(), Ok(strategy));
        }
        assert!("thread-direction".parse::<Output>().is_err());
        assert!("bsdf-only".parse::<Strategy>().is_err());
    }
}
