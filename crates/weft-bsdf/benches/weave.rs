//! One evaluation of the weave's filtered BSDF (weave spec 8.2) at footprint 0 (the point
//! model: one node), half a cell (16 nodes), three quarters of a repeat (16 nodes and
//! the far field) and a full repeat (the far field alone), beside the far field itself.
//! Each iteration evaluates 256 pairs at 256 positions.
//!
//! `cargo bench -p weft-bsdf --bench weave -- --quick`

// criterion_group! generates an undocumented public function.
#![allow(missing_docs)]

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use weft_bsdf::weave::{Footprint, TwillDirection, WeaveMatrix, WeaveParams, WovenFace};
use weft_bsdf::{Fabric, Vec3};
use weft_stats::Pcg32;

fn pairs() -> Vec<(Vec3, Vec3, f64, f64)> {
    let mut rng = Pcg32::with_stream(1, 2);
    let dir = |rng: &mut Pcg32| {
        let z = rng.next_f32();
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    (0..256)
        .map(|_| {
            let (wi, wo) = (dir(&mut rng), dir(&mut rng));
            (wi, wo, rng.next_f64() * 3.0, rng.next_f64() * 3.0)
        })
        .collect()
}

fn weave(c: &mut Criterion) {
    let pairs = pairs();
    for key in ["linen-plain", "polyester-satin-charmeuse"] {
        let params = weft_bsdf::preset(key).unwrap();
        let weave = WeaveParams::new(
            WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
            1.0,
            1.0,
        );
        let face = WovenFace::new(&params, &weave, false, None).unwrap();
        let far = Fabric::new(params).unwrap();
        let mut group = c.benchmark_group(format!("weave/{key}"));
        group.bench_function("far field", |b| {
            b.iter(|| {
                let mut sum = Vec3::ZERO;
                for &(wi, wo, _, _) in &pairs {
                    sum += far.eval(black_box(wi), black_box(wo));
                }
                sum
            })
        });
        // Box widths in cells (the repeat is 3 x 3 cells at density 1).
        for (name, size) in [
            ("footprint 0", 0.0f32),
            ("half a cell", 0.5),
            ("3/4 repeat", 2.25),
            ("full repeat", 3.0),
        ] {
            group.bench_function(name, |b| {
                b.iter(|| {
                    let mut sum = Vec3::ZERO;
                    for &(wi, wo, u, v) in &pairs {
                        let fp = Footprint {
                            duv: Some([size, 0.0, 0.0, size]),
                            ..Footprint::point(u, v)
                        };
                        sum += face.eval(black_box(&fp), black_box(wi), black_box(wo));
                    }
                    sum
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, weave);
criterion_main!(benches);
