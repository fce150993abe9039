//! F per preset at the default node rule: time per evaluation; divide by the node count
//! (printed) for time per quadrature node.
//!
//! `cargo bench -p weft-bsdf --bench eval`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use weft_bsdf::{Fabric, PRESET_KEYS, Vec3};
use weft_stats::Pcg32;

/// 256 random pairs on the upper hemisphere, the same for every preset.
fn pairs() -> Vec<(Vec3, Vec3)> {
    let mut rng = Pcg32::with_stream(1, 2);
    let mut dir = || {
        let z = rng.next_f32();
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    (0..256).map(|_| (dir(), dir())).collect()
}

fn eval(c: &mut Criterion) {
    let pairs = pairs();
    let mut group = c.benchmark_group("eval");
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap();
        let nodes = fabric.nodes(0).len() + fabric.nodes(1).len();
        eprintln!("{key}: {nodes} nodes");
        // Throughput in "elements" = quadrature nodes, so criterion prints nodes per second.
        group.throughput(Throughput::Elements((nodes * pairs.len()) as u64));
        group.bench_function(key, |b| {
            b.iter(|| {
                let mut sum = Vec3::ZERO;
                for &(wi, wo) in &pairs {
                    sum += fabric.eval(black_box(wi), black_box(wo));
                }
                sum
            })
        });
    }
    group.finish();
}

criterion_group!(benches, eval);
criterion_main!(benches);
