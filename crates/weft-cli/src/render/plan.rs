//! The plan of a render: what to render and how far (the job a checkpoint records), where
//! the images and the checkpoint go and when, and the time this session may spend. It
//! holds no clap types. [`Plan::fresh`] builds it from the arguments of a new render,
//! `resume.rs` from a checkpoint and the flags a resume may change; both check every flag
//! before the first pass.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Result, bail};
use weft_render::Region;

use crate::files::{Role, check_writable, is_checkpoint, is_special, refuse_clashes};
use crate::render::args::RenderArgs;
use crate::render::job::Job;
use crate::render::memory;
use crate::render::outputs::Outputs;
use crate::render::setup::Setup;

/// A render, checked and ready to run.
pub struct Plan {
    /// What to render and how far, as the checkpoint records it.
    pub job: Job,
    /// Render time this session may spend; none: no limit.
    pub budget: Option<Duration>,
    /// The images.
    pub outputs: Outputs,
    /// Where and when the checkpoint is written.
    pub checkpoint: CheckpointPolicy,
    /// Rewrite the images after a pass when this long has passed.
    pub preview_every: Option<Duration>,
    /// Worker threads; none: all cores.
    pub threads: Option<usize>,
}

/// Where and when a render writes its checkpoint.
pub struct CheckpointPolicy {
    /// The checkpoint file; none when `-o` is a device and no `--checkpoint` was given
    /// (nothing is written beside a device).
    pub path: Option<PathBuf>,
    /// Write it after a pass when this long has passed (zero: after every pass).
    pub every: Duration,
    /// Keep it when the render completes.
    pub keep: bool,
}

impl CheckpointPolicy {
    /// The checkpoint `path`, written and kept as `--checkpoint-every` and
    /// `--keep-checkpoint` say.
    pub fn new(path: Option<PathBuf>, args: &RenderArgs) -> CheckpointPolicy {
        CheckpointPolicy {
            path,
            every: args.checkpoint_every,
            keep: args.keep_checkpoint,
        }
    }
}

impl Plan {
    /// The plan of a new render, and its scene: the flags are checked, then the scene is
    /// loaded, whose image size and sample count complete the plan (the region of
    /// `--crop` or `--tile`, the default target).
    pub fn fresh(args: &RenderArgs) -> Result<(Plan, Setup)> {
        if args.spp == Some(0) {
            bail!("--spp must be at least 1");
        }
        if args.threads == Some(0) {
            bail!("--threads must be at least 1");
        }
        if args.crop.is_some() && args.tile.is_some() {
            bail!("give --crop or --tile, not both");
        }
        let mut job = Job {
            version: env!("CARGO_PKG_VERSION").to_owned(),
            scene: args.scene.as_deref().map(absolute),
            defines: args.define.clone(),
            resolution: args.resolution,
            max_depth: args.max_depth,
            seed: args.seed,
            seed_offset: args.seed_offset.unwrap_or(0),
            output_kind: args.output_kind.map(|k| k.to_string()),
            strategy: args.strategy.map(|s| s.to_string()),
            sampler: args.sampler.map(|s| s.to_string()),
            // Set below, once the scene gives the image size.
            region: (0, 0, 0, 0),
            whole: None,
            tile: args.tile.map(|t| (t.index, t.count)),
            spp: args.spp,
            time_budget_ms: args
                .time
                .map(|t| t.as_millis().try_into().unwrap_or(u64::MAX)),
            // Absolute, so that a resume from another directory writes to the same place.
            output: absolute(args.output.as_deref().unwrap_or(Path::new("weft.png"))),
        };
        let outputs = outputs(&job.output, args)?;
        let setup = Setup::new(&job)?;
        // Without --spp, the scene's sample count is the target, unless a budget alone is given.
        if job.spp.is_none() && job.time_budget_ms.is_none() {
            job.spp = Some(setup.settings.spp);
        }
        let region = region(args, setup.settings.resolution)?;
        job.region = (region.x0, region.y0, region.x1, region.y1);
        // A crop's parts are parts of the crop; a tile's, like a full render's, of the image.
        let whole = args.crop.unwrap_or(Region::full(setup.settings.resolution));
        job.whole = Some((whole.x0, whole.y0, whole.x1, whole.y1));
        if let Some(available) = memory::available() {
            let (w, h) = setup.settings.resolution;
            let source = match (&args.resolution, &args.scene) {
                (Some(_), _) => "--resolution".to_owned(),
                (None, Some(scene)) => {
                    format!("the <film> width and height in {}", scene.display())
                }
                (None, None) => "the default scene".to_owned(),
            };
            let what = if region == Region::full((w, h)) {
                format!("{w}x{h} (from {source})")
            } else {
                format!("the region {region} of {w}x{h} (from {source})")
            };
            let channels = weft_render::channel_names(&setup.settings.channels).len();
            memory::check(&what, region.area(), channels, available)?;
        }
        // Beside a device (`-o /dev/null`) there is no place for a checkpoint.
        let beside = (!is_special(&job.output)).then(|| job.output.with_extension("ckpt"));
        let checkpoint = CheckpointPolicy::new(args.checkpoint.clone().or(beside), args);
        let mut outputs_and_checkpoint = outputs.roles();
        if let Some(path) = &checkpoint.path {
            outputs_and_checkpoint.push(Role::new("the checkpoint", path));
        }
        refuse_clashes(&setup.input_roles(), &outputs_and_checkpoint)?;
        for out in &outputs_and_checkpoint {
            check_writable(&out.role, out.path)?;
        }
        if let Some(path) = checkpoint.path.as_deref().filter(|p| is_checkpoint(p)) {
            say!(
                "weft: warning: {} is the checkpoint of an earlier render; this one replaces it (continue that one with --resume {0})",
                path.display()
            );
        }
        let plan = Plan {
            job,
            budget: args.time,
            outputs,
            checkpoint,
            preview_every: args.preview_every,
            threads: args.threads,
        };
        Ok((plan, setup))
    }
}

/// The pixels `--crop` or `--tile` select in an image of `(w, h)`, else all of them.
fn region(args: &RenderArgs, (w, h): (u32, u32)) -> Result<Region> {
    if let Some(c) = args.crop {
        if !c.fits((w, h)) {
            bail!("--crop {c} is not inside the {w}x{h} image");
        }
        Ok(c)
    } else if let Some(t) = args.tile {
        t.band((w, h))
            .map_err(|e| anyhow::anyhow!("--tile {t}: {e}"))
    } else {
        Ok(Region::full((w, h)))
    }
}

/// The images of `-o output`, as `--no-exr`, `--exposure` and `--tonemap` say.
pub fn outputs(output: &Path, args: &RenderArgs) -> Result<Outputs> {
    Outputs::new(output, !args.no_exr, args.exposure, args.tonemap)
}

/// `path` made absolute (so a resume from elsewhere finds it), or as it is if that fails.
pub fn absolute(path: &Path) -> PathBuf {
    std::path::absolute(path).unwrap_or_else(|_| path.to_owned())
}
