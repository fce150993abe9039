//! `blendbsdf`: a linear blend of two materials, Mitsuba 3's model. With the blend weight
//! `w` (a float texture, clamped to [0, 1]) the value is `(1 - w) f_0 + w f_1`: weight 0
//! gives the first material, 1 the second.
//!
//! Sampling picks the second material with probability `w` (the first otherwise, the lobe
//! number rescaled to [0, 1) for the chosen one) and samples it. A sample of a delta lobe
//! keeps the chosen material's weight, its pdf times the choice's probability. A sample
//! with a density reports the *mixture's* pdf and value, `(1 - w) p_0 + w p_1` and
//! `(1 - w) f_0 + w f_1`, which is what `pdf` returns for that direction, so weight x pdf
//! = eval and multiple importance sampling sees one density. (Mitsuba's sample returns the
//! chosen material's own pdf and weight: the same expectation, but not its own `pdf`.)
//!
//! The two materials are kept by reference with the surface point and resolved at each
//! call: a blend of blends is a tree of any depth without a recursive model type.

use glam::{Vec2, Vec3};

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::{BsdfScratch, Material};
use crate::Rgb;
use crate::texture::{FloatTexture, Texture, TextureContext};

/// A blend of two materials.
#[derive(Clone, Debug)]
pub struct BlendMaterial {
    /// The blend weight: 0 is `first`, 1 is `second` (clamped to [0, 1]).
    pub weight: FloatTexture,
    /// The material at weight 0.
    pub first: Box<Material>,
    /// The material at weight 1.
    pub second: Box<Material>,
}

impl MaterialModel for BlendMaterial {
    type Bxdf<'a> = BlendBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> BlendBxdf<'_> {
        BlendBxdf {
            weight: self.weight.eval(ctx).clamp(0.0, 1.0),
            first: &self.first,
            second: &self.second,
            ctx: *ctx,
        }
    }
}

/// A blend at one hit.
#[derive(Clone, Copy, Debug)]
pub struct BlendBxdf<'a> {
    /// The weight of `second`, in [0, 1].
    pub weight: f32,
    /// The material at weight 0.
    pub first: &'a Material,
    /// The material at weight 1.
    pub second: &'a Material,
    /// The surface point both are resolved at.
    pub ctx: TextureContext,
}

/// The union of two materials' kinds of scattering (delta only if both are).
pub(super) fn union_flags(a: BsdfFlags, b: BsdfFlags) -> BsdfFlags {
    BsdfFlags {
        reflection: a.reflection || b.reflection,
        transmission: a.transmission || b.transmission,
        specular: a.specular && b.specular,
    }
}

impl<'a> BlendBxdf<'a> {
    /// `(1 - w) x_0 + w x_1`.
    #[inline]
    fn mix<T>(&self, x0: T, x1: T) -> T
    where
        T: std::ops::Mul<f32, Output = T> + std::ops::Add<Output = T>,
    {
        x0 * (1.0 - self.weight) + x1 * self.weight
    }
}

impl<'a> Bxdf<'a> for BlendBxdf<'a> {
    /// The two materials' scratches, allocated at the first `prepare`.
    type Scratch = Option<Box<[BsdfScratch<'a>; 2]>>;

    fn flags(&self) -> BsdfFlags {
        union_flags(
            self.first.bxdf(&self.ctx).flags(),
            self.second.bxdf(&self.ctx).flags(),
        )
    }

    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        let s = scratch.get_or_insert_with(Default::default);
        self.first.bxdf(&self.ctx).prepare(wo, &mut s[0]);
        self.second.bxdf(&self.ctx).prepare(wo, &mut s[1]);
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.mix(
            self.first.bxdf(&self.ctx).eval(wi, wo),
            self.second.bxdf(&self.ctx).eval(wi, wo),
        )
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        let Some(s) = scratch else { return 0.0 };
        self.mix(
            self.first.bxdf(&self.ctx).pdf(wi, wo, &s[0]),
            self.second.bxdf(&self.ctx).pdf(wi, wo, &s[1]),
        )
    }

    fn sample(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        scratch: &Self::Scratch,
    ) -> Option<BsdfSample> {
        let s = scratch.as_ref()?;
        let w = self.weight;
        // The second material on [0, w), the first on [w, 1); the lobe number rescaled.
        let (chosen, k, p, u_lobe) = if u_lobe < w {
            (self.second, 1, w, u_lobe / w)
        } else {
            (self.first, 0, 1.0 - w, (u_lobe - w) / (1.0 - w))
        };
        let mut bs =
            chosen
                .bxdf(&self.ctx)
                .sample(wo, u_lobe.min(1.0 - f32::EPSILON / 2.0), u, &s[k])?;
        if bs.specular {
            bs.pdf *= p;
            return Some(bs);
        }
        let pdf = self.pdf(bs.wi, wo, scratch);
        if pdf.is_nan() || pdf <= 0.0 {
            return None;
        }
        bs.weight = self.eval(bs.wi, wo) / pdf;
        bs.pdf = pdf;
        Some(bs)
    }

    fn albedo(&self, wo: Vec3) -> Rgb {
        self.mix(
            self.first.bxdf(&self.ctx).albedo(wo),
            self.second.bxdf(&self.ctx).albedo(wo),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{
        ConductorFresnel, MaterialBxdf, MicrofacetKind, RoughDielectricMaterial, Roughness, checks,
    };

    fn ctx() -> TextureContext {
        TextureContext::at_uv(Vec2::new(0.3, 0.7))
    }

    fn blend(weight: f32, first: Material, second: Material) -> BlendMaterial {
        BlendMaterial {
            weight: weight.into(),
            first: Box::new(first),
            second: Box::new(second),
        }
    }

    /// Weight 0 is the first material and 1 the second, exactly; 0.25 is the mix by hand.
    #[test]
    fn weight_selects_and_mixes() {
        let (a, b) = (Rgb::splat(0.8), Rgb::new(0.2, 0.4, 0.6));
        let (wi, wo) = (
            Vec3::new(0.3, 0.1, 0.9).normalize(),
            Vec3::new(-0.5, 0.2, 0.7).normalize(),
        );
        let f = |w: f32| {
            let m = Material::Blend(blend(w, Material::diffuse(a), Material::diffuse(b)));
            m.eval_pdf_local(&ctx(), wi, wo)
        };
        let lambert = wi.z / std::f32::consts::PI;
        assert_eq!(f(0.0).0, a * lambert);
        assert_eq!(f(1.0).0, b * lambert);
        let e = f(0.25).0;
        assert!((e - (a * 0.75 + b * 0.25) * lambert).abs().max_element() < 1e-6);
        // Out of range weights are clamped.
        assert_eq!(f(-3.0).0, a * lambert);
        assert_eq!(f(7.0).0, b * lambert);
    }

    /// A rough gold-coloured conductor (Schlick, GGX).
    fn rough_conductor(alpha: f32) -> Material {
        Material::conductor(
            ConductorFresnel::Reflectance(Rgb::new(1.0, 0.78, 0.34)),
            alpha,
        )
    }

    /// A perfect mirror.
    fn mirror() -> Material {
        Material::conductor(ConductorFresnel::Reflectance(Rgb::ONE), 0.0)
    }

    fn rough_glass() -> Material {
        Material::RoughDielectric(RoughDielectricMaterial {
            eta: 1.5,
            roughness: Roughness::isotropic(MicrofacetKind::Ggx, 0.3),
            specular_reflectance: Rgb::ONE.into(),
            specular_transmittance: Rgb::ONE.into(),
        })
    }

    /// Every check on blends of a density with a density, with a delta lobe, and of a
    /// blend with a conductor.
    #[test]
    fn property_checks() {
        let cases = [
            (
                0.5,
                Material::diffuse(Rgb::splat(0.7)),
                rough_conductor(0.2),
            ),
            (
                0.3,
                Material::diffuse(Rgb::splat(0.9)),
                Material::dielectric(1.5),
            ),
            (
                0.6,
                Material::Blend(blend(
                    0.4,
                    Material::diffuse(Rgb::ONE),
                    rough_conductor(0.1),
                )),
                rough_conductor(0.5),
            ),
        ];
        let n = cases.len() as u32 * checks::TESTS_PER_MODEL + 2;
        for (k, (w, a, b)) in cases.into_iter().enumerate() {
            let m = blend(w, a, b);
            let reciprocal = !m.bxdf(&ctx()).flags().transmission;
            let seed = k as u64 * checks::TESTS_PER_MODEL as u64;
            checks::all(m.bxdf(&ctx()).into(), reciprocal, n, seed);
        }
        // Rough glass with a rough conductor: the chi-square from normal incidence and from
        // below only, as rough glass's own tests (from oblique directions its density ends
        // at curves the harness's cells cannot resolve); the other checks from all four.
        let m = blend(0.8, rough_glass(), rough_conductor(0.5));
        let b: MaterialBxdf = m.bxdf(&ctx()).into();
        let wos = checks::outgoing();
        checks::chi2(b, wos[0], n, n as u64 - 2);
        checks::chi2(b, wos[3], n, n as u64 - 1);
        for wo in wos {
            checks::consistency(b, wo);
            let (a, se) = checks::albedo(b, wo, 50_000);
            assert!(a <= 1.0 + 4.0 * se, "albedo {a} +- {se} from {wo}");
        }
    }

    /// A blend of lossless materials is lossless: white diffuse and a perfect mirror.
    #[test]
    fn lossless_blend_keeps_energy() {
        let m = blend(0.4, Material::diffuse(Rgb::ONE), mirror());
        for wo in checks::outgoing() {
            let (a, se) = checks::albedo(m.bxdf(&ctx()).into(), wo, 50_000);
            assert!((a - 1.0).abs() < 4.0 * se + 1e-5, "{a} +- {se} from {wo}");
        }
    }
}
