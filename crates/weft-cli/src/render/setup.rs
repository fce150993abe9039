//! The scene of a render job, loaded, with the job's flags applied to its settings, and
//! the hash that checkpoints and parts of it carry.

use std::path::{Path, PathBuf};
use std::thread;

use anyhow::{Context, Result};
use weft_render::{
    Batch, PartInfo, Reconstruction, Region, RenderSettings, Renderer, Scene, splat_tile_size,
};
use weft_render::{default_scene, default_settings};

use crate::files::Role;
use crate::render::job::Job;
use crate::render::scene_hash::{LightFields, hex, scene_hash};

/// A scene ready to render, with the settings and the hash its job gives.
pub struct Setup {
    /// The scene.
    pub scene: Scene,
    /// Its settings with the job's flags applied.
    pub settings: RenderSettings,
    /// The scene hash (see [`scene_hash`]).
    pub hash: [u8; 16],
    /// The scene's name in messages.
    pub name: String,
    /// Every file the scene read (none for the default scene).
    pub inputs: Vec<PathBuf>,
}

impl Setup {
    /// Load the job's scene and apply its flags.
    pub fn new(job: &Job) -> Result<Setup> {
        let t0 = std::time::Instant::now();
        let (scene, mut settings, inputs) = match &job.scene {
            Some(path) => {
                let l = load_scene_file(path, &job.defines, job.resolution)?;
                let inputs = l.inputs().to_vec();
                (l.scene, l.settings, Some(inputs))
            }
            None => {
                let mut settings = default_settings();
                if let Some(r) = job.resolution {
                    settings.resolution = r;
                }
                let scene = default_scene().context("building the default scene")?;
                (scene, settings, None)
            }
        };
        if let Some(d) = job.max_depth {
            settings.max_depth = d;
        }
        if let Some(seed) = job.seed {
            settings.seed = seed;
        }
        settings.seed_offset = job.seed_offset;
        if let Some(kind) = &job.output_kind {
            settings.output = kind.parse().map_err(anyhow::Error::msg)?;
        }
        if let Some(strategy) = &job.strategy {
            settings.strategy = strategy.parse().map_err(anyhow::Error::msg)?;
        }
        if let Some(sampler) = &job.sampler {
            settings.sampler = sampler.parse().map_err(anyhow::Error::msg)?;
        }
        let hash = scene_hash(
            inputs.as_deref(),
            &job.defines,
            &settings,
            LightFields::of(&scene),
        )?;
        let inputs = inputs.unwrap_or_default();
        let name = job.scene.as_deref().map_or_else(
            || "the default scene".to_owned(),
            |p| p.display().to_string(),
        );
        let placed = match scene.instance_count() {
            0 => String::new(),
            1 => ", 1 instance".to_owned(),
            n => format!(", {n} instances"),
        };
        say!(
            "weft: {name}, {} triangles{placed} (BVH {:.2?}, scene {:.2?})",
            scene.triangle_count(),
            scene.accel_build_time,
            t0.elapsed(),
        );
        Ok(Setup {
            scene,
            settings,
            hash,
            name,
            inputs,
        })
    }

    /// The renderer of the scene, on `threads` worker threads (none: all cores), for films
    /// of `region`. A splatting film's tiles recompute the samples of a margin around
    /// them, which costs less in large tiles ((64 + 4)^2 / 64^2 = 1.13 for a margin of 2,
    /// 1.06 at 128): its tiles are made as large as `splat_tile_size` allows for the
    /// region and the workers. No pixel depends on the tiling.
    pub fn renderer(&self, threads: Option<usize>, region: Region) -> Result<Renderer<'_>> {
        let mut settings = self.settings.clone();
        if let Some(t) = threads {
            settings.threads = Some(t);
        }
        if settings.filter.reconstruction() == Reconstruction::Splat {
            let workers =
                threads.unwrap_or_else(|| thread::available_parallelism().map_or(1, |n| n.get()));
            let large = splat_tile_size(region.width(), region.height(), workers);
            settings.tile_size = settings.tile_size.max(large);
        }
        Renderer::new(&self.scene, &settings).context("setting up the renderer")
    }

    /// The files the scene read, in their roles, for [`crate::files::refuse_clashes`].
    pub fn input_roles(&self) -> Vec<Role<'_>> {
        self.inputs
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let role = if i == 0 {
                    "the scene"
                } else {
                    "a file the scene reads,"
                };
                Role::new(role, p)
            })
            .collect()
    }

    /// What the parts of this render are parts of, as far as the scene says: the region
    /// they cover is the job's ([`crate::render::job::Job::part_info`]).
    pub fn part_info(&self) -> PartInfo {
        PartInfo {
            version: env!("CARGO_PKG_VERSION").to_owned(),
            scene_hash: hex(&self.hash),
            batches: vec![Batch {
                seed: self.settings.seed,
                seed_offset: self.settings.seed_offset,
            }],
            whole: None,
            tile: None,
        }
    }
}

/// Load a scene file, print its warnings, and apply `--resolution` to its camera.
fn load_scene_file(
    path: &Path,
    defines: &[(String, String)],
    resolution: Option<(u32, u32)>,
) -> Result<weft_scene::LoadedScene> {
    let options = weft_scene::LoadOptions {
        defines: defines.to_vec(),
    };
    let mut loaded = weft_scene::load_file(path, &options).context("loading the scene")?;
    for w in &loaded.warnings {
        say!("weft: warning: {w}");
    }
    if let Some(r) = resolution {
        loaded.set_resolution(r);
    }
    Ok(loaded)
}
