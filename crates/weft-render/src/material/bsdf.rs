//! The BSDF at a shading point: a material's model, its shading frame and the outgoing
//! direction it was prepared for (pbrt-v4's `BSDF`). It converts between world and local
//! directions and owns the degenerate cases every model shares, so the models stay clean
//! and the integrator does no frame arithmetic.

use glam::{Vec2, Vec3};
use weft_core::Frame;

use super::{BsdfFlags, BsdfSample, BsdfScratch, Bxdf, Material, MaterialBxdf};
use crate::Rgb;
use crate::texture::TextureContext;

/// A material's BSDF at one shading point, seen from one outgoing direction; directions in
/// and out are world space.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf<'a, 's> {
    bxdf: MaterialBxdf<'a>,
    frame: Frame,
    /// The outgoing direction, local frame.
    wo: Vec3,
    scratch: &'s BsdfScratch<'a>,
    /// Black: a two-sided material seen exactly edge-on.
    black: bool,
    /// The model's flags (none when black), taken once here: the path reads them twice
    /// per hit, and the model's dispatch is a call (1.1% of the Cornell box's
    /// instructions).
    flags: BsdfFlags,
}

impl<'a, 's> Bsdf<'a, 's> {
    /// The BSDF `bxdf` in `frame`, seen from world direction `wo`; the model builds what
    /// it needs for `wo` (a cloth's sampling table) in `scratch`, kept from hit to hit.
    #[inline]
    pub fn new(
        bxdf: MaterialBxdf<'a>,
        frame: Frame,
        wo: Vec3,
        scratch: &'s mut BsdfScratch<'a>,
    ) -> Bsdf<'a, 's> {
        let wo = frame.to_local(wo);
        bxdf.prepare(wo, scratch);
        let flags = bxdf.flags();
        Bsdf {
            bxdf,
            frame,
            wo,
            scratch,
            black: false,
            flags,
        }
    }

    /// The material `twosided(front, back)` (Mitsuba's adapter, and its one-sided plugins,
    /// which weft-scene loads as `twosided(front, black)`) resolved once at the hit: the
    /// material of the side `wo` is on, the back's in the frame turned over, and nothing
    /// exactly on the surface. Value for value what the general wrapper gives (its flags
    /// are those of the face seen, not the union of both), without resolving the side's
    /// material again at every call (16% of the Cornell box's instructions). `ctx` makes
    /// the surface point's texture context, called only if the side's model reads it.
    #[inline]
    pub fn two_sided(
        front: &'a Material,
        back: &'a Material,
        ctx: impl FnOnce() -> TextureContext,
        frame: Frame,
        wo: Vec3,
        scratch: &'s mut BsdfScratch<'a>,
    ) -> Bsdf<'a, 's> {
        let (material, frame) = if wo.dot(frame.z) < 0.0 {
            let turned = Frame {
                z: -frame.z,
                ..frame
            };
            (back, turned)
        } else {
            (front, frame)
        };
        let wo = frame.to_local(wo);
        // Edge-on (or NaN): no side to scatter to.
        let black = wo.z.is_nan() || wo.z <= 0.0;
        // The BSDF is made in the model's own arm (a model made as the enum and moved
        // into it was copied).
        material.prepared_bxdf(ctx, wo, !black, scratch, |bxdf, flags, scratch| Bsdf {
            bxdf,
            frame,
            wo,
            scratch,
            black,
            flags,
        })
    }

    /// Whether the model is Lambertian (a glossy one gets more samples of the lights
    /// at infinity at a path's first vertex, `LightSampler::sky_samples`).
    #[inline]
    pub fn is_diffuse(&self) -> bool {
        matches!(self.bxdf, MaterialBxdf::Diffuse(_))
    }

    /// The kinds of scattering.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        // The face seen: the general two-sided wrapper reports the union of both faces',
        // which for `twosided(mirror, black)` is not specular (so light sampling at a
        // mirror, whose eval is 0, was traced for nothing; the image is the same).
        self.flags
    }

    /// The world normal of the side this BSDF reflects to, when it only reflects (zero
    /// when it transmits too, or scatters nothing): light selection weighs lights by the
    /// light they give that side.
    #[inline]
    pub fn reflecting_side(&self) -> Vec3 {
        let f = self.flags();
        if f.transmission || !f.reflection {
            Vec3::ZERO
        } else if self.wo.z < 0.0 {
            -self.frame.z
        } else {
            self.frame.z
        }
    }

    /// BSDF times |cos theta_i| for world direction `wi`.
    #[inline]
    pub fn eval(&self, wi: Vec3) -> Rgb {
        if self.black {
            return Rgb::ZERO;
        }
        // The diffuse model called in its own arm: through one call with the direction
        // of `local_for_model`, the full `to_local` was computed for it too and dropped.
        match &self.bxdf {
            MaterialBxdf::Diffuse(d) => d.eval(self.local_for_model(wi), self.wo),
            bxdf => bxdf.eval(self.frame.to_local(wi), self.wo),
        }
    }

    /// Solid-angle density with which [`Bsdf::sample`] returns world direction `wi`.
    #[inline]
    pub fn pdf(&self, wi: Vec3) -> f32 {
        if self.black {
            return 0.0;
        }
        // As in `eval`.
        match &self.bxdf {
            MaterialBxdf::Diffuse(d) => d.pdf(self.local_for_model(wi), self.wo, &()),
            bxdf => bxdf.pdf(self.frame.to_local(wi), self.wo, self.scratch),
        }
    }

    /// World direction `wi` in the local frame, as far as the model reads it: a diffuse
    /// model's `eval` and `pdf` read only the cosine `z` (the same dot product
    /// `Frame::to_local` takes for it), so the two tangent components are left at zero
    /// for it (two dot products fewer in each of `eval` and `pdf`).
    #[inline(always)]
    fn local_for_model(&self, wi: Vec3) -> Vec3 {
        match self.bxdf {
            MaterialBxdf::Diffuse(_) => Vec3::new(0.0, 0.0, wi.dot(self.frame.z)),
            _ => self.frame.to_local(wi),
        }
    }

    /// Sample a world incident direction; `u_lobe` picks a lobe, `u` the direction. None
    /// for a grazing `wo` (on the surface, no side to scatter to) and for a sample of
    /// zero density.
    #[inline]
    pub fn sample(&self, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if self.black || self.wo.z == 0.0 {
            return None;
        }
        let mut s = self.bxdf.sample(self.wo, u_lobe, u, self.scratch)?;
        if s.pdf.is_nan() || s.pdf <= 0.0 {
            return None;
        }
        s.wi = self.frame.to_world(s.wi);
        Some(s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::Bxdf;
    use crate::material::diffuse::DiffuseBxdf;
    use crate::material::{ConductorFresnel, Material, TwoSidedMaterial};
    use crate::texture::TextureContext;
    use weft_core::Pcg32;

    /// A diffuse BSDF, given only the cosine of `wi`, evaluates and weighs every
    /// direction as its model does with the whole local direction, bit for bit (from
    /// either face, and for directions on the other side, where both are zero).
    #[test]
    fn a_diffuse_bsdf_reads_only_the_cosine() {
        let ctx = TextureContext::at_uv(Vec2::ZERO);
        let albedo = Rgb::new(0.8, 0.5, 0.2);
        let model = DiffuseBxdf { albedo };
        let diffuse = Material::diffuse(albedo);
        let frame = Frame::from_normal(Vec3::new(-0.4, 0.1, 0.8).normalize());
        let mut rng = Pcg32::new(11);
        let mut dir = || {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            v.normalize()
        };
        for _ in 0..300 {
            let wo = dir();
            let mut s = BsdfScratch::default();
            let b = Bsdf::two_sided(&diffuse, &diffuse, || ctx, frame, wo, &mut s);
            let local_wo = b.wo;
            let turned = if frame.to_local(wo).z < 0.0 {
                Frame {
                    z: -frame.z,
                    ..frame
                }
            } else {
                frame
            };
            for _ in 0..10 {
                let wi = dir();
                let local = turned.to_local(wi);
                let want = model.eval(local, local_wo);
                assert_eq!(b.eval(wi).to_array(), want.to_array(), "{wo} {wi}");
                let want = model.pdf(local, local_wo, &());
                assert_eq!(b.pdf(wi).to_bits(), want.to_bits(), "{wo} {wi}");
            }
        }
    }

    /// `Bsdf::two_sided(front, back)` is `twosided(front, back)` through the general
    /// wrapper, to the bit, seen from either face and edge-on: eval, pdf and samples, for
    /// a black back (Mitsuba's one-sided plugins) and for backs of their own; its flags are
    /// those of the face seen (none edge-on).
    #[test]
    fn two_sided_is_the_general_twosided_wrapper() {
        let ctx = TextureContext::at_uv(Vec2::new(0.3, 0.7));
        let fronts = [
            Material::diffuse(Rgb::new(0.8, 0.5, 0.2)),
            Material::conductor(ConductorFresnel::Reflectance(Rgb::new(1.0, 0.8, 0.3)), 0.3),
            Material::conductor(ConductorFresnel::Reflectance(Rgb::ONE), 0.0),
        ];
        let backs = [
            Material::Black,
            Material::diffuse(Rgb::new(0.1, 0.6, 0.3)),
            Material::conductor(ConductorFresnel::Reflectance(Rgb::new(0.9, 0.9, 0.5)), 0.2),
        ];
        let frame = Frame::from_normal(Vec3::new(0.3, -0.2, 0.9).normalize());
        let mut rng = Pcg32::new(7);
        let dir = |rng: &mut Pcg32| {
            let v = Vec3::new(rng.next_f32(), rng.next_f32(), rng.next_f32()) * 2.0 - 1.0;
            v.normalize()
        };
        let pairs = fronts
            .iter()
            .flat_map(|f| backs.iter().map(move |b| (f.clone(), b.clone())));
        for (front, back) in pairs {
            let two = Material::TwoSided(TwoSidedMaterial {
                front: Box::new(front.clone()),
                back: Box::new(back.clone()),
            });
            let edge = frame.to_world(Vec3::new(0.6, 0.8, 0.0));
            for k in 0..200 {
                let wo = if k == 0 { edge } else { dir(&mut rng) };
                let (mut s1, mut s2) = (BsdfScratch::default(), BsdfScratch::default());
                let a = Bsdf::new(two.bxdf(&ctx), frame, wo, &mut s1);
                let b = Bsdf::two_sided(&front, &back, || ctx, frame, wo, &mut s2);
                let local = frame.to_local(wo);
                if local.z > 0.0 {
                    assert_eq!(b.flags(), front.bxdf(&ctx).flags());
                } else if local.z < 0.0 {
                    assert_eq!(b.flags(), back.bxdf(&ctx).flags());
                } else {
                    assert_eq!(b.flags(), BsdfFlags::NONE);
                }
                for _ in 0..20 {
                    let wi = dir(&mut rng);
                    assert_eq!(a.eval(wi).to_array(), b.eval(wi).to_array(), "{wo} {wi}");
                    assert_eq!(a.pdf(wi).to_bits(), b.pdf(wi).to_bits(), "{wo} {wi}");
                    let (ul, u) = (rng.next_f32(), Vec2::new(rng.next_f32(), rng.next_f32()));
                    let (sa, sb) = (a.sample(ul, u), b.sample(ul, u));
                    assert_eq!(sa.is_some(), sb.is_some(), "{wo}");
                    if let (Some(sa), Some(sb)) = (sa, sb) {
                        assert_eq!(sa.wi.to_array(), sb.wi.to_array());
                        assert_eq!(sa.weight.to_array(), sb.weight.to_array());
                        assert_eq!(sa.pdf.to_bits(), sb.pdf.to_bits());
                        assert_eq!(sa.specular, sb.specular);
                    }
                }
            }
        }
    }
}
