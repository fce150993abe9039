//! `plastic`: smooth plastic as Mitsuba 3 models it, a dielectric coat over a diffuse
//! base.
//!
//! Parameters: `albedo`, the diffuse base's reflectance (RGB texture in [0, 1]);
//! `specular_reflectance`, a factor on the coat's reflection (RGB texture in [0, 1],
//! Mitsuba's); `eta`, the coat's index of refraction over the outside (> 1);
//! `nonlinear`, Mitsuba's switch for
//! the colour shift of repeated internal bounces (divide by `1 - albedo fdr_int` instead of
//! `1 - fdr_int`). The coat's internal reflections are folded into the base by the
//! internal diffuse Fresnel reflectance `fdr_int`, computed by [`PlasticMaterial::new`].
//! The coat is a delta lobe (sampled, never evaluated); the base is cosine-sampled. Light
//! is chosen between them as Mitsuba does: the coat's Fresnel reflectance times `w`
//! against the transmitted share times `1 - w`, where `w = s / (s + d)` from the means `s`
//! of `specular_reflectance` and `d` of the base over the whole texture.
//! Not modelled: a rough coat, absorption in the coat.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};
use weft_core::{fr_dielectric, fr_diffuse_reflectance};

use super::Material;
use super::bxdf::{
    BsdfFlags, BsdfSample, Bxdf, MaterialModel, mirror, same_side, sample_cosine_side,
};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A smooth plastic material.
#[derive(Clone, Debug)]
pub struct PlasticMaterial {
    /// Albedo of the diffuse base, in [0, 1] per channel.
    pub albedo: RgbTexture,
    /// Mitsuba's `specular_reflectance`: a factor on the coat's reflection.
    pub specular_reflectance: RgbTexture,
    /// The probability weight `w` of the coat against the base (from the textures'
    /// means, as Mitsuba).
    pub specular_sampling_weight: f32,
    /// Index of refraction of the coat over the outside (> 1).
    pub eta: f32,
    /// Hemispherical average of the Fresnel reflectance seen from inside the coat.
    pub fdr_int: f32,
    /// Mitsuba's `nonlinear`: divide by `1 - albedo fdr_int` (colour shifts with
    /// repeated internal bounces) instead of `1 - fdr_int`.
    pub nonlinear: bool,
}

impl PlasticMaterial {
    /// Smooth plastic with a diffuse base `albedo` under a coat of index `eta` (> 1)
    /// whose reflection is scaled by `specular`.
    pub fn new(
        albedo: RgbTexture,
        specular: RgbTexture,
        eta: f32,
        nonlinear: bool,
    ) -> PlasticMaterial {
        let (d_mean, s_mean) = (albedo.mean(), specular.mean());
        PlasticMaterial {
            albedo,
            specular_reflectance: specular,
            // Both black: the coat and the base reflect nothing, either lobe will do.
            specular_sampling_weight: if d_mean + s_mean > 0.0 {
                s_mean / (d_mean + s_mean)
            } else {
                0.5
            },
            eta,
            fdr_int: fr_diffuse_reflectance(1.0 / eta),
            nonlinear,
        }
    }
}

impl Material {
    /// Smooth plastic with a diffuse base `albedo` under a coat of index `eta` (> 1)
    /// (`specular_reflectance` 1).
    pub fn plastic(albedo: RgbTexture, eta: f32, nonlinear: bool) -> Material {
        let specular = RgbTexture::Constant(Rgb::ONE);
        Material::Plastic(PlasticMaterial::new(albedo, specular, eta, nonlinear))
    }
}

impl MaterialModel for PlasticMaterial {
    type Bxdf<'a> = PlasticBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> PlasticBxdf {
        let a = self.albedo.eval(ctx);
        PlasticBxdf {
            albedo: a,
            specular: self.specular_reflectance.eval(ctx),
            specular_weight: self.specular_sampling_weight,
            eta: self.eta,
            // The base's albedo after the coat's internal reflections.
            base: if self.nonlinear {
                a / (Rgb::ONE - a * self.fdr_int)
            } else {
                a / (1.0 - self.fdr_int)
            },
        }
    }
}

/// Smooth plastic at one hit: a specular coat (a delta lobe, sampled only) over a diffuse
/// base.
#[derive(Clone, Copy, Debug)]
pub struct PlasticBxdf {
    /// The diffuse base's albedo.
    pub albedo: Rgb,
    /// `specular_reflectance` here.
    pub specular: Rgb,
    /// The probability weight of the coat against the base.
    pub specular_weight: f32,
    /// Coat index.
    pub eta: f32,
    /// The base's albedo divided by the internal-reflection term.
    pub base: Rgb,
}

impl PlasticBxdf {
    /// The coat's Fresnel reflectance for an outgoing cosine `cos_o`, and the probability
    /// of sampling the coat, as Mitsuba weighs it: the reflectance times the coat's
    /// weight against the transmitted share times the base's.
    #[inline]
    fn specular_probability(&self, cos_o: f32) -> (f32, f32) {
        let f = fr_dielectric(self.eta, cos_o);
        let weight = self.specular_weight;
        let ps = f * weight;
        let pd = (1.0 - f) * (1.0 - weight);
        let total = ps + pd;
        (f, if total > 0.0 { ps / total } else { 1.0 })
    }
}

impl Bxdf<'_> for PlasticBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::REFLECTION
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if !same_side(wi, wo) {
            return Rgb::ZERO;
        }
        let eta = self.eta;
        // Through the coat in, scattered by the base, through the coat out; the
        // 1 / eta^2 is the radiance compression of the coat's solid angle.
        let (ci, co) = (wi.z.abs(), wo.z.abs());
        let t = (1.0 - fr_dielectric(eta, ci)) * (1.0 - fr_dielectric(eta, co));
        self.base * (t * FRAC_1_PI * ci / (eta * eta))
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        if !same_side(wi, wo) {
            return 0.0;
        }
        let (_, ps) = self.specular_probability(wo.z.abs());
        (1.0 - ps) * wi.z.abs() * FRAC_1_PI
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        let (f, ps) = self.specular_probability(wo.z.abs());
        if u_lobe < ps {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: Rgb::splat(f / ps) * self.specular,
                pdf: ps,
                specular: true,
            });
        }
        let (wi, pdf_cos) = sample_cosine_side(wo, u);
        let pdf = (1.0 - ps) * pdf_cos;
        Some(BsdfSample {
            wi,
            weight: self.eval(wi, wo) / pdf,
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.albedo
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;
    use crate::material::tests::white_furnace;

    #[test]
    fn plastic_sampling_matches_eval_and_white_plastic_conserves_energy() {
        // A white base under a lossless coat reflects everything: F at the coat plus
        // (1 - F) through it, since (1 - Fdr_ext) = eta^2 (1 - Fdr_int).
        let m = Material::plastic(RgbTexture::Constant(Rgb::ONE), 1.5, false);
        let ctx = TextureContext::at_uv(Vec2::ZERO);
        for wo in [
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(0.8, 0.1, 0.2).normalize(),
        ] {
            let (w, _) = white_furnace(m.bxdf(&ctx), wo, 200_000);
            assert!((w - 1.0).abs() < 0.01, "white plastic albedo {w}");
        }
        // A black base leaves only the coat: the mean weight is F(wo).
        let m = Material::plastic(RgbTexture::Constant(Rgb::ZERO), 1.5, true);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let (w, _) = white_furnace(m.bxdf(&ctx), wo, 10_000);
        assert!((w - f64::from(fr_dielectric(1.5, 0.8))).abs() < 1e-4, "{w}");
    }

    /// Every property check on several parameter sets (the coat's delta samples are the
    /// chi-square harness's own category; the base is reciprocal): linear and nonlinear,
    /// a textured-looking specular factor, a dense coat.
    #[test]
    fn plastics_pass_every_check() {
        use crate::material::checks;
        let c = |r, g, b| RgbTexture::Constant(Rgb::new(r, g, b));
        let sets = [
            (c(0.5, 0.5, 0.5), c(1.0, 1.0, 1.0), 1.49, false),
            (c(0.9, 0.2, 0.1), c(1.0, 1.0, 1.0), 1.5, true),
            (c(0.1, 0.4, 0.8), c(0.9, 0.6, 0.3), 1.7, false),
            (c(0.3, 0.3, 0.3), c(0.5, 0.5, 0.5), 2.4, true),
        ];
        let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
        let ctx = TextureContext::at_uv(Vec2::ZERO);
        for (k, (albedo, specular, eta, nonlinear)) in sets.into_iter().enumerate() {
            let m = PlasticMaterial::new(albedo, specular, eta, nonlinear);
            checks::all(m.bxdf(&ctx).into(), true, n, 4 * k as u64);
        }
    }
}
