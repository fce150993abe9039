//! `cloth`: the microcylinder cloth model of weft-bsdf (spec sections 1 to 6).
//!
//! Parameters: `cloth`, weft-bsdf's [`Cloth`] (the fabric seen from the side the normal
//! points to, the fabric of the other side, and the rotation of the thread frame about
//! the normal); optionally `albedo`, one RGB texture per thread set (warp, weft) replacing
//! the facing fabric's per-set albedos. `eval` is the projected BSDF F of the spec (it
//! already holds the cosine). Sampling is weft-bsdf's importance sampling of F with its
//! exact mixture density; the per-node table it needs for one `wo` is built by `prepare`
//! in scratch space kept from hit to hit. Reflection only: cloth transmits nothing.

use glam::{Vec2, Vec3};
use weft_bsdf::{Cloth, ClothSampler};

use super::Material;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use crate::Rgb;
use crate::texture::{RgbTexture, Texture, TextureContext};

/// A cloth material.
#[derive(Clone, Debug)]
pub struct ClothMaterial {
    /// Front and back fabric and frame rotation.
    pub cloth: Box<Cloth>,
    /// Optional textures for the facing fabric's per-thread-set albedos.
    pub albedo: Option<Box<[RgbTexture; 2]>>,
}

impl Material {
    /// A cloth material with the fabrics' own albedos.
    pub fn cloth(cloth: Cloth) -> Material {
        Material::Cloth(ClothMaterial {
            cloth: Box::new(cloth),
            albedo: None,
        })
    }
}

impl MaterialModel for ClothMaterial {
    type Bxdf<'a> = ClothBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> ClothBxdf<'_> {
        ClothBxdf {
            cloth: &self.cloth,
            albedo: self
                .albedo
                .as_ref()
                .map(|t| [t[0].eval(ctx), t[1].eval(ctx)]),
        }
    }
}

/// Microcylinder cloth at one hit.
#[derive(Clone, Copy, Debug)]
pub struct ClothBxdf<'a> {
    /// The cloth.
    pub cloth: &'a Cloth,
    /// Per-set albedo override from textures.
    pub albedo: Option<[Rgb; 2]>,
}

impl ClothBxdf<'_> {
    /// The renderer's sample from weft-bsdf's cloth sample `s` for `wo`.
    #[inline]
    fn sample_from(&self, wo: Vec3, s: BsdfSample) -> Option<BsdfSample> {
        if !(s.pdf > 0.0 && s.pdf.is_finite()) {
            return None;
        }
        // Textured albedos change F but not the sampling density.
        let weight = match self.albedo {
            Some(_) => self.eval(s.wi, wo) / s.pdf,
            None => s.weight,
        };
        if !weight.is_finite() {
            return None;
        }
        Some(BsdfSample { weight, ..s })
    }
}

impl<'a> Bxdf<'a> for ClothBxdf<'a> {
    /// The facing fabric's sampling table for the `wo` of the last `prepare` (a few
    /// kilobytes, so it is kept from hit to hit and rebuilt in place).
    type Scratch = Option<Box<ClothSampler<'a>>>;

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags::REFLECTION
    }

    #[inline]
    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        match scratch {
            Some(sampler) => sampler.reset(self.cloth, wo),
            None => *scratch = Some(Box::new(self.cloth.sampler(wo))),
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let v = match self.albedo {
            Some(a) => self.cloth.eval_with_albedo(wi, wo, a),
            None => self.cloth.eval(wi, wo),
        };
        if v.is_finite() { v } else { Rgb::ZERO }
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        let p = match scratch {
            Some(sampler) => sampler.pdf(wi),
            None => self.cloth.pdf(wi, wo),
        };
        if p.is_finite() { p } else { 0.0 }
    }

    #[inline]
    fn sample(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        scratch: &Self::Scratch,
    ) -> Option<BsdfSample> {
        // weft-bsdf's importance sampling of F (its exact mixture pdf).
        let s = match scratch {
            Some(sampler) => sampler.sample(u_lobe, u)?,
            None => self.cloth.sample(wo, u_lobe, u)?,
        };
        self.sample_from(wo, s)
    }

    /// The facing fabric's albedo, its thread sets weighted by their coverage.
    fn albedo(&self, wo: Vec3) -> Rgb {
        let fabric = if wo.z < 0.0 {
            &self.cloth.back
        } else {
            &self.cloth.front
        };
        let p = fabric.params();
        let a = self
            .albedo
            .unwrap_or([p.threads[0].albedo, p.threads[1].albedo]);
        a[0] * p.threads[0].coverage + a[1] * p.threads[1].coverage
    }
}

#[cfg(test)]
mod tests {
    use weft_bsdf::Fabric;

    use super::*;

    #[test]
    fn the_prepared_table_gives_the_unprepared_values_bit_for_bit() {
        let mut cloth = Cloth::new(Fabric::preset("polyester-satin-charmeuse").unwrap());
        cloth.back = Fabric::preset("velvet").unwrap();
        cloth.rotation = 0.4;
        let b = ClothBxdf {
            cloth: &cloth,
            albedo: None,
        };
        let mut scratch = None;
        for wo in [Vec3::new(0.3, 0.2, 0.9), Vec3::new(-0.5, 0.1, -0.4)] {
            let wo = wo.normalize();
            b.prepare(wo, &mut scratch);
            for k in 0..50 {
                let u = Vec2::new((k as f32 + 0.5) / 50.0, ((k * 7) % 50) as f32 / 50.0);
                let (a, c) = (b.sample(wo, u.y, u, &scratch), b.sample(wo, u.y, u, &None));
                assert_eq!(format!("{a:?}"), format!("{c:?}"));
                if let Some(s) = a {
                    let (p, q) = (b.pdf(s.wi, wo, &scratch), b.pdf(s.wi, wo, &None));
                    assert_eq!(p.to_bits(), q.to_bits());
                }
            }
        }
    }

    #[test]
    fn the_albedo_is_the_facing_fabrics() {
        let mut cloth = Cloth::new(Fabric::preset("linen-plain").unwrap());
        cloth.back = Fabric::preset("velvet").unwrap();
        let b = ClothBxdf {
            cloth: &cloth,
            albedo: None,
        };
        let front = ClothBxdf {
            cloth: &Cloth::new(cloth.front.clone()),
            albedo: None,
        };
        let back = ClothBxdf {
            cloth: &Cloth::new(cloth.back.clone()),
            albedo: None,
        };
        assert_eq!(b.albedo(Vec3::Z), front.albedo(Vec3::Z));
        assert_eq!(b.albedo(-Vec3::Z), back.albedo(-Vec3::Z));
        assert_ne!(b.albedo(Vec3::Z), b.albedo(-Vec3::Z));
    }
}
