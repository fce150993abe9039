//! `principledthin`: Mitsuba 3's thin Disney BSDF (Burley 2015), a two-sided sheet with
//! no inside (a leaf, paper, a curtain), evaluated, sampled and its density computed as
//! Mitsuba 3 does.
//!
//! Lobes, for a viewer on either side (the model mirrors the pair to the viewer's side;
//! `t` spec_trans, `d` half of diff_trans):
//!
//! - specular reflection, weight `t`: GGX of roughness `roughness^2` (stretched by
//!   `anisotropic`), Fresnel of a dielectric of index `eta`, lerped by `spec_tint`
//!   towards Schlick's of the base colour's hue;
//! - specular transmission, weight `t`: the same microfacets' reflection turned through the
//!   sheet (no refraction), roughness scaled by `0.65 eta - 0.35` (Burley 2015, figure
//!   15), coloured by `base_color (1 - F)`;
//! - Burley's diffuse with retro-reflection and fake subsurface (`flatness`), and sheen,
//!   weight `(1 - t)(1 - d)`;
//! - Lambertian transmission, weight `(1 - t) d`.
//!
//! Sampling picks the lobes in proportion to `specular_reflectance_sampling_rate t / 2`,
//! `specular_transmittance_sampling_rate t / 2`, `diffuse_reflectance_sampling_rate (1 -
//! t)(1 - d)` and `diffuse_transmittance_sampling_rate (1 - t) d`; the pdf is the mixture's.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};
use weft_core::sample_cosine_hemisphere;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::microfacet::{Microfacet, MicrofacetKind, reflect};
use super::principled_lobes::{
    calc_schlick, diffuse, dist_params, fresnel, lerp_rgb, mac_mic, schlick_r0, sheen, tint,
};
use crate::Rgb;
use crate::texture::{FloatTexture, RgbTexture, Texture, TextureContext};

/// The relative weights of the thin lobes in sampling (Mitsuba's `*_sampling_rate`,
/// default 1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PrincipledThinRates {
    /// `specular_reflectance_sampling_rate`.
    pub specular_reflection: f32,
    /// `specular_transmittance_sampling_rate`.
    pub specular_transmission: f32,
    /// `diffuse_reflectance_sampling_rate`.
    pub diffuse_reflection: f32,
    /// `diffuse_transmittance_sampling_rate`.
    pub diffuse_transmission: f32,
}

impl Default for PrincipledThinRates {
    fn default() -> Self {
        PrincipledThinRates {
            specular_reflection: 1.0,
            specular_transmission: 1.0,
            diffuse_reflection: 1.0,
            diffuse_transmission: 1.0,
        }
    }
}

/// A thin principled material: Mitsuba's parameters, each a texture.
#[derive(Clone, Debug)]
pub struct PrincipledThinMaterial {
    /// `base_color` (default 0.5).
    pub base_color: RgbTexture,
    /// `roughness` (default 0.5).
    pub roughness: FloatTexture,
    /// `anisotropic` (default 0); `None` when not given.
    pub anisotropic: Option<FloatTexture>,
    /// `spec_trans` (default 0); `None` when not given or 0: no specular lobes at all.
    pub spec_trans: Option<FloatTexture>,
    /// `eta` (default 1.5): the sheet's index of refraction.
    pub eta: FloatTexture,
    /// `spec_tint` (default 0).
    pub spec_tint: FloatTexture,
    /// `sheen` (default 0).
    pub sheen: FloatTexture,
    /// `sheen_tint` (default 0).
    pub sheen_tint: FloatTexture,
    /// `flatness` (default 0).
    pub flatness: FloatTexture,
    /// `diff_trans` (default 0, in [0, 2]); `None` when not given or 0.
    pub diff_trans: Option<FloatTexture>,
    /// The lobes' sampling rates.
    pub rates: PrincipledThinRates,
}

impl PrincipledThinMaterial {
    /// Mitsuba's defaults: base colour 0.5, roughness 0.5, eta 1.5, every weight 0.
    pub fn new() -> PrincipledThinMaterial {
        let zero = FloatTexture::Constant(0.0);
        PrincipledThinMaterial {
            base_color: RgbTexture::Constant(Rgb::splat(0.5)),
            roughness: FloatTexture::Constant(0.5),
            anisotropic: None,
            spec_trans: None,
            eta: FloatTexture::Constant(1.5),
            spec_tint: zero.clone(),
            sheen: zero.clone(),
            sheen_tint: zero.clone(),
            flatness: zero,
            diff_trans: None,
            rates: PrincipledThinRates::default(),
        }
    }
}

impl Default for PrincipledThinMaterial {
    fn default() -> Self {
        PrincipledThinMaterial::new()
    }
}

impl MaterialModel for PrincipledThinMaterial {
    type Bxdf<'a> = PrincipledThinBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> PrincipledThinBxdf {
        let opt = |t: &Option<FloatTexture>| t.as_ref().map_or(0.0, |t| t.eval(ctx));
        let roughness = self.roughness.eval(ctx);
        let anisotropic = opt(&self.anisotropic);
        let has_aniso = self.anisotropic.is_some();
        let eta = self.eta.eval(ctx);
        let (ax, ay) = dist_params(anisotropic, roughness, has_aniso);
        let (tx, ty) = dist_params(anisotropic, (0.65 * eta - 0.35) * roughness, has_aniso);
        PrincipledThinBxdf {
            base_color: self.base_color.eval(ctx),
            roughness,
            reflection: Microfacet::new(MicrofacetKind::Ggx, ax, ay, true),
            transmission: Microfacet::new(MicrofacetKind::Ggx, tx, ty, true),
            spec_trans: opt(&self.spec_trans),
            has_spec_trans: self.spec_trans.is_some(),
            diff_trans: opt(&self.diff_trans) / 2.0,
            has_diff_trans: self.diff_trans.is_some(),
            eta,
            spec_tint: self.spec_tint.eval(ctx),
            sheen: self.sheen.eval(ctx),
            sheen_tint: self.sheen_tint.eval(ctx),
            flatness: self.flatness.eval(ctx),
            rates: self.rates,
        }
    }
}

/// A thin principled material at one hit.
#[derive(Clone, Copy, Debug)]
pub struct PrincipledThinBxdf {
    base_color: Rgb,
    roughness: f32,
    reflection: Microfacet,
    transmission: Microfacet,
    spec_trans: f32,
    has_spec_trans: bool,
    /// Half of `diff_trans`: in [0, 1].
    diff_trans: f32,
    has_diff_trans: bool,
    eta: f32,
    spec_tint: f32,
    sheen: f32,
    sheen_tint: f32,
    flatness: f32,
    rates: PrincipledThinRates,
}

/// The thin lobes' probabilities, normalised: specular reflection and transmission,
/// diffuse reflection and transmission.
type Probabilities = [f32; 4];

impl PrincipledThinBxdf {
    #[inline]
    fn probabilities(&self) -> Probabilities {
        let (t, d, r) = (self.spec_trans, self.diff_trans, self.rates);
        let p = [
            if self.has_spec_trans {
                t * r.specular_reflection / 2.0
            } else {
                0.0
            },
            if self.has_spec_trans {
                t * r.specular_transmission / 2.0
            } else {
                0.0
            },
            r.diffuse_reflection * (1.0 - t) * (1.0 - d),
            if self.has_diff_trans {
                r.diffuse_transmission * (1.0 - t) * d
            } else {
                0.0
            },
        ];
        let s = 1.0 / p.iter().sum::<f32>();
        p.map(|x| x * s)
    }

    /// The pair mirrored to the viewer's side (`v.z > 0`), as the model sees it.
    #[inline]
    fn front(v: Vec3, l: Vec3) -> (Vec3, Vec3) {
        if v.z < 0.0 { (-v, -l) } else { (v, l) }
    }

    /// The half vector of the pair, with `l` mirrored to `v`'s side if it is below.
    #[inline]
    fn half_vector(v: Vec3, l: Vec3) -> Vec3 {
        (v + Vec3::new(l.x, l.y, l.z.abs())).normalize()
    }

    /// eval in Mitsuba's roles (`v` towards the viewer), the pair on the front.
    fn eval_front(&self, v: Vec3, l: Vec3) -> Rgb {
        let (cos_v, cos_l) = (v.z, l.z);
        let reflects = cos_l > 0.0;
        let refracts = cos_l < 0.0;
        let h = Self::half_vector(v, l);
        if !h.is_finite() {
            return Rgb::ZERO;
        }
        let (t, d) = (self.spec_trans, self.diff_trans);
        let mut value = Rgb::ZERO;
        if self.has_spec_trans && t > 0.0 {
            let vh = v.dot(h);
            let (f, ..) = fresnel(vh, self.eta);
            if reflects && mac_mic(h, v, l, cos_v, true) {
                let r0 = tint(self.base_color) * schlick_r0(self.eta);
                let f_schlick = calc_schlick(r0, vh, self.eta);
                let f_thin = lerp_rgb(Rgb::splat(f), f_schlick, self.spec_tint);
                let dist = self.reflection;
                value += f_thin * (t * dist.d(h) * dist.g(v, l, h) / (4.0 * cos_v));
            }
            if refracts && mac_mic(h, v, l, cos_v, false) {
                let dist = self.transmission;
                value +=
                    self.base_color * (t * (1.0 - f) * dist.d(h) * dist.g(v, l, h) / (4.0 * cos_v));
            }
        }
        if reflects && t < 1.0 && d < 1.0 {
            let cos_d = h.dot(l);
            let w = (1.0 - t) * (1.0 - d);
            let f_d = diffuse(cos_v, cos_l, cos_d, self.roughness, self.flatness);
            value += self.base_color * (w * f_d);
            if self.sheen > 0.0 {
                value += sheen(self.base_color, self.sheen_tint, cos_d, cos_l) * (self.sheen * w);
            }
        }
        if self.has_diff_trans && refracts && t < 1.0 && d > 0.0 {
            value += self.base_color * ((1.0 - t) * d * FRAC_1_PI * cos_l.abs());
        }
        value
    }

    /// pdf in Mitsuba's roles, the pair on the front.
    fn pdf_front(&self, v: Vec3, l: Vec3) -> f32 {
        let cos_l = l.z;
        let (reflects, refracts) = (cos_l > 0.0, cos_l < 0.0);
        let [p_sr, p_st, p_dr, p_dt] = self.probabilities();
        let mut pdf = 0.0;
        if self.has_spec_trans {
            let h = Self::half_vector(v, l);
            if h.is_finite() {
                let lr = Vec3::new(l.x, l.y, l.z.abs());
                let dwh_dwo = (1.0 / (4.0 * lr.dot(h))).abs();
                if reflects && mac_mic(h, v, l, v.z, true) {
                    pdf += p_sr * self.reflection.pdf(v, h) * dwh_dwo;
                }
                if refracts && mac_mic(h, v, l, v.z, false) {
                    pdf += p_st * self.transmission.pdf(v, h) * dwh_dwo;
                }
            }
        }
        if reflects {
            pdf += p_dr * cos_l * FRAC_1_PI;
        }
        if self.has_diff_trans && refracts {
            pdf += p_dt * -cos_l * FRAC_1_PI;
        }
        if pdf.is_finite() { pdf } else { 0.0 }
    }

    /// A direction sampled in Mitsuba's roles from `v` on the front, or None where
    /// Mitsuba's sample is inactive.
    fn sample_front(&self, v: Vec3, u_lobe: f32, u: Vec2) -> Option<Vec3> {
        let [p_sr, p_st, p_dr, _] = self.probabilities();
        if self.has_spec_trans && u_lobe < p_sr {
            let (m, _) = self.reflection.sample(v, u);
            let l = reflect(v, m);
            (l.z > 0.0 && mac_mic(m, v, l, v.z, true)).then_some(l)
        } else if self.has_spec_trans && u_lobe < p_sr + p_st {
            let (m, _) = self.transmission.sample(v, u);
            let r = reflect(v, m);
            let l = Vec3::new(r.x, r.y, -r.z);
            (l.z < 0.0 && mac_mic(m, v, l, v.z, false)).then_some(l)
        } else if u_lobe < p_sr + p_st + p_dr || !self.has_diff_trans {
            Some(sample_cosine_hemisphere(u))
        } else {
            Some(-sample_cosine_hemisphere(u))
        }
    }
}

impl Bxdf<'_> for PrincipledThinBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags {
            reflection: true,
            transmission: self.has_spec_trans || self.has_diff_trans,
            specular: false,
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if wo.z == 0.0 {
            return Rgb::ZERO;
        }
        let (v, l) = Self::front(wo, wi);
        self.eval_front(v, l)
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        if wo.z == 0.0 {
            return 0.0;
        }
        let (v, l) = Self::front(wo, wi);
        self.pdf_front(v, l)
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        let (v, _) = Self::front(wo, Vec3::Z);
        let l = self.sample_front(v, u_lobe, u)?;
        let pdf = self.pdf_front(v, l);
        if pdf <= 0.0 {
            return None;
        }
        let wi = if wo.z < 0.0 { -l } else { l };
        Some(BsdfSample {
            wi,
            weight: self.eval_front(v, l) / pdf,
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.base_color
    }
}

#[cfg(test)]
#[path = "principledthin_tests.rs"]
mod tests;
