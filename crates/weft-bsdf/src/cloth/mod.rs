//! A two-sided cloth material: front and back fabrics and a thread-frame rotation
//! (spec sections 1 and 6), its evaluation and sampling in the shading frame.
//!
//! Everything here maps directions to the local frame of the fabric facing `wo`
//! (`side`) and calls that fabric; [`ClothSampler`] (`sampler`) caches the facing
//! fabric's sampling table for one `wo`.

mod sampler;
mod side;

pub use sampler::ClothSampler;

use crate::{BsdfSample, Fabric, Rgb, Vec2, Vec3};
use side::Side;

/// A cloth material as a renderer uses it.
///
/// Directions are in the shading frame `(u, v, n)` of the surface. When `wo` is below the
/// surface the back fabric is evaluated in the flipped frame `(u, -v, -n)`; a pair on
/// opposite sides gives 0.
#[derive(Debug, Clone)]
pub struct Cloth {
    /// The fabric seen from the side the normal points to.
    pub front: Fabric,
    /// The fabric seen from the other side.
    pub back: Fabric,
    /// Rotation of the thread frame about n, radians: the warp runs along
    /// `cos(rotation) u + sin(rotation) v`.
    pub rotation: f32,
}

impl Cloth {
    /// A cloth with the same fabric on both sides and no rotation.
    pub fn new(fabric: Fabric) -> Cloth {
        Cloth {
            back: fabric.clone(),
            front: fabric,
            rotation: 0.0,
        }
    }

    /// The fabric that faces `wo` and the map from shading-frame directions into its
    /// local frame, or `None` for a pair on opposite sides.
    #[inline]
    pub fn side(&self, wi: Vec3, wo: Vec3) -> Option<(&Fabric, impl Fn(Vec3) -> Vec3 + Copy)> {
        let side = self.facing(wo);
        side.contains(wi)
            .then(|| (self.fabric(side), move |w: Vec3| side.to_local(w)))
    }

    /// The inverse of the map [`Cloth::side`] returns: a direction in the local frame of
    /// the front (`back = false`) or back fabric, in the shading frame.
    pub fn from_local(&self, back: bool, w: Vec3) -> Vec3 {
        Side::new(back, self.rotation).to_shading(w)
    }

    /// The projected BSDF F of the side facing `wo`.
    #[inline]
    pub fn eval(&self, wi: Vec3, wo: Vec3) -> Rgb {
        match self.side(wi, wo) {
            Some((fabric, to_local)) => fabric.eval(to_local(wi), to_local(wo)),
            None => Rgb::ZERO,
        }
    }

    /// [`Cloth::eval`] with the facing fabric's per-set albedos replaced.
    #[inline]
    pub fn eval_with_albedo(&self, wi: Vec3, wo: Vec3, albedo: [Rgb; 2]) -> Rgb {
        match self.side(wi, wo) {
            Some((fabric, to_local)) => fabric.eval_with_albedo(to_local(wi), to_local(wo), albedo),
            None => Rgb::ZERO,
        }
    }

    /// Samples `wi` for `wo` in the shading frame: the side `wo` is on picks the fabric
    /// ([`Cloth::side`]), the sample is drawn in that fabric's local frame and mapped
    /// back, so `wi` is on the same side as `wo`. The density is [`Cloth::pdf`].
    pub fn sample(&self, wo: Vec3, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let side = self.facing(wo);
        let s = self.fabric(side).sample(side.to_local(wo), u_lobe, u_dir)?;
        Some(BsdfSample {
            wi: side.to_shading(s.wi),
            ..s
        })
    }

    /// The density of [`Cloth::sample`] in solid angle; 0 for a pair on opposite sides.
    pub fn pdf(&self, wi: Vec3, wo: Vec3) -> f32 {
        match self.side(wi, wo) {
            Some((fabric, to_local)) => fabric.pdf(to_local(wi), to_local(wo)),
            None => 0.0,
        }
    }

    /// The sampler of this cloth for one fixed `wo` in the shading frame: the facing
    /// fabric's [`Fabric::sampler`], so that the per-node table is built once for any
    /// number of [`ClothSampler::sample`] and [`ClothSampler::pdf`] calls. It returns bit
    /// for bit what [`Cloth::sample`] and [`Cloth::pdf`] return for that `wo`.
    pub fn sampler(&self, wo: Vec3) -> ClothSampler<'_> {
        ClothSampler::new(self, wo)
    }

    /// The side `wo` is on.
    #[inline]
    fn facing(&self, wo: Vec3) -> Side {
        Side::of(wo, self.rotation)
    }

    /// The fabric on `side`.
    #[inline]
    fn fabric(&self, side: Side) -> &Fabric {
        if side.back { &self.back } else { &self.front }
    }
}
