//! Evaluates F for a million random pairs per preset and prints the time per node, for
//! quick comparisons on a busy machine: on Linux the thread's own time on a CPU (from
//! `/proc/thread-self/schedstat`, in nanoseconds), which other processes do not inflate
//! (they still slow it through shared caches and clocks); elsewhere wall time. The
//! criterion bench `benches/eval.rs` gives wall-clock figures for an idle machine.
//!
//! The kernel runs at the widest instruction set the processor has (`SimdLevel::best`);
//! a second argument (`avx512`, `avx2`, `wide8`, `scalar`) picks another, for comparison.
//!
//! `cargo run --release -p weft-bsdf --example eval_throughput [PAIRS] [LEVEL]`

#[path = "common/timing.rs"]
mod timing;

use std::hint::black_box;
use weft_bsdf::{Fabric, PRESET_KEYS, Vec3};

fn main() {
    // Optional argument: the number of pairs (default 2^20).
    let count: usize = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(1 << 20);
    let level = match timing::level_arg(2) {
        Ok(level) => level,
        Err(e) => return eprintln!("{e}"),
    };
    println!("level {} ({} lanes)", level.name(), level.lanes());
    let mut state = 0x853c_49e6_748f_ea9bu64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32) / (1u64 << 24) as f32
    };
    let mut dir = || {
        let z = next();
        let phi = std::f32::consts::TAU * next();
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    let pairs: Vec<(Vec3, Vec3)> = (0..count).map(|_| (dir(), dir())).collect();
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap().with_simd_level(level).unwrap();
        let nodes = fabric.nodes(0).len() + fabric.nodes(1).len();
        let (elapsed, clock, sum) = timing::timed(|| {
            let mut sum = Vec3::ZERO;
            for &(wi, wo) in &pairs {
                sum += fabric.eval(black_box(wi), black_box(wo));
            }
            sum
        });
        let ns = elapsed / pairs.len() as f64;
        println!(
            "{key:<32} {nodes:>3} nodes  {ns:>7.1} ns/eval  {:>5.1} ns/node {clock}  (checksum {:.3})",
            ns / nodes as f64,
            sum.x
        );
    }
}
