//! The sampler's three calls timed per preset, for comparisons on a busy machine: the
//! table fill of one `wo` (`FabricSampler::reset`), one draw (`FabricSampler::sample`,
//! which also evaluates F and the mixture's pdf at the drawn direction) and one density
//! (`FabricSampler::pdf` at an independent direction, as light sampling's MIS asks it,
//! the directions cosine-weighted, so some fall where the fabric's nodes see none).
//! Each is timed over `CALLS` calls (default 2^20) as the thread's own time on a CPU
//! (`/proc/thread-self/schedstat`, Linux; wall time elsewhere) and printed per call and
//! per node (the fabric's node count). Sums of the results are printed so that two builds
//! can be compared.
//!
//! The sampler runs at the widest instruction set the processor has; a second argument
//! (`avx512`, `avx2`, `wide8`, `scalar`) picks another.
//!
//! `cargo run --release -p weft-bsdf --example sample_throughput [CALLS] [LEVEL]`

#[path = "common/timing.rs"]
mod timing;

use std::hint::black_box;
use timing::timed;
use weft_bsdf::{Fabric, PRESET_KEYS, Vec2, Vec3};

fn main() {
    let count: usize = std::env::args()
        .nth(1)
        .map(|a| a.parse().expect("CALLS must be a positive integer"))
        .unwrap_or(1 << 20);
    let level = match timing::level_arg(2) {
        Ok(level) => level,
        Err(e) => return eprintln!("{e}"),
    };
    println!(
        "level {} ({} lanes), {count} calls each",
        level.name(),
        level.lanes()
    );
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f32) / (1u64 << 24) as f32
    };
    // Cosine-weighted directions on the upper hemisphere, as a renderer's wo and wi.
    let mut dir = || {
        let (u, v) = (next(), next());
        let r = u.sqrt();
        let phi = std::f32::consts::TAU * v;
        Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u).max(0.0).sqrt())
    };
    // A few thousand wo, each used for a run of calls: the table then stays warm in the
    // cache as it does at a renderer's hit.
    let wos: Vec<Vec3> = (0..4096).map(|_| dir()).collect();
    let wis: Vec<Vec3> = (0..count).map(|_| dir()).collect();
    let us: Vec<(f32, Vec2)> = (0..count)
        .map(|_| (next(), Vec2::new(next(), next())))
        .collect();
    println!(
        "{:<32} {:>5} {:>17} {:>17} {:>17}",
        "preset", "nodes", "fill ns (/node)", "sample ns (/node)", "pdf ns (/node)"
    );
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap().with_simd_level(level).unwrap();
        let nodes = fabric.nodes(0).len() + fabric.nodes(1).len();
        let mut sampler = fabric.sampler(wos[0]);
        // The fill alone.
        let (fill, _, _) = timed(|| {
            for k in 0..count {
                sampler.reset(&fabric, black_box(wos[k % wos.len()]));
            }
        });
        // Draws and densities from the samplers of 64 wo taken in turn (their tables,
        // about 350 KB, stay in the cache as a renderer's one table does).
        let samplers: Vec<_> = wos[..64].iter().map(|&wo| fabric.sampler(wo)).collect();
        let (sample, _, (mut pdf_sum, weight_sum, failed)) = timed(|| {
            let (mut p, mut w, mut f) = (0.0f64, 0.0f64, 0u64);
            for (k, &(u, d)) in us.iter().enumerate() {
                match samplers[k % 64].sample(black_box(u), black_box(d)) {
                    Some(s) => {
                        p += f64::from(s.pdf);
                        w += f64::from(s.weight.element_sum());
                    }
                    None => f += 1,
                }
            }
            (p, w, f)
        });
        let (pdf, _, p) = timed(|| {
            let mut p = 0.0f64;
            for (k, &w) in wis.iter().enumerate() {
                p += f64::from(samplers[k % 64].pdf(black_box(w)));
            }
            p
        });
        pdf_sum += p;
        let per = |ns: f64| {
            let call = ns / count as f64;
            format!("{call:>8.1} ({:>5.2})", call / nodes as f64)
        };
        println!(
            "{key:<32} {nodes:>5} {} {} {}  (sums {pdf_sum:.6e} {weight_sum:.6e} {failed})",
            per(fill),
            per(sample),
            per(pdf)
        );
    }
}
