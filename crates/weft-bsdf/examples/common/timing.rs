//! What the timing examples (`eval_throughput`, `sample_throughput`) share: the thread's
//! own CPU time, and the instruction set named on the command line.

use std::time::Instant;
use weft_bsdf::SimdLevel;

/// Nanoseconds this thread has run on a CPU, when the system says (Linux:
/// `/proc/thread-self/schedstat`, which other processes do not inflate; they still slow
/// it through shared caches and clocks).
fn cpu_ns() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    text.split_whitespace().next()?.parse().ok()
}

/// Runs `f` and returns its time in nanoseconds, which clock gave it (`"CPU"`, or
/// `"wall"` where the system gives no CPU time), and what `f` returned.
pub fn timed<R>(f: impl FnOnce() -> R) -> (f64, &'static str, R) {
    let (start, cpu_start) = (Instant::now(), cpu_ns());
    let r = f();
    match (cpu_start, cpu_ns()) {
        (Some(a), Some(b)) => ((b - a) as f64, "CPU", r),
        _ => (start.elapsed().as_secs_f64() * 1e9, "wall", r),
    }
}

/// The instruction set named by command-line argument `n` (`avx512`, `avx2`, `wide8`,
/// `scalar`), or the widest the processor has when there is none; an error saying what
/// is wrong for a name that is unknown or that this processor lacks.
pub fn level_arg(n: usize) -> Result<SimdLevel, String> {
    let Some(name) = std::env::args().nth(n) else {
        return Ok(SimdLevel::best());
    };
    match SimdLevel::ALL.into_iter().find(|l| l.name() == name) {
        Some(l) if l.is_available() => Ok(l),
        Some(_) => Err(format!("this processor does not have {name}")),
        None => Err(format!(
            "unknown level {name:?}: avx512, avx2, wide8 or scalar"
        )),
    }
}
