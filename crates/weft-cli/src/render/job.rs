//! A render job: what `weft render` was asked to render and how far, as recorded in a
//! checkpoint so that `--resume` can set up exactly the same render.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use serde::{Deserialize, Serialize};
use weft_render::Region;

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
            spp: Some(128),
            time_budget_ms: Some(90_000),
            output: "out/x.exr".into(),
            ..Default::default()
        };
        let back = Job::from_toml(&job.to_toml(), Path::new("x.ckpt")).unwrap();
        assert_eq!(back, job);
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
