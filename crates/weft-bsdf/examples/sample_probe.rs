//! A fixed workload of the sampler for instruction counts under callgrind:
//! `sample_probe [ROUNDS]` (default 200). For every preset and a spread of `wo` it
//! resets a [`weft_bsdf::FabricSampler`] the way a renderer does at each hit, draws
//! samples from it and asks it for the pdf of an independent direction (light sampling's
//! MIS), and calls `Fabric::sample` and `Fabric::pdf` directly. Prints sums of the
//! results so that two builds can be compared.

use weft_bsdf::{Fabric, PRESET_KEYS, Vec2, Vec3};
use weft_stats::Pcg32;

fn main() {
    let rounds: u32 = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("ROUNDS must be a positive integer"))
        .unwrap_or(200);
    let fabrics: Vec<Fabric> = PRESET_KEYS
        .iter()
        .map(|k| Fabric::preset(k).expect("presets are valid"))
        .collect();
    let mut rng = Pcg32::new(7);
    let (mut pdf_sum, mut weight_sum, mut failed) = (0.0f64, 0.0f64, 0u64);
    let cosine = |u: Vec2| {
        let r = u.x.sqrt();
        let phi = std::f32::consts::TAU * u.y;
        Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u.x).max(0.0).sqrt())
    };
    for _ in 0..rounds {
        for fabric in &fabrics {
            let wo = cosine(Vec2::new(rng.next_f32(), rng.next_f32()));
            let mut sampler = fabric.sampler(wo);
            for _ in 0..4 {
                let wo = cosine(Vec2::new(rng.next_f32(), rng.next_f32()));
                sampler.reset(fabric, wo);
                let light = cosine(Vec2::new(rng.next_f32(), rng.next_f32()));
                pdf_sum += f64::from(sampler.pdf(light));
                let u = rng.next_f32();
                let d = Vec2::new(rng.next_f32(), rng.next_f32());
                match sampler.sample(u, d) {
                    Some(s) => {
                        pdf_sum += f64::from(s.pdf);
                        weight_sum += f64::from(s.weight.element_sum());
                    }
                    None => failed += 1,
                }
            }
            let u = rng.next_f32();
            let d = Vec2::new(rng.next_f32(), rng.next_f32());
            match fabric.sample(wo, u, d) {
                Some(s) => {
                    pdf_sum += f64::from(fabric.pdf(s.wi, wo));
                    weight_sum += f64::from(s.weight.element_sum());
                }
                None => failed += 1,
            }
        }
    }
    println!("pdf sum {pdf_sum:.6e}, weight sum {weight_sum:.6e}, failed {failed}");
}
