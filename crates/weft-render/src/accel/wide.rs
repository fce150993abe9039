//! The wide BVH weft traverses: obvhs's compressed 8-wide nodes with their child planes
//! dequantised once at build time, and the ray-node test.

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::ray::Ray as BvhRay;
use wide::{CmpLe, f32x8};

/// obvhs's compressed wide BVH with each node's child planes dequantised ahead of time
/// (obvhs's node test converts its 48 bytes to floats one at a time on every visit).
/// Traversed by `traverse::traverse` (obvhs's `traverse!` written out), which reads
/// `nodes` and each node's `child_base_idx`, `primitive_base_idx` and `imask`.
pub(super) struct WideBvh {
    pub(super) nodes: Vec<WideNode>,
}

impl WideBvh {
    /// The tree's surface-area cost: each node visit costs 1 and each triangle test 1,
    /// weighted by the area of the box that leads to them (a node's box: the union of its
    /// children's planes), over the root's area.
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
                let q = n.q.map(|q| q.to_array()[slot]);
                let lo = Vec3A::new(q[0], q[2], q[4]);
                let hi = Vec3A::new(q[1], q[3], q[5]);
                let b = Aabb::new(n.p + lo * n.extent, n.p + hi * n.extent);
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

/// A `CwBvhNode` with its quantised child planes as floats (exact: they are bytes).
#[derive(Clone, Copy, Debug)]
pub(super) struct WideNode {
    /// Child planes: min x, max x, min y, max y, min z, max z, child slot order.
    pub(super) q: [f32x8; 6],
    /// The node's origin and its quantisation step per axis (`CwBvhNode::compute_extent`).
    pub(super) p: Vec3A,
    /// The quantisation step per axis.
    pub(super) extent: Vec3A,
    /// The bit index of each child slot in obvhs's hit mask before the ray's octant
    /// enters (`CwBvhNode::child_meta` as one little-endian word, low 5 bits per byte).
    index8: u64,
    /// 0x1f in the bytes of inner children: where the octant enters the bit index.
    inner8: u64,
    /// Each child slot's hit bits (`child_meta >> 5`: one per triangle of a leaf, one
    /// for an inner child, none for an empty slot), four bits per slot.
    slot_bits: u32,
    /// Index of the first child node.
    pub(super) child_base_idx: u32,
    /// Index of the first primitive of the leaf children.
    pub(super) primitive_base_idx: u32,
    /// Which children are inner nodes.
    pub(super) imask: u8,
}

/// obvhs's `EPSILON`: the least entry distance of its ray-box test.
const BOX_T_MIN: f32 = 0.0001;

impl WideNode {
    /// The node with its planes dequantised.
    pub(super) fn new(n: &CwBvhNode) -> WideNode {
        let meta8 = u64::from_le_bytes(n.child_meta);
        let f = |q: &[u8; 8]| f32x8::from(q.map(f32::from));
        WideNode {
            q: [
                f(&n.child_min_x),
                f(&n.child_max_x),
                f(&n.child_min_y),
                f(&n.child_max_y),
                f(&n.child_min_z),
                f(&n.child_max_z),
            ],
            p: n.p.into(),
            extent: n.compute_extent(),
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

    /// The child planes in ray order (near plane first on each axis, by the sign of the
    /// direction), and the ray's scale and offset on each axis for this node's frame.
    #[inline(always)]
    fn planes(&self, ray: &BvhRay, oct_inv4: u32) -> ([f32x8; 6], Vec3A, Vec3A) {
        let adj_dir = self.extent * ray.inv_direction;
        let adj_org = (self.p - ray.origin) * ray.inv_direction;
        // The near plane's index from the sign (0 or 1, the far one the other): two
        // loads at computed indices, where selecting between the two loaded 256-bit
        // values by a branch copied them (about 26 instructions per node test).
        let pick = |neg: bool, axis: usize| {
            let n = usize::from(neg);
            (self.q[2 * axis + n], self.q[2 * axis + (n ^ 1)])
        };
        // The signs from the octant code (its bit of an axis is clear where the direction
        // is negative), which the query computed once.
        let (x0, x1) = pick(oct_inv4 & 4 == 0, 0);
        let (y0, y1) = pick(oct_inv4 & 2 == 0, 1);
        let (z0, z1) = pick(oct_inv4 & 1 == 0, 2);
        ([x0, x1, y0, y1, z0, z1], adj_dir, adj_org)
    }

    /// The hit mask of the children for a ray with range end `t_max` and octant code
    /// `oct_inv4` (`octant_inv4` of the ray's direction): the arithmetic of obvhs's
    /// `CwBvhNode::intersect_ray_simd` (the same operations in the same order, with its
    /// `maxps`/`minps` selects), so the same children are hit.
    #[inline(always)]
    pub(super) fn hitmask(&self, ray: &BvhRay, t_max: f32, oct_inv4: u32) -> u32 {
        let ([x0, x1, y0, y1, z0, z1], adj_dir, adj_org) = self.planes(ray, oct_inv4);
        // All eight children at once. `fast_max(a, b)` and `fast_min` are `maxps`/`minps`
        // (b unless a is strictly larger, smaller), and the product and the sum are
        // separate operations (no fused multiply-add), so every lane is the scalar test.
        let (sx, ox) = (f32x8::splat(adj_dir.x), f32x8::splat(adj_org.x));
        let (sy, oy) = (f32x8::splat(adj_dir.y), f32x8::splat(adj_org.y));
        let (sz, oz) = (f32x8::splat(adj_dir.z), f32x8::splat(adj_org.z));
        let tx0 = x0 * sx + ox;
        let tx1 = x1 * sx + ox;
        let ty0 = y0 * sy + oy;
        let ty1 = y1 * sy + oy;
        let tz0 = z0 * sz + oz;
        let tz1 = z1 * sz + oz;
        let t0 = tx0
            .fast_max(ty0.fast_max(tz0))
            .fast_max(f32x8::splat(BOX_T_MIN));
        let t1 = tx1
            .fast_min(ty1.fast_min(tz1))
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
        ray: &BvhRay,
        t_max: f32,
        oct_inv4: u32,
    ) -> u32 {
        use std::arch::x86_64::{__m256, _CMP_LE_OS};
        let (q, adj_dir, adj_org) = self.planes(ray, oct_inv4);
        let q: [__m256; 6] = q.map(pulp::bytemuck::cast);
        let avx = simd.avx;
        let axis = |lo: __m256, hi: __m256, s: f32, o: f32| {
            let (s, o) = (avx._mm256_set1_ps(s), avx._mm256_set1_ps(o));
            (
                avx._mm256_add_ps(avx._mm256_mul_ps(lo, s), o),
                avx._mm256_add_ps(avx._mm256_mul_ps(hi, s), o),
            )
        };
        let (tx0, tx1) = axis(q[0], q[1], adj_dir.x, adj_org.x);
        let (ty0, ty1) = axis(q[2], q[3], adj_dir.y, adj_org.y);
        let (tz0, tz1) = axis(q[4], q[5], adj_dir.z, adj_org.z);
        let t0 = avx._mm256_max_ps(
            avx._mm256_max_ps(tx0, avx._mm256_max_ps(ty0, tz0)),
            avx._mm256_set1_ps(BOX_T_MIN),
        );
        let t1 = avx._mm256_min_ps(
            avx._mm256_min_ps(tx1, avx._mm256_min_ps(ty1, tz1)),
            avx._mm256_set1_ps(t_max),
        );
        let le = avx._mm256_cmp_ps::<_CMP_LE_OS>(t0, t1);
        self.child_bits_v3(simd, le, oct_inv4)
    }

    /// [`WideNode::child_bits`] for the hit lanes `hit` (all ones where hit) in AVX2: each
    /// slot's child bits shifted to its bit index in one variable shift for all eight
    /// lanes, and the lanes or'ed together (the same bits as the scalar loop over the hit
    /// slots, without a branch per slot).
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn child_bits_v3(
        &self,
        simd: pulp::x86::V3,
        hit: std::arch::x86_64::__m256,
        oct_inv4: u32,
    ) -> u32 {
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
        let lanes = avx2._mm256_and_si256(
            avx2._mm256_sllv_epi32(bits, index),
            avx._mm256_castps_si256(hit),
        );
        let half = sse2._mm_or_si128(
            avx._mm256_castsi256_si128(lanes),
            avx2._mm256_extracti128_si256::<1>(lanes),
        );
        let quarter = sse2._mm_or_si128(half, sse2._mm_shuffle_epi32::<0b0100_1110>(half));
        let one = sse2._mm_or_si128(quarter, sse2._mm_shuffle_epi32::<0b0000_0001>(quarter));
        sse2._mm_cvtsi128_si32(one) as u32
    }

    /// The bit index of each child slot in obvhs's hit mask for a ray of octant code
    /// `oct_inv4`, one byte per slot (`CwBvhNode::get_child_and_index_bits`).
    #[inline(always)]
    fn bit_index8(&self, oct_inv4: u32) -> u64 {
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

#[cfg(test)]
mod tests {
    use glam::Vec3;

    use super::*;

    #[test]
    fn hit_masks_are_obvhs_own() {
        // Every node of obvhs's tree over a drape of 3,200 triangles, for 900 rays from
        // all octants: the hit mask of the dequantised node with its bits prepared at
        // build time is obvhs's `CwBvhNode::intersect_ray` (its own SIMD node test).
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 40);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let tree = super::super::build::build(tris.len(), &|i| tris[i], usize::MAX);
        let nodes: Vec<WideNode> = tree.nodes.iter().map(WideNode::new).collect();
        let mut nonzero = 0;
        for i in 0..30 {
            for j in 0..30 {
                let o = Vec3A::new(-1.5 + 0.1 * i as f32, -1.5 + 0.1 * j as f32, 2.0);
                let (a, b) = (i as f32 * 0.41, j as f32 * 0.37);
                let d = Vec3A::new(a.sin(), b.cos(), if (i + j) % 2 == 0 { -1.0 } else { 0.3 });
                let r = BvhRay::new(o, d, 0.0, 3.0 + 0.1 * i as f32);
                let oct = super::super::octant_inv4(r.direction);
                for (n, ours) in tree.nodes.iter().zip(&nodes) {
                    let want = n.intersect_ray(&r, oct);
                    assert_eq!(ours.hitmask(&r, r.tmax, oct), want, "ray {i},{j}");
                    nonzero += usize::from(want != 0);
                }
            }
        }
        assert!(nonzero > 500, "{nonzero} nodes hit");
        // The build-time bits fit the node's padding: still four cache lines.
        assert_eq!(std::mem::size_of::<WideNode>(), 256);
    }
}
