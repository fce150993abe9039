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
use weft_bsdf::weave::{Footprint, TwillDirection, WeaveMatrix, WeaveParams, WovenFace};
use weft_bsdf::{Fabric, Vec3};
use weft_stats::Pcg32;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(key), Some(case)) = (args.get(1), args.get(2)) else {
        eprintln!(
            "usage: weave_cost PRESET CASE [ROUNDS]; CASE: none, far field, footprint 0, half a cell, 3/4 repeat, full repeat"
        );
        std::process::exit(2);
    };
    let rounds: usize = args.get(3).and_then(|r| r.parse().ok()).unwrap_or(10);
    let params = weft_bsdf::preset(key).unwrap_or_else(|e| panic!("{e}"));
    let weave = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        1.0,
        1.0,
    );
    let face = WovenFace::new(&params, &weave, false, None).unwrap();
    let far = Fabric::new(params).unwrap();
    // The pairs and positions of benches/weave.rs.
    let mut rng = Pcg32::with_stream(1, 2);
    let dir = |rng: &mut Pcg32| {
        let z = rng.next_f32();
        let phi = std::f32::consts::TAU * rng.next_f32();
        let r = (1.0 - z * z).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    };
    let pairs: Vec<(Vec3, Vec3, f64, f64)> = (0..256)
        .map(|_| {
            let (wi, wo) = (dir(&mut rng), dir(&mut rng));
            (wi, wo, rng.next_f64() * 3.0, rng.next_f64() * 3.0)
        })
        .collect();
    // Box widths in cells (the repeat is 3 x 3 cells at density 1).
    let size = match case.as_str() {
        "none" | "far field" => None,
        "footprint 0" => Some(0.0f32),
        "half a cell" => Some(0.5),
        "3/4 repeat" => Some(2.25),
        "full repeat" => Some(3.0),
        other => panic!("unknown case '{other}'"),
    };
    let mut sum = Vec3::ZERO;
    for _ in 0..rounds {
        for &(wi, wo, u, v) in &pairs {
            sum += match (case.as_str(), size) {
                ("none", _) => black_box(wi),
                ("far field", _) => far.eval(black_box(wi), black_box(wo)),
                (_, Some(size)) => {
                    let fp = Footprint {
                        duv: Some([size, 0.0, 0.0, size]),
                        ..Footprint::point(u, v)
                    };
                    face.eval(black_box(&fp), black_box(wi), black_box(wo))
                }
                _ => unreachable!(),
            };
        }
    }
    println!("{key} / {case}: {} evaluations, sum {sum}", rounds * 256);
}
