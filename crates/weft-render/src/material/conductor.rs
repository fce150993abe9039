//! `conductor`: a metal, a perfect mirror when smooth, GGX microfacets when rough.
//!
//! Parameters: `fresnel`, the reflectance as a complex index of refraction `eta + i k`
//! per RGB channel or as the reflectance at normal incidence (Schlick elsewhere); and
//! `roughness`, the GGX alpha (>= 0; below 1e-3 the surface counts as smooth). The rough
//! surface is sampled by visible normals (Heitz 2018) and, being single-scattering, loses
//! the energy of light that would bounce between microfacets. Isotropic only.

use glam::{Vec2, Vec3};
use weft_core::fr_complex;

use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, mirror, same_side};
use super::{Material, microfacet as ggx};
use crate::Rgb;
use crate::texture::TextureContext;

/// Roughness below which a conductor is a perfect mirror.
const SMOOTH_ALPHA: f32 = 1e-3;

/// How a conductor's Fresnel reflectance is given.
#[derive(Clone, Debug)]
pub enum ConductorFresnel {
    /// Complex index of refraction `eta + i k` per RGB channel.
    Complex {
        /// Real part.
        eta: Rgb,
        /// Imaginary part (absorption).
        k: Rgb,
    },
    /// Reflectance at normal incidence, Schlick's approximation elsewhere.
    Reflectance(Rgb),
}

impl ConductorFresnel {
    /// Reflectance at incidence cosine `cos_i` (>= 0).
    #[inline]
    pub fn eval(&self, cos_i: f32) -> Rgb {
        match self {
            ConductorFresnel::Complex { eta, k } => Rgb::new(
                fr_complex(eta.x, k.x, cos_i),
                fr_complex(eta.y, k.y, cos_i),
                fr_complex(eta.z, k.z, cos_i),
            ),
            ConductorFresnel::Reflectance(f0) => {
                let m = (1.0 - cos_i.clamp(0.0, 1.0)).powi(5);
                *f0 + (Rgb::ONE - *f0) * m
            }
        }
    }
}

/// A conductor material.
#[derive(Clone, Debug)]
pub struct ConductorMaterial {
    /// Fresnel reflectance.
    pub fresnel: ConductorFresnel,
    /// GGX alpha (>= 0; below 1e-3 counts as smooth).
    pub roughness: f32,
}

impl Material {
    /// A conductor of reflectance `fresnel` and GGX roughness `roughness` (0: a mirror).
    pub fn conductor(fresnel: ConductorFresnel, roughness: f32) -> Material {
        Material::Conductor(ConductorMaterial { fresnel, roughness })
    }
}

impl MaterialModel for ConductorMaterial {
    type Bxdf<'a> = ConductorBxdf<'a>;

    #[inline]
    fn bxdf(&self, _ctx: &TextureContext) -> ConductorBxdf<'_> {
        ConductorBxdf {
            fresnel: &self.fresnel,
            alpha: self.roughness,
        }
    }
}

/// A conductor at one hit: a mirror when `alpha` is below 1e-3, otherwise GGX
/// (Trowbridge-Reitz) microfacets with visible-normal sampling.
#[derive(Clone, Copy, Debug)]
pub struct ConductorBxdf<'a> {
    /// Fresnel.
    pub fresnel: &'a ConductorFresnel,
    /// GGX alpha.
    pub alpha: f32,
}

impl ConductorBxdf<'_> {
    #[inline]
    fn is_smooth(&self) -> bool {
        self.alpha < SMOOTH_ALPHA
    }
}

impl Bxdf<'_> for ConductorBxdf<'_> {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        if self.is_smooth() {
            BsdfFlags::SPECULAR_REFLECTION
        } else {
            BsdfFlags::REFLECTION
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        if self.is_smooth() || !same_side(wi, wo) {
            return Rgb::ZERO;
        }
        let s = wo.z.signum();
        let (wi, wo) = (wi * Vec3::new(1.0, 1.0, s), wo * Vec3::new(1.0, 1.0, s));
        let wm = wi + wo;
        if wm.length_squared() == 0.0 {
            return Rgb::ZERO;
        }
        let wm = wm.normalize();
        let f = self.fresnel.eval(wo.dot(wm).abs());
        f * (ggx::d(wm, self.alpha) * ggx::g(wo, wi, self.alpha) / (4.0 * wo.z))
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        if self.is_smooth() || !same_side(wi, wo) {
            return 0.0;
        }
        let s = wo.z.signum();
        let (wi, wo) = (wi * Vec3::new(1.0, 1.0, s), wo * Vec3::new(1.0, 1.0, s));
        let wm = wi + wo;
        if wm.length_squared() == 0.0 {
            return 0.0;
        }
        let wm = wm.normalize();
        ggx::pdf_visible(wo, wm, self.alpha) / (4.0 * wo.dot(wm).abs())
    }

    #[inline]
    fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        if self.is_smooth() {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: self.fresnel.eval(wo.z.abs()),
                pdf: 1.0,
                specular: true,
            });
        }
        let alpha = self.alpha;
        let s = wo.z.signum();
        let flip = Vec3::new(1.0, 1.0, s);
        let wo_u = wo * flip;
        let wm = ggx::sample_visible(wo_u, u, alpha);
        let wi_u = ggx::reflect(wo_u, wm);
        if wi_u.z <= 0.0 {
            return None;
        }
        let pdf = ggx::pdf_visible(wo_u, wm, alpha) / (4.0 * wo_u.dot(wm).abs());
        let f = self.fresnel.eval(wo_u.dot(wm).abs())
            * (ggx::d(wm, alpha) * ggx::g(wo_u, wi_u, alpha) / (4.0 * wo_u.z));
        Some(BsdfSample {
            wi: wi_u * flip,
            weight: f / pdf,
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.fresnel.eval(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::tests::white_furnace;

    #[test]
    fn rough_conductor_sampling_matches_eval() {
        let fresnel = ConductorFresnel::Reflectance(Rgb::ONE);
        for alpha in [0.1, 0.5] {
            let b = ConductorBxdf {
                fresnel: &fresnel,
                alpha,
            };
            let wo = Vec3::new(0.5, 0.1, 0.7).normalize();
            let (w, e) = white_furnace(b.into(), wo, 200_000);
            // White GGX loses energy to single scattering (more the rougher it is);
            // sampled and quadrature estimates must agree.
            eprintln!("alpha {alpha}: sampled {w} quadrature {e}");
            assert!(w > 0.5 && w <= 1.0 + 1e-3, "{w}");
            assert!((w - e).abs() < 0.03, "alpha {alpha}: {w} vs {e}");
        }
    }

    #[test]
    fn a_smooth_conductor_is_a_mirror() {
        let fresnel = ConductorFresnel::Reflectance(Rgb::splat(0.9));
        let b = ConductorBxdf {
            fresnel: &fresnel,
            alpha: 0.0,
        };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.5, Vec2::splat(0.5), &()).unwrap();
        assert!(s.specular && (s.wi - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
        assert_eq!(b.eval(s.wi, wo), Rgb::ZERO);
        assert!(b.flags().specular);
    }
}
