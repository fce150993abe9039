//! A small fixed render for profiling (instruction counts under callgrind, wall clock):
//! `perf_probe cornell|default|sphere|sheet WIDTH HEIGHT SPP [THREADS]`. Prints time, rays and a
//! checksum of the image so that two builds can be compared bit for bit.

use weft_render::bench_scenes::{big_mesh, cornell_box, wavy_sheet};
use weft_render::default_scene;
use weft_render::{RenderSettings, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene_name = args.first().map_or("cornell", String::as_str);
    let num = |i: usize, d: u32| args.get(i).map_or(Ok(d), |s| s.parse());
    let (w, h, spp, threads) = (num(1, 64)?, num(2, 64)?, num(3, 4)?, num(4, 1)?);
    let (scene, max_depth) = match scene_name {
        "cornell" => (cornell_box()?, 8),
        "default" => (default_scene()?, 6),
        "sphere" => (big_mesh(100_000)?, 8),
        "sheet" => (wavy_sheet(708)?, 8),
        other => return Err(format!("unknown scene {other}").into()),
    };
    let settings = RenderSettings {
        resolution: (w, h),
        spp,
        max_depth,
        threads: Some(threads as usize),
        ..Default::default()
    };
    eprintln!(
        "{scene_name}: {} triangles, BVH {} bytes ({:.1} per triangle)",
        scene.triangle_count(),
        scene.bvh.memory_bytes(),
        scene.bvh.memory_bytes() as f64 / scene.triangle_count().max(1) as f64
    );
    let (image, stats) = render(&scene, &settings, &|_, _| {})?;
    let mut hash = 0xcbf2_9ce4_8422_2325u64;
    for p in &image.pixels {
        for c in p.to_array() {
            hash = (hash ^ u64::from(c.to_bits())).wrapping_mul(0x100_0000_01b3);
        }
    }
    println!(
        "{scene_name} {w}x{h} {spp} spp: {:.3} s, {} rays, {:.3} M samples/s, {:.2} M rays/s, image {hash:016x}",
        stats.time.as_secs_f64(),
        stats.rays,
        stats.samples_per_second() / 1e6,
        stats.rays_per_second() / 1e6
    );
    Ok(())
}
