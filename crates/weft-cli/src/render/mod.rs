//! `weft render`: render a scene file or the built-in default scene to PNG and EXR,
//! progressively, with a time budget, previews, checkpoints, resume, crops and tiles.
//!
//! The way through a render, one module each: the arguments ([`args`], clap) become a
//! [`plan::Plan`] (no clap types, every flag checked), built fresh ([`plan`]) or from a
//! checkpoint ([`resume`]); the plan's job loads its scene ([`setup`], which also computes
//! the [`scene_hash`]); a [`session`] runs the [`passes`] and writes the [`outputs`].
//! A checkpoint records the plan's [`job`]; [`signals`] turn SIGINT and SIGTERM into a
//! clean stop.

mod args;
mod duration;
mod job;
mod memory;
mod outputs;
mod passes;
mod plan;
mod resume;
mod scene_hash;
mod session;
mod setup;
mod signals;
mod tile;

use anyhow::{Context, Result};
use weft_render::PassStats;

pub use args::RenderArgs;

use crate::render::plan::Plan;

/// Run `weft render`.
pub fn run(args: &RenderArgs) -> Result<()> {
    // Before the scene loads: a scheduler's SIGTERM during loading must still end in a
    // checkpoint and exit 0 (at 0 samples per pixel), not kill the process.
    signals::install();
    if let Some(checkpoint) = &args.resume {
        let resumed = resume::resume(args, checkpoint)?;
        let renderer = resumed
            .setup
            .renderer(resumed.plan.threads, resumed.film.region())?;
        return session::run(
            &resumed.plan,
            &resumed.setup,
            &renderer,
            resumed.film,
            resumed.stats,
        );
    }
    let (plan, setup) = Plan::fresh(args)?;
    let renderer = setup.renderer(plan.threads, plan.job.region())?;
    let film = renderer
        .film(plan.job.region())
        .context("setting up the film")?;
    session::run(&plan, &setup, &renderer, film, PassStats::default())
}
