//! `principled`: Mitsuba 3's Disney-style BSDF (Burley 2012, with the transmission of
//! Burley 2015), evaluated, sampled and its density computed as Mitsuba 3 does.
//!
//! Lobes, seen from `wo` above the surface (every weight is a texture evaluated at the
//! hit; `m` metallic, `t` spec_trans):
//!
//! - main specular reflection, GGX of roughness `roughness^2` (stretched by `anisotropic`),
//!   with a Fresnel term mixing the dielectric's (weight `(1 - m)(1 - spec_tint)`),
//!   Schlick's of the metal `m base_color`, and Schlick's of the tinted dielectric;
//! - specular transmission, weight `(1 - m) t`, Walter et al.'s microfacet refraction
//!   coloured by `sqrt(base_color)`;
//! - the clearcoat, `clearcoat / 4` times GTR1 (alpha from 0.1 to 0.001 with
//!   `clearcoat_gloss`), Schlick's Fresnel of r0 = 0.04 and GGX masking of roughness 0.25
//!   (Mitsuba's form: no `1 / (4 cos cos)`);
//! - Burley's diffuse with retro-reflection, weight `(1 - m)(1 - t)`, blended towards
//!   the fake subsurface by `flatness`;
//! - sheen, `sheen (1 - m)` times Schlick's weight of the half angle, tinted by
//!   `sheen_tint` (only where the diffuse lobe is on, as in Mitsuba).
//!
//! Sampling picks diffuse, clearcoat, transmission or reflection in proportion to
//! `diffuse_reflectance_sampling_rate (1 - m)(1 - t)`, `clearcoat_sampling_rate clearcoat
//! / 4`, `main_specular_sampling_rate (1 - m) t (1 - F)` and the rest of the specular
//! rate, with `F` the dielectric Fresnel at the sampled visible GGX normal; the pdf is the
//! mixture's. From inside (`wo` below, only with transmission) only the specular lobes
//! remain, chosen by `F`, with the dielectric Fresnel `(1 - m) t F` on reflection.
//!
//! Without `spec_trans` the material is two-sided as every weft material is (a `wo` below
//! sees the front's lobes, mirrored); Mitsuba's is black from behind. With `spec_trans`,
//! the back is the inside of the interface, as in Mitsuba. Radiance is scaled by
//! `1 / eta'^2` through the interface (Mitsuba's radiance mode).

use glam::{Vec2, Vec3};
use weft_core::sample_cosine_hemisphere;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::microfacet::{Microfacet, MicrofacetKind, reflect};
use super::principled_lobes::{
    Gtr1, calc_schlick, clearcoat_g, diffuse, dist_params, fresnel, mac_mic, refract, schlick_r0,
    sheen, tint,
};
use crate::Rgb;
use crate::texture::{FloatTexture, RgbTexture, Texture, TextureContext};

/// The relative weights of the lobes in sampling (Mitsuba's `*_sampling_rate`, default 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipledRates {
    /// `main_specular_sampling_rate`: the main specular lobes.
    pub specular: f32,
    /// `clearcoat_sampling_rate`: the clearcoat.
    pub clearcoat: f32,
    /// `diffuse_reflectance_sampling_rate`: the diffuse lobe.
    pub diffuse: f32,
}

impl Default for PrincipledRates {
    fn default() -> Self {
        PrincipledRates {
            specular: 1.0,
            clearcoat: 1.0,
            diffuse: 1.0,
        }
    }
}

/// A principled material: Mitsuba's parameters, each a texture but `eta`.
#[derive(Clone, Debug)]
pub struct PrincipledMaterial {
    /// `base_color` (default 0.5).
    pub base_color: RgbTexture,
    /// `roughness` (default 0.5): GGX alpha is its square.
    pub roughness: FloatTexture,
    /// `anisotropic` (default 0); `None` when not given (Mitsuba then skips the
    /// stretching, which at 0 is the identity anyway).
    pub anisotropic: Option<FloatTexture>,
    /// `metallic` (default 0).
    pub metallic: FloatTexture,
    /// `spec_trans` (default 0); `None` when not given or 0: no transmission lobe, and the
    /// material is two-sided.
    pub spec_trans: Option<FloatTexture>,
    /// The relative index of refraction inside over outside, from `eta` or `specular`.
    pub eta: f32,
    /// `spec_tint` (default 0).
    pub spec_tint: FloatTexture,
    /// `sheen` (default 0).
    pub sheen: FloatTexture,
    /// `sheen_tint` (default 0).
    pub sheen_tint: FloatTexture,
    /// `flatness` (default 0).
    pub flatness: FloatTexture,
    /// `clearcoat` (default 0).
    pub clearcoat: FloatTexture,
    /// `clearcoat_gloss` (default 0).
    pub clearcoat_gloss: FloatTexture,
    /// The lobes' sampling rates.
    pub rates: PrincipledRates,
}

impl PrincipledMaterial {
    /// Mitsuba's defaults: base colour 0.5, roughness 0.5, specular 0.5, every other
    /// weight 0.
    pub fn new() -> PrincipledMaterial {
        let zero = FloatTexture::Constant(0.0);
        PrincipledMaterial {
            base_color: RgbTexture::Constant(Rgb::splat(0.5)),
            roughness: FloatTexture::Constant(0.5),
            anisotropic: None,
            metallic: zero.clone(),
            spec_trans: None,
            eta: eta_from_specular(0.5, false),
            spec_tint: zero.clone(),
            sheen: zero.clone(),
            sheen_tint: zero.clone(),
            flatness: zero.clone(),
            clearcoat: zero.clone(),
            clearcoat_gloss: zero,
            rates: PrincipledRates::default(),
        }
    }
}

impl Default for PrincipledMaterial {
    fn default() -> Self {
        PrincipledMaterial::new()
    }
}

/// The index of refraction of Mitsuba's `specular` (the Disney parameter, whose r0 is
/// `0.08 specular`): `2 / (1 - sqrt(0.08 specular)) - 1`; a specular of 0 becomes 1e-3
/// when the material transmits (an index of 1 would not refract), as in Mitsuba.
pub fn eta_from_specular(specular: f32, transmits: bool) -> f32 {
    let s = if transmits && specular == 0.0 {
        1e-3
    } else {
        specular
    };
    2.0 / (1.0 - (0.08 * s).sqrt()) - 1.0
}

/// Mitsuba's `eta` as given: 1 becomes 1.001 when the material transmits.
pub fn eta_given(eta: f32, transmits: bool) -> f32 {
    if transmits && eta == 1.0 { 1.001 } else { eta }
}

impl MaterialModel for PrincipledMaterial {
    type Bxdf<'a> = PrincipledBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> PrincipledBxdf {
        let opt = |t: &Option<FloatTexture>| t.as_ref().map_or(0.0, |t| t.eval(ctx));
        let roughness = self.roughness.eval(ctx);
        let (ax, ay) = dist_params(
            opt(&self.anisotropic),
            roughness,
            self.anisotropic.is_some(),
        );
        PrincipledBxdf {
            base_color: self.base_color.eval(ctx),
            roughness,
            distribution: Microfacet::new(MicrofacetKind::Ggx, ax, ay, true),
            metallic: self.metallic.eval(ctx),
            spec_trans: opt(&self.spec_trans),
            transmits: self.spec_trans.is_some(),
            eta: self.eta,
            spec_tint: self.spec_tint.eval(ctx),
            sheen: self.sheen.eval(ctx),
            sheen_tint: self.sheen_tint.eval(ctx),
            flatness: self.flatness.eval(ctx),
            clearcoat: self.clearcoat.eval(ctx),
            clearcoat_distribution: Gtr1::for_gloss(self.clearcoat_gloss.eval(ctx)),
            rates: self.rates,
        }
    }
}

/// A principled material at one hit.
#[derive(Clone, Copy, Debug)]
pub struct PrincipledBxdf {
    base_color: Rgb,
    roughness: f32,
    distribution: Microfacet,
    metallic: f32,
    spec_trans: f32,
    /// Whether the transmission lobe exists (Mitsuba's `m_has_spec_trans`).
    transmits: bool,
    eta: f32,
    spec_tint: f32,
    sheen: f32,
    sheen_tint: f32,
    flatness: f32,
    clearcoat: f32,
    clearcoat_distribution: Gtr1,
    rates: PrincipledRates,
}

/// The lobes' selection probabilities for a viewer on the `front` side and dielectric
/// Fresnel `f`: (specular reflection, transmission, clearcoat, diffuse), normalised.
struct Probabilities {
    reflect: f32,
    transmit: f32,
    clearcoat: f32,
    diffuse: f32,
}

impl PrincipledBxdf {
    /// `(1 - m)(1 - t)` and `(1 - m) t`: the weights of the opaque and transmitting parts.
    #[inline]
    fn weights(&self) -> (f32, f32) {
        let m1 = 1.0 - self.metallic;
        (m1 * (1.0 - self.spec_trans), m1 * self.spec_trans)
    }

    /// `wo` and `wi` as the model sees them: mirrored to the front when the material is
    /// opaque and `wo` below (two-sided), and the factor that mirrors back.
    #[inline]
    fn oriented(&self, wi: Vec3, wo: Vec3) -> (Vec3, Vec3, Vec3) {
        let flip = if !self.transmits && wo.z < 0.0 {
            Vec3::new(1.0, 1.0, -1.0)
        } else {
            Vec3::ONE
        };
        (wi * flip, wo * flip, flip)
    }

    #[inline]
    fn probabilities(&self, front: bool, f: f32) -> Probabilities {
        let (brdf, bsdf) = self.weights();
        let r = self.rates;
        let (reflect, transmit, clearcoat, diffuse) = if front {
            (
                r.specular * (1.0 - bsdf * (1.0 - f)),
                if self.transmits {
                    r.specular * bsdf * (1.0 - f)
                } else {
                    0.0
                },
                0.25 * self.clearcoat * r.clearcoat,
                brdf * r.diffuse,
            )
        } else {
            (f, if self.transmits { 1.0 - f } else { 0.0 }, 0.0, 0.0)
        };
        let s = 1.0 / (reflect + transmit + clearcoat + diffuse);
        Probabilities {
            reflect: reflect * s,
            transmit: transmit * s,
            clearcoat: clearcoat * s,
            diffuse: diffuse * s,
        }
    }

    /// The half vector of the pair, on the normal's side (`eta_path` the index ratio
    /// seen from `v`'s side).
    #[inline]
    fn half_vector(v: Vec3, l: Vec3, reflects: bool, eta_path: f32) -> Vec3 {
        let h = (v + l * if reflects { 1.0 } else { eta_path }).normalize();
        if h.z < 0.0 { -h } else { h }
    }

    /// The Fresnel term of the main reflection at micro-cosine `cos`: dielectric,
    /// metallic and tinted parts in front; from inside the dielectric's alone, weighted by
    /// the transmitting part.
    #[inline]
    fn principled_fresnel(&self, f: f32, cos: f32, front: bool) -> Rgb {
        let (_, bsdf) = self.weights();
        if !front {
            return Rgb::splat(bsdf * f);
        }
        let m = self.metallic;
        let eta_it = if cos >= 0.0 { self.eta } else { 1.0 / self.eta };
        let metal = calc_schlick(self.base_color, cos, self.eta) * m;
        let r0 = tint(self.base_color) * schlick_r0(eta_it);
        let tinted = calc_schlick(r0, cos, self.eta) * ((1.0 - m) * self.spec_tint);
        Rgb::splat((1.0 - m) * (1.0 - self.spec_tint) * f) + (metal + tinted)
    }

    /// eval in Mitsuba's roles: `v` towards the viewer, `l` the light.
    fn eval_oriented(&self, v: Vec3, l: Vec3) -> Rgb {
        let (cos_v, cos_l) = (v.z, l.z);
        if cos_v == 0.0 {
            return Rgb::ZERO;
        }
        let (brdf, bsdf) = self.weights();
        let reflects = cos_v * cos_l > 0.0;
        let refracts = cos_v * cos_l < 0.0;
        let front = cos_v > 0.0;
        let eta_path = if front { self.eta } else { 1.0 / self.eta };
        let h = Self::half_vector(v, l, reflects, eta_path);
        if !h.is_finite() {
            return Rgb::ZERO;
        }
        let (vh, lh) = (v.dot(h), l.dot(h));
        let (f, ..) = fresnel(vh, self.eta);
        let reflect_ok = reflects && mac_mic(h, v, l, cos_v, true);
        let dist = self.distribution;
        let d = dist.d(h);
        let g = dist.g(v, l, h);
        let mut value = Rgb::ZERO;
        if reflect_ok && f > 0.0 {
            value += self.principled_fresnel(f, vh, front) * (d * g / (4.0 * cos_v.abs()));
        }
        if self.transmits && bsdf > 0.0 && refracts && mac_mic(h, v, l, cos_v, false) && f < 1.0 {
            let scale = 1.0 / (eta_path * eta_path);
            let den = vh + eta_path * lh;
            let t = (scale * (1.0 - f) * d * g * eta_path * eta_path * vh * lh
                / (cos_v * den * den))
                .abs();
            let c = self.base_color;
            value += Rgb::new(c.x.sqrt(), c.y.sqrt(), c.z.sqrt()) * (bsdf * t);
        }
        if self.clearcoat > 0.0 && reflect_ok && front {
            let fcc = calc_schlick(Rgb::splat(0.04), vh, self.eta).x;
            let dcc = self.clearcoat_distribution.d(h);
            let gcc = clearcoat_g(v, l, h);
            value += Rgb::splat(self.clearcoat * 0.25 * fcc * dcc * gcc * cos_l.abs());
        }
        if brdf > 0.0 && reflects && front {
            let cos_d = h.dot(l);
            let f_d = diffuse(cos_v, cos_l, cos_d, self.roughness, self.flatness);
            value += self.base_color * (brdf * f_d);
            if self.sheen > 0.0 && 1.0 - self.metallic > 0.0 {
                value += sheen(self.base_color, self.sheen_tint, cos_d, cos_l)
                    * (self.sheen * (1.0 - self.metallic));
            }
        }
        value
    }

    /// pdf in Mitsuba's roles.
    fn pdf_oriented(&self, v: Vec3, l: Vec3) -> f32 {
        let (cos_v, cos_l) = (v.z, l.z);
        if cos_v == 0.0 {
            return 0.0;
        }
        let front = cos_v > 0.0;
        let eta_path = if front { self.eta } else { 1.0 / self.eta };
        let reflects = cos_v * cos_l > 0.0;
        let refracts = cos_v * cos_l < 0.0;
        let h = Self::half_vector(v, l, reflects, eta_path);
        if !h.is_finite() {
            return 0.0;
        }
        let (vh, lh) = (v.dot(h), l.dot(h));
        let (f, ..) = fresnel(vh, self.eta);
        let p = self.probabilities(front, f);
        let dwh_dwo = if self.transmits && !reflects {
            (eta_path * eta_path * lh / (vh + eta_path * lh).powi(2)).abs()
        } else {
            (1.0 / (4.0 * lh)).abs()
        };
        let v_up = if front { v } else { -v };
        let mut pdf = 0.0;
        let reflect_ok = reflects && mac_mic(h, v, l, cos_v, true);
        if reflect_ok {
            pdf += p.reflect * self.distribution.pdf(v_up, h) * dwh_dwo;
            pdf += p.clearcoat * self.clearcoat_distribution.pdf(h) * dwh_dwo;
        }
        if reflects {
            pdf += p.diffuse * cos_l * std::f32::consts::FRAC_1_PI;
        }
        if self.transmits && refracts && mac_mic(h, v, l, cos_v, false) {
            pdf += p.transmit * self.distribution.pdf(v_up, h) * dwh_dwo;
        }
        if pdf.is_finite() { pdf } else { 0.0 }
    }

    /// A direction `l` sampled in Mitsuba's roles, or None where Mitsuba's sample is
    /// inactive.
    fn sample_oriented(&self, v: Vec3, u_lobe: f32, u: Vec2) -> Option<Vec3> {
        let cos_v = v.z;
        if cos_v == 0.0 {
            return None;
        }
        let (_, bsdf) = self.weights();
        let front = cos_v > 0.0;
        if !(front || (self.transmits && bsdf > 0.0)) {
            return None;
        }
        let v_up = if front { v } else { -v };
        let (m, _) = self.distribution.sample(v_up, u);
        let (f, cos_t, _, eta_ti) = fresnel(v.dot(m), self.eta);
        let p = self.probabilities(front, f);
        let l = if u_lobe < p.diffuse {
            let l = sample_cosine_hemisphere(u);
            (cos_v * l.z > 0.0).then_some(l)?
        } else if u_lobe < p.diffuse + p.clearcoat {
            let mc = self.clearcoat_distribution.sample(u);
            let l = reflect(v, mc);
            (cos_v * l.z > 0.0 && mac_mic(mc, v, l, cos_v, true)).then_some(l)?
        } else if u_lobe < p.diffuse + p.clearcoat + p.transmit {
            let l = refract(v, m, cos_t, eta_ti);
            (cos_v * l.z < 0.0 && mac_mic(m, v, l, cos_v, false)).then_some(l)?
        } else {
            let l = reflect(v, m);
            (cos_v * l.z > 0.0 && mac_mic(m, v, l, cos_v, true)).then_some(l)?
        };
        Some(l)
    }
}

impl Bxdf<'_> for PrincipledBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags {
            reflection: true,
            transmission: self.transmits,
            specular: false,
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let (wi, wo, _) = self.oriented(wi, wo);
        self.eval_oriented(wo, wi)
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        let (wi, wo, _) = self.oriented(wi, wo);
        self.pdf_oriented(wo, wi)
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        let (_, wo, flip) = self.oriented(Vec3::Z, wo);
        let wi = self.sample_oriented(wo, u_lobe, u)?;
        let pdf = self.pdf_oriented(wo, wi);
        if pdf <= 0.0 {
            return None;
        }
        Some(BsdfSample {
            wi: wi * flip,
            weight: self.eval_oriented(wo, wi) / pdf,
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.base_color
    }
}

#[cfg(test)]
#[path = "principled_tests.rs"]
pub(super) mod tests;
