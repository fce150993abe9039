//! The wide BVH weft traverses: obvhs's 8-wide tree (its topology, child order and hit-mask
//! bits) with each node's eight child boxes stored uncompressed, as full-precision `f32`
//! planes in structure-of-arrays form (six planes of eight lanes), and the ray-node test.
//!
//! obvhs's compressed node (CWBVH) stores each child box as bytes on a per-node grid, so
//! its test first maps the ray into the node's frame (a scale and an offset per axis,
//! computed per node visit). Here the boxes are in world space: the ray's per-axis scale
//! and offset are computed once per query ([`BoxRay`]) and a node visit is six loads,
//! six multiplies, six subtractions, the min/max reductions and one comparison. The
//! boxes are the exact bounds of each child's triangles (or instance boxes), so tighter
//! than the quantised ones, and the test is conservative under rounding: a ray that meets
//! a triangle meets every box around it (see [`BoxRay::new`]).

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::node::CwBvhNode;
use rayon::prelude::*;
use wide::{CmpLe, f32x8};

/// obvhs's wide tree with full-precision child boxes. Traversed by `traverse::traverse`
/// (obvhs's `traverse!` written out), which reads `nodes` and each node's
/// `child_base_idx`, `primitive_base_idx` and `imask`.
pub(super) struct WideBvh {
    pub(super) nodes: Vec<WideNode>,
}

impl WideBvh {
    /// obvhs's tree `nodes` with each child box recomputed exactly: a leaf child's box is
    /// the union of `leaf_box(k)` over its primitives `k` (indices into the tree's leaf
    /// order, `primitive_base_idx` + offset), an inner child's the union of its node's
    /// child boxes. The topology, the child slots and their hit-mask bits are obvhs's.
    pub(super) fn new(nodes: &[CwBvhNode], leaf_box: impl Fn(usize) -> Aabb + Sync) -> WideBvh {
        let mut boxes: Vec<[Aabb; 8]> =
            nodes.par_iter().map(|n| leaf_boxes(n, &leaf_box)).collect();
        if !nodes.is_empty() {
            inner_boxes(nodes, &mut boxes, 0);
        }
        let nodes = nodes
            .par_iter()
            .zip(&boxes)
            .map(|(n, b)| WideNode::new(n, b))
            .collect();
        WideBvh { nodes }
    }

    /// The tree's surface-area cost: each node visit costs 1 and each triangle test 1,
    /// weighted by the area of the box that leads to them (a node's box: the union of its
    /// children's boxes), over the root's area.
    pub(super) fn sah_cost(&self) -> f64 {
        let mut cost = 0.0f64;
        let mut root = 0.0f64;
        for (k, n) in self.nodes.iter().enumerate() {
            let mut node_box = Aabb::empty();
            for slot in 0..8 {
                let bits = (n.slot_bits >> (4 * slot)) & 0xf;
                if bits == 0 {
                    continue;
                }
                let b = n.child_box(slot);
                node_box = node_box.union(&b);
                if (n.imask >> slot) & 1 == 0 {
                    cost += f64::from(bits.count_ones()) * f64::from(b.half_area());
                }
            }
            if k == 0 {
                root = f64::from(node_box.half_area());
            }
            cost += f64::from(node_box.half_area());
        }
        if root > 0.0 { cost / root } else { 0.0 }
    }

    /// The number of nodes and of leaf children holding 1, 2 and 3 triangles (index =
    /// triangles; index 0 holds the node count), for measuring trees.
    #[cfg(feature = "trav-stats")]
    pub(super) fn leaf_sizes(&self) -> [u64; 4] {
        let mut sizes = [self.nodes.len() as u64, 0, 0, 0];
        for n in &self.nodes {
            for slot in 0..8 {
                let bits = (n.slot_bits >> (4 * slot)) & 0xf;
                if bits != 0 && (n.imask >> slot) & 1 == 0 {
                    sizes[(bits.count_ones() as usize).min(3)] += 1;
                }
            }
        }
        sizes
    }
}

/// Node `n`'s leaf children's boxes: each the union of `leaf_box` over its primitives,
/// widened by [`BOX_MARGIN`]; empty for inner children (filled by [`inner_boxes`]) and
/// empty slots.
fn leaf_boxes(n: &CwBvhNode, leaf_box: &impl Fn(usize) -> Aabb) -> [Aabb; 8] {
    std::array::from_fn(|slot| {
        if n.is_child_empty(slot) || !n.is_leaf(slot) {
            return Aabb::empty();
        }
        let (first, count) = n.child_primitives(slot);
        let b =
            (first..first + count).fold(Aabb::empty(), |acc, k| acc.union(&leaf_box(k as usize)));
        widen(&b)
    })
}

/// Fill the inner children's boxes of node `k` and below (each the union of its node's
/// child boxes, computed first); returns node `k`'s box. The tree is at most obvhs's
/// traversal stack deep (32), so the recursion is shallow.
fn inner_boxes(src: &[CwBvhNode], boxes: &mut [[Aabb; 8]], k: usize) -> Aabb {
    for slot in 0..8 {
        if src[k].imask & (1 << slot) != 0 {
            let child = src[k].child_node_index(slot) as usize;
            boxes[k][slot] = inner_boxes(src, boxes, child);
        }
    }
    boxes[k].iter().fold(Aabb::empty(), |acc, b| acc.union(b))
}

/// One 8-wide node: the child boxes as planes, and obvhs's per-node bits.
#[derive(Clone, Copy, Debug)]
pub(super) struct WideNode {
    /// Child planes: min x, max x, min y, max y, min z, max z, lane = child slot. An empty
    /// slot is obvhs's empty box (min `f32::MAX`, max `f32::MIN`), which no ray meets.
    pub(super) planes: [f32x8; 6],
    /// The bit index of each child slot in obvhs's hit mask before the ray's octant
    /// enters (`CwBvhNode::child_meta` as one little-endian word, low 5 bits per byte).
    index8: u64,
    /// 0x1f in the bytes of inner children: where the octant enters the bit index.
    inner8: u64,
    /// Each child slot's hit bits (`child_meta >> 5`: one per triangle of a leaf, one
    /// for an inner child, none for an empty slot), four bits per slot.
    pub(super) slot_bits: u32,
    /// Index of the first child node.
    pub(super) child_base_idx: u32,
    /// Index of the first primitive of the leaf children.
    pub(super) primitive_base_idx: u32,
    /// Which children are inner nodes.
    pub(super) imask: u8,
}

/// The per-query constants of the ray-box test (see [`BoxRay::new`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct BoxRay {
    /// Scale of each plane: min x, max x, min y, max y, min z, max z (the near plane's
    /// scale for the plane the ray enters a slab by, the far plane's for the other).
    pub(super) scale: [f32x8; 6],
    /// Offset of each plane, in the same order: `t = plane * scale - offset`.
    pub(super) offset: [f32x8; 6],
}

/// The least entry distance of the box test: 0, where obvhs's test has 1e-4 (which skips
/// a box the ray leaves before 1e-4, and with it a triangle hit nearer than that).
pub(super) const BOX_T_MIN: f32 = 0.0;

/// The relative widening of each slab's entry and exit distances (2^-16): far above the
/// rounding of the test (a few units of 2^-24) and of the triangle test's distance.
const REL_MARGIN: f32 = 1.0 / 65536.0;
/// The widening by the size of the origin's term (2^-19 = 32 units of 2^-24 of
/// `origin / direction`): above the rounding of `origin * scale`, of the margin's sum and
/// of the subtraction, and of the triangle test's translation by the origin.
const ABS_MARGIN: f32 = 1.0 / 524_288.0;
/// A widening of every slab by 2^-40 in space: what keeps a slab open along an axis the
/// direction has no component on, for a ray whose origin lies exactly on one of its
/// planes (the exit is then `(plane - origin) * 2^72 = 0` plus this times 2^72 = 2^32).
const SPACE_MARGIN: f32 = 1.0 / 1_099_511_627_776.0;
/// The reciprocal of a direction component below 2^-72 in magnitude (2^72 with its sign;
/// +2^72 for +0): large enough that the slab of a ray this close to parallel to it
/// extends past any distance of interest (2^-72 of tilt over 2^32 of distance is 2^-40,
/// [`SPACE_MARGIN`]), small enough that a plane or an origin up to weft's coordinate
/// limit (1e15 < 2^50) times it stays finite (2^122 < 2^127).
const MAX_RECIPROCAL: f32 = 4_722_366_482_869_645_213_696.0;
/// Leaf boxes are widened by 2^-20 of their largest coordinate magnitude on each axis (16
/// units of 2^-24, less one for the rounding of the widening): the triangle test's
/// rounding of its vertices relative to the origin, which grows with the vertices' size.
const BOX_MARGIN: f32 = 1.0 / 1_048_576.0;

/// A leaf box widened by [`BOX_MARGIN`] of its largest coordinate magnitude per axis.
fn widen(b: &Aabb) -> Aabb {
    let m = b.min.abs().max(b.max.abs()) * BOX_MARGIN;
    Aabb::new(b.min - m, b.max + m)
}

/// The reciprocal of a direction component, `±`[`MAX_RECIPROCAL`] where it would be
/// larger (or infinite).
#[inline(always)]
fn reciprocal(d: Vec3A) -> Vec3A {
    let r = Vec3A::splat(MAX_RECIPROCAL).copysign(d);
    Vec3A::select(
        d.abs().cmpgt(Vec3A::splat(1.0 / MAX_RECIPROCAL)),
        1.0 / d,
        r,
    )
}

impl BoxRay {
    /// The constants for a ray from `o` along `d` (no negative zeros). Per axis with
    /// reciprocal `r` (see [`reciprocal`]) and origin `o`, a plane `b`'s distance
    /// `(b - o) r` is computed as `b s - w`: for the near plane with `s = r (1 - 2^-16)`
    /// and `w = o s + 2^-19 |o s| + 2^-40 |s|`, for the far plane with `s = r (1 + 2^-16)`
    /// and `w = o s - 2^-19 |o s| - 2^-40 |s|`. The rounding of `b s`, `o s`, the margins'
    /// sum and the subtraction is at most about 3 units of 2^-24 of `|o s|` plus one of
    /// `|b s|` and one of the result; the leaf boxes' widening ([`BOX_MARGIN`]) covers the
    /// `|b s|` part and the two margins here the rest: the computed entry is never later
    /// than the exact one (where that is not negative, which the clamp to 0 covers) and
    /// the computed exit never earlier. So a ray whose exact line meets a box in its range
    /// passes the test, with room left for the triangle test's own rounding (a relative
    /// 2^-17 of the distance, some 29 units of 2^-24 of the origin and 15 of the box's
    /// coordinates). The entry is clamped to 0, not to obvhs's 1e-4: a triangle the
    /// watertight test hits nearer than 1e-4 is not skipped.
    #[inline(always)]
    pub(super) fn new(o: Vec3A, d: Vec3A) -> BoxRay {
        let r = reciprocal(d);
        let near = r * (1.0 - REL_MARGIN);
        let far = r * (1.0 + REL_MARGIN);
        let (on, of) = (o * near, o * far);
        let wn = on + (on.abs() * ABS_MARGIN + near.abs() * SPACE_MARGIN);
        let wf = of - (of.abs() * ABS_MARGIN + far.abs() * SPACE_MARGIN);
        // The min plane is the near one where the direction is not negative.
        let neg = r.cmplt(Vec3A::ZERO);
        let (s_min, s_max) = (Vec3A::select(neg, far, near), Vec3A::select(neg, near, far));
        let (w_min, w_max) = (Vec3A::select(neg, wf, wn), Vec3A::select(neg, wn, wf));
        let s = f32x8::splat;
        BoxRay {
            scale: [
                s(s_min.x),
                s(s_max.x),
                s(s_min.y),
                s(s_max.y),
                s(s_min.z),
                s(s_max.z),
            ],
            offset: [
                s(w_min.x),
                s(w_max.x),
                s(w_min.y),
                s(w_max.y),
                s(w_min.z),
                s(w_max.z),
            ],
        }
    }
}

impl WideNode {
    /// obvhs's node `n` with the child boxes `boxes` (slot order).
    fn new(n: &CwBvhNode, boxes: &[Aabb; 8]) -> WideNode {
        let meta8 = u64::from_le_bytes(n.child_meta);
        let plane = |f: fn(&Aabb) -> f32| f32x8::from(boxes.each_ref().map(f));
        WideNode {
            planes: [
                plane(|b| b.min.x),
                plane(|b| b.max.x),
                plane(|b| b.min.y),
                plane(|b| b.max.y),
                plane(|b| b.min.z),
                plane(|b| b.max.z),
            ],
            index8: meta8 & 0x1f1f_1f1f_1f1f_1f1f,
            inner8: (((meta8 & (meta8 << 1)) & 0x1010_1010_1010_1010) >> 4) * 0x1f,
            slot_bits: (0..8).fold(0, |bits, slot| {
                bits | (u32::from(n.child_meta[slot] >> 5) << (4 * slot))
            }),
            child_base_idx: n.child_base_idx,
            primitive_base_idx: n.primitive_base_idx,
            imask: n.imask,
        }
    }

    /// Child `slot`'s box (obvhs's empty box for an empty slot).
    pub(super) fn child_box(&self, slot: usize) -> Aabb {
        let p = self.planes.map(|q| q.to_array()[slot]);
        Aabb::new(Vec3A::new(p[0], p[2], p[4]), Vec3A::new(p[1], p[3], p[5]))
    }

    /// The hit mask of the children for a ray with range end `t_max` and octant code
    /// `oct_inv4` (`octant_inv4` of the ray's direction), in obvhs's bit layout: a child
    /// is hit when the latest entry (at least 0) is not after the earliest exit (at most
    /// `t_max`). Each axis's entry and exit are the smaller and the larger of its two
    /// planes' distances (no per-node choice by the direction's sign; for a box, the
    /// entry plane's distance is the smaller, and an empty slot, which then passes, has no
    /// hit bits). Each lane is a product, a subtraction and `maxps`/`minps`, the same
    /// operations as [`WideNode::hitmask_v3`], so both give the same mask.
    #[inline(always)]
    pub(super) fn hitmask(&self, ray: &BoxRay, t_max: f32, oct_inv4: u32) -> u32 {
        let q = &self.planes;
        let t: [f32x8; 6] = std::array::from_fn(|k| q[k] * ray.scale[k] - ray.offset[k]);
        let near = |a: usize| t[2 * a].fast_min(t[2 * a + 1]);
        let far = |a: usize| t[2 * a].fast_max(t[2 * a + 1]);
        let t0 = near(0)
            .fast_max(near(1).fast_max(near(2)))
            .fast_max(f32x8::splat(BOX_T_MIN));
        let t1 = far(0)
            .fast_min(far(1).fast_min(far(2)))
            .fast_min(f32x8::splat(t_max));
        self.child_bits(t0.cmp_le(t1).move_mask() as u32, oct_inv4)
    }

    /// [`WideNode::hitmask`] in one 256-bit AVX operation per step where the portable
    /// build takes two SSE halves: the same IEEE operations lane for lane (`vmaxps` and
    /// `vminps` select as `maxps` and `minps` do, no fused multiply-add), so the same
    /// mask. To be called inside `simd.vectorize`, where AVX code is generated.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    pub(super) fn hitmask_v3(
        &self,
        simd: pulp::x86::V3,
        ray: &BoxRay,
        t_max: f32,
        oct_inv4: u32,
    ) -> u32 {
        use std::arch::x86_64::_CMP_LE_OS;
        let (t0, t1) = self.entry_exit_v3(simd, ray, t_max);
        let le = simd.avx._mm256_cmp_ps::<_CMP_LE_OS>(t0, t1);
        let lanes = simd.avx2._mm256_and_si256(
            self.shifted_bits_v3(simd, oct_inv4),
            simd.avx._mm256_castps_si256(le),
        );
        or_lanes_v3(simd, lanes)
    }

    /// The latest entry (at least [`BOX_T_MIN`]) and the earliest exit (at most `t_max`)
    /// of each child box, as [`WideNode::hitmask`] computes them.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn entry_exit_v3(
        &self,
        simd: pulp::x86::V3,
        ray: &BoxRay,
        t_max: f32,
    ) -> (std::arch::x86_64::__m256, std::arch::x86_64::__m256) {
        use std::arch::x86_64::__m256;
        let avx = simd.avx;
        // Each plane's distance by an always-inlined function, not `std::array::from_fn`:
        // LLVM may leave that generic call out of line, and its closure is then compiled
        // without AVX, each intrinsic a call (it did in the render loop without splats
        // once unrelated code there changed: the sheet's 2.3 G instructions became 5.1 G).
        #[inline(always)]
        fn plane(simd: pulp::x86::V3, node: &WideNode, ray: &BoxRay, k: usize) -> __m256 {
            let avx = simd.avx;
            avx._mm256_sub_ps(
                avx._mm256_mul_ps(
                    pulp::bytemuck::cast(node.planes[k]),
                    pulp::bytemuck::cast(ray.scale[k]),
                ),
                pulp::bytemuck::cast(ray.offset[k]),
            )
        }
        let t: [__m256; 6] = [
            plane(simd, self, ray, 0),
            plane(simd, self, ray, 1),
            plane(simd, self, ray, 2),
            plane(simd, self, ray, 3),
            plane(simd, self, ray, 4),
            plane(simd, self, ray, 5),
        ];
        let near = |a: usize| avx._mm256_min_ps(t[2 * a], t[2 * a + 1]);
        let far = |a: usize| avx._mm256_max_ps(t[2 * a], t[2 * a + 1]);
        let t0 = avx._mm256_max_ps(
            avx._mm256_max_ps(near(0), avx._mm256_max_ps(near(1), near(2))),
            avx._mm256_set1_ps(BOX_T_MIN),
        );
        let t1 = avx._mm256_min_ps(
            avx._mm256_min_ps(far(0), avx._mm256_min_ps(far(1), far(2))),
            avx._mm256_set1_ps(t_max),
        );
        (t0, t1)
    }

    /// Each slot's child bits shifted to its bit index for a ray of octant code
    /// `oct_inv4`, one lane per slot, in one variable shift for all eight lanes (the bits
    /// of [`WideNode::child_bits`] for the slots hit, before they are or'ed).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn shifted_bits_v3(&self, simd: pulp::x86::V3, oct_inv4: u32) -> std::arch::x86_64::__m256i {
        let (sse2, avx, avx2) = (simd.sse2, simd.avx, simd.avx2);
        // The indices are below 32 already; the mask tells the compiler so, which lets it
        // drop its handling of shift counts of 32 and more (six instructions).
        let index = avx2._mm256_and_si256(
            avx2._mm256_cvtepu8_epi32(sse2._mm_set1_epi64x(self.bit_index8(oct_inv4) as i64)),
            avx._mm256_set1_epi32(0x1f),
        );
        let slot_shift = avx._mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28);
        let bits = avx2._mm256_and_si256(
            avx2._mm256_srlv_epi32(avx._mm256_set1_epi32(self.slot_bits as i32), slot_shift),
            avx._mm256_set1_epi32(0xf),
        );
        avx2._mm256_sllv_epi32(bits, index)
    }

    /// The bit index of each child slot in obvhs's hit mask for a ray of octant code
    /// `oct_inv4`, one byte per slot (`CwBvhNode::get_child_and_index_bits`).
    #[inline(always)]
    pub(super) fn bit_index8(&self, oct_inv4: u32) -> u64 {
        let mut oct_inv8 = u64::from(oct_inv4);
        oct_inv8 |= oct_inv8 << 32;
        self.index8 ^ (oct_inv8 & self.inner8)
    }

    /// obvhs's hit mask from the hit child slots `lanes` (bit `i`: slot `i`).
    #[inline(always)]
    fn child_bits(&self, mut lanes: u32, oct_inv4: u32) -> u32 {
        // obvhs's `CwBvhNode::get_child_and_index_bits`, with what depends only on the
        // node computed at build time: the same bit indices and child bits.
        let bit_index8 = self.bit_index8(oct_inv4);
        let mut mask = 0u32;
        while lanes != 0 {
            let l = lanes.trailing_zeros();
            lanes &= lanes - 1;
            let child_bits = (self.slot_bits >> (4 * l)) & 0xf;
            let bit_index = (bit_index8 >> (8 * l)) as u32 & 0xff;
            mask |= child_bits << bit_index;
        }
        mask
    }
}

/// The or of the eight lanes of `lanes`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn or_lanes_v3(simd: pulp::x86::V3, lanes: std::arch::x86_64::__m256i) -> u32 {
    let (sse2, avx, avx2) = (simd.sse2, simd.avx, simd.avx2);
    let half = sse2._mm_or_si128(
        avx._mm256_castsi256_si128(lanes),
        avx2._mm256_extracti128_si256::<1>(lanes),
    );
    let quarter = sse2._mm_or_si128(half, sse2._mm_shuffle_epi32::<0b0100_1110>(half));
    let one = sse2._mm_or_si128(quarter, sse2._mm_shuffle_epi32::<0b0000_0001>(quarter));
    sse2._mm_cvtsi128_si32(one) as u32
}

#[cfg(test)]
mod tests;
