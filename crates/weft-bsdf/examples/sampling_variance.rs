//! Variance per sample of the directional-albedo estimator with `Fabric::sample` versus
//! cosine-weighted hemisphere sampling, for every preset and `wo` at polar 0, 45 and 75
//! degrees (azimuth 20 degrees), issue 3.
//!
//! The estimated quantity is the mean of the three channels of `rho(wo) = integral of
//! F(wi, wo) dwi`. One sample of the importance-sampled estimator is `weight` (0 for a
//! failed sample); one of the cosine estimator is `F(wi, wo) pi / wi.z`. Both use the
//! same number of sampler calls, so the ratio of variances is the ratio of the sample
//! counts needed for the same error.
//!
//! Run with `cargo run --release -p weft-bsdf --example sampling_variance [samples]`
//! (default 10^6, about five minutes: the cosine estimator's weights are heavy-tailed, so
//! its variance needs many samples to settle).

use std::f64::consts::PI;
use weft_bsdf::{Fabric, PRESET_KEYS, Vec2, Vec3};
use weft_stats::{Pcg32, RunningStats};

fn main() {
    let samples: u64 = std::env::args()
        .nth(1)
        .map(|s| {
            s.parse()
                .expect("the sample count must be a positive integer")
        })
        .unwrap_or(1_000_000);
    println!(
        "{samples} samples per estimate; variance per sample of the mean-channel albedo estimator"
    );
    println!(
        "{:<32} {:>5} {:>9} {:>9} {:>11} {:>11} {:>9} {:>7}",
        "preset", "theta", "rho", "rho_cos", "var", "var_cos", "ratio", "failed"
    );
    for key in PRESET_KEYS {
        let fabric = Fabric::preset(key).expect("presets are valid");
        for theta in [0.0f64, 45.0, 75.0] {
            let (t, p) = (theta.to_radians(), 20f64.to_radians());
            let wo = Vec3::new(
                (t.sin() * p.cos()) as f32,
                (t.sin() * p.sin()) as f32,
                t.cos() as f32,
            );
            let mut rng = Pcg32::new(1);
            let (mut ours, mut cosine) = (RunningStats::new(), RunningStats::new());
            let mut failed = 0u64;
            for _ in 0..samples {
                let u = rng.next_f32();
                let d = Vec2::new(rng.next_f32(), rng.next_f32());
                match fabric.sample(wo, u, d) {
                    Some(s) => ours.push(f64::from(s.weight.element_sum()) / 3.0),
                    None => {
                        failed += 1;
                        ours.push(0.0);
                    }
                }
                // Cosine-weighted hemisphere sampling, density wi.z / pi.
                let (u1, u2) = (rng.next_f64(), rng.next_f64());
                let r = u1.sqrt();
                let phi = 2.0 * PI * u2;
                let z = (1.0 - u1).max(0.0).sqrt();
                let wi = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
                let f = f64::from(fabric.eval(wi, wo).element_sum()) / 3.0;
                cosine.push(if z > 0.0 { f * PI / z } else { 0.0 });
            }
            println!(
                "{:<32} {:>5.0} {:>9.5} {:>9.5} {:>11.4e} {:>11.4e} {:>9.2} {:>6.2}%",
                key,
                theta,
                ours.mean(),
                cosine.mean(),
                ours.variance(),
                cosine.variance(),
                cosine.variance() / ours.variance(),
                100.0 * failed as f64 / samples as f64
            );
        }
    }
}
