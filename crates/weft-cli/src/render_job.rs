//! Running a render job: the passes, then the images, the checkpoint and the summary.

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use weft_render::{CheckpointRef, Film, Part, PartInfo, PassStats, Region, Renderer};

use crate::job::Job;
use crate::passes::{self, Ending, Schedule};
use crate::render::{RenderArgs, Setup};

/// Run the passes of a job and write what it leaves.
#[allow(clippy::too_many_arguments)]
pub fn render_job(
    job: &Job,
    setup: &Setup,
    renderer: &Renderer<'_>,
    mut film: Film,
    mut totals: PassStats,
    budget: Option<Duration>,
    outputs: &Outputs,
    checkpoint_path: &Path,
    args: &RenderArgs,
) -> Result<()> {
    let region = film.region();
    let (w, h) = setup.settings.resolution;
    let target = job.spp.map_or("no limit".to_owned(), |t| t.to_string());
    let extent = if region == Region::full((w, h)) {
        format!("{w}x{h}")
    } else {
        format!("{w}x{h} (region {region})")
    };
    let budget_text = budget.map_or(String::new(), |b| format!(", budget {b:.1?}"));
    eprintln!("weft: {extent}, target {target} spp{budget_text}");

    let bar = ProgressBar::new(0);
    let template = if job.spp.is_some() {
        "{bar:40} {percent:>3}% {msg} {elapsed} eta {eta}"
    } else {
        "{spinner} {msg} {elapsed}"
    };
    bar.set_style(
        ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.enable_steady_tick(Duration::from_millis(200));

    let info = setup.part_info();
    let job_text = job.to_toml();
    let write = |job_text: &str, film: &Film, stats: &PassStats| -> Result<()> {
        CheckpointRef {
            scene_hash: setup.hash,
            job: job_text,
            film,
            stats: *stats,
        }
        .write(checkpoint_path)?;
        Ok(())
    };
    let write_checkpoint = |film: &Film, stats: &PassStats| write(&job_text, film, stats);
    let schedule = Schedule {
        target: job.spp,
        budget,
        preview_every: args.preview_every,
        checkpoint_every: args.checkpoint_every,
    };
    let session_start = totals;
    let ending = passes::run(
        renderer,
        &mut film,
        &mut totals,
        &schedule,
        &bar,
        &mut |film| outputs.write(film, &info, args, false),
        &mut |film, stats| write_checkpoint(film, stats),
    )?;
    bar.finish_and_clear();

    outputs.write(&film, &info, args, true)?;
    let (lo, hi) = film.spp_range();
    let spp = if lo == hi {
        format!("{lo} spp")
    } else {
        format!("{lo} to {hi} spp")
    };
    match ending {
        Ending::Done => {
            if args.keep_checkpoint {
                write_checkpoint(&film, &totals)?;
                eprintln!("weft: kept the checkpoint {}", checkpoint_path.display());
            } else if checkpoint_path.exists() {
                std::fs::remove_file(checkpoint_path).with_context(|| {
                    format!("removing the checkpoint {}", checkpoint_path.display())
                })?;
            }
        }
        Ending::Budget | Ending::Interrupted => {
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
            eprintln!(
                "weft: {why} at {spp} (target {target}); checkpoint {}\nweft: to continue: weft render --resume {}{more}",
                checkpoint_path.display(),
                checkpoint_path.display()
            );
        }
    }
    let session = PassStats {
        time: totals.time.saturating_sub(session_start.time),
        samples: totals.samples - session_start.samples,
        rays: totals.rays - session_start.rays,
        dropped: totals.dropped - session_start.dropped,
        aborted: false,
    };
    let secs = session.time.as_secs_f64().max(1e-9);
    eprintln!(
        "weft: {spp}, {:.2} s, {:.3} M samples/s, {:.2} M rays/s, {} rays, {} dropped samples",
        session.time.as_secs_f64(),
        session.samples as f64 / secs / 1e6,
        session.rays as f64 / secs / 1e6,
        session.rays,
        session.dropped
    );
    Ok(())
}

/// Where a render's images go.
pub struct Outputs {
    png: PathBuf,
    exr: Option<PathBuf>,
}

impl Outputs {
    /// The PNG and EXR paths for `-o out`; the directory must exist.
    pub fn new(out: &Path, args: &RenderArgs) -> Result<Outputs> {
        let is_exr = out
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
        let png = if is_exr {
            out.with_extension("png")
        } else {
            out.to_owned()
        };
        if let Some(dir) = png.parent().filter(|d| !d.as_os_str().is_empty()) {
            if !dir.is_dir() {
                bail!("output directory {} does not exist", dir.display());
            }
        }
        let exr = (!args.no_exr).then(|| out.with_extension("exr"));
        Ok(Outputs { png, exr })
    }

    /// Write the film's image (atomically); `last` says so on stderr.
    fn write(&self, film: &Film, info: &PartInfo, args: &RenderArgs, last: bool) -> Result<()> {
        film.image()
            .write_png(&self.png, args.exposure, args.tonemap)
            .with_context(|| format!("writing {}", self.png.display()))?;
        if let Some(exr) = &self.exr {
            Part::from_film(film, info.clone())
                .write_exr(exr)
                .with_context(|| format!("writing {}", exr.display()))?;
        }
        if last {
            eprintln!("weft: wrote {}", self.png.display());
            if let Some(exr) = &self.exr {
                eprintln!("weft: wrote {}", exr.display());
            }
        }
        Ok(())
    }
}
