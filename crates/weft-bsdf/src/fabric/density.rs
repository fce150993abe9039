//! The mixture's node densities on lanes: [`NodeLobes::density`] of a vector of nodes at
//! once, at the width the fabric's level dispatches to, with the bits of the one-node
//! function in every lane (a test checks it), summed in node order as the one-node loop
//! sums them.

use super::lobes::{COS_THETA_ACCEPT, MIN_AZIMUTH_SHARE, MIN_COS_THETA_I};
use super::table::{
    COS_A, ENERGY, EXP2_SCALE, LobeBlock, MAX_LANES, MEAN, NORM, NORMAL, SET, SIN_A, TOTAL,
};
use crate::fastmath::atan2_estrin;
use crate::frame::SetDir;
use crate::lanes::Lane;
use crate::simd::{Dispatch, LaneOp};
use crate::warp::normal_density;
use std::f32::consts::FRAC_1_PI;

/// `sum_k lobes[k].density(wi[lobes[k].set])` over the lobes of `blocks`, summed from 0
/// in node order.
#[inline]
pub(super) fn density_sum(dispatch: Dispatch, blocks: &[LobeBlock], wi: [SetDir; 2]) -> f32 {
    dispatch.run(DensitySum { blocks, wi })
}

struct DensitySum<'a> {
    blocks: &'a [LobeBlock],
    wi: [SetDir; 2],
}

impl LaneOp for DensitySum<'_> {
    type Output = f32;

    #[inline(always)]
    fn run<L: Lane, H: Lane>(self) -> f32 {
        let mut sum = 0.0f32;
        let mut values = [0.0f32; MAX_LANES];
        for block in self.blocks {
            let mut first = 0;
            while first < block.len() {
                densities::<L>(block, first, self.wi).store(&mut values);
                for &v in &values[..(block.len() - first).min(L::WIDTH)] {
                    sum += v;
                }
                first += L::WIDTH;
            }
        }
        sum
    }
}

/// [`NodeLobes::density`](super::lobes::NodeLobes::density) of the `L::WIDTH` lobes of
/// `block` from lobe `first` on (a multiple of `L::WIDTH`; lanes past the block's
/// length compute from whatever the columns hold there), one per lane, at `wi` in each
/// set's frame.
#[inline(always)]
fn densities<L: Lane>(block: &LobeBlock, first: usize, wi: [SetDir; 2]) -> L {
    let field = |c: usize| L::load(&block.column(c)[first..]);
    let s = L::splat;
    let zero = s(0.0);
    let weft = field(SET).gt(s(0.5));
    let pick = |a: f32, b: f32| L::select(weft, s(b), s(a));
    let (d, e, z) = (pick(wi[0].d, wi[1].d), pick(wi[0].e, wi[1].e), s(wi[0].z));
    let (cos_a, sin_a) = (field(COS_A), field(SIN_A));
    let energy = ENERGY.map(field);
    let total = field(TOTAL);

    // NodeFrame::to_node.
    let t = cos_a * d + sin_a * z;
    let n = sin_a.negate() * d + cos_a * z;
    let b = e;
    let cos_theta_i = (n * n + b * b).sqrt().max(s(MIN_COS_THETA_I));
    let mut p = energy[2] * n * s(FRAC_1_PI);
    // The Gaussian lobes, kept where their energy is positive.
    let theta_i = atan2_estrin(t, cos_theta_i);
    let sin_theta_i = t / (t * t + cos_theta_i * cos_theta_i).sqrt();
    let share = horizon_share(cos_a, sin_a, sin_theta_i, cos_theta_i).max(s(MIN_AZIMUTH_SHARE));
    let shared = s(0.5) * n / (cos_theta_i * cos_theta_i.max(s(COS_THETA_ACCEPT)) * share);
    for (k, &e_k) in energy[..2].iter().enumerate() {
        let mean = field(MEAN[k]);
        let norm = field(NORMAL[k] + NORM);
        let exp2_scale = field(NORMAL[k] + EXP2_SCALE);
        let x = theta_i - mean;
        let with = p + e_k * normal_density(norm, exp2_scale, x) * shared;
        p = L::select(e_k.gt(zero), with, p);
    }
    // Every lobe lives where wi.n_t > 0 (false for NaN); none where the total energy is
    // 0 (neither below nor above 0, but not NaN).
    let p = L::select(n.gt(zero), p, zero);
    let nonzero = |p: L| L::select(total.ge(zero), zero, p);
    L::select(total.lt(zero), p, L::select(total.gt(zero), p, nonzero(p)))
}

/// `lobes::horizon_share` on lanes.
#[inline(always)]
pub(super) fn horizon_share<L: Lane>(cos_a: L, sin_a: L, sin_theta: L, cos_theta: L) -> L {
    let above = sin_a * sin_theta;
    let across = cos_a * cos_theta;
    let c = above.negate() / across;
    let r = (L::splat(1.0) - c * c).max(L::splat(0.0)).sqrt();
    let r = L::select(across.le(above.negate()), L::splat(0.0), r);
    L::select(above.ge(L::splat(0.0)), L::splat(1.0), r)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fabric::Fabric;
    use crate::fabric::lobes::NodeLobes;
    use crate::fabric::mixture::Outgoing;
    use crate::fabric::table::INLINE_NODES;
    use crate::simd::SimdLevel;
    use crate::{PRESET_KEYS, Vec3};

    /// Pseudo-random unit vectors on the sphere (the densities are asked below the
    /// surface too, where they must be 0), and some on the axes.
    fn directions(count: usize) -> Vec<Vec3> {
        crate::test_directions::unit_vectors(
            0x2545_f491_4f6c_dd1d,
            count,
            true,
            &[
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                -Vec3::X,
                Vec3::new(0.6, 0.0, 0.8),
            ],
        )
    }

    /// Each node's density at one `wi`, as bits, on the lanes of the level it runs on.
    struct Each<'a> {
        blocks: &'a [LobeBlock],
        wi: [SetDir; 2],
    }

    impl LaneOp for Each<'_> {
        type Output = Vec<u32>;
        fn run<L: Lane, H: Lane>(self) -> Vec<u32> {
            let mut out = Vec::new();
            for block in self.blocks {
                for first in (0..block.len()).step_by(L::WIDTH) {
                    let mut values = [0.0f32; MAX_LANES];
                    densities::<L>(block, first, self.wi).store(&mut values);
                    let len = (block.len() - first).min(L::WIDTH);
                    out.extend(values[..len].iter().map(|v| v.to_bits()));
                }
            }
            out
        }
    }

    /// `lobes` in blocks, as a table keeps them.
    fn blocks(lobes: &[NodeLobes]) -> Vec<LobeBlock> {
        lobes
            .chunks(INLINE_NODES)
            .map(|part| {
                let mut block = LobeBlock::new();
                for l in part {
                    block.push(l);
                }
                block
            })
            .collect()
    }

    #[test]
    fn every_level_gives_each_node_the_bits_of_the_one_node_density() {
        let levels: Vec<Dispatch> = SimdLevel::ALL
            .into_iter()
            .filter_map(Dispatch::at)
            .collect();
        let dirs = directions(40);
        for key in PRESET_KEYS {
            let fabric = Fabric::preset(key).unwrap();
            for &wo in dirs.iter().filter(|w| w.z >= 0.0) {
                let out = Outgoing::new(&fabric, wo).unwrap();
                // Every node, those without energy too.
                let lobes: Vec<NodeLobes> = out.node_lobes(&fabric).collect();
                let table = blocks(&lobes);
                for &wi in &dirs {
                    let wi_sets = [SetDir::new(0, wi), SetDir::new(1, wi)];
                    let want: Vec<u32> = lobes
                        .iter()
                        .map(|l| l.density(wi_sets[l.set]).to_bits())
                        .collect();
                    let mut sum = 0.0f32;
                    for l in &lobes {
                        sum += l.density(wi_sets[l.set]);
                    }
                    for &d in &levels {
                        let each = d.run(Each {
                            blocks: &table,
                            wi: wi_sets,
                        });
                        assert_eq!(each, want, "{key} {:?}: {wi} {wo}", d.level());
                        let got = density_sum(d, &table, wi_sets);
                        assert_eq!(got.to_bits(), sum.to_bits(), "{key} {:?}", d.level());
                    }
                }
            }
        }
    }
}
