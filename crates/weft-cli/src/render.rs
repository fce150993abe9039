//! `weft render`: render a scene file or the built-in default scene to PNG and EXR,
//! progressively, with a time budget, previews, checkpoints, resume, crops and tiles.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use weft_render::{
    Batch, Checkpoint, Output, PartInfo, PassStats, Region, RenderSettings, Renderer, Scene,
    Strategy, ToneMap,
};
use weft_render::{default_scene, default_settings};

use crate::job::{Job, hex, scene_hash};
use crate::parse::{Crop, TileSpec, parse_crop, parse_duration, parse_tile};
use crate::render_job::{Outputs, render_job};

/// Arguments of `weft render`.
#[derive(Args, Debug, Default)]
pub struct RenderArgs {
    /// Scene file (Mitsuba 3 XML subset, docs/scene-format.md); without it the built-in scene of the six presets is rendered.
    pub scene: Option<PathBuf>,
    /// Set a scene parameter `$NAME` (overrides the file's <default>); repeatable.
    #[arg(short = 'D', value_name = "NAME=VALUE", value_parser = weft_scene::parse_define)]
    pub define: Vec<(String, String)>,
    /// Output path (default weft.png): the PNG and, next to it with the extension .exr, the
    /// linear EXR with per-pixel sample counts (a part `weft merge` can combine).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Samples per pixel to reach (default: the scene's). With --time, whichever comes first.
    #[arg(long)]
    pub spp: Option<u32>,
    /// Time budget (e.g. 90s, 30m, 1h30m): stop after the last pass that fits, write the image
    /// and a checkpoint. Alone, it renders until the budget is spent.
    #[arg(long, value_name = "DURATION", value_parser = parse_duration)]
    pub time: Option<Duration>,
    /// Rewrite the output images (atomically) after a pass when this long has passed.
    #[arg(long, value_name = "DURATION", value_parser = parse_duration)]
    pub preview_every: Option<Duration>,
    /// Checkpoint file (default: the output path with the extension .ckpt).
    #[arg(long)]
    pub checkpoint: Option<PathBuf>,
    /// Write the checkpoint after a pass when this long has passed (0s: after every pass).
    #[arg(long, value_name = "DURATION", value_parser = parse_duration, default_value = "5m")]
    pub checkpoint_every: Duration,
    /// Keep the checkpoint when the render completes (to extend it later with --spp).
    #[arg(long)]
    pub keep_checkpoint: bool,
    /// Continue the render recorded in a checkpoint, to its original target.
    #[arg(long, value_name = "CHECKPOINT")]
    pub resume: Option<PathBuf>,
    /// Render only the pixels x0 <= x < x1, y0 <= y < y1.
    #[arg(long, value_name = "X0,Y0,X1,Y1", value_parser = parse_crop)]
    pub crop: Option<Crop>,
    /// Render tile I of N (0-based): the rows [I*h/N, (I+1)*h/N), for splitting a render across
    /// machines; `weft merge` assembles the tiles.
    #[arg(long, value_name = "I/N", value_parser = parse_tile)]
    pub tile: Option<TileSpec>,
    /// Render an independent batch of samples (0: the plain render); `weft merge` combines
    /// batches weighted by their sample counts.
    #[arg(long, value_name = "K")]
    pub seed_offset: Option<u64>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
    /// Seed of the random streams (default: the scene file's sampler seed, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Longest path in bounces.
    #[arg(long)]
    pub max_depth: Option<u32>,
    /// Exposure of the PNG in stops.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Tone map of the PNG: clamp, reinhard or aces.
    #[arg(long, default_value = "aces")]
    pub tonemap: ToneMap,
    /// What to render (default: the scene file's integrator, else radiance).
    #[arg(long, value_enum)]
    pub output_kind: Option<OutputKind>,
    /// Direct-light estimator (default: mis).
    #[arg(long, value_enum)]
    pub strategy: Option<StrategyKind>,
    /// Write only the PNG.
    #[arg(long)]
    pub no_exr: bool,
}

/// Render output selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default, PartialEq, Eq)]
pub enum OutputKind {
    /// Radiance.
    #[default]
    Radiance,
    /// First-hit albedo.
    Albedo,
    /// Shading normals.
    Normal,
    /// Thread direction u.
    Thread,
    /// Texture coordinates.
    Uv,
}

/// Direct-light strategy selectable on the command line.
#[derive(Clone, Copy, Debug, ValueEnum, Default, PartialEq, Eq)]
pub enum StrategyKind {
    /// Multiple importance sampling.
    #[default]
    Mis,
    /// BSDF sampling only.
    Bsdf,
    /// Light sampling only.
    Light,
}

fn parse_resolution(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("'{s}' is not WIDTHxHEIGHT"))?;
    let w: u32 = w
        .trim()
        .parse()
        .map_err(|_| format!("bad width in '{s}'"))?;
    let h: u32 = h
        .trim()
        .parse()
        .map_err(|_| format!("bad height in '{s}'"))?;
    if w == 0 || h == 0 || w > 16384 || h > 16384 {
        return Err(format!(
            "resolution '{s}' must be between 1x1 and 16384x16384"
        ));
    }
    Ok((w, h))
}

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
}

impl Setup {
    /// Load the job's scene and apply its flags.
    fn new(job: &Job) -> Result<Setup> {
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
            settings.output = match OutputKind::from_str(kind, false).map_err(anyhow::Error::msg)? {
                OutputKind::Radiance => Output::Radiance,
                OutputKind::Albedo => Output::Albedo,
                OutputKind::Normal => Output::Normal,
                OutputKind::Thread => Output::ThreadDirection,
                OutputKind::Uv => Output::Uv,
            };
        }
        if let Some(strategy) = &job.strategy {
            settings.strategy =
                match StrategyKind::from_str(strategy, false).map_err(anyhow::Error::msg)? {
                    StrategyKind::Mis => Strategy::Mis,
                    StrategyKind::Bsdf => Strategy::BsdfOnly,
                    StrategyKind::Light => Strategy::LightOnly,
                };
        }
        let hash = scene_hash(inputs.as_deref(), &job.defines, &settings)?;
        let name = job.scene.as_deref().map_or_else(
            || "the default scene".to_owned(),
            |p| p.display().to_string(),
        );
        eprintln!(
            "weft: {name}, {} triangles (BVH {:.2?}, scene {:.2?})",
            scene.triangle_count(),
            scene.bvh.build_time,
            t0.elapsed(),
        );
        Ok(Setup {
            scene,
            settings,
            hash,
            name,
        })
    }

    /// What the parts of this render are parts of.
    pub fn part_info(&self) -> PartInfo {
        PartInfo {
            version: env!("CARGO_PKG_VERSION").to_owned(),
            scene_hash: hex(&self.hash),
            batches: vec![Batch {
                seed: self.settings.seed,
                seed_offset: self.settings.seed_offset,
            }],
        }
    }
}

/// The name clap gives a value of a `ValueEnum`.
fn value_name(v: impl ValueEnum) -> Option<String> {
    v.to_possible_value().map(|p| p.get_name().to_owned())
}

/// Run `weft render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    // Before the scene loads: a scheduler's SIGTERM during loading must still end in a
    // checkpoint and exit 0 (at 0 samples per pixel), not kill the process.
    crate::signals::install();
    if let Some(checkpoint) = &args.resume {
        return resume(args, checkpoint);
    }
    if args.spp == Some(0) {
        bail!("--spp must be at least 1");
    }
    if args.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    if args.crop.is_some() && args.tile.is_some() {
        bail!("give --crop or --tile, not both");
    }
    let scene = args.scene.as_deref().map(absolute);
    let mut job = Job {
        version: env!("CARGO_PKG_VERSION").to_owned(),
        scene,
        defines: args.define.clone(),
        resolution: args.resolution,
        max_depth: args.max_depth,
        seed: args.seed,
        seed_offset: args.seed_offset.unwrap_or(0),
        output_kind: args.output_kind.and_then(value_name),
        strategy: args.strategy.and_then(value_name),
        region: (0, 0, 0, 0),
        spp: args.spp,
        time_budget_ms: args
            .time
            .map(|t| t.as_millis().try_into().unwrap_or(u64::MAX)),
        // Absolute, so that a resume from another directory writes to the same place.
        output: absolute(args.output.as_deref().unwrap_or(Path::new("weft.png"))),
    };
    let outputs = Outputs::new(&job.output, args)?;
    let setup = Setup::new(&job)?;
    let (w, h) = setup.settings.resolution;
    // Without --spp, the scene's sample count is the target, unless a budget alone is given.
    if job.spp.is_none() && job.time_budget_ms.is_none() {
        job.spp = Some(setup.settings.spp);
    }
    let region = if let Some(c) = args.crop {
        let r = Region {
            x0: c.x0,
            y0: c.y0,
            x1: c.x1,
            y1: c.y1,
        };
        if !r.fits((w, h)) {
            bail!("--crop {c} is not inside the {w}x{h} image");
        }
        r
    } else if let Some(t) = args.tile {
        let (y0, y1) = t.rows(h).map_err(|e| anyhow::anyhow!("--tile {t}: {e}"))?;
        Region {
            x0: 0,
            y0,
            x1: w,
            y1,
        }
    } else {
        Region::full((w, h))
    };
    job.region = (region.x0, region.y0, region.x1, region.y1);
    let checkpoint = args
        .checkpoint
        .clone()
        .unwrap_or_else(|| job.output.with_extension("ckpt"));
    if checkpoint.exists() {
        eprintln!(
            "weft: warning: {} is the checkpoint of an earlier render; this one replaces it (continue that one with --resume {0})",
            checkpoint.display()
        );
    }
    let renderer = renderer(&setup, args)?;
    let film = renderer.film(region).context("setting up the film")?;
    let budget = args.time;
    render_job(
        &job,
        &setup,
        &renderer,
        film,
        PassStats::default(),
        budget,
        &outputs,
        &checkpoint,
        args,
    )
}

/// `path` made absolute (so a resume from elsewhere finds it), or as it is if that fails.
fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}

/// The renderer of a setup, with `--threads`.
fn renderer<'s>(setup: &'s Setup, args: &RenderArgs) -> Result<Renderer<'s>> {
    let mut settings = setup.settings.clone();
    if let Some(t) = args.threads {
        settings.threads = Some(t);
    }
    Renderer::new(&setup.scene, &settings).context("setting up the renderer")
}

/// Continue the render recorded in the checkpoint `path`.
fn resume(args: &RenderArgs, path: &Path) -> Result<()> {
    let recorded = [
        (!args.define.is_empty(), "-D"),
        (args.seed.is_some(), "--seed"),
        (args.seed_offset.is_some(), "--seed-offset"),
        (args.resolution.is_some(), "--resolution"),
        (args.max_depth.is_some(), "--max-depth"),
        (args.output_kind.is_some(), "--output-kind"),
        (args.strategy.is_some(), "--strategy"),
        (args.crop.is_some(), "--crop"),
        (args.tile.is_some(), "--tile"),
    ];
    if let Some((_, flag)) = recorded.iter().find(|(given, _)| *given) {
        bail!(
            "{flag} cannot be given with --resume: it is recorded in the checkpoint {}",
            path.display()
        );
    }
    if args.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    let checkpoint = Checkpoint::read(path)?;
    let mut job = Job::from_toml(&checkpoint.job, path)?;
    let version = env!("CARGO_PKG_VERSION");
    if job.version != version {
        bail!(
            "checkpoint {}: written by weft {}, but this is weft {version}; resume it with the version that started it",
            path.display(),
            job.version
        );
    }
    if let Some(scene) = &args.scene {
        job.scene = Some(absolute(scene));
    }
    if let Some(o) = &args.output {
        job.output = absolute(o);
    }
    let outputs = Outputs::new(&job.output, args)?;
    let setup = Setup::new(&job)?;
    if setup.hash != checkpoint.scene_hash {
        bail!(
            "checkpoint {}: the scene has changed since the checkpoint was written ({}: a file it reads, a -D value or a setting that changes pixels is different); resuming would mix two different images, so render it afresh or restore the scene",
            path.display(),
            setup.name
        );
    }
    let film = checkpoint.film;
    if film.region() != job.region() || film.resolution() != setup.settings.resolution {
        bail!(
            "checkpoint {}: its film ({:?}, region {}) does not match its job",
            path.display(),
            film.resolution(),
            film.region()
        );
    }
    let (lo, hi) = film.spp_range();
    if let Some(spp) = args.spp {
        if spp < hi {
            bail!("--spp {spp} is below the {hi} samples per pixel already taken");
        }
        job.spp = Some(spp);
    }
    let spent = checkpoint.stats.time;
    let budget = match args.time {
        Some(t) => {
            job.time_budget_ms = Some((spent + t).as_millis().try_into().unwrap_or(u64::MAX));
            Some(t)
        }
        None => match job.time_budget_ms.map(Duration::from_millis) {
            // An interrupted render keeps what is left of its budget.
            Some(b) if b > spent => Some(b - spent),
            // A spent budget did its job: go on to the sample target.
            Some(_) if job.spp.is_some() => {
                job.time_budget_ms = None;
                None
            }
            Some(_) => bail!(
                "checkpoint {}: the render had a time budget and no sample target, and the budget is spent; give --time or --spp to render more",
                path.display()
            ),
            None => None,
        },
    };
    let target = job.spp.map_or("no limit".to_owned(), |t| t.to_string());
    eprintln!(
        "weft: resuming {}: {lo} spp taken (target {target}) in {spent:.2?} of rendering",
        path.display()
    );
    let checkpoint_path = args.checkpoint.clone().unwrap_or_else(|| path.to_owned());
    let renderer = renderer(&setup, args)?;
    render_job(
        &job,
        &setup,
        &renderer,
        film,
        checkpoint.stats,
        budget,
        &outputs,
        &checkpoint_path,
        args,
    )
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
    let mut loaded = weft_scene::load_file(path, &options)
        .with_context(|| format!("loading the scene {}", path.display()))?;
    for w in &loaded.warnings {
        eprintln!("weft: warning: {w}");
    }
    if let Some(r) = resolution {
        loaded.set_resolution(r);
    }
    Ok(loaded)
}

impl RenderArgs {
    /// The arguments `weft render` gets with no flags.
    pub fn default_cli() -> RenderArgs {
        RenderArgs {
            tonemap: ToneMap::Aces,
            checkpoint_every: Duration::from_secs(300),
            ..Default::default()
        }
    }
}
