//! Pointwise accuracy of the tangent-curve node rule: for every preset, the 99th
//! percentile over a grid of direction pairs of the relative error of F against 1024
//! nodes per segment, for the default rule and for fixed counts:
//! `cargo run --release -p weft-bsdf --example node_rule [COUNTS...]`.

mod pointwise;

use pointwise::{direction_grid, p99};
use weft_bsdf::{Fabric, PRESET_KEYS, Rgb};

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
