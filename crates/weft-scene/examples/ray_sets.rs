//! Packet against single-ray BVH queries, per kind of ray of a scene's render:
//! `cargo run --release -p weft-scene --features ray-sets --example ray_sets --
//! SCENE.xml|default [-D name=value ...] [--block N] [--batch N] [--mode M] [--reps N]
//! [--kind camera|shadow|bounce|bounce2] [--pairs]`.
//!
//! Builds the scene's camera rays in pixel blocks (the renderer's samples), shadow and
//! bounce rays from their first hits and second-bounce rays (`weft_render::ray_sets`),
//! checks that every packet width gives each ray's single-ray hit, then prints per kind:
//! rays, hits, CPU time per ray of each mode (this thread's CPU time over `--reps` runs,
//! the modes interleaved) and the packets' lane occupancy. With `--mode M` only that mode
//! runs, once per rep and without the check: for callgrind (`--toggle-collect` on
//! `weft_render::ray_sets::run`). With `--pairs`: the bounce rays each with a shadow ray,
//! in the two single queries, the paired query and the paired query compiled for AVX-512
//! (`ray_sets::run_pairs`), checked to agree, then CPU time per pair of each, interleaved
//! over `--reps` rounds, and each one's ratio to the single queries of its round
//! (min-median-max).

use std::path::Path;

use weft_render::ray_sets::{Mode, PairMode, RaySet, ray_sets, run, run_pairs, thread_cpu_time};
use weft_render::{RenderSettings, Scene, default_scene, default_settings};
use weft_scene::{LoadOptions, load_file, parse_define};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args
        .next()
        .ok_or("usage: ray_sets SCENE.xml|default [options]")?;
    let (mut defines, mut block, mut batch, mut reps, mut only) = (Vec::new(), 8, 256, 20, None);
    let mut kind: Option<String> = None;
    let mut pairs = false;
    while let Some(a) = args.next() {
        let mut value = || args.next().ok_or(format!("{a} needs a value"));
        match a.as_str() {
            "-D" => defines.push(parse_define(&value()?)?),
            "--block" => block = value()?.parse()?,
            "--batch" => batch = value()?.parse()?,
            "--reps" => reps = value()?.parse()?,
            "--kind" => kind = Some(value()?),
            "--pairs" => pairs = true,
            "--mode" => {
                let m = value()?;
                only = Some(Mode::parse(&m).ok_or(format!("unknown mode {m}"))?);
            }
            _ => return Err(format!("unexpected argument {a}").into()),
        }
    }
    let (scene, settings): (Scene, RenderSettings) = if path == "default" {
        let mut s = default_settings();
        s.resolution = (240, 136);
        s.spp = 4;
        (default_scene()?, s)
    } else {
        let loaded = load_file(Path::new(&path), &LoadOptions { defines })?;
        (loaded.scene, loaded.settings)
    };
    let mut sets = ray_sets(&scene, &settings, block);
    if let Some(k) = &kind {
        sets.retain(|s| s.name == k);
    }
    let bvh = &scene.bvh;
    if pairs {
        return time_pairs(bvh, &sets, reps);
    }
    if let Some(mode) = only {
        for set in &sets {
            let mut r = run(bvh, set, mode, batch);
            for _ in 1..reps {
                r = run(bvh, set, mode, batch);
            }
            println!(
                "{} {:?}: {} rays, {} hits, checksum {:016x}",
                set.name,
                mode,
                set.len(),
                r.hits,
                r.checksum
            );
        }
        return Ok(());
    }
    let modes = [Mode::Single, Mode::Avx512, Mode::Avx2, Mode::Portable];
    println!(
        "{path}: {} triangles, {}x{} at {} spp, blocks of {block}, batches of {batch}, {reps} reps",
        scene.triangle_count(),
        settings.resolution.0,
        settings.resolution.1,
        settings.spp
    );
    println!(
        "| rays | count | hits | single ns/ray | avx512 | avx2 | portable | occupancy avx512 / avx2 | visits per ray (single-ray: trav_stats) avx512 / avx2 |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for set in &sets {
        let want = run(bvh, set, Mode::Single, batch);
        let mut results = Vec::new();
        for &m in &modes[1..] {
            let r = run(bvh, set, m, batch);
            if (r.checksum, r.hits) != (want.checksum, want.hits) {
                return Err(format!("{}: {m:?} differs from single rays", set.name).into());
            }
            results.push(r);
        }
        let ns = time(bvh, set, &modes, batch, reps);
        let per = |t: f64| t / set.len().max(1) as f64;
        let occ = |r: &weft_render::ray_sets::RunResult, w: f64| {
            r.lanes as f64 / r.visits.max(1) as f64 / w
        };
        let vis = |r: &weft_render::ray_sets::RunResult| r.visits as f64 / set.len().max(1) as f64;
        println!(
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} / {:.2} | {:.3} / {:.3} |",
            set.name,
            set.len(),
            want.hits,
            per(ns[0]),
            per(ns[1]),
            per(ns[2]),
            per(ns[3]),
            occ(&results[0], 16.0),
            occ(&results[1], 8.0),
            vis(&results[0]),
            vis(&results[1]),
        );
    }
    Ok(())
}

/// The median over `reps` rounds of each mode's CPU time (ns) for one run of `set`, the
/// modes interleaved within each round. The thread's CPU time advances by scheduler
/// ticks (some milliseconds), so each round runs a mode as many times as take about
/// 0.1 s of the single-ray mode.
fn time(
    bvh: &weft_render::Bvh,
    set: &RaySet,
    modes: &[Mode],
    batch: usize,
    reps: usize,
) -> Vec<f64> {
    let start = std::time::Instant::now();
    std::hint::black_box(run(bvh, set, Mode::Single, batch));
    let inner = (0.1 / start.elapsed().as_secs_f64().max(1e-6))
        .ceil()
        .max(1.0) as usize;
    let mut t = vec![Vec::new(); modes.len()];
    for _ in 0..reps {
        for (k, &m) in modes.iter().enumerate() {
            let a = thread_cpu_time().unwrap_or_default();
            for _ in 0..inner {
                std::hint::black_box(run(bvh, set, m, batch));
            }
            let b = thread_cpu_time().unwrap_or_default();
            t[k].push((b - a).as_secs_f64() * 1e9 / inner as f64);
        }
    }
    t.iter_mut()
        .map(|v| {
            v.sort_by(f64::total_cmp);
            v[v.len() / 2]
        })
        .collect()
}

/// `--pairs`: the bounce and shadow sets in paired and single queries, interleaved.
fn time_pairs(
    bvh: &weft_render::Bvh,
    sets: &[RaySet],
    reps: usize,
) -> Result<(), Box<dyn std::error::Error>> {
    let find = |n: &str| sets.iter().find(|s| s.name == n).ok_or("no such set");
    let (bounce, shadow) = (find("bounce")?, find("shadow")?);
    let n = bounce.len().min(shadow.len()).max(1);
    let modes = [PairMode::Single, PairMode::Paired, PairMode::PairedAvx512];
    let want = run_pairs(bvh, bounce, shadow, PairMode::Single);
    for m in &modes[1..] {
        if run_pairs(bvh, bounce, shadow, *m) != want {
            return Err(format!("{m:?} differs from single queries").into());
        }
    }
    let start = std::time::Instant::now();
    std::hint::black_box(run_pairs(bvh, bounce, shadow, PairMode::Single));
    let inner = (0.1 / start.elapsed().as_secs_f64().max(1e-6))
        .ceil()
        .max(1.0) as usize;
    // Per mode: ns per pair, and its ratio to the single queries of the same round.
    let mut t = vec![Vec::new(); modes.len()];
    let mut ratio = vec![Vec::new(); modes.len()];
    for _ in 0..reps {
        let mut round = [0.0; 3];
        for (k, &m) in modes.iter().enumerate() {
            let a = thread_cpu_time().unwrap_or_default();
            for _ in 0..inner {
                std::hint::black_box(run_pairs(bvh, bounce, shadow, m));
            }
            let b = thread_cpu_time().unwrap_or_default();
            round[k] = (b - a).as_secs_f64() * 1e9 / (inner * n) as f64;
        }
        for k in 0..modes.len() {
            t[k].push(round[k]);
            ratio[k].push(round[k] / round[0]);
        }
    }
    let mmm = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        (v[0], v[v.len() / 2], v[v.len() - 1])
    };
    println!(
        "{n} pairs (bounce {}, shadow {}), {reps} rounds of {inner}, min-median-max:",
        bounce.len(),
        shadow.len()
    );
    for k in 0..modes.len() {
        let (a, r) = (mmm(&mut t[k]), mmm(&mut ratio[k]));
        println!(
            "  {:?}: ns per pair {:.0}-{:.0}-{:.0}, to single {:.3}-{:.3}-{:.3}",
            modes[k], a.0, a.1, a.2, r.0, r.1, r.2
        );
    }
    Ok(())
}
