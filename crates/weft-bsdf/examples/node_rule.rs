//! Pointwise accuracy of the tangent-curve node rule: for every preset, the 99th
//! percentile over a grid of direction pairs of the relative error of F against 1024
//! nodes per segment, for the default rule and for fixed counts:
//! `cargo run --release -p weft-bsdf --example node_rule [COUNTS...]`.

use weft_bsdf::{Fabric, PRESET_KEYS, Rgb, Vec3};

/// 40 directions: theta 10, 30, 50, 70, 85 degrees, phi 10 + 45 k.
fn direction_grid() -> Vec<Vec3> {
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

fn values(key: &str, tangent_samples: Option<u32>) -> (Vec<Rgb>, usize) {
    let mut p = weft_bsdf::preset(key).unwrap();
    p.tangent_samples = tangent_samples;
    let fabric = Fabric::new(p).unwrap();
    let dirs = direction_grid();
    let mut out = Vec::new();
    for &wi in &dirs {
        for &wo in &dirs {
            out.push(fabric.eval(wi, wo));
        }
    }
    (out, fabric.nodes(0).len() + fabric.nodes(1).len())
}

/// The 99th percentile of the per-pair relative error (summed over the channels: the
/// sum of |F - F_ref| over the sum of F_ref), over the pairs whose reference sum is above
/// `floor` times the largest.
fn p99(v: &[Rgb], reference: &[Rgb], floor: f32) -> f64 {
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

fn main() {
    let counts: Vec<u32> = std::env::args()
        .skip(1)
        .map(|s| s.parse().unwrap())
        .collect();
    for key in PRESET_KEYS {
        let (reference, _) = values(key, Some(1024));
        let (d, nd) = values(key, None);
        let mut line = format!(
            "{key:<30} default: {nd:>3} nodes, p99 {:.2e} (floor 1e-6), {:.2e} (floor 1e-3)",
            p99(&d, &reference, 1e-6),
            p99(&d, &reference, 1e-3)
        );
        for &n in &counts {
            let (v, nn) = values(key, Some(n));
            line += &format!(" | n={n}: {nn} nodes {:.2e}", p99(&v, &reference, 1e-6));
        }
        println!("{line}");
    }
}
