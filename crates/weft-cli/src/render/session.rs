//! One session of a render: the passes of its plan, with a progress bar, then the
//! images, the checkpoint (kept, removed or left to resume from) and the summary.

use std::time::Duration;

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use weft_render::{Film, PassStats, Region, Renderer};

use crate::render::job::Job;
use crate::render::outputs::write_checkpoint;
use crate::render::passes::{self, Ending, Schedule};
use crate::render::plan::Plan;
use crate::render::setup::Setup;

/// Run the passes of `plan` over `film` (whose figures so far are `totals`) and write what
/// they leave.
pub fn run(
    plan: &Plan,
    setup: &Setup,
    renderer: &Renderer<'_>,
    mut film: Film,
    mut totals: PassStats,
) -> Result<()> {
    let job = &plan.job;
    let budget = plan.budget;
    let outputs = &plan.outputs;
    let checkpoint_path = plan.checkpoint.path.as_deref();
    let region = film.region();
    let (w, h) = setup.settings.resolution;
    let target = job.spp.map_or("no limit".to_owned(), |t| t.to_string());
    let extent = if region == Region::full((w, h)) {
        format!("{w}x{h}")
    } else {
        format!("{w}x{h} (region {region})")
    };
    let budget_text = budget.map_or(String::new(), |b| format!(", budget {b:.1?}"));
    say!("weft: {extent}, target {target} spp{budget_text}");

    let bar = progress_bar(job.spp.is_some());
    let info = job.part_info(setup.part_info());
    let job_text = job.to_toml();
    let write = |job_text: &str, film: &Film, stats: &PassStats| match checkpoint_path {
        Some(path) => write_checkpoint(path, setup.hash, job_text, film, stats),
        None => Ok(()),
    };
    let write_checkpoint = |film: &Film, stats: &PassStats| write(&job_text, film, stats);
    let schedule = Schedule {
        target: job.spp,
        budget,
        preview_every: plan.preview_every,
        checkpoint_every: plan.checkpoint.every,
    };
    let session_start = totals;
    let ending = passes::run(
        renderer,
        &mut film,
        &mut totals,
        &schedule,
        &bar,
        &mut |film| outputs.write(film, &info, false),
        &mut |film, stats| write_checkpoint(film, stats),
    )?;
    bar.finish_and_clear();

    let (lo, hi) = film.spp_range();
    if lo == 0 {
        // Interrupted before the first pass ended: pixels without samples are black, and
        // such an image must not replace an earlier render's images.
        say!(
            "weft: the first pass did not finish, so no image was written (the checkpoint keeps the samples taken)"
        );
    } else {
        outputs.write(&film, &info, true)?;
    }
    let spp = if lo == hi {
        format!("{lo} spp")
    } else {
        format!("{lo} to {hi} spp")
    };
    let added = totals.samples > session_start.samples;
    match (ending, checkpoint_path) {
        (Ending::Done, None) => {}
        (Ending::Done, Some(path)) => {
            if plan.checkpoint.keep {
                write_checkpoint(&film, &totals)?;
                say!("weft: kept the checkpoint {}", path.display());
            } else if !added {
                // A resume of a finished render that took no sample: the checkpoint is
                // still the only record of the render; this session has nothing to
                // replace it with.
                say!(
                    "weft: kept the checkpoint {}: the render was already complete and this session added no samples",
                    path.display()
                );
            } else if path.is_file() {
                // Only a regular file: `--checkpoint /dev/null` must not delete the device.
                std::fs::remove_file(path)
                    .with_context(|| format!("removing the checkpoint {}", path.display()))?;
            }
            // A finished render may never write its checkpoint: the temporaries of one a
            // killed render was writing would stay for good.
            weft_render::remove_stale_temporaries(path);
        }
        (Ending::Budget | Ending::Interrupted, None) => {
            say!(
                "weft: stopped at {spp} (target {target}); no checkpoint was written: -o is a device and no --checkpoint FILE was given, so the render cannot be continued"
            );
        }
        (Ending::Budget | Ending::Interrupted, Some(path)) => {
            let (why, more) = if ending == Ending::Interrupted {
                write_checkpoint(&film, &totals)?;
                ("interrupted", "")
            } else {
                // Record the budget as spent, so a resume without --time goes on to the
                // target instead of rendering the few milliseconds the passes left over.
                let spent = Job {
                    time_budget_ms: Some(totals.time.as_millis().try_into().unwrap_or(u64::MAX)),
                    ..job.clone()
                };
                write(&spent.to_toml(), &film, &totals)?;
                if job.spp.is_some() {
                    (
                        "the time budget is spent",
                        " (to the target; add --time DURATION for another budget)",
                    )
                } else {
                    ("the time budget is spent", " --time DURATION")
                }
            };
            say!(
                "weft: {why} at {spp} (target {target}); checkpoint {}\nweft: to continue: weft render --resume {}{more}",
                path.display(),
                path.display()
            );
        }
    }
    print_summary(&spp, &session_start, &totals);
    Ok(())
}

/// A progress bar towards the sample target, or a spinner when there is none.
fn progress_bar(has_target: bool) -> ProgressBar {
    let bar = ProgressBar::new(0);
    let template = if has_target {
        "{bar:40} {percent:>3}% {msg} {elapsed} eta {eta}"
    } else {
        "{spinner} {msg} {elapsed}"
    };
    bar.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(200));
    bar
}

/// The figures of this session (from `start` to `totals`) on stderr; `spp` is the
/// film's sample count.
fn print_summary(spp: &str, start: &PassStats, totals: &PassStats) {
    let session = PassStats {
        time: totals.time.saturating_sub(start.time),
        samples: totals.samples - start.samples,
        rays: totals.rays - start.rays,
        dropped: totals.dropped - start.dropped,
        aborted: false,
    };
    let secs = session.time.as_secs_f64().max(1e-9);
    say!(
        "weft: {spp}, {:.2} s, {:.3} M samples/s, {:.2} M rays/s, {} rays, {} dropped samples",
        session.time.as_secs_f64(),
        session.samples as f64 / secs / 1e6,
        session.rays as f64 / secs / 1e6,
        session.rays,
        session.dropped
    );
}
