//! The sampler of a fabric for one fixed `wo`: the node lobes' table built once, for any
//! number of draws and densities.

use super::Fabric;
use super::lobes::NodeLobes;
use super::mixture::{Mixture, Outgoing, Totals};
use super::table::{InlineLobes, Table};
use crate::{BsdfSample, Vec2, Vec3};
use std::iter::Copied;
use std::slice::Iter;

/// The sampler of one fabric for one fixed `wo` ([`Fabric::sampler`]).
#[derive(Debug, Clone)]
pub struct FabricSampler<'a> {
    fabric: &'a Fabric,
    out: Option<Outgoing>,
    /// The nodes with a non-zero energy, in node order.
    table: Table,
    /// [`Totals::sum`] of `table`.
    totals: Totals,
}

impl<'a> FabricSampler<'a> {
    /// [`Fabric::sampler`].
    pub(super) fn new(fabric: &'a Fabric, wo: Vec3) -> FabricSampler<'a> {
        let mut sampler = FabricSampler {
            fabric,
            out: None,
            table: Table::Inline(InlineLobes::new()),
            totals: Totals::ZERO,
        };
        sampler.reset(fabric, wo);
        sampler
    }

    /// Makes this the sampler of `fabric` for `wo` in place: the same as
    /// `*self = fabric.sampler(wo)`, without building (and copying) a new inline table,
    /// for a renderer that keeps one sampler and moves it from hit to hit.
    pub fn reset(&mut self, fabric: &'a Fabric, wo: Vec3) {
        self.fabric = fabric;
        self.out = Outgoing::new(fabric, wo);
        self.table.clear(fabric.node_count());
        self.totals = match &self.out {
            Some(out) => {
                out.fill(fabric, &mut self.table);
                Totals::sum(self.table.as_slice().iter().copied(), out.gap)
            }
            None => Totals::ZERO,
        };
    }
}

impl FabricSampler<'_> {
    /// [`Fabric::sample`] for this sampler's `wo`.
    pub fn sample(&self, u_lobe: f32, u_dir: Vec2) -> Option<BsdfSample> {
        self.mixture()?.sample(u_lobe, u_dir)
    }

    /// The direction [`FabricSampler::sample`] returns, without its pdf and weight.
    pub fn sample_wi(&self, u_lobe: f32, u_dir: Vec2) -> Option<Vec3> {
        self.mixture()?.sample_wi(u_lobe, u_dir)
    }

    /// [`Fabric::pdf`] for this sampler's `wo`.
    pub fn pdf(&self, wi: Vec3) -> f32 {
        self.mixture().map_or(0.0, |m| m.pdf(wi))
    }

    /// The mixture over the table; `None` when `wo` is below the surface or not finite.
    #[inline]
    fn mixture<'s>(&'s self) -> Option<Mixture<'s, impl Fn() -> Copied<Iter<'s, NodeLobes>>>> {
        let out = self.out.as_ref()?;
        let lobes = self.table.as_slice();
        Some(
            Mixture::with_totals(self.fabric, out, move || lobes.iter().copied(), self.totals)
                .on_table(lobes),
        )
    }
}
