//! `twosided` with two materials, Mitsuba 3's adapter: the front material scatters light
//! seen from the side the normal points to (`wo.z > 0`), the back material light seen
//! from the other side (`wo.z < 0`), evaluated in the frame turned over (both directions'
//! z negated, so the back material sees `wo` above its surface); nothing scatters at
//! `wo.z = 0`. weft's own materials are two-sided already: this is for a surface whose
//! two faces differ (a leaf, a coloured card).
//!
//! The two materials are kept by reference with the surface point and resolved at each
//! call, as in `blend`.

use glam::{Vec2, Vec3};

use super::blend::union_flags;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use super::{BsdfScratch, Material, MaterialBxdf};
use crate::Rgb;
use crate::texture::TextureContext;

/// A surface with a different material on each face.
#[derive(Clone, Debug)]
pub struct TwoSidedMaterial {
    /// The material seen from the side the normal points to.
    pub front: Box<Material>,
    /// The material seen from the other side.
    pub back: Box<Material>,
}

impl MaterialModel for TwoSidedMaterial {
    type Bxdf<'a> = TwoSidedBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> TwoSidedBxdf<'_> {
        TwoSidedBxdf {
            front: &self.front,
            back: &self.back,
            ctx: *ctx,
        }
    }
}

/// A two-sided surface at one hit.
#[derive(Clone, Copy, Debug)]
pub struct TwoSidedBxdf<'a> {
    /// The material for `wo.z > 0`.
    pub front: &'a Material,
    /// The material for `wo.z < 0`, in the turned-over frame.
    pub back: &'a Material,
    /// The surface point both are resolved at.
    pub ctx: TextureContext,
}

/// `v` with its z negated (the frame turned over).
#[inline]
fn flip(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

impl<'a> TwoSidedBxdf<'a> {
    /// The material of the side of `wo` and whether it is the back (None on the surface).
    #[inline]
    fn side(&self, wo: Vec3) -> Option<(MaterialBxdf<'a>, bool)> {
        if wo.z > 0.0 {
            Some((self.front.bxdf(&self.ctx), false))
        } else if wo.z < 0.0 {
            Some((self.back.bxdf(&self.ctx), true))
        } else {
            None
        }
    }
}

/// `v` in the frame of the side: turned over for the back.
#[inline]
fn local(v: Vec3, back: bool) -> Vec3 {
    if back { flip(v) } else { v }
}

impl<'a> Bxdf<'a> for TwoSidedBxdf<'a> {
    /// The scratch of the side `prepare` was called for, allocated at the first call.
    type Scratch = Option<Box<BsdfScratch<'a>>>;

    fn flags(&self) -> BsdfFlags {
        union_flags(
            self.front.bxdf(&self.ctx).flags(),
            self.back.bxdf(&self.ctx).flags(),
        )
    }

    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        if let Some((m, back)) = self.side(wo) {
            m.prepare(
                local(wo, back),
                scratch.get_or_insert_with(Default::default),
            );
        }
    }

    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.side(wo).map_or(Rgb::ZERO, |(m, back)| {
            m.eval(local(wi, back), local(wo, back))
        })
    }

    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        match (self.side(wo), scratch) {
            (Some((m, back)), Some(s)) => m.pdf(local(wi, back), local(wo, back), s),
            _ => 0.0,
        }
    }

    fn sample(
        &self,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
        scratch: &Self::Scratch,
    ) -> Option<BsdfSample> {
        let (m, back) = self.side(wo)?;
        let mut bs = m.sample(local(wo, back), u_lobe, u, scratch.as_ref()?)?;
        bs.wi = local(bs.wi, back);
        Some(bs)
    }

    fn albedo(&self, wo: Vec3) -> Rgb {
        self.side(wo)
            .map_or(Rgb::ZERO, |(m, back)| m.albedo(local(wo, back)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::{ConductorFresnel, checks};

    fn ctx() -> TextureContext {
        TextureContext::at_uv(Vec2::new(0.3, 0.7))
    }

    fn two(front: Material, back: Material) -> TwoSidedMaterial {
        TwoSidedMaterial {
            front: Box::new(front),
            back: Box::new(back),
        }
    }

    /// The front's value above, the back's below (by hand: Lambert), nothing across.
    #[test]
    fn each_face_its_material() {
        let (a, b) = (Rgb::splat(0.8), Rgb::new(0.2, 0.4, 0.6));
        let m = Material::TwoSided(two(Material::diffuse(a), Material::diffuse(b)));
        let (wi, wo) = (
            Vec3::new(0.3, 0.1, 0.9).normalize(),
            Vec3::new(-0.5, 0.2, 0.7).normalize(),
        );
        let lambert = wi.z / std::f32::consts::PI;
        let (e, p) = m.eval_pdf_local(&ctx(), wi, wo);
        assert!((e - a * lambert).abs().max_element() < 1e-6);
        assert!((p - lambert).abs() < 1e-6);
        let (e, p) = m.eval_pdf_local(&ctx(), -wi, -wo);
        assert!((e - b * lambert).abs().max_element() < 1e-6);
        assert!((p - lambert).abs() < 1e-6);
        assert_eq!(m.eval_pdf_local(&ctx(), -wi, wo).0, Rgb::ZERO);
        assert_eq!(m.eval_pdf_local(&ctx(), wi, Vec3::X).0, Rgb::ZERO);
    }

    /// Every check, on a diffuse front over a rough conductor back and on a mirror front
    /// over a glossy back; samples from below land below.
    #[test]
    fn property_checks() {
        let gold = ConductorFresnel::Reflectance(Rgb::new(1.0, 0.78, 0.34));
        let cases = [
            two(
                Material::diffuse(Rgb::splat(0.7)),
                Material::conductor(gold.clone(), 0.3),
            ),
            two(
                Material::conductor(ConductorFresnel::Reflectance(Rgb::ONE), 0.0),
                Material::conductor(gold, 0.15),
            ),
        ];
        let n = cases.len() as u32 * checks::TESTS_PER_MODEL;
        for (k, m) in cases.into_iter().enumerate() {
            let b: MaterialBxdf = m.bxdf(&ctx()).into();
            // The chi-square where the face seen has a density (not the mirror's).
            for (j, wo) in checks::outgoing().into_iter().enumerate() {
                let face = if wo.z > 0.0 { &m.front } else { &m.back };
                if face.bxdf(&ctx()).flags().has_density() {
                    checks::chi2(b, wo, n, (k * 4 + j) as u64);
                }
                checks::consistency(b, wo);
                let (a, se) = checks::albedo(b, wo, 50_000);
                assert!(a <= 1.0 + 4.0 * se, "albedo {a} +- {se} from {wo}");
            }
            checks::reciprocity(b);
            let mut scratch = BsdfScratch::default();
            let wo = Vec3::new(0.2, 0.1, -0.9).normalize();
            b.prepare(wo, &mut scratch);
            let s = b.sample(wo, 0.5, Vec2::new(0.3, 0.6), &scratch).unwrap();
            assert!(s.wi.z < 0.0, "{s:?}");
        }
    }
}
