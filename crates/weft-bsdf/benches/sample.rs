//! Cost of `Fabric::sample` and `Fabric::pdf` relative to one `Fabric::eval` (issue 3):
//! per preset at the default node rule, the three functions over the same 256 random
//! outgoing directions (and, for `eval` and `pdf`, incident ones). Compare the times of
//! `sample/<preset>`, `pdf/<preset>` and `eval/<preset>` in this group.
//!
//! `cargo bench -p weft-bsdf --bench sample`
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use weft_bsdf::{Fabric, PRESET_KEYS, Vec2, Vec3};
use weft_stats::Pcg32;

struct Input {
    wi: Vec3,
    wo: Vec3,
    u: f32,
    v: Vec2,
}

/// 256 random inputs, the same for every preset.
fn inputs() -> Vec<Input> {
    let mut rng = Pcg32::with_stream(1, 3);
    let dir = |rng: &mut Pcg32| {
        let z = rng.next_f32();
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    (0..256)
        .map(|_| Input {
            wi: dir(&mut rng),
            wo: dir(&mut rng),
            u: rng.next_f32(),
            v: Vec2::new(rng.next_f32(), rng.next_f32()),
        })
        .collect()
}

fn sampling(c: &mut Criterion) {
    let inputs = inputs();
    let mut group = c.benchmark_group("sampling");
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).unwrap();
        group.bench_function(format!("eval/{key}"), |b| {
            b.iter(|| {
                let mut sum = Vec3::ZERO;
                for x in &inputs {
                    sum += fabric.eval(black_box(x.wi), black_box(x.wo));
                }
                sum
            })
        });
        group.bench_function(format!("pdf/{key}"), |b| {
            b.iter(|| {
                let mut sum = 0.0f32;
                for x in &inputs {
                    sum += fabric.pdf(black_box(x.wi), black_box(x.wo));
                }
                sum
            })
        });
        group.bench_function(format!("sample/{key}"), |b| {
            b.iter(|| {
                let mut sum = 0.0f32;
                for x in &inputs {
                    if let Some(s) = fabric.sample(black_box(x.wo), black_box(x.u), black_box(x.v))
                    {
                        sum += s.pdf;
                    }
                }
                sum
            })
        });
    }
    group.finish();
}

criterion_group!(benches, sampling);
criterion_main!(benches);
