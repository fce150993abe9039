//! `conductor` and `roughconductor`: a metal, a perfect mirror when smooth, Mitsuba 3's
//! microfacet model when rough.
//!
//! Parameters: `fresnel`, the reflectance as a complex index of refraction `eta + i k`
//! per RGB channel (both textures, as Mitsuba's) or as the reflectance at normal
//! incidence (Schlick elsewhere);
//! `specular_reflectance`, a texture scaling it (Mitsuba's, default 1); and for a rough
//! surface a [`Microfacet`] distribution (Beckmann or GGX, `alpha_u` and `alpha_v`
//! textured, visible-normal sampling or not), evaluated as Mitsuba does:
//! `F(wo.m) D(m) G1(wo) G1(wi) / (4 cos theta_o)` times the cosine. Being single-scattering,
//! the rough surface loses the energy of light that would bounce between microfacets.

use glam::{Vec2, Vec3};

use super::Material;
use super::bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel, mirror, same_side};
use super::microfacet::{Microfacet, MicrofacetKind, reflect};
use crate::Rgb;
use crate::texture::{FloatTexture, RgbTexture, Texture, TextureContext};

/// Roughness below which a conductor is a perfect mirror.
const SMOOTH_ALPHA: f32 = 1e-3;

/// How a conductor's Fresnel reflectance is given.
#[derive(Clone, Debug)]
pub enum ConductorFresnel {
    /// Complex index of refraction `eta + i k` per RGB channel, each a texture (Mitsuba's
    /// `eta` and `k`).
    Complex {
        /// Real part.
        eta: RgbTexture,
        /// Imaginary part (absorption).
        k: RgbTexture,
    },
    /// Reflectance at normal incidence, Schlick's approximation elsewhere.
    Reflectance(Rgb),
}

impl ConductorFresnel {
    /// The complex index `eta + i k`, the same everywhere.
    pub fn complex(eta: Rgb, k: Rgb) -> ConductorFresnel {
        ConductorFresnel::Complex {
            eta: RgbTexture::Constant(eta),
            k: RgbTexture::Constant(k),
        }
    }

    /// The Fresnel reflectance at surface point `ctx` (its textures evaluated there).
    #[inline]
    pub fn at(&self, ctx: &TextureContext) -> FresnelAt {
        match self {
            ConductorFresnel::Complex { eta, k } => FresnelAt::Complex {
                eta: eta.eval(ctx),
                k: k.eval(ctx),
            },
            ConductorFresnel::Reflectance(f0) => FresnelAt::Reflectance(*f0),
        }
    }
}

/// A conductor's Fresnel reflectance at one surface point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FresnelAt {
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

impl FresnelAt {
    /// Reflectance at incidence cosine `cos_i` (>= 0).
    #[inline]
    pub fn eval(&self, cos_i: f32) -> Rgb {
        match self {
            FresnelAt::Complex { eta, k } => Rgb::new(
                fr_conductor(eta.x, k.x, cos_i),
                fr_conductor(eta.y, k.y, cos_i),
                fr_conductor(eta.z, k.z, cos_i),
            ),
            FresnelAt::Reflectance(f0) => {
                let m = (1.0 - cos_i.clamp(0.0, 1.0)).powi(5);
                *f0 + (Rgb::ONE - *f0) * m
            }
        }
    }
}

/// The microfacet roughness of a rough conductor, as a scene gives it.
#[derive(Clone, Debug)]
pub struct Roughness {
    /// Which distribution.
    pub kind: MicrofacetKind,
    /// Roughness along the tangent u (the texture is clamped to 1e-4).
    pub alpha_u: FloatTexture,
    /// Roughness along v.
    pub alpha_v: FloatTexture,
    /// Sample visible normals (Mitsuba's `sample_visible`, default true).
    pub sample_visible: bool,
}

impl Roughness {
    /// Isotropic roughness `alpha` of distribution `kind`, visible normals sampled.
    pub fn isotropic(kind: MicrofacetKind, alpha: f32) -> Roughness {
        Roughness {
            kind,
            alpha_u: FloatTexture::Constant(alpha),
            alpha_v: FloatTexture::Constant(alpha),
            sample_visible: true,
        }
    }

    /// The distribution at surface point `ctx`.
    #[inline]
    pub fn at(&self, ctx: &TextureContext) -> Microfacet {
        Microfacet::new(
            self.kind,
            self.alpha_u.eval(ctx),
            self.alpha_v.eval(ctx),
            self.sample_visible,
        )
    }
}

/// The unpolarised reflectance of a conductor of complex index `eta + i k` at incidence
/// cosine `cos_i` (in [0, 1]), in the real-arithmetic form Mitsuba 3 evaluates (the
/// magnitudes of the s and p amplitudes from `a^2 + b^2` and `a`). It is finite for every
/// `eta, k >= 0`, `eta = k = 0` included (Mitsuba's table has such channels): it gives 1
/// (Mitsuba gives NaN at normal incidence there).
#[inline]
pub fn fr_conductor(eta: f32, k: f32, cos_i: f32) -> f32 {
    let c2 = cos_i * cos_i;
    let s2 = 1.0 - c2;
    let s4 = s2 * s2;
    let t1 = eta * eta - k * k - s2;
    let a2b2 = (t1 * t1 + 4.0 * k * k * eta * eta).max(0.0).sqrt();
    let a = (0.5 * (a2b2 + t1)).max(0.0).sqrt();
    let term1 = a2b2 + c2;
    let term2 = 2.0 * cos_i * a;
    let r_s = (term1 - term2) / (term1 + term2);
    let term3 = a2b2 * c2 + s4;
    let term4 = term2 * s2;
    // 0 / 0 only for eta = k = 0 at normal incidence (NaN in Mitsuba), where r_p = r_s.
    let r_p = if term3 + term4 > 0.0 {
        r_s * (term3 - term4) / (term3 + term4)
    } else {
        r_s
    };
    0.5 * (r_s + r_p)
}

/// A conductor material.
#[derive(Clone, Debug)]
pub struct ConductorMaterial {
    /// Fresnel reflectance.
    pub fresnel: ConductorFresnel,
    /// Mitsuba's `specular_reflectance`: a factor on the Fresnel reflectance.
    pub specular_reflectance: RgbTexture,
    /// The microfacet roughness; `None`: a smooth mirror.
    pub roughness: Option<Roughness>,
}

impl Material {
    /// A conductor of reflectance `fresnel` and isotropic GGX roughness `roughness`
    /// (below 1e-3: a mirror).
    pub fn conductor(fresnel: ConductorFresnel, roughness: f32) -> Material {
        Material::Conductor(ConductorMaterial {
            fresnel,
            specular_reflectance: RgbTexture::Constant(Rgb::ONE),
            roughness: (roughness >= SMOOTH_ALPHA)
                .then(|| Roughness::isotropic(MicrofacetKind::Ggx, roughness)),
        })
    }
}

impl MaterialModel for ConductorMaterial {
    type Bxdf<'a> = ConductorBxdf;

    #[inline]
    fn bxdf(&self, ctx: &TextureContext) -> ConductorBxdf {
        ConductorBxdf {
            fresnel: self.fresnel.at(ctx),
            scale: self.specular_reflectance.eval(ctx),
            distribution: self.roughness.as_ref().map(|r| r.at(ctx)),
        }
    }
}

/// A conductor at one hit: a mirror, or microfacets.
#[derive(Clone, Copy, Debug)]
pub struct ConductorBxdf {
    /// Fresnel, here.
    pub fresnel: FresnelAt,
    /// `specular_reflectance` here.
    pub scale: Rgb,
    /// The microfacet distribution; `None` for a mirror.
    pub distribution: Option<Microfacet>,
}

/// `wi` and `wo` mirrored to the upper side when `wo` is below (the model is two-sided),
/// and the sign to mirror back with.
#[inline]
pub(super) fn upper(wi: Vec3, wo: Vec3) -> (Vec3, Vec3, Vec3) {
    let flip = Vec3::new(1.0, 1.0, wo.z.signum());
    (wi * flip, wo * flip, flip)
}

impl Bxdf<'_> for ConductorBxdf {
    type Scratch = ();

    #[inline]
    fn flags(&self) -> BsdfFlags {
        match self.distribution {
            None => BsdfFlags::SPECULAR_REFLECTION,
            Some(_) => BsdfFlags::REFLECTION,
        }
    }

    #[inline]
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        let Some(m) = self.distribution else {
            return Rgb::ZERO;
        };
        if !same_side(wi, wo) {
            return Rgb::ZERO;
        }
        let (wi, wo, _) = upper(wi, wo);
        let h = (wi + wo).normalize();
        let d = m.d(h);
        if d == 0.0 || !h.is_finite() {
            return Rgb::ZERO;
        }
        let f = self.fresnel.eval(wo.dot(h)) * self.scale;
        f * (d * m.g(wo, wi, h) / (4.0 * wo.z))
    }

    #[inline]
    fn pdf(&self, wi: Vec3, wo: Vec3, _: &()) -> f32 {
        let Some(m) = self.distribution else {
            return 0.0;
        };
        if !same_side(wi, wo) {
            return 0.0;
        }
        let (wi, wo, _) = upper(wi, wo);
        let h = (wi + wo).normalize();
        if !(wo.dot(h) > 0.0 && wi.dot(h) > 0.0) {
            return 0.0;
        }
        m.pdf(wo, h) / (4.0 * wi.dot(h))
    }

    #[inline]
    fn sample(&self, wo: Vec3, _u_lobe: f32, u: Vec2, _: &()) -> Option<BsdfSample> {
        let Some(m) = self.distribution else {
            return Some(BsdfSample {
                wi: mirror(wo),
                weight: self.fresnel.eval(wo.z.abs()) * self.scale,
                pdf: 1.0,
                specular: true,
            });
        };
        let (_, wo_u, flip) = upper(Vec3::Z, wo);
        let (h, pdf_h) = m.sample(wo_u, u);
        let wi_u = reflect(wo_u, h);
        if wi_u.z <= 0.0 || pdf_h <= 0.0 {
            return None;
        }
        // eval over pdf (not Mitsuba's closed form, which assumes the rational G1 of
        // Beckmann normalises the visible normals).
        let pdf = pdf_h / (4.0 * wi_u.dot(h));
        let f = m.d(h) * m.g(wo_u, wi_u, h) / (4.0 * wo_u.z);
        Some(BsdfSample {
            wi: wi_u * flip,
            weight: self.fresnel.eval(wo_u.dot(h)) * self.scale * (f / pdf),
            pdf,
            specular: false,
        })
    }

    fn albedo(&self, _wo: Vec3) -> Rgb {
        self.fresnel.eval(1.0) * self.scale
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::checks;

    fn rough(kind: MicrofacetKind, au: f32, av: f32, vis: bool) -> ConductorMaterial {
        ConductorMaterial {
            fresnel: ConductorFresnel::complex(Rgb::new(0.2, 0.9, 1.1), Rgb::new(3.9, 2.4, 2.1)),
            specular_reflectance: RgbTexture::Constant(Rgb::new(1.0, 0.8, 0.5)),
            roughness: Some(Roughness {
                kind,
                alpha_u: FloatTexture::Constant(au),
                alpha_v: FloatTexture::Constant(av),
                sample_visible: vis,
            }),
        }
    }

    /// Both distributions, isotropic and anisotropic, both samplers: every property
    /// check (the model is reciprocal).
    #[test]
    fn rough_conductors_pass_every_check() {
        let sets = [
            (MicrofacetKind::Ggx, 0.3, 0.3, true),
            (MicrofacetKind::Ggx, 0.08, 0.5, true),
            (MicrofacetKind::Ggx, 0.6, 0.2, false),
            (MicrofacetKind::Beckmann, 0.3, 0.3, true),
            (MicrofacetKind::Beckmann, 0.1, 0.4, true),
            (MicrofacetKind::Beckmann, 0.5, 0.5, false),
        ];
        let ctx = TextureContext::at_uv(Vec2::ZERO);
        let n = sets.len() as u32 * checks::TESTS_PER_MODEL;
        for (k, &(kind, au, av, vis)) in sets.iter().enumerate() {
            let m = rough(kind, au, av, vis);
            checks::all(m.bxdf(&ctx).into(), true, n, 4 * k as u64);
        }
    }

    /// A white rough conductor loses only what single scattering misses: its albedo
    /// from the normal is close to 1 when smooth-ish (alpha 0.05).
    #[test]
    fn a_nearly_smooth_white_conductor_reflects_nearly_everything() {
        let mut m = rough(MicrofacetKind::Beckmann, 0.05, 0.05, true);
        m.fresnel = ConductorFresnel::Reflectance(Rgb::ONE);
        m.specular_reflectance = RgbTexture::Constant(Rgb::ONE);
        let b = m.bxdf(&TextureContext::at_uv(Vec2::ZERO));
        let (a, _) = checks::albedo(b.into(), Vec3::Z, 20_000);
        assert!((0.99..=1.0 + 1e-6).contains(&a), "{a}");
    }

    /// Mitsuba's form agrees with the complex-arithmetic Fresnel equations, gives 1 for
    /// `eta = 0, k = 1` (Mitsuba's `none`) and for `eta = k = 0`.
    #[test]
    fn conductor_fresnel_matches_the_complex_form() {
        for (eta, k) in [(0.2f32, 3.9f32), (1.1, 2.1), (2.9, 0.9), (1.5, 0.0)] {
            for i in 0..=20 {
                let c = i as f32 / 20.0;
                let (a, b) = (fr_conductor(eta, k, c), weft_core::fr_complex(eta, k, c));
                assert!((a - b).abs() < 2e-6, "eta {eta} k {k} cos {c}: {a} vs {b}");
            }
        }
        for i in 0..=20 {
            let c = i as f32 / 20.0;
            assert_eq!(fr_conductor(0.0, 1.0, c), 1.0);
            assert_eq!(fr_conductor(0.0, 0.0, c), 1.0);
        }
    }

    /// A checkerboard `eta` and `k` is, in each square, the conductor of that square's
    /// constants (bit for bit); one of equal colours is the constant everywhere.
    #[test]
    fn textured_eta_and_k_are_the_constants_of_their_square() {
        use crate::texture::Checkerboard;
        let (eta_a, k_a) = (Rgb::new(0.2, 0.9, 1.1), Rgb::new(3.9, 2.4, 2.1));
        let (eta_b, k_b) = (Rgb::new(1.3, 0.6, 0.3), Rgb::new(2.2, 2.9, 3.4));
        let checker = |a, b| RgbTexture::Checkerboard(Checkerboard { a, b, scale: 2.0 });
        let with = |fresnel, roughness: Option<Roughness>| ConductorMaterial {
            fresnel,
            specular_reflectance: RgbTexture::Constant(Rgb::new(1.0, 0.8, 0.5)),
            roughness,
        };
        let wo = Vec3::new(0.5, 0.3, 0.75).normalize();
        let dirs = [Vec3::Z, wo, Vec3::new(-0.8, 0.5, 0.15).normalize()];
        for roughness in [
            None,
            Some(Roughness::isotropic(MicrofacetKind::Beckmann, 0.2)),
            Some(Roughness::isotropic(MicrofacetKind::Ggx, 0.4)),
        ] {
            let textured = with(
                ConductorFresnel::Complex {
                    eta: checker(eta_a, eta_b),
                    k: checker(k_a, k_b),
                },
                roughness.clone(),
            );
            let same = with(
                ConductorFresnel::Complex {
                    eta: checker(eta_a, eta_a),
                    k: checker(k_a, k_a),
                },
                roughness.clone(),
            );
            let a = with(ConductorFresnel::complex(eta_a, k_a), roughness.clone());
            let b = with(ConductorFresnel::complex(eta_b, k_b), roughness.clone());
            for (uv, second) in [
                (Vec2::new(0.1, 0.2), false),
                (Vec2::new(0.7, 0.9), false),
                (Vec2::new(0.7, 0.2), true),
                (Vec2::new(0.3, 0.6), true),
            ] {
                let ctx = TextureContext::at_uv(uv);
                let expect = if second { &b } else { &a };
                let (t, s, e) = (textured.bxdf(&ctx), same.bxdf(&ctx), expect.bxdf(&ctx));
                let a_here = a.bxdf(&ctx);
                for wo in dirs {
                    for wi in dirs {
                        assert_eq!(t.eval(wi, wo), e.eval(wi, wo), "{uv}");
                        assert_eq!(s.eval(wi, wo), a_here.eval(wi, wo), "{uv}");
                    }
                    let u = Vec2::new(0.3, 0.6);
                    let st = t.sample(wo, 0.5, u, &()).map(|s| (s.wi, s.weight, s.pdf));
                    let se = e.sample(wo, 0.5, u, &()).map(|s| (s.wi, s.weight, s.pdf));
                    assert_eq!(st, se, "{uv}");
                    assert_eq!(s.fresnel, a_here.fresnel);
                }
            }
        }
    }

    #[test]
    fn a_smooth_conductor_is_a_mirror() {
        let b = ConductorBxdf {
            fresnel: FresnelAt::Reflectance(Rgb::splat(0.9)),
            scale: Rgb::ONE,
            distribution: None,
        };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.5, Vec2::splat(0.5), &()).unwrap();
        assert!(s.specular && (s.wi - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
        assert_eq!(b.eval(s.wi, wo), Rgb::ZERO);
        assert!(b.flags().specular);
    }
}
