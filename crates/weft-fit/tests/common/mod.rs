//! Shared helpers of the recovery tests.
#![allow(dead_code)]

use weft_bsdf::{Fabric, FabricParams};
use weft_fit::{Dataset, Param, ParamSpace, Quantity, space};
use weft_stats::Pcg32;

/// Starts from `truth` with each free parameter off by 20-30% (seeded sizes and signs),
/// kept inside its bounds.
pub fn perturbed(truth: &FabricParams, free: &[Param], seed: u64) -> FabricParams {
    let exact = ParamSpace::new(truth.clone(), free.to_vec()).unwrap();
    let mut x = exact.start();
    let mut rng = Pcg32::new(seed);
    for v in &mut x {
        let size = 0.2 + 0.1 * rng.next_f64();
        let sign = if rng.next_u32() & 1 == 0 { -1.0 } else { 1.0 };
        *v *= 1.0 + sign * size;
    }
    exact.project(&mut x);
    exact.fabric_params(&x)
}

/// The relative RMS of `fabric` against `data`, computed here from weft-bsdf directly
/// so the tests do not trust the crate's own figure. As documented (docs/fitting.md), the
/// denominator is the measured value with a floor of 1e-3 of the mean |value|, so values
/// that underflow to near 0 in f32 far from every lobe do not dominate.
pub fn relative_rms(fabric: &FabricParams, data: &Dataset) -> f64 {
    let f = Fabric::new(fabric.clone()).unwrap();
    let values: Vec<f64> = data.points.iter().flat_map(|p| p.value).collect();
    let floor = 1e-3 * values.iter().map(|v| v.abs()).sum::<f64>() / values.len() as f64;
    let mut sum = 0.0;
    for p in &data.points {
        let mut v = f.eval(p.wi, p.wo).to_array().map(f64::from);
        if data.quantity == Quantity::Conventional {
            v = v.map(|x| x / f64::from(p.wi.z));
        }
        for c in 0..3 {
            sum += ((v[c] - p.value[c]) / p.value[c].abs().max(floor)).powi(2);
        }
    }
    (sum / values.len() as f64).sqrt()
}

/// The default free parameters minus `fixed`.
pub fn free_without(truth: &FabricParams, fixed: &str) -> Vec<Param> {
    let fixed = space::parse_list(fixed).unwrap();
    space::default_free(truth)
        .into_iter()
        .filter(|p| !fixed.contains(p))
        .collect()
}
