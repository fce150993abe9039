//! Warps from the unit square used by the sampler, each with the density it realises.

use crate::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, TAU};

/// The inverse error function, `erf(erf_inv(x)) = x` for `x` in (-1, 1), in single
/// precision (relative error about 1e-7; M. Giles, "Approximating the erfinv function",
/// GPU Computing Gems, 2011). Infinite at +-1, NaN outside [-1, 1].
#[inline]
pub(crate) fn erf_inv(x: f32) -> f32 {
    let w = -((1.0 - x) * (1.0 + x)).ln();
    let p = if w < 5.0 {
        let w = w - 2.5;
        let mut p = 2.810_226_4e-8_f32;
        p = 3.432_739_4e-7 + p * w;
        p = -3.523_387_7e-6 + p * w;
        p = -4.391_506_5e-6 + p * w;
        p = 2.185_808_7e-4 + p * w;
        p = -1.253_725_e-3 + p * w;
        p = -4.177_681_6e-3 + p * w;
        p = 2.466_407_3e-1 + p * w;
        1.501_409_4 + p * w
    } else {
        let w = w.sqrt() - 3.0;
        let mut p = -2.002_142_6e-4_f32;
        p = 1.009_505_6e-4 + p * w;
        p = 1.349_343_2e-3 + p * w;
        p = -3.673_428_4e-3 + p * w;
        p = 5.739_507_7e-3 + p * w;
        p = -7.622_461_3e-3 + p * w;
        p = 9.438_870_5e-3 + p * w;
        p = 1.001_674 + p * w;
        2.832_976_8 + p * w
    };
    p * x
}

/// A normal variate of mean 0 and standard deviation `gamma` from `u` in [0, 1), by the
/// inverse of its distribution function: its density is `g(gamma, x)` of spec section
/// 2.1. Not finite for `u = 0`.
#[inline]
pub(crate) fn normal(gamma: f32, u: f32) -> f32 {
    gamma * std::f32::consts::SQRT_2 * erf_inv(2.0 * u - 1.0)
}

/// A direction on the upper hemisphere (z >= 0) with density `1 / (2 pi)`.
#[inline]
pub(crate) fn uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let (s, c) = (TAU * u.y).sin_cos();
    Vec3::new(r * c, r * s, z)
}

/// The density of [`uniform_hemisphere`].
pub(crate) const UNIFORM_HEMISPHERE_PDF: f32 = 0.5 * FRAC_1_PI;

/// A direction on the hemisphere about +z with density `z / pi` (Malley's method: a
/// uniform point on the unit disk, lifted).
#[inline]
pub(crate) fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let r = u.x.sqrt();
    let (s, c) = (TAU * u.y).sin_cos();
    Vec3::new(r * c, r * s, (1.0 - u.x).max(0.0).sqrt())
}

/// An azimuth `phi` in [-pi/2, pi/2] with density `cos(phi) / 2`.
#[inline]
pub(crate) fn cosine_azimuth(u: f32) -> f32 {
    (2.0 * u - 1.0).clamp(-1.0, 1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erf by its Taylor series in f64, accurate to 1e-15 for |x| <= 3.
    fn erf(x: f64) -> f64 {
        let mut term = x;
        let mut sum = x;
        for n in 1..200 {
            term *= -x * x / n as f64;
            sum += term / (2 * n + 1) as f64;
        }
        sum * 2.0 / std::f64::consts::PI.sqrt()
    }

    #[test]
    fn erf_inv_inverts_erf() {
        for k in -99..=99 {
            let x = k as f64 / 100.0;
            let y = f64::from(erf_inv(x as f32));
            assert!((erf(y) - x).abs() < 2e-7, "erf(erf_inv({x})) = {}", erf(y));
        }
        // Deep in the tail (the second branch), against a value from the series.
        let y = 2.5f64;
        let x = erf(y);
        assert!((f64::from(erf_inv(x as f32)) - y).abs() < 1e-3 * y);
    }

    /// The density realised by a warp is the reciprocal of its derivative; check it by
    /// central differences against the density the sampler's pdf uses.
    #[test]
    fn warps_realise_their_densities() {
        let h = 1e-3f64;
        let gamma = 0.1f32;
        for k in 1..40 {
            let u = k as f32 / 40.0;
            let d = (f64::from(normal(gamma, u + h as f32))
                - f64::from(normal(gamma, u - h as f32)))
                / (2.0 * h);
            let x = f64::from(normal(gamma, u));
            let g = (-x * x / (2.0 * 0.01)).exp() / (0.1 * (2.0 * std::f64::consts::PI).sqrt());
            assert!(
                (1.0 / d - g).abs() < 1e-3 * g,
                "normal at u = {u}: {} vs {g}",
                1.0 / d
            );

            let d = (f64::from(cosine_azimuth(u + h as f32))
                - f64::from(cosine_azimuth(u - h as f32)))
                / (2.0 * h);
            let phi = f64::from(cosine_azimuth(u));
            assert!((1.0 / d - 0.5 * phi.cos()).abs() < 2e-3, "cosine azimuth");
        }
    }
}
