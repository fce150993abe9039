//! `diffuse`: Lambertian reflection, on both sides of the surface.
//!
//! Parameters: `albedo`, an RGB texture in [0, 1] per channel. It reflects `albedo / pi`
//! on the side of `wo` and transmits nothing; it is sampled by the cosine.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use super::Material;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, same_side, sample_cosine_side};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A Lambertian material.
#[derive(Clone, Debug)]
pub struct DiffuseMaterial {
    /// Albedo in [0, 1] per channel.
    pub albedo: RgbTexture,
}

impl Material {
    /// A diffuse material of albedo `albedo` (a colour or any RGB texture).
    pub fn diffuse(albedo: impl Into<RgbTexture>) -> Material {
        Material::Diffuse(DiffuseMaterial {
            albedo: albedo.into(),
        })
    }
}

impl MaterialModel for DiffuseMaterial {
    type Bxdf<'a> = DiffuseBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> DiffuseBxdf {
        // A constant albedo read here: through the texture's dispatch, out of line, it
        // cost a call per hit for the commonest material (the same value).
        let albedo = match &self.albedo {
            RgbTexture::Constant(c) => *c,
            t => t.eval(ctx),
        };
        DiffuseBxdf { albedo }
    }

    #[inline(always)]
    fn bxdf_without_context(&self) -> Option<DiffuseBxdf> {
        match &self.albedo {
            RgbTexture::Constant(c) => Some(DiffuseBxdf { albedo: *c }),
            _ => None,
        }
    }
}

/// Lambertian reflection of one albedo.
#[derive(Clone, Copy, Debug)]
pub struct DiffuseBxdf {
    /// Albedo.
    pub albedo: Rgb,
}

impl Bxdf<'_> for DiffuseBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::REFLECTION
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if same_side(wi, wo) {
            self.albedo * (FRAC_1_PI * wi.z.abs())
        } else {
            Rgb::ZERO
        }
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        if same_side(wi, wo) {
            wi.z.abs() * FRAC_1_PI
        } else {
            0.0
        }
    }

    #[inline]
    fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        let (wi, pdf) = sample_cosine_side(wo, u);
        Some(BsdfSample {
            wi,
            weight: self.albedo,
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
    use super::*;
    use crate::material::tests::white_furnace;

    #[test]
    fn diffuse_integrates_to_albedo_on_both_sides() {
        let b = DiffuseBxdf {
            albedo: Rgb::splat(0.5),
        };
        for wo in [
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(0.3, 0.2, -0.9).normalize(),
        ] {
            let (w, e) = white_furnace(b.into(), wo, 100_000);
            assert!((w - 0.5).abs() < 1e-5);
            assert!((e - 0.5).abs() < 0.01, "{e}");
        }
    }

    /// A constant albedo's model needs no context and is the one `bxdf` gives at any
    /// context; a textured albedo's is not made without one.
    #[test]
    fn only_a_constant_albedo_is_made_without_a_context() {
        let c = Rgb::new(0.7, 0.2, 0.4);
        let m = DiffuseMaterial { albedo: c.into() };
        let without = m
            .bxdf_without_context()
            .expect("a constant reads no context");
        for uv in [Vec2::ZERO, Vec2::new(0.3, 0.9)] {
            let with = m.bxdf(&TextureContext::at_uv(uv));
            assert_eq!(without.albedo.to_array(), with.albedo.to_array());
        }
        let checker = crate::texture::Checkerboard {
            a: Rgb::ONE,
            b: Rgb::ZERO,
            scale: 2.0,
        };
        let textured = DiffuseMaterial {
            albedo: RgbTexture::Checkerboard(checker),
        };
        assert!(textured.bxdf_without_context().is_none());
    }

    /// Every property check (chi-square, consistency, reciprocity, the albedo bound) on
    /// a grey, a coloured and a white base.
    #[test]
    fn diffuse_passes_every_check() {
        let sets = [Rgb::splat(0.5), Rgb::new(0.9, 0.3, 0.1), Rgb::ONE];
        let n = sets.len() as u32 * crate::material::checks::TESTS_PER_MODEL;
        for (k, albedo) in sets.into_iter().enumerate() {
            let b = DiffuseBxdf { albedo };
            crate::material::checks::all(b.into(), true, n, 4 * k as u64);
        }
    }
}
