//! `mask`, Mitsuba 3's opacity adapter: a surface that is there with probability
//! `opacity` (a float texture clamped to [0, 1]; 1 is opaque) and is not there otherwise
//! (a leaf cut out of a rectangle by an alpha map).
//!
//! Where a mask is the material of an object, the integrator lets rays through it: a
//! path continues straight on with probability `1 - opacity` without a bounce, and a
//! shadow ray is attenuated by `1 - opacity` (see [`Material::pass_through`]); otherwise
//! the nested material scatters, at full strength. That is Mitsuba's model in
//! expectation, with the transparent part no vertex of the path, so that light sampling
//! sees through it too.
//!
//! Nested inside another material (a blend, a bump map), a mask is Mitsuba's BSDF itself:
//! `opacity` times the nested material, plus a delta lobe straight through (`wi = -wo`,
//! probability `1 - opacity`, weight 1) that the path follows as a specular bounce.
//! Shadow rays do not see through such a mask (they do not in Mitsuba either).

use glam::{Vec2, Vec3};

use super::blend::union_flags;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::{BsdfScratch, Material};
use crate::Rgb;
use crate::texture::{FloatTexture, Texture, TextureContext};

/// A material cut out by an opacity texture.
#[derive(Clone, Debug)]
pub struct MaskMaterial {
    /// The opacity, clamped to [0, 1]: 1 opaque, 0 absent.
    pub opacity: FloatTexture,
    /// The material where the surface is there.
    pub nested: Box<Material>,
}

impl MaskMaterial {
    /// The opacity at `ctx`, in [0, 1] (a NaN texel is opaque).
    #[inline]
    pub(crate) fn opacity(&self, ctx: &TextureContext) -> f32 {
        let a = self.opacity.eval(ctx);
        if a.is_nan() { 1.0 } else { a.clamp(0.0, 1.0) }
    }
}

impl MaterialModel for MaskMaterial {
    type Bxdf<'a> = MaskBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> MaskBxdf<'_> {
        MaskBxdf {
            opacity: self.opacity(ctx),
            nested: &self.nested,
            ctx: *ctx,
        }
    }
}

/// A mask at one hit, as a BSDF with a lobe straight through.
#[derive(Clone, Copy, Debug)]
pub struct MaskBxdf<'a> {
    /// The opacity here, in [0, 1].
    pub opacity: f32,
    /// The material where the surface is there.
    pub nested: &'a Material,
    /// The surface point it is resolved at.
    pub ctx: TextureContext,
}

impl<'a> Bxdf<'a> for MaskBxdf<'a> {
    /// The nested model's scratch, allocated at the first `prepare`.
    type Scratch = Option<Box<BsdfScratch<'a>>>;

    fn flags(&self) -> BsdfFlags {
        union_flags(
            self.nested.bxdf(&self.ctx).flags(),
            BsdfFlags::SPECULAR_TRANSMISSION,
        )
    }

    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        let s = scratch.get_or_insert_with(Default::default);
        self.nested.bxdf(&self.ctx).prepare(wo, s);
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.nested.bxdf(&self.ctx).eval(wi, wo) * self.opacity
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        let Some(s) = scratch else { return 0.0 };
        self.nested.bxdf(&self.ctx).pdf(wi, wo, s) * self.opacity
    }

    fn sample(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        scratch: &Self::Scratch,
    ) -> Option<BsdfSample> {
        let s = scratch.as_ref()?;
        let a = self.opacity;
        if u_lobe < a {
            let u_lobe = (u_lobe / a).min(1.0 - f32::EPSILON / 2.0);
            let mut bs = self.nested.bxdf(&self.ctx).sample(wo, u_lobe, u, s)?;
            bs.pdf *= a;
            return Some(bs);
        }
        Some(BsdfSample {
            wi: -wo,
            weight: Rgb::ONE,
            pdf: 1.0 - a,
            specular: true,
        })
    }

    fn albedo(&self, wo: Vec3) -> Rgb {
        self.nested.bxdf(&self.ctx).albedo(wo)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rgb;
    use crate::material::{MicrofacetKind, RoughPlasticMaterial, checks};
    use crate::texture::RgbTexture;

    /// Every property check on a mask as a BSDF (nested in another material): its
    /// material's lobes times the opacity, and the straight-through delta lobe.
    #[test]
    fn masks_pass_every_check() {
        let plastic = Material::RoughPlastic(RoughPlasticMaterial::new(
            1.5,
            MicrofacetKind::Ggx,
            0.3,
            true,
            RgbTexture::Constant(Rgb::new(0.2, 0.5, 0.8)),
            RgbTexture::Constant(Rgb::ONE),
            false,
        ));
        let sets = [
            (0.3, plastic),
            (0.7, Material::diffuse(Rgb::new(0.8, 0.5, 0.3))),
        ];
        let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
        let ctx = TextureContext::at_uv(Vec2::ZERO);
        for (k, (opacity, nested)) in sets.into_iter().enumerate() {
            let m = MaskMaterial {
                opacity: FloatTexture::Constant(opacity),
                nested: Box::new(nested),
            };
            checks::all(m.bxdf(&ctx).into(), true, n, 4 * k as u64);
        }
    }
}
