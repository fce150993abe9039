//! The node lobes of one `wo` computed on lanes: [`NodeLobes::new`](super::lobes::NodeLobes::new) for a vector of nodes
//! at once, at the width the fabric's level dispatches to, with the bits of the one-node
//! function in every lane that keeps energy (a test checks it), appended in node order
//! as `Outgoing::lobes_with_energy` appends them. The nodes are read from the fabric's
//! [`PackedNodes`](crate::thread::PackedNodes), whose rows the evaluation loads too, and
//! each set's constants are blended from two splats by the weft mask. The sine and cosine of the lobes'
//! mean angles (in [-pi/2, pi/2]) are `fastmath::sin_cos_half_pi`, polynomials without a
//! reduction, and what is the same at every node of a set (the length of `wo`'s
//! projection for `P_o`, the truncated normals' constants) is computed once per set.

use super::Fabric;
use super::density::horizon_share;
use super::lobes::{
    DIFFUSE_SCALE, MIN_COS_THETA_O, MIN_HORIZON_SHARE, SURFACE_SCALE, SetConsts, VOLUME_SCALE,
    fr_lanes, ft_exit, inv_visible_length,
};
use super::table::LobeSink;
use crate::fastmath::{atan2_estrin, sin_cos_half_pi};
use crate::frame::SetDir;
use crate::lanes::Lane;
use crate::params::FresnelMode;
use crate::simd::LaneOp;
use crate::thread::PackedNodes;
use crate::warp::TruncatedNormal;
use std::f32::consts::FRAC_PI_2;

/// Appends the lobes with energy of every node of `fabric` seen from `wo` (in each set's
/// frame) to `table`, in node order, warp first.
#[inline]
pub(super) fn fill_table<T: LobeSink>(
    fabric: &Fabric,
    consts: &[SetConsts; 2],
    wo: [SetDir; 2],
    table: &mut T,
) {
    fabric.dispatch.run(Fill {
        fabric,
        consts,
        wo,
        table,
    });
}

struct Fill<'a, T> {
    fabric: &'a Fabric,
    consts: &'a [SetConsts; 2],
    wo: [SetDir; 2],
    table: &'a mut T,
}

impl<T: LobeSink> LaneOp for Fill<'_, T> {
    type Output = ();

    #[inline(always)]
    fn run<L: Lane, H: Lane>(self) {
        let schlick = self.fabric.params().fresnel == FresnelMode::Schlick;
        let packed = &self.fabric.packed;
        let mut first = 0;
        while first < packed.count() {
            let nodes = Nodes {
                packed,
                first,
                len: (packed.count() - first).min(L::WIDTH),
            };
            flush::<L, T>(schlick, nodes, self.consts, self.wo, self.table);
            first += L::WIDTH;
        }
    }
}

/// A vector of packed nodes: the fabric's [`PackedNodes`], the index of the first, and how
/// many of the lanes are nodes (each lane's set is the packed weft row). (The
/// lanes themselves are loaded where they are used: passed along, their 320 bytes were
/// copied with `memcpy` at every vector.)
#[derive(Clone, Copy)]
struct Nodes<'a> {
    packed: &'a PackedNodes,
    first: usize,
    len: usize,
}

/// The lobes with energy of `nodes`, appended to `table`.
#[inline(always)]
fn flush<L: Lane, T: LobeSink>(
    schlick: bool,
    nodes: Nodes<'_>,
    consts: &[SetConsts; 2],
    wo: [SetDir; 2],
    table: &mut T,
) {
    if schlick {
        node_lobes::<L, T, true>(nodes, consts, wo, table)
    } else {
        node_lobes::<L, T, false>(nodes, consts, wo, table)
    }
}

/// [`NodeLobes::new`](super::lobes::NodeLobes::new) of the packed nodes `nodes`, one per lane, appended to `table` where their energy is positive (a lane whose node `wo`
/// does not see gets energies 0, and the rest of its lobes would be of no use).
#[inline(always)]
fn node_lobes<L: Lane, T: LobeSink, const SCHLICK: bool>(
    nodes: Nodes<'_>,
    consts: &[SetConsts; 2],
    wo: [SetDir; 2],
    table: &mut T,
) {
    let s = L::splat;
    let (zero, one) = (s(0.0), s(1.0));
    let [cos_a, sin_a, warp_weight, weft_weight, weft] = nodes.packed.frames::<L>(nodes.first);
    // Per set: the warp's value in the warp's lanes (and the padding's), the weft's in
    // the weft's; two splats and a blend instead of a lane-by-lane gather.
    let weft_lanes = weft;
    let weft = weft.gt(s(0.5));
    let pick = |f: &dyn Fn(&SetConsts) -> f32| L::select(weft, s(f(&consts[1])), s(f(&consts[0])));
    let (d, e, z) = (
        L::select(weft, s(wo[1].d), s(wo[0].d)),
        L::select(weft, s(wo[1].e), s(wo[0].e)),
        L::select(weft, s(wo[1].z), s(wo[0].z)),
    );
    // NodeFrame::to_node.
    let (t, n, b) = (cos_a * d + sin_a * z, sin_a.negate() * d + cos_a * z, e);
    // P_o: the (t, n_t)-plane length of wo is the same at every node of a set.
    let inv_len = L::select(
        weft,
        s(inv_visible_length(wo[1])),
        s(inv_visible_length(wo[0])),
    );
    let p_o = (n * inv_len).max(zero);
    let cos_theta_o = (n * n + b * b).sqrt();
    // F vanishes unless P_o > 0, cos(theta_o) > 0 and n > 0: one mask for the three
    // energies.
    let visible = L::select(
        p_o.gt(zero),
        L::select(cos_theta_o.gt(zero), L::select(n.gt(zero), one, zero), zero),
        zero,
    )
    .gt(zero);
    let seen = |x: L| L::select(visible, x, zero);
    let m_o = n / cos_theta_o;
    let theta_o = atan2_estrin(t, cos_theta_o);
    let mut means = [zero; 2];
    let mut normals = [[zero; 5]; 2];
    for k in 0..2 {
        let mean = theta_o.negate() * pick(&|c| c.shrink[k]);
        means[k] = mean;
        // (Written out: `[0, 1, 2].map` was compiled as a call per element.)
        let normal = [
            pick(&|c| c.normal[k][0]),
            pick(&|c| c.normal[k][1]),
            pick(&|c| c.normal[k][2]),
        ];
        normals[k] = TruncatedNormal::new_lanes(normal, s(-FRAC_PI_2) - mean, s(FRAC_PI_2) - mean);
    }
    let cos_half_phi_o = (s(0.5) * (one + m_o)).sqrt();
    let eta = pick(&|c| c.eta);
    let fr_in = fr_lanes::<L, SCHLICK>(eta, cos_theta_o);
    let ft_out = ft_exit::<L, SCHLICK>(eta, [t, n, b], cos_theta_o, m_o);
    let common = pick(&|c| c.coverage) * L::select(weft, weft_weight, warp_weight) * p_o * m_o;
    let transmitted =
        common * (one - fr_in) * ft_out * pick(&|c| c.albedo) / cos_theta_o.max(s(MIN_COS_THETA_O));
    // The share of a Gaussian lobe above the surface: 1 where sin(a) * mean >= 0, else
    // the horizon share at the mean. (A function, not a closure: as a closure it was
    // compiled out of line, one call per vector and lobe, 17 M more instructions in
    // `FabricSampler::reset` on the default scene.)
    #[inline(always)]
    fn above<L: Lane>(cos_a: L, sin_a: L, mean: L) -> L {
        let up = (sin_a * mean).ge(L::splat(0.0));
        let (sines, cosines) = sin_cos_half_pi(mean);
        let share = horizon_share(cos_a, sin_a, sines, cosines);
        L::select(up, L::splat(1.0), share.max(L::splat(MIN_HORIZON_SHARE)))
    }
    let kd = pick(&|c| c.kd);
    let energy = [
        seen(common * fr_in * s(SURFACE_SCALE) * cos_half_phi_o * above(cos_a, sin_a, means[0])),
        seen(transmitted * (one - kd) * s(VOLUME_SCALE) * above(cos_a, sin_a, means[1])),
        seen(transmitted * kd * s(DIFFUSE_SCALE) * s(0.5) * (one + cos_a)),
    ];
    let broad =
        pick(&|c| c.breadth[0]) * energy[0] + pick(&|c| c.breadth[1]) * energy[1] + energy[2];

    // Stored as the table's columns where the nodes go, those without energy with
    // energies and broad part +0 (see `table`).
    let total = energy[0] + energy[1] + energy[2];
    let kept = total.gt(zero);
    let kept = |x: L| L::select(kept, x, zero);
    let [n0, n1] = normals;
    table.store(
        nodes.first,
        nodes.len,
        &[
            weft_lanes,
            cos_a,
            sin_a,
            theta_o,
            means[0],
            means[1],
            n0[0],
            n0[1],
            n0[2],
            n0[3],
            n0[4],
            n1[0],
            n1[1],
            n1[2],
            n1[3],
            n1[4],
            kept(broad),
            kept(energy[0]),
            kept(energy[1]),
            kept(energy[2]),
            kept(total),
        ],
    );
}

#[cfg(test)]
mod tests {
    use super::super::mixture::Outgoing;
    use super::super::table::{INLINE_NODES, LobeBlock, TOTAL, Table};
    use super::*;
    use crate::simd::SimdLevel;
    use crate::{PRESET_KEYS, Vec3};

    /// Unit vectors on the upper hemisphere, pseudo-random and on its boundary.
    fn directions(count: usize) -> Vec<Vec3> {
        crate::test_directions::unit_vectors(
            0x853c_49e6_748f_ea9b,
            count,
            false,
            &[
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                -Vec3::X,
                Vec3::new(0.0, -0.6, 0.8),
            ],
        )
    }

    #[test]
    fn every_level_fills_the_table_with_the_bits_of_the_one_node_lobes() {
        let mut cases = Vec::new();
        for key in PRESET_KEYS {
            let p = crate::presets::preset(key).unwrap();
            let mut schlick = p.clone();
            schlick.fresnel = FresnelMode::Schlick;
            cases.extend([p, schlick]);
        }
        let mut bare = crate::presets::preset("linen-plain").unwrap();
        bare.threads[1].coverage = 0.0;
        cases.push(bare);
        // More nodes than one block holds: a table of several blocks.
        let mut big = crate::presets::preset("velvet").unwrap();
        big.tangent_samples = Some(80);
        cases.push(big);
        let (mut kept, mut most) = (0, 0);
        for p in cases {
            let fabric = Fabric::new(p).unwrap();
            for wo in directions(60) {
                let out = Outgoing::new(&fabric, wo).unwrap();
                // Debug prints each float so that it reads back to the same bits.
                let want: Vec<String> = out
                    .lobes_with_energy(&fabric)
                    .map(|l| format!("{l:?}"))
                    .collect();
                kept += want.len();
                most = most.max(want.len());
                for level in SimdLevel::ALL.into_iter().filter(|l| l.is_available()) {
                    let at = fabric.clone().with_simd_level(level).unwrap();
                    let mut table = Table::Heap(Vec::new());
                    out.fill(&at, &mut table);
                    let mut tables = vec![table];
                    if fabric.node_count() <= INLINE_NODES {
                        let mut inline = Table::Inline(LobeBlock::new());
                        out.fill(&at, &mut inline);
                        tables.push(inline);
                    }
                    for table in &tables {
                        // The nodes with energy, as the reference keeps them; the others
                        // with energies, their sum and broad part +0.
                        let mut got = Vec::new();
                        let mut nodes = 0;
                        for b in table.blocks() {
                            for k in 0..b.len() {
                                let l = b.get(k);
                                // The sum column holds the sum of the energy columns.
                                assert_eq!(b.column(TOTAL)[k].to_bits(), l.total().to_bits());
                                if b.has_energy(k) {
                                    got.push(format!("{l:?}"));
                                } else {
                                    let zeros = l.energy.iter().chain([&l.broad]);
                                    assert!(zeros.into_iter().all(|x| x.to_bits() == 0), "{l:?}");
                                }
                                nodes += 1;
                            }
                        }
                        assert_eq!(nodes, fabric.packed.count());
                        assert_eq!(got, want, "{level:?}: {wo}");
                        // Every block but the last is full.
                        let blocks = table.blocks();
                        let full = &blocks[..blocks.len().saturating_sub(1)];
                        assert!(full.iter().all(|b| b.len() == INLINE_NODES));
                    }
                }
            }
        }
        assert!(kept > 1000, "{kept}");
        assert!(most > 2 * INLINE_NODES, "{most}");
    }
}
