//! `roughplastic`: Mitsuba 3's rough plastic, a microfacet dielectric coat (Beckmann or
//! GGX, isotropic) over a diffuse base.
//!
//! Parameters: `eta`, the coat's index over the outside (> 0, not 1); the distribution
//! (kind, `alpha`, `sample_visible`); `diffuse_reflectance` (textured), the base;
//! `specular_reflectance` (textured), a factor on the coat's lobe; `nonlinear`, as
//! `plastic`. Seen from `wo`, with `h` the half vector:
//!
//! - coat: `F(wo.h) D G / (4 cos theta_o)`, times `specular_reflectance`;
//! - base: `d / (1 - r) T(cos theta_o) T(cos theta_i) cos theta_i / (pi eta^2)`, with
//!   `d` the base (`r` replaced by `d r` when `nonlinear`).
//!
//! `T` is the coat's transmittance from outside (Fresnel and Smith's masking, integrated
//! over the visible normals) tabulated at 64 cosines and interpolated linearly; `r` is the
//! cosine-weighted hemispherical reflectance of the coat seen from inside. Both are
//! computed when the material is made, on Mitsuba's quadrature (Gauss-Legendre on the
//! visible-normal sampler's square, 32 x 32 nodes from the side of index above 1, 128 x
//! 128 from the other), so the values are Mitsuba's. The coat is sampled with probability
//! `(1 - T) w / ((1 - T) w + T (1 - w))`, `w` the mean of `specular_reflectance` over its
//! mean plus the base's mean (over the whole texture, as Mitsuba). Not modelled:
//! anisotropy (Mitsuba rejects it too), light scattered between the coat's microfacets.

use std::f32::consts::FRAC_1_PI;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use weft_core::fr_dielectric;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, same_side, sample_cosine_side};
use super::microfacet::{Microfacet, MicrofacetKind, reflect};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// Cosines at which the coat's transmittance is tabulated (Mitsuba's resolution).
const RES: usize = 64;

/// A rough plastic material.
#[derive(Clone, Debug)]
pub struct RoughPlasticMaterial {
    /// Index of refraction of the coat over the outside.
    pub eta: f32,
    /// The coat's microfacets (isotropic).
    pub distribution: Microfacet,
    /// The diffuse base.
    pub diffuse_reflectance: RgbTexture,
    /// Factor on the coat's lobe.
    pub specular_reflectance: RgbTexture,
    /// Mitsuba's `nonlinear` (see `plastic`).
    pub nonlinear: bool,
    /// Probability weight of the coat's lobe against the base's.
    pub specular_sampling_weight: f32,
    /// The coat's transmittance from outside at cosines `i / 63` (the first at 1e-6).
    pub transmittance: Arc<[f32; RES]>,
    /// The coat's hemispherical reflectance from inside.
    pub internal_reflectance: f32,
}

impl RoughPlasticMaterial {
    /// Rough plastic of coat index `eta` (> 0, not 1) and `kind` microfacets of roughness
    /// `alpha` (isotropic), over `diffuse` with the coat's lobe scaled by `specular`.
    pub fn new(
        eta: f32,
        kind: MicrofacetKind,
        alpha: f32,
        sample_visible: bool,
        diffuse: RgbTexture,
        specular: RgbTexture,
        nonlinear: bool,
    ) -> RoughPlasticMaterial {
        let distribution = Microfacet::new(kind, alpha, alpha, sample_visible);
        let (d_mean, s_mean) = (diffuse.mean(), specular.mean());
        let table = Microfacet::new(kind, alpha, alpha, true);
        let cosines: Vec<Vec3> = (0..RES)
            .map(|i| {
                let mu = (i as f32 / (RES - 1) as f32).max(1e-6);
                Vec3::new((1.0 - mu * mu).sqrt(), 0.0, mu)
            })
            .collect();
        let mut transmittance = [0.0; RES];
        for (t, &w) in transmittance.iter_mut().zip(&cosines) {
            *t = coat_integral(&table, w, eta, false);
        }
        let internal: f32 = cosines
            .iter()
            .map(|&w| coat_integral(&table, w, 1.0 / eta, true) * w.z)
            .sum();
        RoughPlasticMaterial {
            eta,
            distribution,
            diffuse_reflectance: diffuse,
            specular_reflectance: specular,
            nonlinear,
            // Both black: the coat and the base reflect nothing, either lobe will do
            // (Mitsuba's 0 / 0 here is a NaN weight).
            specular_sampling_weight: if d_mean + s_mean > 0.0 {
                s_mean / (d_mean + s_mean)
            } else {
                0.5
            },
            transmittance: Arc::new(transmittance),
            internal_reflectance: internal / RES as f32 * 2.0,
        }
    }
}

/// Gauss-Legendre nodes and weights of order `n` on [-1, 1] (Newton on the Legendre
/// polynomial, in f64).
fn gauss_legendre(n: usize) -> Vec<(f32, f32)> {
    (0..n)
        .map(|i| {
            // Ascending nodes: start from the Chebyshev-like guess of the i-th root.
            let mut x = -(std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    let p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let step = p1 / dp;
                x -= step;
                if step.abs() < 1e-15 {
                    break;
                }
            }
            (x as f32, (2.0 / ((1.0 - x * x) * dp * dp)) as f32)
        })
        .collect()
}

/// The share of light arriving from `w` (z > 0) on a rough interface of relative index
/// `eta` that leaves it unmasked, reflected (`reflected`) or transmitted, by Mitsuba's
/// quadrature over the visible-normal sampler's unit square.
fn coat_integral(d: &Microfacet, w: Vec3, eta: f32, reflected: bool) -> f32 {
    let rule = gauss_legendre(if eta > 1.0 { 32 } else { 128 });
    let mut sum = 0.0f32;
    for &(y, wy) in &rule {
        for &(x, wx) in &rule {
            let (m, _) = d.sample(w, Vec2::new(0.5 * x + 0.5, 0.5 * y + 0.5));
            let c = w.dot(m);
            let f = fr_dielectric(eta, c);
            let v = if reflected {
                let o = reflect(w, m);
                if o.z <= 0.0 {
                    0.0
                } else {
                    d.smith_g1(o, m) * f
                }
            } else {
                // Refract about m (c > 0 for the visible normals drawn).
                let sin2_t = (1.0 - c * c) / (eta * eta);
                if sin2_t >= 1.0 {
                    0.0
                } else {
                    let o = -w / eta + (c / eta - (1.0 - sin2_t).sqrt()) * m;
                    if o.z * w.z >= 0.0 {
                        0.0
                    } else {
                        d.smith_g1(o, m) * (1.0 - f)
                    }
                }
            };
            sum += v * wx * wy * 0.25;
        }
    }
    sum
}

impl MaterialModel for RoughPlasticMaterial {
    type Bxdf<'a> = RoughPlasticBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> RoughPlasticBxdf<'_> {
        let d = self.diffuse_reflectance.eval(ctx);
        let r = self.internal_reflectance;
        RoughPlasticBxdf {
            eta: self.eta,
            distribution: self.distribution,
            specular: self.specular_reflectance.eval(ctx),
            diffuse: d,
            base: if self.nonlinear {
                d / (Rgb::ONE - d * r)
            } else {
                d / (1.0 - r)
            },
            weight: self.specular_sampling_weight,
            transmittance: &self.transmittance,
        }
    }
}

/// Rough plastic at one hit.
#[derive(Clone, Copy, Debug)]
pub struct RoughPlasticBxdf<'a> {
    /// Coat index.
    pub eta: f32,
    /// The coat's microfacets.
    pub distribution: Microfacet,
    /// Factor on the coat's lobe.
    pub specular: Rgb,
    /// The base's reflectance.
    pub diffuse: Rgb,
    /// The base after the coat's internal reflections.
    pub base: Rgb,
    /// Sampling weight of the coat.
    pub weight: f32,
    /// The coat's tabulated transmittance.
    pub transmittance: &'a [f32; RES],
}

impl RoughPlasticBxdf<'_> {
    /// The tabulated transmittance at cosine `c` in [0, 1], linearly interpolated.
    #[inline]
    fn t(&self, c: f32) -> f32 {
        let x = c * (RES - 1) as f32;
        let i = (x as usize).min(RES - 2);
        let (v0, v1) = (self.transmittance[i], self.transmittance[i + 1]);
        let w = x - i as f32;
        v0 + (v1 - v0) * w
    }

    /// Probability of sampling the coat from cosine `c`.
    #[inline]
    fn specular_probability(&self, c: f32) -> f32 {
        let t = self.t(c);
        let ps = (1.0 - t) * self.weight;
        let pd = t * (1.0 - self.weight);
        ps / (ps + pd)
    }
}

/// `wi`, `wo` turned to the upper side together (both must be on `wo`'s side).
#[inline]
fn upper(wi: Vec3, wo: Vec3) -> (Vec3, Vec3) {
    if wo.z < 0.0 { (-wi, -wo) } else { (wi, wo) }
}

impl Bxdf<'_> for RoughPlasticBxdf<'_> {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::REFLECTION
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if !same_side(wi, wo) || wi.z == 0.0 || wo.z == 0.0 {
            return Rgb::ZERO;
        }
        let (wi, wo) = upper(wi, wo);
        let h = (wi + wo).normalize();
        let dist = self.distribution;
        let coat =
            fr_dielectric(self.eta, wo.dot(h)) * dist.d(h) * dist.g(wo, wi, h) / (4.0 * wo.z);
        let base = self.t(wo.z) * self.t(wi.z) * FRAC_1_PI * wi.z / (self.eta * self.eta);
        let v = self.specular * coat + self.base * base;
        if v.is_finite() { v } else { Rgb::ZERO }
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        if !same_side(wi, wo) || wi.z == 0.0 || wo.z == 0.0 {
            return 0.0;
        }
        let (wi, wo) = upper(wi, wo);
        let ps = self.specular_probability(wo.z);
        let h = (wi + wo).normalize();
        let coat = self.distribution.pdf(wo, h) / (4.0 * wo.dot(h));
        let p = ps * coat + (1.0 - ps) * wi.z * FRAC_1_PI;
        if p.is_finite() { p } else { 0.0 }
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, s: &()) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let sign = wo.z.signum();
        let wo_up = wo * sign;
        let wi = if u_lobe < self.specular_probability(wo_up.z) {
            let (m, _) = self.distribution.sample(wo_up, u);
            reflect(wo_up, m) * sign
        } else {
            sample_cosine_side(wo, u).0
        };
        let pdf = self.pdf(wi, wo, s);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi,
            weight: self.eval(wi, wo) / pdf,
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.diffuse
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::checks;

    fn plastic(
        kind: MicrofacetKind,
        eta: f32,
        alpha: f32,
        vis: bool,
        d: Rgb,
    ) -> RoughPlasticMaterial {
        RoughPlasticMaterial::new(
            eta,
            kind,
            alpha,
            vis,
            RgbTexture::Constant(d),
            RgbTexture::Constant(Rgb::ONE),
            false,
        )
    }

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in [32, 128] {
            let rule = gauss_legendre(n);
            let s: f64 = rule.iter().map(|&(_, w)| f64::from(w)).sum();
            assert!((s - 2.0).abs() < 1e-5, "{n}: {s}");
            // x^4 over [-1, 1] = 2/5.
            let s: f64 = rule.iter().map(|&(x, w)| f64::from(w * x.powi(4))).sum();
            assert!((s - 0.4).abs() < 1e-5, "{n}: {s}");
        }
    }

    /// A nearly smooth coat transmits 1 - F at each cosine and reflects, from inside, the
    /// cosine-weighted average of F of the inverse index (within the table's resolution).
    #[test]
    fn smooth_limit_matches_fresnel() {
        let m = plastic(MicrofacetKind::Ggx, 1.5, 1e-4, true, Rgb::splat(0.5));
        for (i, &t) in m.transmittance.iter().enumerate().skip(1) {
            let c = i as f32 / 63.0;
            let f = 1.0 - fr_dielectric(1.5, c);
            assert!((t - f).abs() < 1e-3, "cos {c}: {t} vs {f}");
        }
        // Fdr_int of 1 / 1.5, from the integrated formula: 0.5963 (2 int F cos d cos).
        let fdr = weft_core::fr_diffuse_reflectance(1.0 / 1.5);
        assert!(
            (m.internal_reflectance - fdr).abs() < 0.01,
            "{}",
            m.internal_reflectance
        );
    }

    #[test]
    fn rough_plastics_pass_every_check() {
        let sets = [
            (
                MicrofacetKind::Beckmann,
                1.49,
                0.1,
                true,
                Rgb::new(0.2, 0.5, 0.8),
            ),
            (MicrofacetKind::Ggx, 1.5, 0.3, true, Rgb::ONE),
            (MicrofacetKind::Ggx, 1.33, 0.5, false, Rgb::splat(0.9)),
            (MicrofacetKind::Beckmann, 1.7, 0.4, false, Rgb::splat(0.0)),
        ];
        let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
        for (k, &(kind, eta, alpha, vis, d)) in sets.iter().enumerate() {
            let m = plastic(kind, eta, alpha, vis, d);
            let b = m.bxdf(&TextureContext::at_uv(Vec2::ZERO));
            checks::all(b.into(), true, n, k as u64 * checks::TESTS_PER_MODEL as u64);
        }
    }

    /// The sampling weight is Mitsuba's: with the default white specular factor and a base
    /// of mean 0.5, w = 1 / 1.5; a lossless coat's probability follows 1 - T.
    #[test]
    fn sampling_weight_by_hand() {
        let m = plastic(
            MicrofacetKind::Beckmann,
            1.5,
            0.2,
            true,
            Rgb::new(0.2, 0.5, 0.8),
        );
        assert!((m.specular_sampling_weight - 1.0 / 1.5).abs() < 1e-6);
        let b = m.bxdf(&TextureContext::at_uv(Vec2::ZERO));
        let t = b.t(1.0);
        let w = 1.0 / 1.5;
        let want = (1.0 - t) * w / ((1.0 - t) * w + t * (1.0 - w));
        assert!((b.specular_probability(1.0) - want).abs() < 1e-6);
    }

    /// Both reflectances black: no lobe weight of 0 / 0. Nothing is reflected, and the
    /// samples carry a finite zero weight rather than a NaN that would reach the image.
    #[test]
    fn black_coat_over_black_base_reflects_nothing_finitely() {
        let m = RoughPlasticMaterial::new(
            1.5,
            MicrofacetKind::Ggx,
            0.3,
            true,
            RgbTexture::Constant(Rgb::ZERO),
            RgbTexture::Constant(Rgb::ZERO),
            false,
        );
        assert_eq!(m.specular_sampling_weight, 0.5);
        let b = m.bxdf(&TextureContext::at_uv(Vec2::ZERO));
        let wo = Vec3::new(0.3, 0.2, 0.9).normalize();
        for k in 0..16 {
            let u = Vec2::new((k as f32 + 0.5) / 16.0, 0.37);
            let wi = Vec3::new(u.x - 0.5, 0.1, 0.8).normalize();
            assert_eq!(b.eval(wi, wo), Rgb::ZERO);
            assert!(b.pdf(wi, wo, &()).is_finite());
            if let Some(s) = b.sample(wo, u.x, u, &()) {
                assert!(s.weight.is_finite() && s.pdf.is_finite(), "{s:?}");
            }
        }
    }
}
