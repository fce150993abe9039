//! The arguments of `weft render`, as clap parses them. Nothing here decides anything:
//! the plan (`plan.rs`) checks them.

use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, Command, FromArgMatches};
use weft_render::{Output, Region, SamplerKind, Strategy, ToneMap};

use crate::render::duration::parse_duration;
use crate::render::tile::{TileSpec, parse_tile};

/// Most worker threads `--threads` accepts: far beyond the cores of any one machine, and
/// short of what the OS can spawn (a huge count used to keep spawning until it failed).
const MAX_THREADS: u64 = 1024;

/// Arguments of `weft render`.
#[derive(Args, Debug)]
pub struct RenderArgs {
    /// Scene file (Mitsuba 3 XML subset, docs/scene-format.md); without it the built-in scene of the six presets is rendered.
    pub scene: Option<PathBuf>,
    /// Set a scene parameter `$NAME` (overrides the file's <default>); repeatable.
    #[arg(short = 'D', value_name = "NAME=VALUE", value_parser = weft_scene::parse_define)]
    pub define: Vec<(String, String)>,
    /// Output path ending in .png or .exr (default weft.png): the PNG and, next to it with the
    /// extension .exr, the linear EXR with per-pixel sample counts (a part `weft merge` can
    /// combine).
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
    #[arg(long, value_name = "X0,Y0,X1,Y1")]
    pub crop: Option<Region>,
    /// Render tile I of N (0-based): the rows [I*h/N, (I+1)*h/N), for splitting a render across
    /// machines; `weft merge` assembles the tiles.
    #[arg(long, value_name = "I/N", value_parser = parse_tile)]
    pub tile: Option<TileSpec>,
    /// Render an independent batch of samples (0: the plain render); `weft merge` combines
    /// batches weighted by their sample counts.
    #[arg(long, value_name = "K")]
    pub seed_offset: Option<u64>,
    /// Worker threads, 1 to 1024 (default: all cores).
    #[arg(long, value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS))]
    pub threads: Option<usize>,
    /// Seed of the random streams (default: the scene file's sampler seed, else 0).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_resolution)]
    pub resolution: Option<(u32, u32)>,
    /// Longest path in bounces, 0 to 1024 (a scene file's max_depth minus one).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=i64::from(weft_scene::UNBOUNDED_DEPTH)))]
    pub max_depth: Option<u32>,
    /// Exposure of the PNG in stops (-64 to 64).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true,
          value_parser = crate::exposure::parse_exposure)]
    pub exposure: f32,
    /// Tone map of the PNG: clamp, reinhard or aces.
    #[arg(long, default_value = "aces")]
    pub tonemap: ToneMap,
    /// What to render (default: the scene file's integrator, else radiance).
    #[arg(long, value_enum)]
    pub output_kind: Option<Output>,
    /// Direct-light estimator (default: mis).
    #[arg(long, value_enum)]
    pub strategy: Option<Strategy>,
    /// Sample numbers (default: the scene file's sampler, else sobol; a file's
    /// `independent` sampler is independent, the stratified kinds sobol).
    #[arg(long, value_enum)]
    pub sampler: Option<SamplerKind>,
    /// Write only the PNG.
    #[arg(long)]
    pub no_exr: bool,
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

impl RenderArgs {
    /// The arguments `weft render` gets with no flags: clap's defaults, so that they
    /// cannot drift from the ones `--help` shows.
    pub fn default_cli() -> RenderArgs {
        let matches = RenderArgs::augment_args(Command::new("render"))
            .try_get_matches_from(["render"])
            .expect("no flags are valid flags");
        RenderArgs::from_arg_matches(&matches).expect("no flags are valid flags")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_flags_give_the_documented_defaults() {
        let args = RenderArgs::default_cli();
        assert_eq!(args.tonemap, ToneMap::Aces);
        assert_eq!(args.checkpoint_every, Duration::from_secs(300));
        assert_eq!(args.exposure, 0.0);
        assert!(args.scene.is_none() && args.output.is_none() && args.spp.is_none());
        assert!(args.define.is_empty() && !args.no_exr && !args.keep_checkpoint);
    }
}
