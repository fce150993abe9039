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
use weft_bsdf::Vec3;

mod weave_cases;

use weave_cases::{SIZES, faces, footprint, pairs};

fn weave(c: &mut Criterion) {
    let pairs = pairs();
    for key in ["linen-plain", "polyester-satin-charmeuse"] {
        let (face, far) = faces(key);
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
        for (name, size) in SIZES {
            group.bench_function(name, |b| {
                b.iter(|| {
                    let mut sum = Vec3::ZERO;
                    for &(wi, wo, u, v) in &pairs {
                        let fp = footprint(u, v, size);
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
