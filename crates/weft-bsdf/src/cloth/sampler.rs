//! The sampler of a cloth for one fixed `wo`: the facing fabric's sampler, and the side.

use super::Cloth;
use super::side::Side;
use crate::{BsdfSample, FabricSampler, Vec2, Vec3};

/// The sampler of one cloth for one fixed `wo` ([`Cloth::sampler`]): the per-node
/// sampling table of the fabric facing `wo`, and the map into its local frame.
#[derive(Debug, Clone)]
pub struct ClothSampler<'a> {
    /// The side `wo` is on, with the rotation's sine and cosine.
    side: Side,
    sampler: FabricSampler<'a>,
}

impl<'a> ClothSampler<'a> {
    /// [`Cloth::sampler`].
    pub(super) fn new(cloth: &'a Cloth, wo: Vec3) -> ClothSampler<'a> {
        let side = cloth.facing(wo);
        ClothSampler {
            side,
            sampler: cloth.fabric(side).sampler(side.to_local(wo)),
        }
    }

    /// Makes this the sampler of `cloth` for `wo` in place: the same as
    /// `*self = cloth.sampler(wo)` (see [`FabricSampler::reset`]).
    pub fn reset(&mut self, cloth: &'a Cloth, wo: Vec3) {
        self.side = cloth.facing(wo);
        self.sampler
            .reset(cloth.fabric(self.side), self.side.to_local(wo));
    }
}

impl ClothSampler<'_> {
    /// [`Cloth::sample`] for this sampler's `wo`.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        let s = self.sampler.sample(u_lobe, u_dir)?;
        Some(BsdfSample {
            wi: self.side.to_shading(s.wi),
            ..s
        })
    }

    /// [`Cloth::pdf`] for this sampler's `wo`: 0 for a `wi` on the other side.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        if !self.side.contains(wi) {
            return 0.0;
        }
        self.sampler.pdf(self.side.to_local(wi))
    }
}
