//! The BSDF at a shading point: a material's model, its shading frame and the outgoing
//! direction it was prepared for (pbrt-v4's `BSDF`). It converts between world and local
//! directions and owns the degenerate cases every model shares, so the models stay clean
//! and the integrator does no frame arithmetic.

use glam::{Vec2, Vec3};
use weft_core::Frame;

use super::{BsdfFlags, BsdfSample, BsdfScratch, MaterialBxdf};
use crate::Rgb;

/// A material's BSDF at one shading point, seen from one outgoing direction; directions in
/// and out are world space.
#[derive(Clone, Copy, Debug)]
pub struct Bsdf<'a, 's> {
    bxdf: MaterialBxdf<'a>,
    frame: Frame,
    /// The outgoing direction, local frame.
    wo: Vec3,
    scratch: &'s BsdfScratch<'a>,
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
        Bsdf {
            bxdf,
            frame,
            wo,
            scratch,
        }
    }

    /// The kinds of scattering.
    #[inline]
    pub fn flags(&self) -> BsdfFlags {
        self.bxdf.flags()
    }

    /// BSDF times |cos theta_i| for world direction `wi`.
    #[inline]
    pub fn eval(&self, wi: Vec3) -> Rgb {
        self.bxdf.eval(self.frame.to_local(wi), self.wo)
    }

    /// Solid-angle density with which [`Bsdf::sample`] returns world direction `wi`.
    #[inline]
    pub fn pdf(&self, wi: Vec3) -> f32 {
        self.bxdf
            .pdf(self.frame.to_local(wi), self.wo, self.scratch)
    }

    /// Sample a world incident direction; `u_lobe` picks a lobe, `u` the direction. None
    /// for a grazing `wo` (on the surface, no side to scatter to) and for a sample of
    /// zero density.
    #[inline]
    pub fn sample(&self, u_lobe: f32, u: Vec2) -> Option<BsdfSample> {
        if self.wo.z == 0.0 {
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
