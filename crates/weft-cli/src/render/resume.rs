//! `weft render --resume`: the plan of a render continued from its checkpoint. The flags
//! that decide the image are refused (the checkpoint records them); the checkpoint must
//! come from this weft version, its scene must hash as it did, and its film must match
//! its job. A new `--spp` or `--time` extends the job.

use std::path::Path;
use std::time::Duration;

use anyhow::{Result, bail};
use weft_render::{Checkpoint, Film, PassStats, Reconstruction};

use crate::files::{Role, check_readable, check_writable, refuse_clashes};
use crate::render::args::RenderArgs;
use crate::render::job::Job;
use crate::render::plan::{self, CheckpointPolicy, Plan, absolute};
use crate::render::setup::Setup;

/// A render continued from a checkpoint: its plan and scene, and the film and figures it
/// goes on from.
pub struct Resumed {
    /// The plan.
    pub plan: Plan,
    /// The scene.
    pub setup: Setup,
    /// The film so far.
    pub film: Film,
    /// The figures so far.
    pub stats: PassStats,
}

/// Continue the render recorded in the checkpoint `path`.
pub fn resume(args: &RenderArgs, path: &Path) -> Result<Resumed> {
    refuse_recorded_flags(args, path)?;
    if args.threads == Some(0) {
        bail!("--threads must be at least 1");
    }
    check_readable("the checkpoint", path)?;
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
    let outputs = plan::outputs(&job.output, args)?;
    let setup = Setup::new(&job)?;
    let (had, wants) = (
        checkpoint.film.reconstruction(),
        setup.settings.filter.reconstruction(),
    );
    if had != wants {
        let how = |r| match r {
            Reconstruction::Pixel => "gives each sample to its own pixel",
            Reconstruction::Splat => "splats each sample onto every pixel its filter reaches",
        };
        bail!(
            "checkpoint {}: its film {}, but this weft's render of {} {} (a checkpoint of a Gaussian filter from a weft before splatting, format version 1 or 2); the two cannot be mixed, so render it afresh",
            path.display(),
            how(had),
            setup.name,
            how(wants)
        );
    }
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
    if let Err(e) = job.check_whole(film.resolution()) {
        bail!("checkpoint {}: {e}", path.display());
    }
    let (lo, hi) = film.spp_range();
    if let Some(spp) = args.spp {
        if spp < hi {
            bail!("--spp {spp} is below the {hi} samples per pixel already taken");
        }
        job.spp = Some(spp);
    }
    let spent = checkpoint.stats.time;
    let budget = budget(&mut job, args.time, spent, path)?;
    let target = job.spp.map_or("no limit".to_owned(), |t| t.to_string());
    say!(
        "weft: resuming {}: {lo} spp taken (target {target}) in {spent:.2?} of rendering",
        path.display()
    );
    let ckpt_out = args.checkpoint.clone().unwrap_or_else(|| path.to_owned());
    // The images must not land on the scene, its files or the checkpoint read; the
    // checkpoint written may be the one read (it is by default), but none of the others.
    let mut inputs = setup.input_roles();
    inputs.push(Role::new("the checkpoint resumed", path));
    refuse_clashes(&inputs, &outputs.roles())?;
    let mut inputs = setup.input_roles();
    inputs.extend(outputs.roles());
    refuse_clashes(&inputs, &[Role::new("the checkpoint", &ckpt_out)])?;
    check_writable("the checkpoint", &ckpt_out)?;
    let path = ckpt_out;
    let plan = Plan {
        job,
        budget,
        outputs,
        checkpoint: CheckpointPolicy::new(Some(path), args),
        preview_every: args.preview_every,
        threads: args.threads,
    };
    Ok(Resumed {
        plan,
        setup,
        film,
        stats: checkpoint.stats,
    })
}

/// An error naming the first flag given that the checkpoint `path` records.
fn refuse_recorded_flags(args: &RenderArgs, path: &Path) -> Result<()> {
    let recorded = [
        (!args.define.is_empty(), "-D"),
        (args.seed.is_some(), "--seed"),
        (args.seed_offset.is_some(), "--seed-offset"),
        (args.resolution.is_some(), "--resolution"),
        (args.max_depth.is_some(), "--max-depth"),
        (args.output_kind.is_some(), "--output-kind"),
        (args.strategy.is_some(), "--strategy"),
        (args.sampler.is_some(), "--sampler"),
        (args.crop.is_some(), "--crop"),
        (args.tile.is_some(), "--tile"),
    ];
    if let Some((_, flag)) = recorded.iter().find(|(given, _)| *given) {
        bail!(
            "{flag} cannot be given with --resume: it is recorded in the checkpoint {}",
            path.display()
        );
    }
    Ok(())
}

/// The render time this session may spend, after `spent` in earlier ones: a new `--time`
/// (`time`), else what is left of the job's budget. Records the change in `job`.
fn budget(
    job: &mut Job,
    time: Option<Duration>,
    spent: Duration,
    path: &Path,
) -> Result<Option<Duration>> {
    Ok(match time {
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
    })
}
