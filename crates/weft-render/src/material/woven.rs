//! `woven cloth`: the microcylinder cloth with a weave pattern and see-through gaps
//! (weft-bsdf's [`WovenCloth`], `docs/weave.md`).
//!
//! At a hit with a texture-space footprint (camera rays and their delta bounces carry ray
//! differentials) the BSDF is the weave filtered over that footprint, the single thread
//! under a small one and exactly the far-field cloth once it covers a weave repeat;
//! without a footprint (after any other scattering) it is the far field. When the fabric
//! has a transmission, light passes straight through the gaps: a delta lobe `wi = -wo`
//! sampled with its own probability, which `eval` and `pdf` leave out.

use glam::{Vec2, Vec3};
use weft_bsdf::weave::{Footprint, WovenCloth, WovenClothSampler};

use super::Material;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
use crate::Rgb;
use crate::differential::UvFootprint;
use crate::texture::TextureContext;

/// A cloth material with a weave or see-through gaps.
#[derive(Clone, Debug)]
pub struct WovenClothMaterial {
    /// Faces, far fields, rotation and transmission.
    pub cloth: Box<WovenCloth>,
}

impl Material {
    /// A woven cloth material.
    pub fn woven_cloth(cloth: WovenCloth) -> Material {
        Material::WovenCloth(WovenClothMaterial {
            cloth: Box::new(cloth),
        })
    }
}

/// The weave library's footprint at a hit: (u, v), the uv derivatives, and the
/// orientation signs of weave spec 1.3 from the triangle's dP/du and dP/dv (local frame),
/// turned by the thread-frame rotation `rho`. `None` (no differentials): the far field.
pub(crate) fn weave_footprint(uv: Vec2, fp: Option<&UvFootprint>, rho: f32) -> Footprint {
    let mut out = Footprint {
        duv: None,
        ..Footprint::point(f64::from(uv.x), f64::from(uv.y))
    };
    if let Some(fp) = fp {
        let (s, c) = rho.sin_cos();
        let dpdu_r = fp.dpdu * c + fp.dpdv * s;
        let dpdv_r = fp.dpdv * c - fp.dpdu * s;
        // The thread frame's u and v in the shading frame.
        let (u_t, v_t) = (Vec3::new(c, s, 0.0), Vec3::new(-s, c, 0.0));
        let sign = |x: f32| if x < 0.0 { -1.0 } else { 1.0 };
        out.duv = Some(fp.duv);
        out.sigma = [sign(u_t.dot(dpdu_r)), sign(v_t.dot(dpdv_r))];
    }
    out
}

impl MaterialModel for WovenClothMaterial {
    type Bxdf<'a> = WovenClothBxdf<'a>;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> WovenClothBxdf<'_> {
        WovenClothBxdf {
            cloth: &self.cloth,
            footprint: weave_footprint(ctx.uv, ctx.footprint.as_ref(), self.cloth.cloth.rotation),
        }
    }
}

/// Woven cloth at one hit.
#[derive(Clone, Copy, Debug)]
pub struct WovenClothBxdf<'a> {
    /// The cloth.
    pub cloth: &'a WovenCloth,
    /// The hit's footprint in the weave's terms.
    pub footprint: Footprint,
}

impl<'a> Bxdf<'a> for WovenClothBxdf<'a> {
    /// The sampling table for the `wo` of the last `prepare`, kept from hit to hit.
    type Scratch = Option<Box<WovenClothSampler<'a>>>;

    #[inline]
    fn flags(&self) -> BsdfFlags {
        BsdfFlags {
            reflection: true,
            transmission: self.cloth.is_see_through(),
            specular: false,
        }
    }

    #[inline]
    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        let s = self.cloth.sampler(&self.footprint, wo);
        match scratch {
            Some(b) => **b = s,
            None => *scratch = Some(Box::new(s)),
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let v = self.cloth.eval(&self.footprint, wi, wo);
        if v.is_finite() { v } else { Rgb::ZERO }
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32 {
        let p = match scratch {
            Some(s) => s.pdf(wi),
            None => self.cloth.sampler(&self.footprint, wo).pdf(wi),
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
        let s = match scratch {
            Some(s) => s.sample(u_lobe, u)?,
            None => self.cloth.sampler(&self.footprint, wo).sample(u_lobe, u)?,
        };
        if !(s.pdf > 0.0 && s.pdf.is_finite() && s.weight.is_finite()) {
            return None;
        }
        Some(s)
    }

    /// The facing fabric's albedo, its thread sets weighted by their coverage.
    fn albedo(&self, wo: Vec3) -> Rgb {
        let c = &self.cloth.cloth;
        let p = if wo.z < 0.0 {
            c.back.params()
        } else {
            c.front.params()
        };
        p.threads[0].albedo * p.threads[0].coverage + p.threads[1].albedo * p.threads[1].coverage
    }
}

#[cfg(test)]
mod tests {
    use weft_bsdf::weave::{TwillDirection, WeaveMatrix, WeaveParams};
    use weft_bsdf::{Cloth, preset};

    use super::super::cloth::ClothBxdf;
    use super::*;

    /// With a footprint covering a repeat, and without differentials, every value is the
    /// unwoven cloth's bit for bit (weave spec 5.4).
    #[test]
    fn far_footprints_give_the_unwoven_cloth_bit_for_bit() {
        let p = preset("polyester-satin-charmeuse").unwrap();
        let weave = WeaveParams::new(
            WeaveMatrix::twill(2, 1, TwillDirection::Z).unwrap(),
            48.0,
            24.0,
        );
        let woven = WovenCloth::new(&p, &p, Some(&weave), Rgb::ZERO, 0.4).unwrap();
        let mut plain = Cloth::new(weft_bsdf::Fabric::new(p).unwrap());
        plain.rotation = 0.4;
        let b0 = ClothBxdf {
            cloth: &plain,
            albedo: None,
        };
        let big = UvFootprint {
            duv: [1.0, 0.0, 0.0, 1.0],
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
        };
        for fp in [None, Some(&big)] {
            let b1 = WovenClothBxdf {
                cloth: &woven,
                footprint: weave_footprint(Vec2::new(0.3, 0.7), fp, 0.4),
            };
            let (mut s0, mut s1) = (None, None);
            for wo in [Vec3::new(0.3, 0.2, 0.9), Vec3::new(-0.5, 0.1, -0.4)] {
                let wo = wo.normalize();
                b0.prepare(wo, &mut s0);
                b1.prepare(wo, &mut s1);
                for k in 0..40 {
                    let u = Vec2::new((k as f32 + 0.5) / 40.0, ((k * 7) % 40) as f32 / 40.0);
                    let (a, c) = (b0.sample(wo, u.y, u, &s0), b1.sample(wo, u.y, u, &s1));
                    assert_eq!(format!("{a:?}"), format!("{c:?}"));
                    if let Some(s) = a {
                        assert_eq!(
                            b0.pdf(s.wi, wo, &s0).to_bits(),
                            b1.pdf(s.wi, wo, &s1).to_bits()
                        );
                        assert_eq!(b0.eval(s.wi, wo), b1.eval(s.wi, wo));
                    }
                }
            }
        }
    }

    #[test]
    fn signs_follow_the_uv_map() {
        let fp = |dpdv: Vec3| UvFootprint {
            duv: [0.0; 4],
            dpdu: Vec3::X,
            dpdv,
        };
        let uv = Vec2::ZERO;
        assert_eq!(
            weave_footprint(uv, Some(&fp(Vec3::Y)), 0.0).sigma,
            [1.0, 1.0]
        );
        assert_eq!(
            weave_footprint(uv, Some(&fp(-Vec3::Y)), 0.0).sigma,
            [1.0, -1.0]
        );
        // Turning the thread frame turns the pattern axes with it.
        assert_eq!(
            weave_footprint(uv, Some(&fp(Vec3::Y)), 1.2).sigma,
            [1.0, 1.0]
        );
        assert_eq!(weave_footprint(uv, None, 0.0).duv, None);
    }
}
