//! Materials: what a scene holds ([`Material`]), resolved at each hit into a model in the
//! local shading frame ([`Bxdf`], one type per material) and wrapped with the frame into
//! a [`Bsdf`].
//!
//! Every material is two-sided: it scatters on the side `wo` is on. Each lives in its own
//! file (`diffuse`, `conductor`, `dielectric`, `roughdielectric`, `thindielectric`,
//! `plastic`, `roughplastic`, `cloth`, `woven`, `blend`, `twosided`, `perturbed` (normal and bump
//! maps), `mask`; the Beckmann and GGX
//! distributions in `microfacet`), with its description type, its model and the model's tests. The enums
//! below dispatch to them statically (no `dyn`, no allocation on the hot path).
//!
//! Adding a material: its file here, one line in the `materials!` list below, and its
//! plugin in the scene loader.

mod blend;
mod bsdf;
mod bxdf;
#[cfg(test)]
mod checks;
mod cloth;
mod conductor;
mod dielectric;
mod diffuse;
mod erf;
#[cfg(test)]
mod furnace_tests;
mod mask;
mod microfacet;
mod perturbed;
mod plastic;
mod principled;
mod principled_lobes;
mod principledthin;
mod roughdielectric;
mod roughplastic;
mod thindielectric;
mod twosided;
mod woven;

use glam::{Vec2, Vec3};

pub use blend::BlendMaterial;
pub use bsdf::Bsdf;
pub use bxdf::{BsdfFlags, BsdfSample, Bxdf, MaterialModel};
pub use cloth::ClothMaterial;
pub use conductor::{ConductorFresnel, ConductorMaterial, Roughness};
pub use dielectric::DielectricMaterial;
pub use diffuse::DiffuseMaterial;
pub use mask::MaskMaterial;
pub use microfacet::MicrofacetKind;
pub use perturbed::{Perturbation, PerturbedMaterial};
pub use plastic::PlasticMaterial;
pub use principled::{PrincipledMaterial, PrincipledRates, eta_from_specular, eta_given};
pub use principledthin::{PrincipledThinMaterial, PrincipledThinRates};
pub use roughdielectric::RoughDielectricMaterial;
pub use roughplastic::RoughPlasticMaterial;
pub use thindielectric::ThinDielectricMaterial;
pub use twosided::TwoSidedMaterial;
pub use woven::WovenClothMaterial;

use crate::Rgb;
use crate::texture::TextureContext;

/// Defines [`Material`], [`MaterialBxdf`] and [`BsdfScratch`] and their dispatch from one
/// line per material: the scratch field, the variant and the description type (which
/// implements [`MaterialModel`]). `Black` (no scattering) is added to both enums.
macro_rules! materials {
    ($($(#[$doc:meta])* $field:ident: $variant:ident($model:ty),)*) => {
        /// A material description, as a scene holds it.
        #[derive(Clone, Debug)]
        pub enum Material {
            $($(#[$doc])* $variant($model),)*
            /// Scatters nothing (for pure emitters and absorbers).
            Black,
        }

        $(impl From<$model> for Material {
            fn from(m: $model) -> Material {
                Material::$variant(m)
            }
        })*

        /// A material's model at one hit, local frame: the enum over every [`Bxdf`].
        #[derive(Clone, Copy, Debug)]
        pub enum MaterialBxdf<'a> {
            $($(#[$doc])* $variant(<$model as MaterialModel>::Bxdf<'a>),)*
            /// No scattering.
            Black,
        }

        $(impl<'a> From<<$model as MaterialModel>::Bxdf<'a>> for MaterialBxdf<'a> {
            fn from(b: <$model as MaterialModel>::Bxdf<'a>) -> MaterialBxdf<'a> {
                MaterialBxdf::$variant(b)
            }
        })*

        /// Every model's [`Bxdf::Scratch`], kept by a tracer from hit to hit.
        #[derive(Debug, Default)]
        pub struct BsdfScratch<'a> {
            $($field: <<$model as MaterialModel>::Bxdf<'a> as Bxdf<'a>>::Scratch,)*
        }

        impl Material {
            /// The model at the surface point `ctx` (its textures evaluated there).
            // Always inlined: called out of line, the context is built in memory for it
            // at every hit (0.35% of the Cornell box's instructions).
            #[inline(always)]
            pub(crate) fn bxdf(&self, ctx: &TextureContext) -> MaterialBxdf<'_> {
                match self {
                    $(Material::$variant(m) => MaterialBxdf::$variant(m.bxdf(ctx)),)*
                    Material::Black => MaterialBxdf::Black,
                }
            }

            /// [`Material::bxdf`], prepared for `wo` in `scratch` when `prepare` holds,
            /// handed to `finish` with its flags (none when it is not prepared) and the
            /// scratch: each model built, prepared and asked for its flags as its own
            /// type, then put in the enum and given to `finish` in its own arm, so that
            /// the caller builds its BSDF in place (a model made as the 160-byte enum
            /// first was copied into the BSDF with a `memcpy`, and one returned from the
            /// match was copied from a temporary, 88 bytes per hit). The context is made by `ctx` only
            /// for a model that may read it ([`MaterialModel::bxdf_without_context`]):
            /// building it cost about 35 instructions per hit on the Cornell box, whose
            /// constant diffuse reads none of it.
            #[inline(always)]
            pub(crate) fn prepared_bxdf<'a, 's, R>(
                &'a self,
                ctx: impl FnOnce() -> TextureContext,
                wo: Vec3,
                prepare: bool,
                scratch: &'s mut BsdfScratch<'a>,
                finish: impl FnOnce(MaterialBxdf<'a>, BsdfFlags, &'s mut BsdfScratch<'a>) -> R,
            ) -> R {
                match self {
                    $(Material::$variant(m) => {
                        let b = match m.bxdf_without_context() {
                            Some(b) => b,
                            None => m.bxdf(&ctx()),
                        };
                        let flags = if prepare {
                            b.prepare(wo, &mut scratch.$field);
                            b.flags()
                        } else {
                            BsdfFlags::NONE
                        };
                        finish(MaterialBxdf::$variant(b), flags, scratch)
                    })*
                    Material::Black => finish(MaterialBxdf::Black, BsdfFlags::NONE, scratch),
                }
            }
        }

        impl<'a> MaterialBxdf<'a> {
            /// [`Bxdf::flags`].
            #[inline]
            pub fn flags(&self) -> BsdfFlags {
                match self {
                    $(MaterialBxdf::$variant(b) => b.flags(),)*
                    MaterialBxdf::Black => BsdfFlags::NONE,
                }
            }

            /// [`Bxdf::prepare`], in the model's field of `scratch`.
            // Always inlined: most models build nothing, and the call to this match cost
            // 18 instructions per hit for them (0.5% of the Cornell box's).
            #[inline(always)]
            pub fn prepare(&self, wo: Vec3, scratch: &mut BsdfScratch<'a>) {
                match self {
                    $(MaterialBxdf::$variant(b) => b.prepare(wo, &mut scratch.$field),)*
                    MaterialBxdf::Black => {}
                }
            }

            /// [`Bxdf::eval`].
            #[inline]
            pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
                match self {
                    $(MaterialBxdf::$variant(b) => b.eval(wi, wo),)*
                    MaterialBxdf::Black => Rgb::ZERO,
                }
            }

            /// [`Bxdf::pdf`], with what [`MaterialBxdf::prepare`] built for `wo`.
            #[inline]
            pub fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &BsdfScratch<'a>) -> f32 {
                match self {
                    $(MaterialBxdf::$variant(b) => b.pdf(wi, wo, &scratch.$field),)*
                    MaterialBxdf::Black => 0.0,
                }
            }

            /// [`Bxdf::sample`], with what [`MaterialBxdf::prepare`] built for `wo`.
            #[inline]
            pub fn sample(
                &self,
                wo: Vec3,
                u_lobe: f32,
                u: Vec2,
                scratch: &BsdfScratch<'a>,
            ) -> Option<BsdfSample> {
                match self {
                    $(MaterialBxdf::$variant(b) => b.sample(wo, u_lobe, u, &scratch.$field),)*
                    MaterialBxdf::Black => None,
                }
            }

            /// [`Bxdf::albedo`].
            pub fn albedo(&self, wo: Vec3) -> Rgb {
                match self {
                    $(MaterialBxdf::$variant(b) => b.albedo(wo),)*
                    MaterialBxdf::Black => Rgb::ZERO,
                }
            }
        }
    };
}

impl Material {
    /// eval (value times |cos theta_i|) and pdf of the model at `ctx` for local directions
    /// `wi`, `wo`: for tools comparing weft's materials with other renderers' (the path
    /// tracer goes through [`Bsdf`]).
    pub fn eval_pdf_local(&self, ctx: &TextureContext, wi: Vec3, wo: Vec3) -> (Rgb, f32) {
        let bxdf = self.bxdf(ctx);
        let mut scratch = BsdfScratch::default();
        bxdf.prepare(wo, &mut scratch);
        (bxdf.eval(wi, wo), bxdf.pdf(wi, wo, &scratch))
    }

    /// A sample of the model at `ctx` seen from local direction `wo`, `u_lobe` picking the
    /// lobe and `u` the direction (Mitsuba's `sample1` and `sample2`), with [`Bsdf`]'s
    /// guards: for tools comparing weft's materials with other renderers', delta lobes
    /// included.
    pub fn sample_local(
        &self,
        ctx: &TextureContext,
        wo: Vec3,
        u_lobe: f32,
        u: Vec2,
    ) -> Option<BsdfSample> {
        let bxdf = self.bxdf(ctx);
        let mut scratch = BsdfScratch::default();
        let identity = weft_core::Frame {
            x: Vec3::X,
            y: Vec3::Y,
            z: Vec3::Z,
        };
        Bsdf::new(bxdf, identity, wo, &mut scratch).sample(u_lobe, u)
    }
}

materials! {
    /// Lambertian reflection (`diffuse.rs`).
    diffuse: Diffuse(DiffuseMaterial),
    /// A conductor: a mirror, or Beckmann or GGX microfacets when rough (`conductor.rs`).
    conductor: Conductor(ConductorMaterial),
    /// A smooth dielectric interface, glass (`dielectric.rs`).
    dielectric: Dielectric(DielectricMaterial),
    /// The microcylinder cloth model of weft-bsdf (`cloth.rs`).
    cloth: Cloth(ClothMaterial),
    /// Smooth plastic: a dielectric coat over a diffuse base (`plastic.rs`).
    plastic: Plastic(PlasticMaterial),
    /// A rough dielectric interface, frosted glass (`roughdielectric.rs`).
    rough_dielectric: RoughDielectric(RoughDielectricMaterial),
    /// A thin dielectric sheet, a window pane (`thindielectric.rs`).
    thin_dielectric: ThinDielectric(ThinDielectricMaterial),
    /// Rough plastic: a microfacet coat over a diffuse base (`roughplastic.rs`).
    rough_plastic: RoughPlastic(RoughPlasticMaterial),
    /// A blend of two materials by a textured weight (`blend.rs`).
    blend: Blend(BlendMaterial),
    /// A different material on each face (`twosided.rs`).
    two_sided: TwoSided(TwoSidedMaterial),
    /// Mitsuba's Disney-style BSDF (`principled.rs`).
    principled: Principled(PrincipledMaterial),
    /// Mitsuba's thin Disney-style BSDF (`principledthin.rs`).
    principled_thin: PrincipledThin(PrincipledThinMaterial),
    /// The cloth with a weave and see-through gaps (`woven.rs`).
    woven: WovenCloth(WovenClothMaterial),
    /// A material in a frame tilted by a normal or bump map (`perturbed.rs`).
    perturbed: Perturbed(PerturbedMaterial),
    /// A material cut out by an opacity texture (`mask.rs`).
    mask: Mask(MaskMaterial),
}

impl Material {
    /// The probability that a ray crosses this material's surface at a point without
    /// meeting it (a mask's transparency there; `ctx` gives the point, asked for only by
    /// a mask), and the material that scatters when the ray does meet it. `(0, self)` for
    /// every material but a mask; for a mask, its nested material (masks in a chain
    /// multiply their opacities).
    #[inline]
    pub(crate) fn pass_through(&self, ctx: impl FnOnce() -> TextureContext) -> (f32, &Material) {
        let Material::Mask(m) = self else {
            return (0.0, self);
        };
        let ctx = ctx();
        let mut opacity = m.opacity(&ctx);
        let mut inner = &*m.nested;
        while let Material::Mask(m) = inner {
            opacity *= m.opacity(&ctx);
            inner = &m.nested;
        }
        (1.0 - opacity, inner)
    }

    /// Whether a material can let rays through ([`Material::pass_through`] not always 0).
    pub(crate) fn has_pass_through(&self) -> bool {
        matches!(self, Material::Mask(_))
    }

    /// Whether this material (or one nested in it) reads the surface's dp/du and dp/dv
    /// (a bump map), which hits then compute.
    pub(crate) fn needs_uv_derivatives(&self) -> bool {
        match self {
            Material::Perturbed(m) => m.needs_uv_derivatives() || m.nested.needs_uv_derivatives(),
            Material::Mask(m) => m.nested.needs_uv_derivatives(),
            Material::Blend(m) => m.first.needs_uv_derivatives() || m.second.needs_uv_derivatives(),
            Material::TwoSided(m) => {
                m.front.needs_uv_derivatives() || m.back.needs_uv_derivatives()
            }
            _ => false,
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng::SampleStream;
    use weft_core::Frame;

    /// The local frame as world frame.
    const IDENTITY: Frame = Frame {
        x: Vec3::X,
        y: Vec3::Y,
        z: Vec3::Z,
    };

    /// The mean of the sample weights of `bxdf` seen from `wo` (through [`Bsdf`], with its
    /// guards), and a quadrature estimate of the integral of eval; checks on the way that
    /// each weight is eval / pdf.
    pub(crate) fn white_furnace(bxdf: MaterialBxdf, wo: Vec3, n: usize) -> (f64, f64) {
        let mut scratch = BsdfScratch::default();
        let bsdf = Bsdf::new(bxdf, IDENTITY, wo, &mut scratch);
        let mut s = SampleStream::new(1, 2, 3, 4);
        let mut sum = 0.0f64;
        let mut sum_eval = 0.0f64;
        for _ in 0..n {
            if let Some(bs) = bsdf.sample(s.next_1d(), s.next_2d()) {
                sum += bs.weight.x as f64;
                if !bs.specular {
                    // Consistency of weight with eval / pdf.
                    let e = bsdf.eval(bs.wi).x / bsdf.pdf(bs.wi);
                    assert!(
                        (e - bs.weight.x).abs() <= 1e-3 * e.max(1.0),
                        "{e} {}",
                        bs.weight.x
                    );
                }
            }
            let wi = weft_core::sample_uniform_sphere(s.next_2d());
            sum_eval += bsdf.eval(wi).x as f64 * 4.0 * std::f64::consts::PI;
        }
        (sum / n as f64, sum_eval / n as f64)
    }

    #[test]
    fn black_scatters_nothing() {
        let b = Material::Black.bxdf(&TextureContext::at_uv(Vec2::ZERO));
        assert_eq!(b.flags(), BsdfFlags::NONE);
        let (w, e) = white_furnace(b, Vec3::Z, 100);
        assert_eq!((w, e), (0.0, 0.0));
    }
}
