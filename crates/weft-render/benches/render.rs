//! Criterion benchmarks: BVH build and small renders of the Cornell box and the default
//! scene. Full figures (peak memory, the 1M-triangle mesh) come from
//! `cargo run --release -p weft-render --example figures`.

// criterion_group! generates undocumented items.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use weft_render::bench_scenes::{big_mesh, cornell_box};
use weft_render::default_scene;
use weft_render::{RenderSettings, render};

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("render");
    g.sample_size(10);
    let cornell = cornell_box().unwrap();
    let settings = RenderSettings {
        resolution: (128, 128),
        spp: 4,
        max_depth: 8,
        ..Default::default()
    };
    g.bench_function("cornell_128x128_4spp", |b| {
        b.iter(|| render(&cornell, &settings, &|_, _| {}).unwrap())
    });
    let scene = default_scene().unwrap();
    let settings = RenderSettings {
        resolution: (160, 90),
        spp: 2,
        max_depth: 6,
        ..Default::default()
    };
    g.bench_function("default_scene_160x90_2spp", |b| {
        b.iter(|| render(&scene, &settings, &|_, _| {}).unwrap())
    });
    g.bench_function("bvh_build_100k_triangles", |b| {
        b.iter(|| big_mesh(100_000).unwrap())
    });
    g.finish();
}

criterion_group!(render_benches, benches);
criterion_main!(render_benches);
