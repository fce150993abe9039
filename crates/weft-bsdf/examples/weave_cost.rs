//! The cost of one evaluation of the weave's filtered BSDF, for instruction counts under
//! callgrind (the machine this project is built on is too loaded for wall-clock timing):
//! the cases of `benches/weave.rs` (footprint 0, half a cell, three quarters of a repeat,
//! a full repeat, and the far field), `none` for the setup alone.
//!
//! ```text
//! cargo build --release -p weft-bsdf --example weave_cost
//! valgrind --tool=callgrind target/release/examples/weave_cost linen-plain "half a cell" 20
//! ```
//!
//! Instructions per evaluation: (the case's count - `none`'s count) / (256 x ROUNDS).

use std::hint::black_box;
use weft_bsdf::Vec3;

#[path = "../benches/weave_cases/mod.rs"]
mod weave_cases;

use weave_cases::{SIZES, faces, footprint, pairs};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(key), Some(case)) = (args.get(1), args.get(2)) else {
        eprintln!(
            "usage: weave_cost PRESET CASE [ROUNDS]; CASE: none, far field, footprint 0, half a cell, 3/4 repeat, full repeat"
        );
        std::process::exit(2);
    };
    let rounds: usize = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(10);
    let (face, far) = faces(key);
    // The pairs and positions of benches/weave.rs.
    let pairs = pairs();
    let size = match case.as_str() {
        "none" | "far field" => None,
        other => Some(
            SIZES
                .iter()
                .find(|(name, _)| *name == other)
                .unwrap_or_else(|| panic!("unknown case '{other}'"))
                .1,
        ),
    };
    let mut sum = Vec3::ZERO;
    for _ in 0..rounds {
        for &(wi, wo, u, v) in &pairs {
            sum += match (case.as_str(), size) {
                ("none", _) => black_box(wi),
                ("far field", _) => far.eval(black_box(wi), black_box(wo)),
                (_, Some(size)) => {
                    let fp = footprint(u, v, size);
                    face.eval(black_box(&fp), black_box(wi), black_box(wo))
                }
                _ => unreachable!(),
            };
        }
    }
    println!("{key} / {case}: {} evaluations, sum {sum}", rounds * 256);
}
