//! Quadrature convergence (spec section 7): over a grid of direction pairs, the relative L1
//! change from `tangent_samples` = 512 to 1024 is below 1e-4 for every preset, and the
//! default node rule is within 1% of the 1024 value. Prints the figures per preset
//! (`cargo test --release -p weft-bsdf --test quadrature -- --nocapture`).

mod common;
use common::*;
use weft_bsdf::{Fabric, PRESET_KEYS, Rgb};

fn values(key: &str, tangent_samples: Option<u32>) -> (Vec<Rgb>, usize) {
    let mut p = weft_bsdf::preset(key).unwrap();
    p.tangent_samples = tangent_samples;
    let fabric = Fabric::new(p).unwrap();
    let dirs = direction_grid();
    let mut out = Vec::with_capacity(dirs.len() * dirs.len());
    for &wi in &dirs {
        for &wo in &dirs {
            out.push(fabric.eval(wi, wo));
        }
    }
    (out, fabric.nodes(0).len() + fabric.nodes(1).len())
}

#[test]
fn midpoint_rule_converges_and_default_rule_is_within_one_percent() {
    println!(
        "{:<32} {:>6} {:>12} {:>12}",
        "preset", "nodes", "default err", "512 vs 1024"
    );
    let mut failures = Vec::new();
    for key in PRESET_KEYS {
        let (fine, _) = values(key, Some(1024));
        let (half, _) = values(key, Some(512));
        let (default, nodes) = values(key, None);
        let change = relative_l1(&half, &fine);
        let default_err = relative_l1(&default, &fine);
        println!("{key:<32} {nodes:>6} {default_err:>12.3e} {change:>12.3e}");
        if change >= 1e-4 {
            failures.push(format!("{key}: 512 -> 1024 change {change:.3e} >= 1e-4"));
        }
        if default_err >= 1e-2 {
            failures.push(format!(
                "{key}: default rule error {default_err:.3e} >= 1e-2"
            ));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
