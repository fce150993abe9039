//! Materials and their per-hit BSDFs, behind one interface shaped like pbrt-v4's BxDF:
//! `eval` (value times |cos theta_i|, see docs/conventions.md), `sample`, `pdf`, `flags`.
//!
//! All directions are in the local shading frame (x, y, z) = (u, v, n). Every material is
//! two-sided: it scatters on the side `wo` is on. A [`Material`] holds textures; at a hit
//! it is resolved into a [`Bsdf`], an enum (no dynamic dispatch on the hot path).

use std::f32::consts::{FRAC_1_PI, PI};

use glam::{Vec2, Vec3};
use weft_bsdf::{Cloth, ClothSampler};

use crate::Rgb;
use crate::texture::Texture;
use weft_core::{
    fr_complex, fr_dielectric, fr_diffuse_reflectance, sample_cosine_hemisphere,
    sample_disk_concentric,
};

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

/// A material description, as a scene holds it.
#[derive(Clone, Debug)]
pub enum Material {
    /// Lambertian reflection.
    Diffuse {
        /// Albedo in [0, 1] per channel.
        albedo: Texture,
    },
    /// Conductor: perfect mirror when `roughness` is 0, otherwise GGX microfacets.
    Conductor {
        /// Fresnel reflectance.
        fresnel: ConductorFresnel,
        /// GGX alpha (>= 0; below 1e-3 counts as smooth).
        roughness: f32,
    },
    /// A smooth dielectric interface (glass): Fresnel-weighted reflection and refraction.
    Dielectric {
        /// Index of refraction inside over outside (> 0, not 1).
        eta: f32,
    },
    /// The microcylinder cloth model (weft-bsdf).
    Cloth {
        /// Front and back fabric and frame rotation.
        cloth: Box<Cloth>,
        /// Optional textures for the facing fabric's per-thread-set albedos.
        albedo: Option<Box<[Texture; 2]>>,
    },
    /// Smooth plastic (Mitsuba 3's `plastic`): a dielectric coat of relative index `eta`
    /// over a diffuse base, with the coat's internal reflections folded into the base by
    /// the internal diffuse Fresnel reflectance `fdr_int`. Build it with
    /// [`Material::plastic`], which computes `fdr_int`.
    Plastic {
        /// Albedo of the diffuse base, in [0, 1] per channel.
        albedo: Texture,
        /// Index of refraction of the coat over the outside (> 1).
        eta: f32,
        /// Hemispherical average of the Fresnel reflectance seen from inside the coat.
        fdr_int: f32,
        /// Mitsuba's `nonlinear`: divide by `1 - albedo fdr_int` (colour shifts with
        /// repeated internal bounces) instead of `1 - fdr_int`.
        nonlinear: bool,
    },
    /// Scatters nothing (for pure emitters and absorbers).
    Black,
}

impl Material {
    /// Smooth plastic with a diffuse base `albedo` under a coat of index `eta` (> 1).
    pub fn plastic(albedo: Texture, eta: f32, nonlinear: bool) -> Material {
        Material::Plastic {
            albedo,
            eta,
            fdr_int: fr_diffuse_reflectance(1.0 / eta),
            nonlinear,
        }
    }

    /// A diffuse material of constant albedo.
    pub fn diffuse(albedo: Rgb) -> Material {
        Material::Diffuse {
            albedo: Texture::Constant(albedo),
        }
    }

    /// A cloth material with the same preset fabric on both sides.
    pub fn cloth(cloth: Cloth) -> Material {
        Material::Cloth {
            cloth: Box::new(cloth),
            albedo: None,
        }
    }

    /// Resolve the textures at `uv` into a BSDF.
    #[inline]
    pub fn bsdf(&self, uv: Vec2) -> Bsdf<'_> {
        match self {
            Material::Diffuse { albedo } => Bsdf::Diffuse {
                albedo: albedo.eval(uv),
            },
            Material::Conductor { fresnel, roughness } => {
                if *roughness < 1e-3 {
                    Bsdf::SmoothConductor { fresnel }
                } else {
                    Bsdf::RoughConductor {
                        fresnel,
                        alpha: *roughness,
                    }
                }
            }
            Material::Dielectric { eta } => Bsdf::Dielectric { eta: *eta },
            Material::Cloth { cloth, albedo } => Bsdf::Cloth {
                cloth,
                albedo: albedo.as_ref().map(|t| [t[0].eval(uv), t[1].eval(uv)]),
            },
            Material::Plastic {
                albedo,
                eta,
                fdr_int,
                nonlinear,
            } => {
                let a = albedo.eval(uv);
                Bsdf::Plastic {
                    albedo: a,
                    eta: *eta,
                    // The base's albedo after the coat's internal reflections.
                    base: if *nonlinear {
                        a / (Rgb::ONE - a * *fdr_int)
                    } else {
                        a / (1.0 - *fdr_int)
                    },
                }
            }
            Material::Black => Bsdf::Black,
        }
    }
}

/// What kind of scattering a BSDF does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BsdfFlags {
    /// Reflects light.
    pub reflection: bool,
    /// Transmits light.
    pub transmission: bool,
    /// Only delta (specular) lobes: eval and pdf are 0, light sampling is useless.
    pub specular: bool,
}

/// A sampled direction.
#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    /// The incident direction (towards the light), local frame.
    pub wi: Vec3,
    /// `eval(wi, wo) / pdf`, or the delta lobe's weight.
    pub weight: Rgb,
    /// Solid-angle density (meaningless, and set to 1, for a specular sample).
    pub pdf: f32,
    /// Whether `wi` came from a delta lobe.
    pub specular: bool,
}

/// A BSDF at one hit, local frame.
#[derive(Clone, Copy, Debug)]
pub enum Bsdf<'a> {
    /// Lambertian.
    Diffuse {
        /// Albedo.
        albedo: Rgb,
    },
    /// Perfect mirror.
    SmoothConductor {
        /// Fresnel.
        fresnel: &'a ConductorFresnel,
    },
    /// GGX (Trowbridge-Reitz) microfacet conductor with visible-normal sampling.
    RoughConductor {
        /// Fresnel.
        fresnel: &'a ConductorFresnel,
        /// GGX alpha.
        alpha: f32,
    },
    /// Smooth dielectric.
    Dielectric {
        /// Relative index.
        eta: f32,
    },
    /// Microcylinder cloth.
    Cloth {
        /// The cloth.
        cloth: &'a Cloth,
        /// Per-set albedo override from textures.
        albedo: Option<[Rgb; 2]>,
    },
    /// Smooth plastic: a specular coat (a delta lobe, sampled only) over a diffuse base.
    Plastic {
        /// The diffuse base's albedo (steers the choice between the lobes).
        albedo: Rgb,
        /// Coat index.
        eta: f32,
        /// The base's albedo divided by the internal-reflection term.
        base: Rgb,
    },
    /// No scattering.
    Black,
}

/// Probability of sampling a plastic's specular coat for an outgoing cosine `cos_o`, as
/// Mitsuba weighs it: the coat's Fresnel reflectance against the base's transmitted albedo.
#[inline]
fn plastic_specular_probability(cos_o: f32, eta: f32, albedo: Rgb) -> (f32, f32) {
    let f = fr_dielectric(eta, cos_o);
    let weight = 1.0 / (1.0 + albedo.element_sum() / 3.0);
    let ps = f * weight;
    let pd = (1.0 - f) * (1.0 - weight);
    let total = ps + pd;
    (f, if total > 0.0 { ps / total } else { 1.0 })
}

#[inline]
fn same_side(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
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

/// GGX (Trowbridge-Reitz) isotropic microfacet distribution.
mod ggx {
    use super::*;

    #[inline]
    pub fn d(wm: Vec3, alpha: f32) -> f32 {
        let cos2 = wm.z * wm.z;
        if cos2 <= 0.0 {
            return 0.0;
        }
        let tan2 = (1.0 - cos2) / cos2;
        let a2 = alpha * alpha;
        let e = 1.0 + tan2 / a2;
        1.0 / (PI * a2 * cos2 * cos2 * e * e)
    }

    #[inline]
    pub fn lambda(w: Vec3, alpha: f32) -> f32 {
        let cos2 = w.z * w.z;
        if cos2 <= 0.0 {
            return f32::INFINITY;
        }
        let tan2 = (1.0 - cos2).max(0.0) / cos2;
        ((1.0 + alpha * alpha * tan2).sqrt() - 1.0) / 2.0
    }

    #[inline]
    pub fn g1(w: Vec3, alpha: f32) -> f32 {
        1.0 / (1.0 + lambda(w, alpha))
    }

    #[inline]
    pub fn g(wo: Vec3, wi: Vec3, alpha: f32) -> f32 {
        1.0 / (1.0 + lambda(wo, alpha) + lambda(wi, alpha))
    }

    /// Density of visible normals seen from `wo` (z > 0).
    #[inline]
    pub fn pdf_visible(wo: Vec3, wm: Vec3, alpha: f32) -> f32 {
        g1(wo, alpha) / wo.z * d(wm, alpha) * wo.dot(wm).abs()
    }

    /// Sample a visible normal (Heitz 2018), `wo.z > 0`.
    #[inline]
    pub fn sample_visible(wo: Vec3, u: Vec2, alpha: f32) -> Vec3 {
        let wh = Vec3::new(alpha * wo.x, alpha * wo.y, wo.z).normalize();
        let t1 = if wh.z < 0.99999 {
            Vec3::Z.cross(wh).normalize()
        } else {
            Vec3::X
        };
        let t2 = wh.cross(t1);
        let mut p = sample_disk_concentric(u);
        let h = (1.0 - p.x * p.x).max(0.0).sqrt();
        let s = (1.0 + wh.z) / 2.0;
        p.y = h + s * (p.y - h);
        let pz = (1.0 - p.length_squared()).max(0.0).sqrt();
        let nh = p.x * t1 + p.y * t2 + pz * wh;
        Vec3::new(alpha * nh.x, alpha * nh.y, nh.z.max(1e-6)).normalize()
    }
}

/// Cosine-weighted sampling on the side of `wo`; returns (wi, pdf).
#[inline]
fn sample_cosine_side(wo: Vec3, u: Vec2) -> (Vec3, f32) {
    let mut wi = sample_cosine_hemisphere(u);
    if wo.z < 0.0 {
        wi.z = -wi.z;
    }
    (wi, wi.z.abs() * FRAC_1_PI)
}

/// A BSDF at one shading point together with what it precomputes for that point's `wo`
/// (for cloth, the per-node sampling table, otherwise built by each of `pdf` and
/// `sample`). It returns bit for bit what the [`Bsdf`] methods return for that `wo`.
pub(crate) struct ShadingBsdf<'a, 's> {
    pub(crate) bsdf: Bsdf<'a>,
    cloth: Option<&'s ClothSampler<'a>>,
}

impl<'a, 's> ShadingBsdf<'a, 's> {
    /// The BSDF `bsdf` seen from `wo` (local frame). A cloth's sampling table is built in
    /// `slot` (a few kilobytes, so it is kept from hit to hit and rebuilt in place).
    #[inline]
    pub(crate) fn new(
        bsdf: Bsdf<'a>,
        wo: Vec3,
        slot: &'s mut Option<Box<ClothSampler<'a>>>,
    ) -> ShadingBsdf<'a, 's> {
        let cloth = match bsdf {
            Bsdf::Cloth { cloth, .. } => {
                match slot {
                    Some(sampler) => sampler.reset(cloth, wo),
                    None => *slot = Some(Box::new(cloth.sampler(wo))),
                }
                slot.as_deref()
            }
            _ => None,
        };
        ShadingBsdf { bsdf, cloth }
    }

    /// [`Bsdf::eval`].
    #[inline]
    pub(crate) fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        self.bsdf.eval(wi, wo)
    }

    /// [`Bsdf::pdf`] for this point's `wo`.
    #[inline]
    pub(crate) fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        match self.cloth {
            Some(sampler) => {
                let p = sampler.pdf(wi);
                if p.is_finite() { p } else { 0.0 }
            }
            None => self.bsdf.pdf(wi, wo),
        }
    }

    /// [`Bsdf::sample`] for this point's `wo`.
    #[inline]
    pub(crate) fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        match (self.cloth, self.bsdf) {
            (Some(sampler), Bsdf::Cloth { albedo, .. }) => {
                if wo.z == 0.0 {
                    return None;
                }
                let s = sampler.sample(u_lobe, u)?;
                cloth_sample(&self.bsdf, wo, albedo, s)
            }
            _ => self.bsdf.sample(wo, u_lobe, u),
        }
    }
}

/// The renderer's sample from weft-bsdf's cloth sample `s` for `wo`.
#[inline]
fn cloth_sample(
    bsdf: &Bsdf,
    wo: Vec3,
    albedo: Option<[Rgb; 2]>,
    s: weft_bsdf::BsdfSample,
) -> Option<BsdfSample> {
    if !(s.pdf > 0.0 && s.pdf.is_finite()) {
        return None;
    }
    // Textured albedos change F but not the sampling density.
    let weight = match albedo {
        Some(_) => bsdf.eval(s.wi, wo) / s.pdf,
        None => s.weight,
    };
    if !weight.is_finite() {
        return None;
    }
    Some(BsdfSample {
        wi: s.wi,
        weight,
        pdf: s.pdf,
        specular: false,
    })
}

impl Bsdf<'_> {
    /// The kinds of scattering.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        match self {
            Bsdf::SmoothConductor { .. } => BsdfFlags {
                reflection: true,
                transmission: false,
                specular: true,
            },
            Bsdf::Dielectric { .. } => BsdfFlags {
                reflection: true,
                transmission: true,
                specular: true,
            },
            Bsdf::Black => BsdfFlags {
                reflection: false,
                transmission: false,
                specular: false,
            },
            _ => BsdfFlags {
                reflection: true,
                transmission: false,
                specular: false,
            },
        }
    }

    /// BSDF times |cos theta_i| (for cloth: the projected BSDF F of the spec).
    #[inline]
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        match *self {
            Bsdf::Diffuse { albedo } => {
                if same_side(wi, wo) {
                    albedo * (FRAC_1_PI * wi.z.abs())
                } else {
                    Rgb::ZERO
                }
            }
            Bsdf::RoughConductor { fresnel, alpha } => {
                if !same_side(wi, wo) {
                    return Rgb::ZERO;
                }
                let s = wo.z.signum();
                let (wi, wo) = (wi * Vec3::new(1.0, 1.0, s), wo * Vec3::new(1.0, 1.0, s));
                let wm = wi + wo;
                if wm.length_squared() == 0.0 {
                    return Rgb::ZERO;
                }
                let wm = wm.normalize();
                let f = fresnel.eval(wo.dot(wm).abs());
                f * (ggx::d(wm, alpha) * ggx::g(wo, wi, alpha) / (4.0 * wo.z))
            }
            Bsdf::Cloth { cloth, albedo } => {
                let v = match albedo {
                    Some(a) => cloth.eval_with_albedo(wi, wo, a),
                    None => cloth.eval(wi, wo),
                };
                if v.is_finite() { v } else { Rgb::ZERO }
            }
            Bsdf::Plastic { eta, base, .. } => {
                if !same_side(wi, wo) {
                    return Rgb::ZERO;
                }
                // Through the coat in, scattered by the base, through the coat out; the
                // 1 / eta^2 is the radiance compression of the coat's solid angle.
                let (ci, co) = (wi.z.abs(), wo.z.abs());
                let t = (1.0 - fr_dielectric(eta, ci)) * (1.0 - fr_dielectric(eta, co));
                base * (t * FRAC_1_PI * ci / (eta * eta))
            }
            Bsdf::SmoothConductor { .. } | Bsdf::Dielectric { .. } | Bsdf::Black => Rgb::ZERO,
        }
    }

    /// Solid-angle density with which [`Bsdf::sample`] returns `wi` (0 for delta lobes).
    #[inline]
    pub fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        match *self {
            Bsdf::Diffuse { .. } => {
                if same_side(wi, wo) {
                    wi.z.abs() * FRAC_1_PI
                } else {
                    0.0
                }
            }
            Bsdf::Cloth { cloth, .. } => {
                let p = cloth.pdf(wi, wo);
                if p.is_finite() { p } else { 0.0 }
            }
            Bsdf::RoughConductor { alpha, .. } => {
                if !same_side(wi, wo) {
                    return 0.0;
                }
                let s = wo.z.signum();
                let (wi, wo) = (wi * Vec3::new(1.0, 1.0, s), wo * Vec3::new(1.0, 1.0, s));
                let wm = wi + wo;
                if wm.length_squared() == 0.0 {
                    return 0.0;
                }
                let wm = wm.normalize();
                ggx::pdf_visible(wo, wm, alpha) / (4.0 * wo.dot(wm).abs())
            }
            Bsdf::Plastic { eta, albedo, .. } => {
                if !same_side(wi, wo) {
                    return 0.0;
                }
                let (_, ps) = plastic_specular_probability(wo.z.abs(), eta, albedo);
                (1.0 - ps) * wi.z.abs() * FRAC_1_PI
            }
            Bsdf::SmoothConductor { .. } | Bsdf::Dielectric { .. } | Bsdf::Black => 0.0,
        }
    }

    /// Sample an incident direction for `wo`; `u_lobe` picks a lobe, `u` the direction.
    #[inline]
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if wo.z == 0.0 {
            return None;
        }
        match *self {
            Bsdf::Diffuse { albedo } => {
                let (wi, pdf) = sample_cosine_side(wo, u);
                if pdf == 0.0 {
                    return None;
                }
                Some(BsdfSample {
                    wi,
                    weight: albedo,
                    pdf,
                    specular: false,
                })
            }
            Bsdf::Cloth { cloth, albedo } => {
                // weft-bsdf's importance sampling of F (its exact mixture pdf).
                cloth_sample(self, wo, albedo, cloth.sample(wo, u_lobe, u)?)
            }
            Bsdf::SmoothConductor { fresnel } => Some(BsdfSample {
                wi: Vec3::new(-wo.x, -wo.y, wo.z),
                weight: fresnel.eval(wo.z.abs()),
                pdf: 1.0,
                specular: true,
            }),
            Bsdf::RoughConductor { fresnel, alpha } => {
                let s = wo.z.signum();
                let flip = Vec3::new(1.0, 1.0, s);
                let wo_u = wo * flip;
                let wm = ggx::sample_visible(wo_u, u, alpha);
                let wi_u = crate::math::reflect(wo_u, wm);
                if wi_u.z <= 0.0 {
                    return None;
                }
                let pdf = ggx::pdf_visible(wo_u, wm, alpha) / (4.0 * wo_u.dot(wm).abs());
                if pdf.is_nan() || pdf <= 0.0 {
                    return None;
                }
                let f = fresnel.eval(wo_u.dot(wm).abs())
                    * (ggx::d(wm, alpha) * ggx::g(wo_u, wi_u, alpha) / (4.0 * wo_u.z));
                Some(BsdfSample {
                    wi: wi_u * flip,
                    weight: f / pdf,
                    pdf,
                    specular: false,
                })
            }
            Bsdf::Dielectric { eta } => {
                let r = fr_dielectric(eta, wo.z);
                let t = 1.0 - r;
                if u_lobe < r / (r + t) {
                    Some(BsdfSample {
                        wi: Vec3::new(-wo.x, -wo.y, wo.z),
                        weight: Rgb::ONE,
                        pdf: 1.0,
                        specular: true,
                    })
                } else {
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
                        weight: Rgb::splat(1.0 / (etap * etap)),
                        pdf: 1.0,
                        specular: true,
                    })
                }
            }
            Bsdf::Plastic { eta, albedo, .. } => {
                let (f, ps) = plastic_specular_probability(wo.z.abs(), eta, albedo);
                if u_lobe < ps {
                    return Some(BsdfSample {
                        wi: Vec3::new(-wo.x, -wo.y, wo.z),
                        weight: Rgb::splat(f / ps),
                        pdf: ps,
                        specular: true,
                    });
                }
                let (wi, pdf_cos) = sample_cosine_side(wo, u);
                let pdf = (1.0 - ps) * pdf_cos;
                if pdf.is_nan() || pdf <= 0.0 {
                    return None;
                }
                Some(BsdfSample {
                    wi,
                    weight: self.eval(wi, wo) / pdf,
                    pdf,
                    specular: false,
                })
            }
            Bsdf::Black => None,
        }
    }

    /// A colour for the albedo debug output.
    pub fn albedo(&self) -> Rgb {
        match *self {
            Bsdf::Diffuse { albedo } => albedo,
            Bsdf::SmoothConductor { fresnel } | Bsdf::RoughConductor { fresnel, .. } => {
                fresnel.eval(1.0)
            }
            Bsdf::Dielectric { .. } => Rgb::ONE,
            Bsdf::Plastic { albedo, .. } => albedo,
            Bsdf::Cloth { cloth, albedo } => {
                let p = cloth.front.params();
                let a = albedo.unwrap_or([p.threads[0].albedo, p.threads[1].albedo]);
                a[0] * p.threads[0].coverage + a[1] * p.threads[1].coverage
            }
            Bsdf::Black => Rgb::ZERO,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SampleStream;

    fn white_furnace(bsdf: &Bsdf, wo: Vec3, n: usize) -> (f64, f64) {
        // Mean of the sample weights, and a quadrature estimate of the integral of eval.
        let mut s = SampleStream::new(1, 2, 3, 4);
        let mut sum = 0.0f64;
        let mut sum_eval = 0.0f64;
        for _ in 0..n {
            if let Some(bs) = bsdf.sample(wo, s.next_1d(), s.next_2d()) {
                sum += bs.weight.x as f64;
                if !bs.specular {
                    // Consistency of weight with eval / pdf.
                    let e = bsdf.eval(bs.wi, wo).x / bsdf.pdf(bs.wi, wo);
                    assert!(
                        (e - bs.weight.x).abs() <= 1e-3 * e.max(1.0),
                        "{e} {}",
                        bs.weight.x
                    );
                }
            }
            let wi = weft_core::sample_uniform_sphere(s.next_2d());
            sum_eval += bsdf.eval(wi, wo).x as f64 * 4.0 * std::f64::consts::PI;
        }
        (sum / n as f64, sum_eval / n as f64)
    }

    #[test]
    fn diffuse_integrates_to_albedo_on_both_sides() {
        let b = Bsdf::Diffuse {
            albedo: Rgb::splat(0.5),
        };
        for wo in [
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(0.3, 0.2, -0.9).normalize(),
        ] {
            let (w, e) = white_furnace(&b, wo, 100_000);
            assert!((w - 0.5).abs() < 1e-5);
            assert!((e - 0.5).abs() < 0.01, "{e}");
        }
    }

    #[test]
    fn rough_conductor_sampling_matches_eval() {
        let f = ConductorFresnel::Reflectance(Rgb::ONE);
        for alpha in [0.1, 0.5] {
            let b = Bsdf::RoughConductor { fresnel: &f, alpha };
            let wo = Vec3::new(0.5, 0.1, 0.7).normalize();
            let (w, e) = white_furnace(&b, wo, 200_000);
            // White GGX loses energy to single scattering (more the rougher it is);
            // sampled and quadrature estimates must agree.
            eprintln!("alpha {alpha}: sampled {w} quadrature {e}");
            assert!(w > 0.5 && w <= 1.0 + 1e-3, "{w}");
            assert!((w - e).abs() < 0.03, "alpha {alpha}: {w} vs {e}");
        }
    }

    #[test]
    fn plastic_sampling_matches_eval_and_white_plastic_conserves_energy() {
        // A white base under a lossless coat reflects everything: F at the coat plus
        // (1 - F) through it, since (1 - Fdr_ext) = eta^2 (1 - Fdr_int).
        let m = Material::plastic(Texture::Constant(Rgb::ONE), 1.5, false);
        let b = m.bsdf(Vec2::ZERO);
        for wo in [
            Vec3::new(0.3, 0.2, 0.9).normalize(),
            Vec3::new(0.8, 0.1, 0.2).normalize(),
        ] {
            let (w, _) = white_furnace(&b, wo, 200_000);
            assert!((w - 1.0).abs() < 0.01, "white plastic albedo {w}");
        }
        // A black base leaves only the coat: the mean weight is F(wo).
        let m = Material::plastic(Texture::Constant(Rgb::ZERO), 1.5, true);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let (w, _) = white_furnace(&m.bsdf(Vec2::ZERO), wo, 10_000);
        assert!((w - f64::from(fr_dielectric(1.5, 0.8))).abs() < 1e-4, "{w}");
    }

    #[test]
    fn dielectric_refraction_obeys_snell() {
        let b = Bsdf::Dielectric { eta: 1.5 };
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let s = b.sample(wo, 0.99, Vec2::ZERO).unwrap();
        assert!(s.wi.z < 0.0);
        let sin_t = (1.0 - s.wi.z * s.wi.z).sqrt();
        assert!((0.6 - 1.5 * sin_t).abs() < 1e-4);
    }
}
