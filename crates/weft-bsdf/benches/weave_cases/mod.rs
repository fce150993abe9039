//! The cases of `benches/weave.rs`, shared with `examples/weave_cost.rs` (which counts
//! their instructions under callgrind): the direction pairs and positions, the woven face
//! and the far field of a preset, and the footprint sizes.

use weft_bsdf::weave::{Footprint, TwillDirection, WeaveMatrix, WeaveParams, WovenFace};
use weft_bsdf::{Fabric, Vec3};
use weft_stats::Pcg32;

/// Footprint box widths in cells (the repeat is 3 x 3 cells at density 1).
pub const SIZES: [(&str, f32); 4] = [
    ("footprint 0", 0.0),
    ("half a cell", 0.5),
    ("3/4 repeat", 2.25),
    ("full repeat", 3.0),
];

/// 256 direction pairs (upper hemisphere, uniform) with a position (u, v) in [0, 3)^2.
pub fn pairs() -> Vec<(Vec3, Vec3, f64, f64)> {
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

/// Preset `key` woven as a 2/1 z twill at density 1, and its far field.
pub fn faces(key: &str) -> (WovenFace, Fabric) {
    let params = weft_bsdf::preset(key).unwrap_or_else(|e| panic!("{e}"));
    let weave = WeaveParams::new(
        WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
        1.0,
        1.0,
    );
    let face = WovenFace::new(&params, &weave, false, None).unwrap();
    (face, Fabric::new(params).unwrap())
}

/// A square footprint `size` cells wide at (u, v).
pub fn footprint(u: f64, v: f64, size: f32) -> Footprint {
    Footprint {
        duv: Some([size, 0.0, 0.0, size]),
        ..Footprint::point(u, v)
    }
}
