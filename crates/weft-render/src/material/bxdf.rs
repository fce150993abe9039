//! The interface every material implements, shaped like pbrt-v4's BxDF: in the local
//! shading frame (x, y, z) = (u, v, n), `eval` (value times |cos theta_i|, see
//! docs/conventions.md), `pdf`, `sample`, `flags`, and an albedo for the debug output.
//!
//! A model may build a table for one outgoing direction (cloth builds its per-node
//! sampling table): `prepare` fills its `Scratch`, which the caller keeps from hit to hit,
//! and `pdf` and `sample` then read it. The degenerate cases every model shares (a
//! grazing `wo`, a sample of zero density) are [`Bsdf`](super::Bsdf)'s, not the models'.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};
use weft_core::sample_cosine_hemisphere;

use crate::Rgb;
use crate::texture::TextureContext;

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

impl BsdfFlags {
    /// Scatters nothing.
    pub const NONE: BsdfFlags = BsdfFlags {
        reflection: false,
        transmission: false,
        specular: false,
    };
    /// Reflects with a density (light sampling helps).
    pub const REFLECTION: BsdfFlags = BsdfFlags {
        reflection: true,
        transmission: false,
        specular: false,
    };
    /// Reflects in delta lobes only.
    pub const SPECULAR_REFLECTION: BsdfFlags = BsdfFlags {
        reflection: true,
        transmission: false,
        specular: true,
    };
    /// Reflects and transmits, in delta lobes only.
    pub const SPECULAR_TRANSMISSION: BsdfFlags = BsdfFlags {
        reflection: true,
        transmission: true,
        specular: true,
    };

    /// Whether it scatters with a density, so that sampling lights can find its light.
    #[inline]
    pub fn has_density(&self) -> bool {
        !self.specular && (self.reflection || self.transmission)
    }
}

/// A sampled incident direction: weft-core's, the type the cloth model returns too. `wi`
/// is in the local frame from a model and in world space from
/// [`Bsdf::sample`](super::Bsdf::sample).
pub use weft_core::BsdfSample;

/// A scattering model at one hit, in the local shading frame. Every material's model
/// implements it; [`MaterialBxdf`](super::MaterialBxdf) dispatches to them statically.
pub trait Bxdf<'a>: Copy {
    /// What [`Bxdf::prepare`] builds for one `wo` and `pdf` and `sample` read; `()` for a
    /// model that builds nothing. The caller keeps it from hit to hit, so that a table is
    /// allocated once and rebuilt in place.
    type Scratch: Default;

    /// The kinds of scattering.
    fn flags(&self) -> BsdfFlags;

    /// Build what `pdf` and `sample` need for outgoing direction `wo` in `scratch`.
    #[inline]
    fn prepare(&self, wo: Vec3, scratch: &mut Self::Scratch) {
        let _ = (wo, scratch);
    }

    /// BSDF times |cos theta_i| (for cloth: the projected BSDF F of the spec).
    fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb;

    /// Solid-angle density with which [`Bxdf::sample`] returns `wi` (0 for delta lobes);
    /// `scratch` is what [`Bxdf::prepare`] built for this `wo`.
    fn pdf(&self, wi: Vec3, wo: Vec3, scratch: &Self::Scratch) -> f32;

    /// Sample an incident direction for `wo` (`wo.z != 0`); `u_lobe` picks a lobe, `u`
    /// the direction. A sample may have density 0: the caller drops it.
    fn sample(&self, wo: Vec3, u_lobe: f32, u: Vec2, scratch: &Self::Scratch)
    -> Option<BsdfSample>;

    /// A colour for the albedo debug output, seen from `wo`.
    fn albedo(&self, wo: Vec3) -> Rgb;
}

/// A material description that resolves into its [`Bxdf`] at a surface point (textures
/// evaluated there).
pub trait MaterialModel {
    /// The model at one hit, borrowing from the material.
    type Bxdf<'a>: Bxdf<'a>
    where
        Self: 'a;

    /// The model at the surface point `ctx`.
    fn bxdf(&self, ctx: &TextureContext) -> Self::Bxdf<'_>;

    /// The model when it reads nothing of the surface point (every parameter a
    /// constant), which then needs no [`TextureContext`]; `None` when it may read one.
    /// [`MaterialModel::bxdf`] gives the same model for any context.
    #[inline(always)]
    fn bxdf_without_context(&self) -> Option<Self::Bxdf<'_>> {
        None
    }
}

/// Whether two local directions lie on the same side of the surface.
#[inline]
pub fn same_side(a: Vec3, b: Vec3) -> bool {
    a.z * b.z > 0.0
}

/// Cosine-weighted sampling on the side of `wo`; returns (wi, pdf).
#[inline]
pub fn sample_cosine_side(wo: Vec3, u: Vec2) -> (Vec3, f32) {
    let mut wi = sample_cosine_hemisphere(u);
    if wo.z < 0.0 {
        wi.z = -wi.z;
    }
    (wi, wi.z.abs() * FRAC_1_PI)
}

/// The mirror direction of `wo` about the normal.
#[inline]
pub fn mirror(wo: Vec3) -> Vec3 {
    Vec3::new(-wo.x, -wo.y, wo.z)
}
