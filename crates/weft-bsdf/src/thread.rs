//! The thread sets of a fabric compiled for evaluation (spec sections 2-4): each set's
//! constants, both sets' quadrature nodes packed one value per lane ([`PackedNodes`]),
//! and the sums over them at the dispatched vector width; the scattering of the nodes
//! themselves is the kernel of `kernel`.
//!
//! Everything here works on directions already expressed in a thread set's own frame
//! `(d, e, n)`: `d` the set's base direction, `e` its in-plane axis (spec section 2); a
//! chunk's lanes of the weft take the fabric's local directions with `u` and `v` swapped.

use crate::curve::Node;
use crate::frame::{NodeDir, NodeFrame, SetDir};
use crate::kernel::{DirLanes, PairLanes, SetLanes, node_lanes};
use crate::lanes::Lane;
use crate::params::{FresnelMode, ThreadParams};
use crate::simd::{Dispatch, LaneOp};
use crate::{Rgb, Vec3};

/// A thread set's parameters, in radians, with the constants its evaluation needs.
#[derive(Debug, Clone)]
pub(crate) struct ThreadSet {
    pub albedo: Rgb,
    pub coverage: f32,
    pub nodes: Vec<Node>,
    /// The kernel's constants of this set.
    pub consts: SetLanes<f32>,
}

impl ThreadSet {
    pub fn new(p: &ThreadParams, nodes: Vec<Node>) -> ThreadSet {
        let eta2 = p.eta * p.eta;
        let [surface, volume] = [p.gamma_s, p.gamma_v].map(|gamma| {
            let g = f64::from(gamma.to_radians());
            (
                (1.0 / (g * (2.0 * std::f64::consts::PI).sqrt())) as f32,
                // -log2(e) / (8 gamma^2), the exponent of 2 per (2 theta_h)^2; capped so
                // that 0 times it stays 0 for absurdly narrow lobes.
                ((-std::f64::consts::LOG2_E / (8.0 * g * g)) as f32).max(-f32::MAX),
            )
        });
        ThreadSet {
            albedo: p.albedo,
            coverage: p.coverage,
            nodes,
            consts: SetLanes {
                eta2,
                inv_eta2: 1.0 / eta2,
                f0: ((p.eta - 1.0) / (p.eta + 1.0)).powi(2),
                kd: p.kd,
                one_minus_kd: 1.0 - p.kd,
                norm: [surface.0, volume.0],
                exp2_scale: [surface.1, volume.1],
            },
        }
    }
}

/// The sums of spec section 4 for one thread set, before coverage and albedo.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub(crate) struct SetSums {
    /// `sum_k w_k P M f_surface / cos^2(theta_d) cos(theta_i)`.
    pub surface: f32,
    /// The same with `f_volume / A`: multiply by the albedo to get the volume part of S_j.
    pub volume: f32,
    /// `sum_k w_k P_o`: the set's share of Q before coverage.
    pub visible: f32,
}

/// The visible length `P_o` of a node seen from `o` alone (spec sections 2.3, 4).
#[inline]
pub(crate) fn visible_length(o: &NodeDir) -> f32 {
    let len = o.len_tn();
    if len > 0.0 { (o.n / len).max(0.0) } else { 0.0 }
}

/// The scattering of one node, `(P M cos(theta_i) f_surface / cos^2(theta_d),
/// P M cos(theta_i) f_volume / (A cos^2(theta_d)), P_o)` (spec sections 2-4): the kernel on
/// one lane, as the weave's point model uses it.
#[inline(always)]
pub(crate) fn node_terms<const SCHLICK: bool>(
    set: &ThreadSet,
    frame: NodeFrame,
    wi: SetDir,
    wo: SetDir,
) -> [f32; 3] {
    let dir = |w: SetDir| DirLanes {
        d: w.d,
        e: w.e,
        z: w.z,
    };
    let (i, o) = (dir(wi), dir(wo));
    let pair = PairLanes::of(&i, &o);
    node_lanes::<f32, SCHLICK, false>(&set.consts, frame.cos_a, frame.sin_a, i, o, &pair)
}

/// The widest vector of any level (`simd`): the packed nodes are padded to a multiple of
/// it, so that every level reads whole vectors.
const MAX_LANES: usize = 16;

/// The packed fields, one row of [`MAX_LANES`] values each in every block.
const COS_A: usize = 0;
const SIN_A: usize = 1;
/// Each node's weight in the sums of the warp (0 for the weft's nodes) and of the weft.
const WEIGHT: [usize; 2] = [2, 3];
/// 1 for the weft's nodes, whose set frame swaps `u` and `v`; 0 for the warp's.
const WEFT: usize = 4;
const ETA2: usize = 5;
const INV_ETA2: usize = 6;
const F0: usize = 7;
const KD: usize = 8;
const ONE_MINUS_KD: usize = 9;
const NORM: [usize; 2] = [10, 11];
const EXP2_SCALE: [usize; 2] = [12, 13];
const FIELDS: usize = 14;

/// The quadrature nodes of both sets, with their sets' constants, in blocks of
/// [`MAX_LANES`] nodes, one row per field in each block (structure of arrays) so that a
/// level of `W` lanes reads `W` nodes with one load per field. The nodes of both sets
/// follow each other (the warp's first), so only one vector mixes the two; the last block
/// is padded with weight-0 nodes of offset 0, of which a level evaluates only those up to
/// its next multiple of `W`. (Blocks of fixed size, not rows of the padded length: the
/// loads of a vector then need one bounds check, not two per field, which callgrind
/// counted as about 70 instructions per vector of the kernel.)
#[derive(Debug, Clone)]
pub(crate) struct PackedNodes {
    /// The number of nodes (both sets).
    len: usize,
    blocks: Vec<[[f32; MAX_LANES]; FIELDS]>,
}

impl PackedNodes {
    /// Packs the nodes of both sets, leaving out a set of coverage 0 (its sums are 0).
    pub fn new(sets: &[ThreadSet; 2]) -> PackedNodes {
        let nodes: Vec<(usize, &Node)> = (0..2)
            .filter(|&j| sets[j].coverage != 0.0)
            .flat_map(|j| sets[j].nodes.iter().map(move |n| (j, n)))
            .collect();
        let mut blocks = vec![[[0.0; MAX_LANES]; FIELDS]; nodes.len().div_ceil(MAX_LANES)];
        for k in 0..blocks.len() * MAX_LANES {
            // Padding: offset 0, weight 0, the warp's constants.
            let (j, node) = nodes.get(k).map_or((0, None), |&(j, n)| (j, Some(n)));
            let c = &sets[j].consts;
            let block = &mut blocks[k / MAX_LANES];
            let mut put = |field: usize, x: f32| block[field][k % MAX_LANES] = x;
            put(COS_A, node.map_or(1.0, |n| n.cos_a));
            put(SIN_A, node.map_or(0.0, |n| n.sin_a));
            for set in 0..2 {
                let w = node.map_or(0.0, |n| if j == set { n.weight } else { 0.0 });
                put(WEIGHT[set], w);
            }
            put(WEFT, if node.is_some() && j == 1 { 1.0 } else { 0.0 });
            put(ETA2, c.eta2);
            put(INV_ETA2, c.inv_eta2);
            put(F0, c.f0);
            put(KD, c.kd);
            put(ONE_MINUS_KD, c.one_minus_kd);
            for lobe in 0..2 {
                put(NORM[lobe], c.norm[lobe]);
                put(EXP2_SCALE[lobe], c.exp2_scale[lobe]);
            }
        }
        PackedNodes {
            len: nodes.len(),
            blocks,
        }
    }

    /// The fields of the `L::WIDTH` nodes from node `first` on (a multiple of
    /// `L::WIDTH`, which divides [`MAX_LANES`]): a view whose loads need no further
    /// bounds checks.
    #[inline(always)]
    fn vector<L: Lane>(&self, first: usize) -> NodeVector<'_> {
        let offset = first % MAX_LANES;
        assert!(offset + L::WIDTH <= MAX_LANES);
        NodeVector {
            block: &self.blocks[first / MAX_LANES],
            offset,
        }
    }
}

impl PackedNodes {
    /// The number of packed nodes (both sets, a set of coverage 0 left out).
    #[inline]
    pub fn count(&self) -> usize {
        self.len
    }

    /// For the sampler's table (`fabric::fill`), the `L::WIDTH` nodes from node `first`
    /// on: `cos(a)`, `sin(a)`, the weight in the warp's and in the weft's sums, and 1 for
    /// the weft's nodes (0 for the warp's and the padding).
    #[inline(always)]
    pub fn frames<L: Lane>(&self, first: usize) -> [L; 5] {
        let v = self.vector::<L>(first);
        [COS_A, SIN_A, WEIGHT[0], WEIGHT[1], WEFT].map(|field| v.load(field))
    }
}

/// The fields of a vector of packed nodes, from [`PackedNodes::vector`].
struct NodeVector<'a> {
    block: &'a [[f32; MAX_LANES]; FIELDS],
    /// The first node's place in the block (`offset + L::WIDTH <= MAX_LANES`).
    offset: usize,
}

impl NodeVector<'_> {
    /// Field `field` of the vector's nodes.
    #[inline(always)]
    fn load<L: Lane>(&self, field: usize) -> L {
        L::load(&self.block[field][self.offset..])
    }
}

/// Sums both thread sets' nodes for the pair (wi, wo) in the fabric's local frame, on
/// the lanes of `dispatch`.
#[inline]
pub(crate) fn scatter(
    nodes: &PackedNodes,
    fresnel: FresnelMode,
    dispatch: Dispatch,
    wi: Vec3,
    wo: Vec3,
) -> [SetSums; 2] {
    dispatch.run(Scatter {
        nodes,
        schlick: fresnel == FresnelMode::Schlick,
        wi,
        wo,
    })
}

/// [`scatter`]'s work, for any lane type.
struct Scatter<'a> {
    nodes: &'a PackedNodes,
    schlick: bool,
    wi: Vec3,
    wo: Vec3,
}

impl LaneOp for Scatter<'_> {
    type Output = [SetSums; 2];

    #[inline(always)]
    fn run<L: Lane, H: Lane>(self) -> [SetSums; 2] {
        if self.schlick {
            scatter_lanes::<L, H, true>(self.nodes, self.wi, self.wo)
        } else {
            scatter_lanes::<L, H, false>(self.nodes, self.wi, self.wo)
        }
    }
}

/// A pair in the fabric's local frame, with its constants in each set's frame
/// (`PairLanes::of`: the same for every node of a set), the warp's first.
#[derive(Clone, Copy)]
struct PairScalars {
    wi: Vec3,
    wo: Vec3,
    sets: [PairLanes<f32>; 2],
}

impl PairScalars {
    #[inline(always)]
    fn new(wi: Vec3, wo: Vec3) -> PairScalars {
        let set = |j: usize| {
            let dir = |w: Vec3| {
                let w = SetDir::new(j, w);
                DirLanes {
                    d: w.d,
                    e: w.e,
                    z: w.z,
                }
            };
            PairLanes::of(&dir(wi), &dir(wo))
        };
        PairScalars {
            wi,
            wo,
            sets: [set(0), set(1)],
        }
    }
}

/// [`PairScalars`] as lanes of `L`.
#[derive(Clone, Copy)]
struct Pair<L> {
    wi: [L; 3],
    wo: [L; 3],
    sets: [PairLanes<L>; 2],
}

impl<L: Lane> Pair<L> {
    #[inline(always)]
    fn new(p: &PairScalars) -> Pair<L> {
        let splat = |w: Vec3| [w.x, w.y, w.z].map(L::splat);
        let set = |c: &PairLanes<f32>| PairLanes {
            inv_len: [L::splat(c.inv_len[0]), L::splat(c.inv_len[1])],
            blend_psi: L::splat(c.blend_psi),
        };
        Pair {
            wi: splat(p.wi),
            wo: splat(p.wo),
            sets: [set(&p.sets[0]), set(&p.sets[1])],
        }
    }
}

/// Adds the terms of the `L::WIDTH` nodes from node `first` on to `acc`: eight
/// accumulators per set and term, node `k` in accumulator `k % 8`.
#[inline(always)]
fn scatter_vector<L: Lane, const SCHLICK: bool>(
    nodes: &PackedNodes,
    pair: &Pair<L>,
    first: usize,
    acc: &mut [[[f32; 8]; 3]; 2],
) {
    let vector = nodes.vector::<L>(first);
    let field = |f: usize| vector.load::<L>(f);
    // The warp's set frame is (u, v, n), the weft's (v, u, n).
    let weft = field(WEFT).gt(L::splat(0.5));
    let dir = |[x, y, z]: [L; 3]| DirLanes {
        d: L::select(weft, y, x),
        e: L::select(weft, x, y),
        z,
    };
    let [warp, weft_pair] = &pair.sets;
    let pick = |weft_value: L, warp_value: L| L::select(weft, weft_value, warp_value);
    let pair_lanes = PairLanes {
        inv_len: [
            pick(weft_pair.inv_len[0], warp.inv_len[0]),
            pick(weft_pair.inv_len[1], warp.inv_len[1]),
        ],
        blend_psi: pick(weft_pair.blend_psi, warp.blend_psi),
    };
    let consts = SetLanes {
        eta2: field(ETA2),
        inv_eta2: field(INV_ETA2),
        f0: field(F0),
        kd: field(KD),
        one_minus_kd: field(ONE_MINUS_KD),
        // Not `map`: it is not always inlined.
        norm: [field(NORM[0]), field(NORM[1])],
        exp2_scale: [field(EXP2_SCALE[0]), field(EXP2_SCALE[1])],
    };
    let (cos_a, sin_a, wi, wo) = (field(COS_A), field(SIN_A), dir(pair.wi), dir(pair.wo));
    // Fused multiply-adds on the lanes of the AVX levels (`Lane::FUSED`).
    let terms = if L::FUSED {
        node_lanes::<L, SCHLICK, true>(&consts, cos_a, sin_a, wi, wo, &pair_lanes)
    } else {
        node_lanes::<L, SCHLICK, false>(&consts, cos_a, sin_a, wi, wo, &pair_lanes)
    };
    for set in 0..2 {
        let weight = field(WEIGHT[set]);
        for t in 0..3 {
            (weight * terms[t]).accumulate8(&mut acc[set][t], first);
        }
    }
}

/// The sums over the nodes in vectors of `L::WIDTH`, the last one in a vector of
/// `H::WIDTH` when its nodes fit: each node is added to accumulator `node % 8` of its set
/// and term, in node order (the order of the eight-lane kernel before the levels, at
/// every width), and the accumulators are summed in order at the end.
///
/// On AVX-512 (one register of [`MAX_LANES`] lanes per value, no narrower last vector)
/// the vectors go two at a time, as two calls of the kernel one after the other in the
/// same loop body: the kernel is a chain of dependent operations (square roots,
/// divisions, polynomials) that leaves most of the core idle while one vector waits for
/// itself, and with two independent chains written out together the compiler
/// interleaves them and the processor overlaps them. Measured with `eval_throughput`:
/// about 8% less CPU time per evaluation; three at a time gained nothing more, and on
/// AVX2 (two registers per value already, 16 registers) it doubled the stack operands
/// without a measurable gain. The same nodes go into the same accumulators in the same
/// order, so the sums keep their bits.
#[inline(always)]
fn scatter_lanes<L: Lane, H: Lane, const SCHLICK: bool>(
    nodes: &PackedNodes,
    wi: Vec3,
    wo: Vec3,
) -> [SetSums; 2] {
    let mut acc = [[[0.0f32; 8]; 3]; 2];
    let scalars = PairScalars::new(wi, wo);
    let pair = Pair::<L>::new(&scalars);
    let pairs_of_vectors = L::WIDTH == MAX_LANES && H::WIDTH == L::WIDTH;
    let mut first = 0;
    while first < nodes.len {
        let left = nodes.len - first;
        if left <= H::WIDTH && H::WIDTH < L::WIDTH {
            scatter_vector::<H, SCHLICK>(nodes, &Pair::new(&scalars), first, &mut acc);
            break;
        }
        if pairs_of_vectors && left > L::WIDTH {
            // Both calls in one block, so that the compiler can interleave them (with
            // the second behind its own test, as a first version had it, the gain
            // was about halved).
            scatter_vector::<L, SCHLICK>(nodes, &pair, first, &mut acc);
            scatter_vector::<L, SCHLICK>(nodes, &pair, first + L::WIDTH, &mut acc);
            first += 2 * L::WIDTH;
            continue;
        }
        scatter_vector::<L, SCHLICK>(nodes, &pair, first, &mut acc);
        first += L::WIDTH;
    }
    // Written out, not `acc.map(..)`: the closure was a call per set (two per
    // evaluation, each with its `vzeroupper` and stack copies).
    let sums = |[surface, volume, visible]: &[[f32; 8]; 3]| SetSums {
        surface: sum8(surface),
        volume: sum8(volume),
        visible: sum8(visible),
    };
    [sums(&acc[0]), sums(&acc[1])]
}

/// `a.iter().sum()`, in the same order: `f32`'s sum starts from -0, and `-0 + x` is `x`
/// for every `x`, so it is `a[0] + a[1] + ... + a[7]` from the left.
#[inline(always)]
fn sum8(a: &[f32; 8]) -> f32 {
    ((((((a[0] + a[1]) + a[2]) + a[3]) + a[4]) + a[5]) + a[6]) + a[7]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::curve;
    use crate::simd::SimdLevel;

    /// Pseudo-random unit vectors on the upper hemisphere, and some on its boundary.
    fn directions(count: usize) -> Vec<Vec3> {
        crate::test_directions::unit_vectors(
            0x9e37_79b9_7f4a_7c15,
            count,
            false,
            &[
                Vec3::X,
                Vec3::Y,
                Vec3::Z,
                -Vec3::Y,
                Vec3::new(0.6, -0.8, 0.0),
            ],
        )
    }

    /// One node's terms from the one-lane kernel, its multiply-adds fused if `fuse`.
    fn one_node(
        set: &ThreadSet,
        frame: NodeFrame,
        (i, o): (SetDir, SetDir),
        schlick: bool,
        fuse: bool,
    ) -> [f32; 3] {
        let dir = |w: SetDir| DirLanes {
            d: w.d,
            e: w.e,
            z: w.z,
        };
        let (i, o) = (dir(i), dir(o));
        let p = PairLanes::of(&i, &o);
        let (c, s, k) = (frame.cos_a, frame.sin_a, &set.consts);
        match (schlick, fuse) {
            (true, true) => node_lanes::<f32, true, true>(k, c, s, i, o, &p),
            (true, false) => node_lanes::<f32, true, false>(k, c, s, i, o, &p),
            (false, true) => node_lanes::<f32, false, true>(k, c, s, i, o, &p),
            (false, false) => node_lanes::<f32, false, false>(k, c, s, i, o, &p),
        }
    }

    /// The sums one node at a time with the one-lane kernel (its multiply-adds fused if
    /// `fuse`): node `k` of the stream (warp, then weft) into accumulator `k % 8`, summed
    /// in order.
    fn one_node_sums(
        sets: &[ThreadSet; 2],
        schlick: bool,
        fuse: bool,
        wi: Vec3,
        wo: Vec3,
    ) -> [SetSums; 2] {
        let mut acc = [[[0.0f32; 8]; 3]; 2];
        let mut k = 0;
        for (j, set) in sets.iter().enumerate() {
            if set.coverage == 0.0 {
                continue;
            }
            let (i, o) = (SetDir::new(j, wi), SetDir::new(j, wo));
            for node in &set.nodes {
                let frame = NodeFrame::of(node);
                let terms = one_node(set, frame, (i, o), schlick, fuse);
                for (t, term) in terms.into_iter().enumerate() {
                    acc[j][t][k % 8] += node.weight * term;
                    // The other set's accumulator gets the node's weight-0 product.
                    acc[1 - j][t][k % 8] += 0.0 * term;
                }
                k += 1;
            }
        }
        acc.map(|[surface, volume, visible]| SetSums {
            surface: surface.iter().sum(),
            volume: volume.iter().sum(),
            visible: visible.iter().sum(),
        })
    }

    #[test]
    fn every_level_sums_the_bits_of_the_one_node_kernel() {
        let levels: Vec<Dispatch> = SimdLevel::ALL
            .into_iter()
            .filter_map(Dispatch::at)
            .collect();
        let dirs = directions(24);
        let mut cases = Vec::new();
        for key in crate::PRESET_KEYS {
            let p = crate::presets::preset(key).unwrap();
            cases.push(p.clone());
            let mut schlick = p;
            schlick.fresnel = FresnelMode::Schlick;
            cases.push(schlick);
        }
        // Node counts that end in every remainder of 16 (the widest vector), and a
        // fabric with the warp left out (coverage 0).
        for samples in 1..=16 {
            let mut p = crate::presets::preset("silk-shot").unwrap();
            p.tangent_samples = Some(samples);
            cases.push(p);
        }
        let mut bare = crate::presets::preset("velvet").unwrap();
        bare.threads[0].coverage = 0.0;
        cases.push(bare);
        let mut remainders = [false; 16];
        for p in &cases {
            let sets = [0, 1].map(|j| {
                let t = &p.threads[j];
                ThreadSet::new(t, curve::nodes(t, p.quadrature, p.tangent_samples))
            });
            let packed = PackedNodes::new(&sets);
            remainders[packed.len % 16] = true;
            for &wi in &dirs {
                for &wo in &dirs {
                    let schlick = p.fresnel == FresnelMode::Schlick;
                    let want =
                        [false, true].map(|fuse| one_node_sums(&sets, schlick, fuse, wi, wo));
                    // The unfused kernel is the point model's (`node_terms`).
                    if !schlick {
                        let (i, o) = (SetDir::new(0, wi), SetDir::new(0, wo));
                        for node in &sets[0].nodes {
                            let frame = NodeFrame::of(node);
                            let want = one_node(&sets[0], frame, (i, o), false, false);
                            let got = node_terms::<false>(&sets[0], frame, i, o);
                            assert_eq!(got.map(f32::to_bits), want.map(f32::to_bits));
                        }
                    }
                    for &d in &levels {
                        let want = want[usize::from(d.level().fuses())];
                        let got = scatter(&packed, p.fresnel, d, wi, wo);
                        for j in 0..2 {
                            let bits =
                                |s: SetSums| [s.surface, s.volume, s.visible].map(f32::to_bits);
                            assert_eq!(
                                bits(got[j]),
                                bits(want[j]),
                                "{} nodes, set {j}, {:?}: {wi} {wo}",
                                packed.len,
                                d.level()
                            );
                        }
                    }
                }
            }
        }
        assert!(remainders.iter().all(|&r| r), "{remainders:?}");
    }
}
