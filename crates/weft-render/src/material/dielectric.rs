//! `dielectric`: a smooth interface between two dielectrics (glass), reflecting and
//! refracting by the exact Fresnel equations.
//!
//! Parameters: `eta`, the index of refraction inside over outside (> 0, not 1), and
//! Mitsuba's `specular_reflectance` and `specular_transmittance`, textured factors on the
//! two lobes (default 1, which leaves the interface lossless). Both lobes are delta
//! lobes, chosen in proportion to the Fresnel reflectance (not to the factors, as in
//! Mitsuba); refracted radiance is scaled by `1 / eta'^2` entering the denser medium. No
//! absorption, no roughness.

use glam::{Vec2, Vec3};
use weft_core::fr_dielectric;

use super::Material;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, mirror};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A smooth dielectric material.
#[derive(Clone, Debug)]
pub struct DielectricMaterial {
    /// Index of refraction inside over outside (> 0, not 1).
    pub eta: f32,
    /// A factor on the reflected lobe (Mitsuba's `specular_reflectance`).
    pub specular_reflectance: RgbTexture,
    /// A factor on the refracted lobe (Mitsuba's `specular_transmittance`).
    pub specular_transmittance: RgbTexture,
}

impl Material {
    /// A smooth lossless dielectric of relative index `eta` (inside over outside).
    pub fn dielectric(eta: f32) -> Material {
        Material::Dielectric(DielectricMaterial {
            eta,
            specular_reflectance: RgbTexture::Constant(Rgb::ONE),
            specular_transmittance: RgbTexture::Constant(Rgb::ONE),
        })
    }
}

impl MaterialModel for DielectricMaterial {
    type Bxdf<'a> = DielectricBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> DielectricBxdf {
        DielectricBxdf {
            eta: self.eta,
            reflectance: self.specular_reflectance.eval(ctx),
            transmittance: self.specular_transmittance.eval(ctx),
        }
    }
}

/// A smooth dielectric interface at one hit.
#[derive(Clone, Copy, Debug)]
pub struct DielectricBxdf {
    /// Relative index.
    pub eta: f32,
    /// The reflected lobe's factor here.
    pub reflectance: Rgb,
    /// The refracted lobe's factor here.
    pub transmittance: Rgb,
}

impl Bxdf<'_> for DielectricBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::SPECULAR_TRANSMISSION
    }

    #[inline]
    fn eval(&self, _wi: Vec3, _wo: Vec3) -> Rgb {
        Rgb::ZERO
    }

    #[inline]
    fn pdf(&self, _wi: Vec3, _wo: Vec3, _: &()) -> f32 {
        0.0
    }

    #[inline]
    fn sample(&self, wo: Vec3, u_lobe: f32, _u: Vec2, _: &()) -> Option<BsdfSample> {
        let eta = self.eta;
        let r = fr_dielectric(eta, wo.z);
        let t = 1.0 - r;
        if u_lobe < r / (r + t) {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: self.reflectance,
                pdf: 1.0,
                specular: true,
            });
        }
        // Refract; etap is the index ratio across the interface seen from wo.
        let (etap, n) = if wo.z > 0.0 {
            (eta, Vec3::Z)
        } else {
            (1.0 / eta, -Vec3::Z)
        };
        let cos_i = wo.dot(n);
        let sin2_t = (1.0 - cos_i * cos_i).max(0.0) / (etap * etap);
        if sin2_t >= 1.0 {
            return None;
        }
        let cos_t = (1.0 - sin2_t).sqrt();
        let wi = -wo / etap + (cos_i / etap - cos_t) * n;
        // Radiance is compressed by etap^2 entering the denser medium.
        Some(BsdfSample {
            wi,
            weight: Rgb::splat(1.0 / (etap * etap)) * self.transmittance,
            pdf: 1.0,
            specular: true,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        Rgb::ONE
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dielectric_refraction_obeys_snell() {
        let b = DielectricBxdf {
            eta: 1.5,
            reflectance: Rgb::ONE,
            transmittance: Rgb::ONE,
        };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.99, Vec2::ZERO, &()).unwrap();
        assert!(s.wi.z < 0.0);
        let sin_t = (1.0 - s.wi.z * s.wi.z).sqrt();
        assert!((0.6 - 1.5 * sin_t).abs() < 1e-4);
    }

    #[test]
    fn specular_factors_scale_each_lobe() {
        // By hand: entering glass of index 1.5, the refracted weight is 1 / 1.5^2 times
        // the transmittance factor; the reflected weight is the reflectance factor (the
        // lobe is chosen with the Fresnel probability, which the weight divides out).
        let (r, t) = (Rgb::new(0.9, 0.5, 0.1), Rgb::new(0.2, 0.4, 0.8));
        let b = DielectricBxdf {
            eta: 1.5,
            reflectance: r,
            transmittance: t,
        };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.99, Vec2::ZERO, &()).unwrap();
        assert!(
            (s.weight - t / 2.25).abs().max_element() < 1e-6,
            "{}",
            s.weight
        );
        let s = b.sample(wo, 0.0, Vec2::ZERO, &()).unwrap();
        assert_eq!(s.weight, r);
    }
}
