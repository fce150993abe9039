//! Directions for the tests that compare the dispatched lanes with the one-node code:
//! pseudo-random unit vectors from a xorshift generator (reproducible, no dependency),
//! then a few chosen ones on the axes and the horizon.

use crate::Vec3;

/// `count` pseudo-random unit vectors from `seed`, uniform in `z` over the upper
/// hemisphere (`whole_sphere` false) or the whole sphere, followed by `extra`.
pub fn unit_vectors(seed: u64, count: usize, whole_sphere: bool, extra: &[Vec3]) -> Vec<Vec3> {
    let mut state = seed;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut v: Vec<Vec3> = (0..count)
        .map(|_| {
            let z = if whole_sphere {
                2.0 * next() - 1.0
            } else {
                next()
            };
            let phi = std::f32::consts::TAU * next();
            let r = (1.0 - z * z).sqrt();
            Vec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect();
    v.extend_from_slice(extra);
    v
}
