//! Performance figures: the default scene, the 512x512 Cornell box (max depth 8) and a
//! 1-million-triangle mesh. Prints samples/s, rays/s, BVH build time, peak memory and
//! BVH memory per triangle.
//!
//! `cargo run --release -p weft-render --example figures [--quick]`

use std::time::Instant;

use weft_render::bench_scenes::{big_mesh, cornell_box, peak_memory_bytes, resident_memory_bytes};
use weft_render::{RenderSettings, Scene, render};
use weft_render::{default_scene, default_settings};

fn report(name: &str, scene: &Scene, settings: &RenderSettings, build_s: f64) {
    let (w, h) = settings.resolution;
    let (_, stats) = render(scene, settings, &|_, _| {}).expect("render");
    println!(
        "{name}: {} triangles, {w}x{h} {} spp, max depth {}: scene build {:.3} s (BVH {:.3} s), render {:.2} s, {:.3} M samples/s, {:.2} M rays/s, {} dropped",
        scene.triangle_count(),
        settings.spp,
        settings.max_depth,
        build_s,
        scene.bvh.build_time.as_secs_f64(),
        stats.time.as_secs_f64(),
        stats.samples_per_second() / 1e6,
        stats.rays_per_second() / 1e6,
        stats.dropped,
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let threads = std::env::var("WEFT_THREADS")
        .ok()
        .and_then(|t| t.parse().ok());

    let t = Instant::now();
    let cornell = cornell_box().expect("cornell box");
    let build = t.elapsed().as_secs_f64();
    let settings = RenderSettings {
        resolution: (512, 512),
        spp: if quick { 4 } else { 64 },
        max_depth: 8,
        threads,
        ..Default::default()
    };
    report("cornell box", &cornell, &settings, build);
    drop(cornell);

    let t = Instant::now();
    let scene = default_scene().expect("default scene");
    let build = t.elapsed().as_secs_f64();
    let mut settings = default_settings();
    settings.threads = threads;
    if quick {
        settings.spp = 2;
    }
    report("default scene", &scene, &settings, build);
    drop(scene);

    let before = resident_memory_bytes().unwrap_or(0);
    let t = Instant::now();
    let big = big_mesh(1_000_000).expect("big mesh");
    let build = t.elapsed().as_secs_f64();
    let after = resident_memory_bytes().unwrap_or(0);
    let n = big.triangle_count() as f64;
    println!(
        "1M mesh: {} triangles, BVH {:.1} bytes/triangle, whole scene {:.1} bytes/triangle (resident growth)",
        big.triangle_count(),
        big.bvh.memory_bytes() as f64 / n,
        after.saturating_sub(before) as f64 / n
    );
    let settings = RenderSettings {
        resolution: (512, 512),
        spp: if quick { 2 } else { 16 },
        max_depth: 2,
        threads,
        ..Default::default()
    };
    report("1M mesh", &big, &settings, build);
    println!(
        "peak memory: {:.1} MiB",
        peak_memory_bytes().unwrap_or(0) as f64 / (1024.0 * 1024.0)
    );
}
