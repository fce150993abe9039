//! Directional albedo `rho(wo) = integral of F(wi, wo) dwi` (spec section 7).

use crate::{Fabric, Rgb, Vec3};
use std::f64::consts::TAU;

/// A directional albedo with an estimate of its integration error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Albedo {
    /// The integral at the full resolution.
    pub value: Rgb,
    /// `|value - value at half resolution|` per channel: the midpoint rule's error shrinks
    /// about fourfold per halving of the cell size, so this bounds the error of `value`
    /// with a margin once the lobes are resolved.
    pub error: Rgb,
}

/// The default grid: cells in `cos(theta)` and in `phi`.
pub const DEFAULT_RESOLUTION: (u32, u32) = (256, 512);

/// `rho(wo)` by the midpoint rule on a grid uniform in `(cos(theta_i), phi_i)`, where
/// `dwi = d(cos theta) d(phi)`, with `resolution = (n_cos_theta, n_phi)` cells, each at least 2.
pub fn directional_albedo(fabric: &Fabric, wo: Vec3, resolution: (u32, u32)) -> Albedo {
    let full = integrate(fabric, wo, resolution);
    let half = integrate(
        fabric,
        wo,
        ((resolution.0 / 2).max(1), (resolution.1 / 2).max(1)),
    );
    let to_rgb = |v: [f64; 3]| Rgb::new(v[0] as f32, v[1] as f32, v[2] as f32);
    let error = [0, 1, 2].map(|c| (full[c] - half[c]).abs());
    Albedo {
        value: to_rgb(full),
        error: to_rgb(error),
    }
}

fn integrate(fabric: &Fabric, wo: Vec3, (n_z, n_phi): (u32, u32)) -> [f64; 3] {
    let mut sum = [0.0f64; 3];
    for iz in 0..n_z {
        let z = (f64::from(iz) + 0.5) / f64::from(n_z);
        let r = (1.0 - z * z).max(0.0).sqrt();
        let mut row = [0.0f64; 3];
        for ip in 0..n_phi {
            let phi = TAU * (f64::from(ip) + 0.5) / f64::from(n_phi);
            let wi = Vec3::new((r * phi.cos()) as f32, (r * phi.sin()) as f32, z as f32);
            let f = fabric.eval(wi, wo);
            row[0] += f64::from(f.x);
            row[1] += f64::from(f.y);
            row[2] += f64::from(f.z);
        }
        for c in 0..3 {
            sum[c] += row[c];
        }
    }
    let cell = TAU / (f64::from(n_z) * f64::from(n_phi));
    sum.map(|s| s * cell)
}
