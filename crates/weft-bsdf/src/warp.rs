//! Warps from the unit square used by the sampling lobes, each with the density it realises.

use crate::fastmath::{exp2_neg_nearest, sin_cos};
use crate::lanes::Lane;
use crate::{Vec2, Vec3};
use std::f32::consts::TAU;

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

/// A normal distribution of mean 0 and standard deviation `gamma` truncated to
/// `[lo, hi]` (with `lo <= 0 <= hi`), sampled by inverting its distribution function.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TruncatedNormal {
    /// `gamma sqrt(2)`.
    scale: f32,
    /// `log2(e) / (2 gamma^2)` and `1 / (gamma sqrt(2 pi) mass)`, for the density.
    exp2_scale: f32,
    norm: f32,
    /// `erf(lo / scale)` and `erf(hi / scale) - erf(lo / scale)`.
    erf_lo: f32,
    erf_span: f32,
}

/// The error function in single precision on lanes, absolute error below 6e-7
/// (Abramowitz and Stegun 7.1.26, 1.5e-7, plus rounding; `exp(-x^2)` as
/// [`exp2_neg_nearest`] of `-x^2 log2(e)`, whose relative error of 2e-7 adds at most
/// 2e-7; 5.5e-7 measured); exactly +-1 beyond |x| = 3.9, where 1 - erf(x) is below f32's
/// epsilon. (Its bits are those of the sampled directions: the truncated normals'
/// `erf_lo` and `erf_span`, which the density reads too, so the draws' density is the
/// density's but in slivers at the range's ends of mass below 1.3e-6; see
/// `docs/model.md`.)
#[inline(always)]
pub(crate) fn erf_lanes<L: Lane>(x: L) -> L {
    let s = L::splat;
    let a = x.abs();
    let t = s(1.0) / (s(1.0) + s(0.327_591_1) * a);
    let poly = t
        * (s(0.254_829_6)
            + t * (s(-0.284_496_74)
                + t * (s(1.421_413_8) + t * (s(-1.453_152) + t * s(1.061_405_4)))));
    let r = (s(1.0) - poly * exp2_neg_nearest(a * s(-std::f32::consts::LOG2_E) * a)).copysign(x);
    L::select(a.ge(s(3.9)), s(1.0).copysign(x), r)
}

/// [`erf_lanes`], with the polynomial and the exponential left out when every lane is at
/// least 3.9 from 0 (where `erf_lanes` gives +-1 from them too): the ends of a sharp lobe's
/// range mostly are, many widths away from its mean. The same bits.
#[inline(always)]
fn erf_or_one<L: Lane>(x: L) -> L {
    if L::all(x.abs().ge(L::splat(3.9))) {
        L::splat(1.0).copysign(x)
    } else {
        erf_lanes(x)
    }
}

/// [`TruncatedNormal::density`] from its constants, on any lanes: `norm 2^(-x^2
/// exp2_scale)`, `exp2_scale = log2(e) / (2 gamma^2)` (relative error below 3e-7 for
/// exponents down to -10: [`exp2_neg_nearest`]'s 2e-7 and the rounding of the product).
#[inline(always)]
pub(crate) fn normal_density<L: Lane>(norm: L, exp2_scale: L, x: L) -> L {
    norm * exp2_neg_nearest(x.negate() * x * exp2_scale)
}

/// The constants of a [`TruncatedNormal`] of deviation `gamma` that do not depend on its
/// range, `[gamma sqrt(2), log2(e) / (2 gamma^2), 2 / (gamma sqrt(2 pi))]`, as
/// [`TruncatedNormal::new_lanes`] takes them: a thread set's lobes compute them once.
#[inline]
pub(crate) fn normal_consts(gamma: f32) -> [f32; 3] {
    [
        gamma * std::f32::consts::SQRT_2,
        (0.5 * std::f32::consts::LOG2_E) / (gamma * gamma),
        2.0 / (gamma * (2.0 * std::f32::consts::PI).sqrt()),
    ]
}

impl TruncatedNormal {
    /// A placeholder for lobes without energy (density 0); never sampled.
    pub const UNUSED: TruncatedNormal = TruncatedNormal {
        scale: 1.0,
        exp2_scale: 0.5,
        norm: 0.0,
        erf_lo: 0.0,
        erf_span: 0.0,
    };

    /// The distribution of deviation `gamma` on `[lo, hi]`: [`TruncatedNormal::new_lanes`]
    /// on one lane, of [`normal_consts`].
    #[inline]
    pub fn new(gamma: f32, lo: f32, hi: f32) -> TruncatedNormal {
        TruncatedNormal::from_parts(TruncatedNormal::new_lanes(normal_consts(gamma), lo, hi))
    }

    /// The density `g(gamma, x) / mass()` of the truncated distribution at `x` in `[lo, hi]`.
    #[inline]
    pub fn density(&self, x: f32) -> f32 {
        normal_density(self.norm, self.exp2_scale, x)
    }

    /// The distributions of the constants `[scale, exp2_scale, norm_scale]`
    /// ([`normal_consts`]) on the ranges `[lo, hi]`, on lanes: `[scale, exp2_scale, norm,
    /// erf_lo, erf_span]` per lane, `norm = norm_scale / erf_span`;
    /// [`TruncatedNormal::from_parts`] makes one lane's distribution of them.
    #[inline(always)]
    pub fn new_lanes<L: Lane>([scale, exp2_scale, norm_scale]: [L; 3], lo: L, hi: L) -> [L; 5] {
        let erf_lo = erf_or_one(lo / scale);
        let erf_span = erf_or_one(hi / scale) - erf_lo;
        [scale, exp2_scale, norm_scale / erf_span, erf_lo, erf_span]
    }

    /// The distribution of one lane of [`TruncatedNormal::new_lanes`].
    #[inline(always)]
    pub fn from_parts([scale, exp2_scale, norm, erf_lo, erf_span]: [f32; 5]) -> TruncatedNormal {
        TruncatedNormal {
            scale,
            exp2_scale,
            norm,
            erf_lo,
            erf_span,
        }
    }

    /// The parts [`TruncatedNormal::from_parts`] takes.
    #[cfg(test)]
    pub fn parts(&self) -> [f32; 5] {
        [
            self.scale,
            self.exp2_scale,
            self.norm,
            self.erf_lo,
            self.erf_span,
        ]
    }

    /// The mass of the untruncated distribution inside `[lo, hi]`: the density of the
    /// truncated one is `g(gamma, x) / mass()`.
    #[cfg(test)]
    pub fn mass(&self) -> f32 {
        0.5 * self.erf_span
    }

    /// The variate for `u` in [0, 1): `x = scale erf_inv(erf(lo / scale) + u span)`, whose
    /// density `1 / (dx/du)` is `g(gamma, x) / mass()`. Not clamped to `[lo, hi]`: it can
    /// leave it by rounding near the ends, or be infinite where `erf(hi / scale)` rounds
    /// to 1.
    #[inline]
    pub fn sample(&self, u: f32) -> f32 {
        self.scale * erf_inv(self.erf_lo + u * self.erf_span)
    }
}

/// A direction on the hemisphere about +z with density `z / pi` (Malley's method: a
/// uniform point on the unit disk, lifted).
#[inline]
pub(crate) fn cosine_hemisphere(u: Vec2) -> Vec3 {
    let r = u.x.sqrt();
    let (s, c) = sin_cos(TAU * u.y);
    Vec3::new(r * c, r * s, (1.0 - u.x).max(0.0).sqrt())
}

/// An azimuth `phi` in `[-asin(s), asin(s)]` with density `cos(phi) / (2 s)`, for `s` in
/// (0, 1] (`s = 1`: [-pi/2, pi/2]).
#[inline]
pub(crate) fn cosine_azimuth(s: f32, u: f32) -> f32 {
    ((2.0 * u - 1.0) * s).clamp(-1.0, 1.0).asin()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// erf by its Taylor series in f64, accurate to 1e-12 for |x| <= 3.9.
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
    fn erf_matches_the_series() {
        // Every 2^-16 on [-3.9, 3.9] (511,181 points): Abramowitz and Stegun's 1.5e-7,
        // plus f32 rounding and exp2_neg_nearest's 2e-7 relative (5.5e-7 measured), below
        // the stated 6e-7.
        let mut worst = 0.0f64;
        for k in -255_590..=255_590 {
            let x = (k as f32 / 65_536.0) as f64;
            let got = f64::from(erf_lanes(x as f32));
            worst = worst.max((got - erf(x)).abs());
        }
        assert!(worst < 6e-7, "worst erf error {worst:e}");
        // +-1 beyond 3.9, where 1 - erf(x) < 3.5e-8 (below f32's epsilon).
        assert!(1.0 - erf(3.9) < 3.5e-8);
        for x in [3.9f32, 4.0, 10.0, f32::INFINITY] {
            assert_eq!(erf_lanes(x), 1.0);
            assert_eq!(erf_lanes(-x), -1.0);
        }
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
    /// central differences against the density the lobes' pdf uses.
    #[test]
    fn warps_realise_their_densities() {
        let h = 1e-3f64;
        for (gamma, lo, hi) in [
            (0.1f32, -0.2f32, 0.4f32),
            (0.5, -1.0, 0.3),
            (0.05, -0.2, 0.1),
        ] {
            let n = TruncatedNormal::new(gamma, lo, hi);
            let (g, lo, hi) = (f64::from(gamma), f64::from(lo), f64::from(hi));
            let mass = 0.5 * (erf(hi / (g * 2f64.sqrt())) - erf(lo / (g * 2f64.sqrt())));
            assert!(
                (f64::from(n.mass()) - mass).abs() < 3e-7,
                "mass {} vs {mass}",
                n.mass()
            );
            let x = 0.3 * lo + 0.2 * hi;
            let want = (-x * x / (2.0 * g * g)).exp() / (g * (2.0 * std::f64::consts::PI).sqrt());
            assert!((f64::from(n.density(x as f32)) - want / mass).abs() < 1e-5 * want / mass);
            assert!((f64::from(n.sample(0.0)) - lo).abs() < 1e-4 * g.max(1.0));
            for k in 1..40 {
                let u = k as f64 / 40.0;
                let f = |u: f64| f64::from(n.sample(u as f32));
                let d = (f(u + h) - f(u - h)) / (2.0 * h);
                let x = f(u);
                let want = (-x * x / (2.0 * g * g)).exp()
                    / (g * (2.0 * std::f64::consts::PI).sqrt())
                    / mass;
                assert!(
                    (1.0 / d - want).abs() < 2e-3 * want,
                    "truncated normal at u = {u}"
                );
            }
        }
        for k in 1..40 {
            let u = k as f32 / 40.0;
            for s in [1.0f32, 0.6, 0.25] {
                let d = (f64::from(cosine_azimuth(s, u + h as f32))
                    - f64::from(cosine_azimuth(s, u - h as f32)))
                    / (2.0 * h);
                let phi = f64::from(cosine_azimuth(s, u));
                let want = phi.cos() / (2.0 * f64::from(s));
                assert!(
                    (1.0 / d - want).abs() < 2e-3 * want,
                    "cosine azimuth, s = {s}"
                );
                assert!(phi.sin().abs() <= f64::from(s) + 1e-6);
            }
        }
    }
}
