//! What the node-rule examples share: the grid of direction pairs and the pointwise
//! error measure (`node_rule`, `node_rule_search`).

use weft_bsdf::{Rgb, Vec3};

/// 40 directions: theta 10, 30, 50, 70, 85 degrees, phi 10 + 45 k.
pub fn direction_grid() -> Vec<Vec3> {
    let mut dirs = Vec::new();
    for theta in [10.0f64, 30.0, 50.0, 70.0, 85.0] {
        for k in 0..8 {
            let (t, p) = (
                theta.to_radians(),
                (10.0 + 45.0 * f64::from(k)).to_radians(),
            );
            dirs.push(Vec3::new(
                (t.sin() * p.cos()) as f32,
                (t.sin() * p.sin()) as f32,
                t.cos() as f32,
            ));
        }
    }
    dirs
}

/// The 99th percentile of the per-pair relative error (summed over the channels: the
/// sum of |F - F_ref| over the sum of F_ref), over the pairs whose reference sum is above
/// `floor` times the largest.
pub fn p99(v: &[Rgb], reference: &[Rgb], floor: f32) -> f64 {
    let top = reference
        .iter()
        .map(|r| r.element_sum())
        .fold(0.0f32, f32::max);
    let mut e: Vec<f64> = v
        .iter()
        .zip(reference)
        .filter(|(_, r)| r.element_sum() > floor * top)
        .map(|(a, r)| f64::from((*a - *r).abs().element_sum() / r.element_sum()))
        .collect();
    e.sort_by(f64::total_cmp);
    e[((e.len() as f64 * 0.99) as usize).min(e.len() - 1)]
}
