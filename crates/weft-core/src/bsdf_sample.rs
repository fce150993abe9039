//! The result of sampling a BSDF: one type for the cloth model and the renderer's materials.

use crate::{Rgb, Vec3};

/// A sampled incident direction (pbrt-v4's `BSDFSample`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// The incident direction (towards the light), a unit vector in the frame the BSDF
    /// was called in: the local shading frame for a model, world space for the renderer's
    /// shading wrapper.
    pub wi: Vec3,
    /// `F(wi, wo) / pdf`: the projected BSDF (cosine included) over the density, or a
    /// delta lobe's weight; finite, >= 0, zero where F is zero.
    pub weight: Rgb,
    /// The density of `wi` in solid angle (1/sr), the value the BSDF's `pdf` returns; for
    /// a delta lobe, the probability of having chosen it. > 0.
    pub pdf: f32,
    /// Whether `wi` came from a delta lobe (no density: light sampling cannot find it).
    pub specular: bool,
}
