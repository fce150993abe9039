//! The sampler of a fabric for one fixed `wo`: the node lobes' table built once, for any
//! number of draws and densities.

use super::Fabric;
use super::mixture::{Lobes, Mixture, Outgoing, Totals};
use super::table::{LobeBlock, Table};
use crate::{BsdfSample, Vec2, Vec3};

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
            table: Table::Inline(LobeBlock::new()),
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
                Totals::of_blocks(self.table.blocks(), out.gap)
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
    fn mixture(&self) -> Option<Mixture<'_>> {
        let out = self.out.as_ref()?;
        let lobes = Lobes::Table(self.table.blocks());
        Some(Mixture::with_totals(self.fabric, out, lobes, self.totals))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::FresnelMode;
    use crate::{PRESET_KEYS, presets};

    /// The fabrics the table is built for: every preset in both Fresnel modes, one with a
    /// set of coverage 0, and one of more nodes than fit inline (a table in heap blocks,
    /// against `Fabric::sample`'s lobes computed afresh at every pass).
    fn fabrics() -> Vec<Fabric> {
        let mut params = Vec::new();
        for key in PRESET_KEYS {
            let p = presets::preset(key).unwrap();
            let mut schlick = p.clone();
            schlick.fresnel = FresnelMode::Schlick;
            params.extend([p, schlick]);
        }
        let mut bare = presets::preset("silk-shot").unwrap();
        bare.threads[0].coverage = 0.0;
        params.push(bare);
        let mut big = presets::preset("polyester-satin-charmeuse").unwrap();
        big.tangent_samples = Some(40);
        params.push(big);
        params
            .into_iter()
            .map(|p| Fabric::new(p).unwrap())
            .collect()
    }

    #[test]
    fn the_sampler_gives_the_bits_of_fabric_sample_and_pdf() {
        let fabrics = fabrics();
        assert!(
            fabrics
                .iter()
                .any(|f| f.node_count() > super::super::table::INLINE_NODES)
        );
        let dirs = crate::test_directions::unit_vectors(0x9e37_79b9_7f4a_7c15, 24, false, &[]);
        let us: Vec<(f32, Vec2)> = (0..64)
            .map(|k| {
                let x = (k as f32 + 0.5) / 64.0;
                (x, Vec2::new((x * 7.3).fract(), (x * 3.1 + 0.2).fract()))
            })
            .collect();
        // One sampler moved from fabric to fabric (inline and heap tables in turn).
        let mut sampler = fabrics[0].sampler(dirs[0]);
        let mut drawn = 0;
        for &wo in &dirs {
            for fabric in &fabrics {
                sampler.reset(fabric, wo);
                for &(u, v) in &us {
                    let want = fabric.sample(wo, u, v);
                    let got = sampler.sample(u, v);
                    assert_eq!(format!("{got:?}"), format!("{want:?}"), "{wo} {u} {v}");
                    assert_eq!(sampler.sample_wi(u, v), want.map(|s| s.wi));
                    if let Some(s) = want {
                        drawn += 1;
                        let pdf = sampler.pdf(s.wi);
                        assert_eq!(pdf.to_bits(), fabric.pdf(s.wi, wo).to_bits());
                        assert_eq!(pdf.to_bits(), s.pdf.to_bits());
                    }
                    // And at a direction drawn for another wo.
                    let wi = Vec3::new(v.x - 0.5, v.y - 0.5, u).normalize();
                    assert_eq!(sampler.pdf(wi).to_bits(), fabric.pdf(wi, wo).to_bits());
                }
            }
        }
        assert!(drawn > 10_000, "{drawn}");
    }
}
