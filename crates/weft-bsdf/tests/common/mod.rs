//! Helpers shared by the BSDF integration tests.
#![allow(dead_code, missing_docs)]

use weft_bsdf::{FabricParams, FresnelMode, Quadrature, Rgb, ThreadParams, Vec3};

/// A thread set with a constant offset (degrees) and the given coverage.
pub fn flat_set(offset: f32, coverage: f32) -> ThreadParams {
    ThreadParams {
        eta: 1.5,
        albedo: Rgb::new(0.8, 0.5, 0.2),
        kd: 0.3,
        gamma_s: 10.0,
        gamma_v: 20.0,
        coverage,
        offsets: vec![offset],
        lengths: None,
    }
}

pub fn fabric_params(warp: ThreadParams, weft: ThreadParams) -> FabricParams {
    FabricParams {
        threads: [warp, weft],
        gap: Rgb::ZERO,
        quadrature: Quadrature::Midpoint,
        tangent_samples: None,
        fresnel: FresnelMode::Exact,
    }
}

/// A unit direction from polar and azimuth angles in degrees.
pub fn dir(theta_deg: f64, phi_deg: f64) -> Vec3 {
    let (t, p) = (theta_deg.to_radians(), phi_deg.to_radians());
    Vec3::new(
        (t.sin() * p.cos()) as f32,
        (t.sin() * p.sin()) as f32,
        t.cos() as f32,
    )
}

/// The grid of direction pairs used by the quadrature checks: polar angles 10..85
/// degrees, azimuths every 45 degrees starting off-axis.
pub fn direction_grid() -> Vec<Vec3> {
    let mut dirs = Vec::new();
    for theta in [10.0, 30.0, 50.0, 70.0, 85.0] {
        for k in 0..8 {
            dirs.push(dir(theta, 10.0 + 45.0 * f64::from(k)));
        }
    }
    dirs
}

/// Relative L1 distance sum |a - b| / sum |b| over all channels.
pub fn relative_l1(a: &[Rgb], b: &[Rgb]) -> f64 {
    let (mut num, mut den) = (0.0f64, 0.0f64);
    for (x, y) in a.iter().zip(b) {
        num += f64::from((*x - *y).abs().element_sum());
        den += f64::from(y.abs().element_sum());
    }
    num / den
}

pub fn assert_close(got: Rgb, want: [f64; 3], rel: f64, what: &str) {
    for c in 0..3 {
        let (g, w) = (f64::from(got[c]), want[c]);
        assert!(
            (g - w).abs() <= rel * w.abs(),
            "{what}: channel {c}: got {g:.9e}, want {w:.9e} (relative error {:.2e})",
            (g - w).abs() / w.abs()
        );
    }
}

/// Exact dielectric Fresnel in f64, written out independently of the crate.
pub fn fresnel(eta: f64, cos_i: f64) -> f64 {
    let sin_t = (1.0 - cos_i * cos_i).sqrt() / eta;
    let cos_t = (1.0 - sin_t * sin_t).sqrt();
    let rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    let rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    0.5 * (rs * rs + rp * rp)
}

/// The normalised Gaussian of the spec, gamma in degrees, x in radians.
pub fn gauss(gamma_deg: f64, x: f64) -> f64 {
    let g = gamma_deg.to_radians();
    (-x * x / (2.0 * g * g)).exp() / (g * (2.0 * std::f64::consts::PI).sqrt())
}

/// The blend u(x) of spec section 2.2, x in radians.
pub fn blend(x: f64) -> f64 {
    let s = 20f64.to_radians();
    (-x * x / (2.0 * s * s)).exp()
}
