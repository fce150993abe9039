//! Packet queries: up to 16 rays at a time through the same wide BVH ([`WideNode`]), each
//! node's eight children tested against all rays of the packet at once (SIMD across rays:
//! 16 lanes in AVX-512, 8 in AVX2 or in `wide`'s portable `f32x8`), with a ray mask per
//! child, and the leaf triangles tested ray by ray with the single-ray test.
//!
//! Every ray gets the hit its single-ray query ([`Bvh::intersect_skipping`],
//! [`Bvh::occluded_skipping`]) gets, bit for bit: each lane's box test is the same IEEE
//! operations on the same values as [`WideNode::hitmask`] (the product of plane and
//! scale, the offset subtracted, `minps`/`maxps` in the same operand order, the same
//! comparison), and a ray takes part in a node only when its own test of the parent passed
//! (per-child ray masks on the stack), so it meets the nodes and triangles of its own
//! traversal. For closest hits the order matters (ties go to the triangle found first,
//! and a triangle's acceptance depends on the range end at the time), so a packet holds
//! rays of one octant only, whose children come in the same order: the depth-first order
//! of obvhs's traversal (a node's triangles, highest bit first, then its hit inner
//! children, highest bit first) restricted to each ray's own nodes. Occlusion does not
//! depend on the order (the range end stays), so its packets mix octants.
//!
//! obvhs's traversal stack holds 32 groups and overwrites its top when full; the builder
//! keeps trees shallower than that, and this stack grows instead (the same visits
//! whenever obvhs's does not overflow).

use glam::Vec3A;
use wide::{CmpLe, f32x8};

use weft_core::Ray;

use super::triangle::{RayShear, TriRecord, TriangleIntersection, dominant_axis};
use super::wide::{BOX_T_MIN, BoxRay, WideBvh, WideNode};
use super::{Bvh, Leaving, NO_INSTANCE, Skip, TriHit, octant_inv4, positive_zeros};

/// The most rays in one packet (AVX-512's lanes).
pub(crate) const MAX_LANES: usize = 16;

/// Reusable state of packet queries (the traversal stack), and counts of the work done,
/// for measuring lane occupancy.
#[derive(Debug, Default)]
pub(crate) struct PacketScratch {
    stack: Vec<(u32, u32)>,
    order: Vec<u32>,
    octs: Vec<u32>,
    /// Node visits by packets.
    pub(crate) visits: u64,
    /// Rays active over those visits (the lane occupancy is `lanes / visits / width`).
    pub(crate) lanes: u64,
    /// Packets traced.
    pub(crate) packets: u64,
}

/// The watertight test's constants of one ray, for its axis permutation.
#[derive(Clone, Copy)]
enum Shear {
    X(RayShear<1, 2, 0>),
    Y(RayShear<2, 0, 1>),
    Z(RayShear<0, 1, 2>),
}

impl Shear {
    /// As the single-ray query chooses: by the dominant axis; `None` where it returns no
    /// hit before traversing.
    #[inline(always)]
    fn new(o: Vec3A, d: Vec3A) -> Option<Shear> {
        Some(match dominant_axis(d) {
            0 => Shear::X(RayShear::new(o, d)?),
            1 => Shear::Y(RayShear::new(o, d)?),
            _ => Shear::Z(RayShear::new(o, d)?),
        })
    }

    #[inline(always)]
    fn intersect(&self, t_max: f32, p: &[[f32; 3]; 3]) -> Option<TriangleIntersection> {
        match self {
            Shear::X(s) => s.intersect(t_max, p),
            Shear::Y(s) => s.intersect(t_max, p),
            Shear::Z(s) => s.intersect(t_max, p),
        }
    }
}

/// A packet's box-test constants in structure-of-arrays form: plane `k`'s scale and
/// offset for ray `r` at `[k][r]` ([`BoxRay`]'s), and each ray's range end.
pub(crate) struct PacketRays {
    scale: [[f32; MAX_LANES]; 6],
    offset: [[f32; MAX_LANES]; 6],
    t_max: [f32; MAX_LANES],
}

/// The ray-node test of a packet: which rays of `active` meet each child box of a node.
trait PacketTest: Copy {
    /// Rays per packet.
    const LANES: usize;
    /// For each child slot, the rays (bit `r`: ray `r`, within `active`) whose box test
    /// passes; 0 for empty slots.
    fn node_masks(self, node: &WideNode, rays: &PacketRays, active: u32) -> [u32; 8];
}

/// The portable test: `wide`'s `f32x8`, the operations of [`WideNode::hitmask`].
#[derive(Clone, Copy)]
struct Portable8;

impl PacketTest for Portable8 {
    const LANES: usize = 8;

    #[inline(always)]
    fn node_masks(self, node: &WideNode, rays: &PacketRays, active: u32) -> [u32; 8] {
        let ld = |a: &[f32; MAX_LANES]| f32x8::from(*a.first_chunk::<8>().expect("16 >= 8"));
        let scale = rays.scale.each_ref().map(ld);
        let offset = rays.offset.each_ref().map(ld);
        let t_max = ld(&rays.t_max);
        let mut out = [0; 8];
        for (slot, m) in out.iter_mut().enumerate() {
            if (node.slot_bits >> (4 * slot)) & 0xf == 0 {
                continue;
            }
            let t: [f32x8; 6] = std::array::from_fn(|k| {
                f32x8::splat(node.planes[k].as_array_ref()[slot]) * scale[k] - offset[k]
            });
            let near = |a: usize| t[2 * a].fast_min(t[2 * a + 1]);
            let far = |a: usize| t[2 * a].fast_max(t[2 * a + 1]);
            let t0 = near(0)
                .fast_max(near(1).fast_max(near(2)))
                .fast_max(f32x8::splat(BOX_T_MIN));
            let t1 = far(0).fast_min(far(1).fast_min(far(2))).fast_min(t_max);
            *m = t0.cmp_le(t1).move_mask() as u32 & active;
        }
        out
    }
}

/// The test in AVX2, eight rays: the operations of [`WideNode::hitmask_v3`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx2x8(pulp::x86::V3);

#[cfg(target_arch = "x86_64")]
impl PacketTest for Avx2x8 {
    const LANES: usize = 8;

    #[inline(always)]
    fn node_masks(self, node: &WideNode, rays: &PacketRays, active: u32) -> [u32; 8] {
        use std::arch::x86_64::{__m256, _CMP_LE_OS};
        let avx = self.0.avx;
        let ld = |a: &[f32; MAX_LANES]| -> [f32; 8] { *a.first_chunk::<8>().expect("16 >= 8") };
        let mut scale = [avx._mm256_setzero_ps(); 6];
        let mut offset = scale;
        for k in 0..6 {
            scale[k] = pulp::bytemuck::cast(ld(&rays.scale[k]));
            offset[k] = pulp::bytemuck::cast(ld(&rays.offset[k]));
        }
        let t_max: __m256 = pulp::bytemuck::cast(ld(&rays.t_max));
        let mut out = [0; 8];
        for (slot, m) in out.iter_mut().enumerate() {
            if (node.slot_bits >> (4 * slot)) & 0xf == 0 {
                continue;
            }
            // Written out without closures: a closure the compiler leaves out of line is
            // compiled without AVX, each intrinsic a call (measured: 3x slower).
            let mut t = [avx._mm256_setzero_ps(); 6];
            for k in 0..6 {
                let p = avx._mm256_set1_ps(node.planes[k].as_array_ref()[slot]);
                t[k] = avx._mm256_sub_ps(avx._mm256_mul_ps(p, scale[k]), offset[k]);
            }
            let (n0, n1, n2) = (
                avx._mm256_min_ps(t[0], t[1]),
                avx._mm256_min_ps(t[2], t[3]),
                avx._mm256_min_ps(t[4], t[5]),
            );
            let (f0, f1, f2) = (
                avx._mm256_max_ps(t[0], t[1]),
                avx._mm256_max_ps(t[2], t[3]),
                avx._mm256_max_ps(t[4], t[5]),
            );
            let t0 = avx._mm256_max_ps(
                avx._mm256_max_ps(n0, avx._mm256_max_ps(n1, n2)),
                avx._mm256_set1_ps(BOX_T_MIN),
            );
            let t1 = avx._mm256_min_ps(avx._mm256_min_ps(f0, avx._mm256_min_ps(f1, f2)), t_max);
            let le = avx._mm256_cmp_ps::<_CMP_LE_OS>(t0, t1);
            *m = avx._mm256_movemask_ps(le) as u32 & active;
        }
        out
    }
}

/// The test in AVX-512, sixteen rays (the same operations, `vminps`/`vmaxps` selecting
/// as in the other two, the comparison into a mask register).
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx512x16(pulp::x86::V4);

#[cfg(target_arch = "x86_64")]
impl PacketTest for Avx512x16 {
    const LANES: usize = 16;

    #[inline(always)]
    fn node_masks(self, node: &WideNode, rays: &PacketRays, active: u32) -> [u32; 8] {
        use std::arch::x86_64::{__m512, _CMP_LE_OS};
        let f = self.0.avx512f;
        let mut scale = [f._mm512_setzero_ps(); 6];
        let mut offset = scale;
        for k in 0..6 {
            scale[k] = pulp::bytemuck::cast(rays.scale[k]);
            offset[k] = pulp::bytemuck::cast(rays.offset[k]);
        }
        let t_max: __m512 = pulp::bytemuck::cast(rays.t_max);
        let mut out = [0; 8];
        for (slot, m) in out.iter_mut().enumerate() {
            if (node.slot_bits >> (4 * slot)) & 0xf == 0 {
                continue;
            }
            let mut t = [f._mm512_setzero_ps(); 6];
            for k in 0..6 {
                let p = f._mm512_set1_ps(node.planes[k].as_array_ref()[slot]);
                t[k] = f._mm512_sub_ps(f._mm512_mul_ps(p, scale[k]), offset[k]);
            }
            let (n0, n1, n2) = (
                f._mm512_min_ps(t[0], t[1]),
                f._mm512_min_ps(t[2], t[3]),
                f._mm512_min_ps(t[4], t[5]),
            );
            let (f0, f1, f2) = (
                f._mm512_max_ps(t[0], t[1]),
                f._mm512_max_ps(t[2], t[3]),
                f._mm512_max_ps(t[4], t[5]),
            );
            let t0 = f._mm512_max_ps(
                f._mm512_max_ps(n0, f._mm512_max_ps(n1, n2)),
                f._mm512_set1_ps(BOX_T_MIN),
            );
            let t1 = f._mm512_min_ps(f._mm512_min_ps(f0, f._mm512_min_ps(f1, f2)), t_max);
            *m = u32::from(f._mm512_mask_cmp_ps_mask::<_CMP_LE_OS>(active as u16, t0, t1));
        }
        out
    }
}

/// One packet's rays: the box-test constants, and per ray the triangle test's constants,
/// the slot it skips and that slot's twin (as the single-ray query skips them), and its
/// nearest hit so far.
struct Packet {
    rays: PacketRays,
    shear: [Option<Shear>; MAX_LANES],
    skip: [Skip; MAX_LANES],
    best: [Option<(u32, TriangleIntersection)>; MAX_LANES],
    /// The rays still looking (bit `r`).
    alive: u32,
}

impl Packet {
    /// An empty packet, to be filled by [`Packet::fill`] (one per batch of packets, so
    /// that the 1.7 KB are not copied per packet).
    fn empty() -> Packet {
        Packet {
            rays: PacketRays {
                scale: [[0.0; MAX_LANES]; 6],
                offset: [[0.0; MAX_LANES]; 6],
                t_max: [0.0; MAX_LANES],
            },
            shear: [None; MAX_LANES],
            skip: [Skip::NONE; MAX_LANES],
            best: [None; MAX_LANES],
            alive: 0,
        }
    }

    /// This packet for `rays[i]` of the indices `idx` (at most [`MAX_LANES`]), skipping
    /// `skip[i]` and its twin in `bvh`; the lanes past `idx.len()` keep what they held but
    /// are not alive.
    #[inline(always)]
    fn fill(&mut self, bvh: &Bvh, rays: &[Ray], skip: &[u32], idx: &[u32]) {
        let p = self;
        p.alive = 0;
        for (r, &i) in idx.iter().enumerate() {
            p.best[r] = None;
            let ray = &rays[i as usize];
            let d = positive_zeros(ray.d);
            let o = Vec3A::from(ray.o);
            p.shear[r] = Shear::new(o, d);
            if p.shear[r].is_none() {
                continue;
            }
            let b = BoxRay::new(o, d);
            for k in 0..6 {
                p.rays.scale[k][r] = b.scale[k].as_array_ref()[0];
                p.rays.offset[k][r] = b.offset[k].as_array_ref()[0];
            }
            p.rays.t_max[r] = ray.t_max;
            p.skip[r] = bvh.skip(skip.get(i as usize).copied().unwrap_or(Leaving::NO_SLOT));
            p.alive |= 1 << r;
        }
    }
}

/// The set bits of `mask`, lowest first.
#[inline(always)]
fn bits(mut mask: u32) -> impl Iterator<Item = u32> {
    core::iter::from_fn(move || {
        (mask != 0).then(|| {
            let i = mask.trailing_zeros();
            mask &= mask - 1;
            i
        })
    })
}

/// Traverse `nodes` with packet `p` (octant code `oct_inv4` for the order of inner
/// children): closest hits, or (`ANY`) occlusion, each ray leaving `alive` at its first hit.
#[inline(always)]
fn traverse_packet<T: PacketTest, const ANY: bool>(
    test: T,
    nodes: &[WideNode],
    tris: &[TriRecord],
    oct_inv4: u32,
    p: &mut Packet,
    scratch: &mut PacketScratch,
) {
    let stack = &mut scratch.stack;
    stack.clear();
    stack.push((0, p.alive));
    while let Some((index, active)) = stack.pop() {
        let active = if ANY { active & p.alive } else { active };
        if active == 0 {
            continue;
        }
        scratch.visits += 1;
        scratch.lanes += u64::from(active.count_ones());
        let node = &nodes[index as usize];
        let masks = test.node_masks(node, &p.rays, active);
        let bit_index8 = node.bit_index8(oct_inv4);
        // Rays per triangle bit (the low 24 bits of obvhs's hit mask) and per inner
        // child bit (the top byte, its index less 24), and which bits are set.
        let mut tri_rays = [0u32; 24];
        let mut tri_bits = 0u32;
        let mut inner = [(0u32, 0u32); 8];
        let mut inner_bits = 0u32;
        for (slot, &m) in masks.iter().enumerate() {
            if m == 0 {
                continue;
            }
            let index = (bit_index8 >> (8 * slot)) as u32 & 0x1f;
            if (node.imask >> slot) & 1 != 0 {
                let below = u32::from(node.imask) & ((1u32 << slot) - 1);
                inner[(index - 24) as usize] = (node.child_base_idx + below.count_ones(), m);
                inner_bits |= 1 << (index - 24);
            } else {
                let slot_tris = ((node.slot_bits >> (4 * slot)) & 0xf) << index;
                for b in bits(slot_tris) {
                    tri_rays[b as usize] = m;
                }
                tri_bits |= slot_tris;
            }
        }
        // The triangles, highest bit first (obvhs's order), each against its rays.
        while tri_bits != 0 {
            let b = 31 - tri_bits.leading_zeros();
            tri_bits &= !(1 << b);
            let id = node.primitive_base_idx + b;
            let tri = &tris[id as usize].p;
            let mut rays = tri_rays[b as usize];
            if ANY {
                rays &= p.alive;
            }
            for r in bits(rays) {
                let r = r as usize;
                if p.skip[r].skips(id) {
                    continue;
                }
                let Some(shear) = &p.shear[r] else {
                    continue;
                };
                if let Some(h) = shear.intersect(p.rays.t_max[r], tri) {
                    if ANY {
                        p.alive &= !(1 << r);
                    } else {
                        p.best[r] = Some((id, h));
                        p.rays.t_max[r] = h.t;
                    }
                }
            }
            if ANY && p.alive == 0 {
                return;
            }
        }
        // The hit inner children, pushed lowest bit first so the highest comes next.
        for b in bits(inner_bits) {
            stack.push(inner[b as usize]);
        }
    }
}

/// Closest hits of `rays` (`skip[i]`: the leaf slot ray `i` does not test) into `out`,
/// in packets of `T::LANES` rays of one octant.
#[inline(always)]
fn closest_many<T: PacketTest>(
    test: T,
    bvh: &Bvh,
    wide: &WideBvh,
    rays: &[Ray],
    skip: &[u32],
    out: &mut [Option<TriHit>],
    scratch: &mut PacketScratch,
) {
    // Ray indices grouped by octant, in their order within each octant.
    let mut order = std::mem::take(&mut scratch.order);
    let mut octs = std::mem::take(&mut scratch.octs);
    octs.clear();
    octs.extend(rays.iter().map(|r| octant_inv4(positive_zeros(r.d))));
    let mut starts = [0usize; 9];
    for &o in &octs {
        starts[(o & 7) as usize + 1] += 1;
    }
    for k in 0..8 {
        starts[k + 1] += starts[k];
    }
    order.clear();
    order.resize(rays.len(), 0);
    let mut fill = starts;
    for (i, &o) in octs.iter().enumerate() {
        order[fill[(o & 7) as usize]] = i as u32;
        fill[(o & 7) as usize] += 1;
    }
    let mut p = Packet::empty();
    for k in 0..8 {
        for idx in order[starts[k]..starts[k + 1]].chunks(T::LANES) {
            p.fill(bvh, rays, skip, idx);
            scratch.packets += 1;
            if p.alive != 0 {
                let oct = octs[idx[0] as usize];
                traverse_packet::<T, false>(test, &wide.nodes, &bvh.tris, oct, &mut p, scratch);
            }
            for (r, &i) in idx.iter().enumerate() {
                out[i as usize] = p.best[r].map(|(id, h)| TriHit {
                    prim: bvh.prims[id as usize],
                    t: h.t,
                    b: h.b,
                    instance: NO_INSTANCE,
                    slot: id,
                });
            }
        }
    }
    scratch.order = order;
    scratch.octs = octs;
}

/// Occlusion of `rays` into `out`, in packets of `T::LANES` consecutive rays.
#[inline(always)]
fn occluded_many<T: PacketTest>(
    test: T,
    bvh: &Bvh,
    wide: &WideBvh,
    rays: &[Ray],
    skip: &[u32],
    out: &mut [bool],
    scratch: &mut PacketScratch,
) {
    let mut p = Packet::empty();
    for start in (0..rays.len()).step_by(T::LANES) {
        let n = T::LANES.min(rays.len() - start);
        let all: [u32; MAX_LANES] = std::array::from_fn(|r| (start + r) as u32);
        let idx = &all[..n];
        p.fill(bvh, rays, skip, idx);
        let started = p.alive;
        scratch.packets += 1;
        if p.alive != 0 {
            let oct = octant_inv4(positive_zeros(rays[idx[0] as usize].d));
            traverse_packet::<T, true>(test, &wide.nodes, &bvh.tris, oct, &mut p, scratch);
        }
        for (r, &i) in idx.iter().enumerate() {
            out[i as usize] = (started & !p.alive) >> r & 1 != 0;
        }
    }
}

/// The widest packet test this processor has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PacketWidth {
    /// AVX-512, 16 rays.
    Avx512,
    /// AVX2, 8 rays.
    Avx2,
    /// `wide`'s portable `f32x8`, 8 rays.
    Portable,
}

impl PacketWidth {
    /// The widest this processor has.
    #[cfg(test)]
    pub(crate) fn best() -> PacketWidth {
        #[cfg(target_arch = "x86_64")]
        {
            if pulp::x86::V4::try_new().is_some() {
                return PacketWidth::Avx512;
            }
            if pulp::x86::V3::try_new().is_some() {
                return PacketWidth::Avx2;
            }
        }
        PacketWidth::Portable
    }
}

/// A batch of queries run inside `vectorize` (code generated for the level's features).
struct Many<'a, T> {
    test: T,
    bvh: &'a Bvh,
    wide: &'a WideBvh,
    rays: &'a [Ray],
    skip: &'a [u32],
    closest: Option<&'a mut [Option<TriHit>]>,
    any: Option<&'a mut [bool]>,
    scratch: &'a mut PacketScratch,
}

impl<T: PacketTest> pulp::NullaryFnOnce for Many<'_, T> {
    type Output = ();

    #[inline(always)]
    fn call(self) {
        let Many {
            test,
            bvh,
            wide,
            rays,
            skip,
            closest,
            any,
            scratch,
        } = self;
        if let Some(out) = closest {
            closest_many(test, bvh, wide, rays, skip, out, scratch);
        }
        if let Some(out) = any {
            occluded_many(test, bvh, wide, rays, skip, out, scratch);
        }
    }
}

impl Bvh {
    /// [`Bvh::intersect_skipping`] of every ray, `rays[i]` skipping `skip[i]` (nothing
    /// when `skip` is empty), into `out[i]`, in packets of `width`'s lanes (one octant per packet): the same hits, bit
    /// for bit.
    pub(crate) fn intersect_packets(
        &self,
        width: PacketWidth,
        rays: &[Ray],
        skip: &[u32],
        out: &mut [Option<TriHit>],
        scratch: &mut PacketScratch,
    ) {
        assert!((skip.is_empty() || rays.len() == skip.len()) && rays.len() == out.len());
        let Some(wide) = self.bvh.as_ref() else {
            out.fill(None);
            return;
        };
        self.run(width, wide, rays, skip, Some(out), None, scratch);
    }

    /// [`Bvh::occluded_skipping`] of every ray into `out`, in packets of `width`'s lanes.
    pub(crate) fn occluded_packets(
        &self,
        width: PacketWidth,
        rays: &[Ray],
        skip: &[u32],
        out: &mut [bool],
        scratch: &mut PacketScratch,
    ) {
        assert!(rays.len() == skip.len() && rays.len() == out.len());
        let Some(wide) = self.bvh.as_ref() else {
            out.fill(false);
            return;
        };
        self.run(width, wide, rays, skip, None, Some(out), scratch);
    }

    #[allow(clippy::too_many_arguments)]
    fn run(
        &self,
        width: PacketWidth,
        wide: &WideBvh,
        rays: &[Ray],
        skip: &[u32],
        closest: Option<&mut [Option<TriHit>]>,
        any: Option<&mut [bool]>,
        scratch: &mut PacketScratch,
    ) {
        #[cfg(target_arch = "x86_64")]
        match width {
            PacketWidth::Avx512 => {
                if let Some(simd) = pulp::x86::V4::try_new() {
                    return simd.vectorize(Many {
                        test: Avx512x16(simd),
                        bvh: self,
                        wide,
                        rays,
                        skip,
                        closest,
                        any,
                        scratch,
                    });
                }
            }
            PacketWidth::Avx2 => {
                if let Some(simd) = pulp::x86::V3::try_new() {
                    return simd.vectorize(Many {
                        test: Avx2x8(simd),
                        bvh: self,
                        wide,
                        rays,
                        skip,
                        closest,
                        any,
                        scratch,
                    });
                }
            }
            PacketWidth::Portable => {}
        }
        pulp::NullaryFnOnce::call(Many {
            test: Portable8,
            bvh: self,
            wide,
            rays,
            skip,
            closest,
            any,
            scratch,
        });
    }
}

#[cfg(test)]
mod tests;
