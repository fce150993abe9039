//! Render the Cornell box (512x512, max depth 8) and print samples/s and rays/s.
//!
//! `cargo run --release -p weft-render --example cornell [SPP] [out.png]`

use weft_render::bench_scenes::cornell_box;
use weft_render::{RenderSettings, ToneMap, render};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let spp = args.next().map(|s| s.parse()).transpose()?.unwrap_or(16);
    let out = args.next();
    let scene = cornell_box()?;
    let settings = RenderSettings {
        resolution: (512, 512),
        spp,
        max_depth: 8,
        ..Default::default()
    };
    let (image, stats) = render(&scene, &settings, &|_, _| {})?;
    if let Some(out) = out {
        image.write_png(std::path::Path::new(&out), 0.0, ToneMap::Aces)?;
    }
    println!(
        "cornell box 512x512 {spp} spp: {:.2} s, {:.3} M samples/s, {:.2} M rays/s",
        stats.time.as_secs_f64(),
        stats.samples_per_second() / 1e6,
        stats.rays_per_second() / 1e6
    );
    Ok(())
}
