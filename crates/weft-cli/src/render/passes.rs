//! The pass loop of a progressive render: passes sized to the time budget and to the
//! preview and checkpoint intervals, stopping at the sample target, at the end of the
//! budget or on an interrupt.

use std::sync::atomic::Ordering;
use std::time::{Duration, Instant};

use anyhow::Result;
use indicatif::ProgressBar;
use weft_render::{Film, PassStats, Renderer};

use crate::render::signals;

/// When to stop and when to write.
#[derive(Clone, Copy, Debug)]
pub struct Schedule {
    /// Samples per pixel to reach; none: until the budget is spent.
    pub target: Option<u32>,
    /// Render time left; none: no limit.
    pub budget: Option<Duration>,
    /// Rewrite the images this often (after a pass).
    pub preview_every: Option<Duration>,
    /// Write a checkpoint this often (after a pass).
    pub checkpoint_every: Duration,
}

/// Why the passes stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Ending {
    /// Every pixel has the target sample count.
    Done,
    /// The time budget is spent.
    Budget,
    /// A signal asked to stop.
    Interrupted,
}

/// The longest a pass should take when nothing asks for shorter ones: an interrupt waits
/// for the pass in flight, so passes stay short.
const LONGEST_PASS: f64 = 5.0;

/// How often progress is logged when there is no progress bar.
const LOG_EVERY: Duration = Duration::from_secs(10);

/// Samples per pixel for the next pass: as many as fit in `pass_time` (at `secs_per_spp`,
/// the rate of the last pass), at least 1. With a budget, also no more than the budget
/// has left and at most twice the last pass (the rate drifts, and a budget should not be
/// overrun on a guess); None when not even one more sample fits.
pub fn next_step(
    last_step: u32,
    secs_per_spp: Option<f64>,
    pass_time: f64,
    remaining: Option<f64>,
) -> Option<u32> {
    let Some(rate) = secs_per_spp.filter(|r| *r > 0.0) else {
        return Some(1);
    };
    let fit = (pass_time / rate).min(u32::MAX as f64);
    let Some(left) = remaining else {
        return Some((fit.floor() as u32).max(1));
    };
    if left < rate {
        return None;
    }
    let most = last_step.saturating_mul(2).max(1);
    Some(((fit.min(left / rate)).floor() as u32).clamp(1, most))
}

/// Run passes over `film` until the schedule says stop. `preview` is called when a preview
/// is due and `checkpoint` when a checkpoint is, both between passes; their failures are
/// warnings, not the end of the render. `totals` gathers the passes' figures.
pub fn run(
    renderer: &Renderer<'_>,
    film: &mut Film,
    totals: &mut PassStats,
    schedule: &Schedule,
    bar: &ProgressBar,
    preview: &mut dyn FnMut(&Film) -> Result<()>,
    checkpoint: &mut dyn FnMut(&Film, &PassStats) -> Result<()>,
) -> Result<Ending> {
    let start = Instant::now();
    let (mut last_preview, mut last_checkpoint, mut last_log) = (start, start, start);
    let mut pass_time = LONGEST_PASS;
    for every in [schedule.preview_every, Some(schedule.checkpoint_every)]
        .into_iter()
        .flatten()
    {
        pass_time = pass_time.min(every.as_secs_f64());
    }
    let mut step = 0u32;
    let mut rate: Option<f64> = None;
    let bar_shown = !bar.is_hidden();
    loop {
        let (lo, hi) = film.spp_range();
        if schedule.target.is_some_and(|t| lo >= t) {
            return Ok(Ending::Done);
        }
        if signals::STOP.load(Ordering::SeqCst) {
            return Ok(Ending::Interrupted);
        }
        let remaining = schedule
            .budget
            .map(|b| b.saturating_sub(start.elapsed()).as_secs_f64());
        // Every render gets one pass, however small its budget.
        let first = lo == 0;
        let step_now = match next_step(step, rate, pass_time, remaining) {
            Some(s) => s,
            None if first => 1,
            None => return Ok(Ending::Budget),
        };
        if !first && remaining.is_some_and(|r| r <= 0.0) {
            return Ok(Ending::Budget);
        }
        step = step_now;
        let mut next = lo.saturating_add(step).max(hi);
        if let Some(t) = schedule.target {
            next = next.min(t);
        }
        let added = next - lo;
        let pass = renderer.pass(film, next, &signals::ABORT, &|done, total| {
            if let Some(t) = schedule.target {
                let pos = lo as u64 * total + added as u64 * done;
                bar.set_length(t as u64 * total);
                bar.set_position(pos);
            }
        })?;
        totals.add(&pass);
        if pass.aborted {
            return Ok(Ending::Interrupted);
        }
        if added > 0 {
            rate = Some(pass.time.as_secs_f64() / added as f64);
        }
        let now = Instant::now();
        if bar_shown {
            bar.set_message(format!("{next} spp"));
        } else if now - last_log >= LOG_EVERY {
            // No progress bar (a batch job's log): a line now and then instead.
            say!("weft: {next} spp after {:.1?} of rendering", totals.time);
            last_log = now;
        }
        if schedule
            .preview_every
            .is_some_and(|every| now - last_preview >= every)
        {
            // A failed preview (a full disk, say) must not end a long render: warn, go on.
            if let Err(e) = preview(film) {
                bar.suspend(|| {
                    say!(
                        "weft: warning: the preview was not written: {}",
                        crate::stderr::report(&e)
                    )
                });
            }
            last_preview = now;
        }
        if now - last_checkpoint >= schedule.checkpoint_every {
            if let Err(e) = checkpoint(film, totals) {
                bar.suspend(|| {
                    say!(
                        "weft: warning: the checkpoint was not written: {}; the last one stays",
                        crate::stderr::report(&e)
                    )
                });
            }
            last_checkpoint = now;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_pass_is_one_sample() {
        assert_eq!(next_step(0, None, 5.0, Some(0.0)), Some(1));
    }

    #[test]
    fn passes_fill_the_pass_time() {
        // 0.1 s per sample: 50 fit in 5 s, whatever the last pass was.
        assert_eq!(next_step(1, Some(0.1), 5.0, None), Some(50));
        assert_eq!(next_step(64, Some(0.1), 5.0, None), Some(50));
        // Slow samples: still one per pass.
        assert_eq!(next_step(1, Some(20.0), 5.0, None), Some(1));
    }

    #[test]
    fn with_a_budget_passes_grow_at_most_twofold() {
        assert_eq!(next_step(4, Some(0.1), 5.0, Some(100.0)), Some(8));
        assert_eq!(next_step(64, Some(0.1), 5.0, Some(100.0)), Some(50));
    }

    #[test]
    fn the_budget_caps_the_pass_and_ends_the_render() {
        assert_eq!(next_step(64, Some(0.1), 5.0, Some(1.25)), Some(12));
        assert_eq!(next_step(64, Some(0.1), 5.0, Some(0.05)), None);
    }
}
