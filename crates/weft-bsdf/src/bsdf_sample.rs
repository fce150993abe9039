//! The result of sampling a BSDF, for a fabric and a cloth alike.

use crate::{Rgb, Vec3};

/// A sampled incident direction (pbrt-v4's `BSDFSample`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BsdfSample {
    /// The incident direction, a unit vector in the frame the BSDF was called in.
    pub wi: Vec3,
    /// `F(wi, wo) / pdf`: the projected BSDF (cosine included) over the density; finite,
    /// >= 0, zero where F is zero.
    pub weight: Rgb,
    /// The density of `wi` in solid angle (1/sr), the value the BSDF's `pdf` returns
    /// ([`Fabric::pdf`](crate::Fabric::pdf), [`Cloth::pdf`](crate::Cloth::pdf)); > 0.
    pub pdf: f32,
}
