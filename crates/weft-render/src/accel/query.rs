//! The closest-hit and any-hit queries of a [`Bvh`]: the traversal loop with the node
//! test and the leaf-block test of one instruction set ([`Kernels`]: portable, or AVX2
//! inside `pulp::x86::V3::vectorize`).

use glam::Vec3A;
use obvhs::ray::Ray as BvhRay;

use weft_core::Ray;

use super::blocks::{LANES, TriBlock};
use super::traverse::{Visitor, highest_bit, traverse};
use super::triangle::{RayShear, TriangleIntersection};
use super::wide::WideNode;
use super::{Bvh, NO_INSTANCE, TriHit, octant_inv4, positive_zeros, stats, triangle8};

/// The node test and the block tests a query runs.
pub(super) trait Kernels: Copy {
    /// The node's hit mask (`WideNode::hitmask`).
    fn node(self, node: &WideNode, r: &BvhRay, t_max: f32, oct: u32) -> u32;
    /// The nearest hit among the lanes `lanes` of a block, tested from the highest down.
    fn closest(
        self,
        r: &RayShear,
        t_max: f32,
        b: &TriBlock,
        lanes: u32,
    ) -> Option<(u32, TriangleIntersection)>;
    /// Whether any of the lanes `lanes` of a block is hit.
    fn any(self, r: &RayShear, t_max: f32, b: &TriBlock, lanes: u32) -> bool;
}

/// The portable kernels (`wide`'s SSE node test, the scalar triangle test).
#[derive(Clone, Copy)]
pub(super) struct Portable;

impl Kernels for Portable {
    #[inline(always)]
    fn node(self, node: &WideNode, r: &BvhRay, t_max: f32, oct: u32) -> u32 {
        node.hitmask(r, t_max, oct)
    }

    #[inline(always)]
    fn closest(
        self,
        r: &RayShear,
        t_max: f32,
        b: &TriBlock,
        lanes: u32,
    ) -> Option<(u32, TriangleIntersection)> {
        triangle8::closest_portable(r, t_max, b, lanes)
    }

    #[inline(always)]
    fn any(self, r: &RayShear, t_max: f32, b: &TriBlock, lanes: u32) -> bool {
        triangle8::any_portable(r, t_max, b, lanes)
    }
}

/// The AVX2 kernels: to be run inside `simd.vectorize`.
#[cfg(target_arch = "x86_64")]
impl Kernels for pulp::x86::V3 {
    #[inline(always)]
    fn node(self, node: &WideNode, r: &BvhRay, t_max: f32, oct: u32) -> u32 {
        node.hitmask_v3(self, r, t_max, oct)
    }

    #[inline(always)]
    fn closest(
        self,
        r: &RayShear,
        t_max: f32,
        b: &TriBlock,
        lanes: u32,
    ) -> Option<(u32, TriangleIntersection)> {
        triangle8::closest_v3(self, r, t_max, b, lanes)
    }

    #[inline(always)]
    fn any(self, r: &RayShear, t_max: f32, b: &TriBlock, lanes: u32) -> bool {
        triangle8::any_v3(self, r, t_max, b, lanes)
    }
}

/// The next block of a node's hit mask `mask` (from the node's first slot `base`), the
/// highest first as the mask's bits: its index and lanes, with `mask` cleared of them.
/// (A loop over this rather than a closure per block: see [`Visitor`].)
#[inline(always)]
fn next_block(base: u32, mask: &mut u32) -> (usize, u32) {
    let k = highest_bit(*mask) / LANES as u32;
    let lanes = *mask >> (k * LANES as u32);
    *mask &= !(u32::MAX << (k * LANES as u32));
    (base as usize / LANES + k as usize, lanes)
}

/// The closest-hit traversal's state.
struct Closest<'a, K> {
    k: K,
    blocks: &'a [TriBlock],
    r: BvhRay,
    shear: RayShear,
    oct: u32,
    t_max: f32,
    /// The slot and the hit of the nearest hit so far.
    best: Option<(usize, TriangleIntersection)>,
}

impl<K: Kernels> Visitor for Closest<'_, K> {
    #[inline(always)]
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        stats::node(false);
        self.k.node(node, &self.r, self.t_max, self.oct)
    }

    #[inline(always)]
    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        let mut mask = mask;
        while mask != 0 {
            let (b, lanes) = next_block(base, &mut mask);
            stats::block(false, lanes);
            if let Some((l, h)) = self
                .k
                .closest(&self.shear, self.t_max, &self.blocks[b], lanes)
            {
                self.best = Some((b * LANES + l as usize, h));
                self.t_max = h.t;
            }
        }
        false
    }
}

/// The any-hit traversal's state.
struct Any<'a, K> {
    k: K,
    blocks: &'a [TriBlock],
    r: BvhRay,
    shear: RayShear,
    oct: u32,
    hit: bool,
}

impl<K: Kernels> Visitor for Any<'_, K> {
    #[inline(always)]
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        stats::node(true);
        self.k.node(node, &self.r, self.r.tmax, self.oct)
    }

    #[inline(always)]
    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        let mut mask = mask;
        while mask != 0 {
            let (b, lanes) = next_block(base, &mut mask);
            stats::block(true, lanes);
            if self.k.any(&self.shear, self.r.tmax, &self.blocks[b], lanes) {
                self.hit = true;
                return true;
            }
        }
        false
    }
}

/// The closest hit with `t < ray.t_max`: obvhs's closest-hit traversal
/// (`CwBvh::ray_traverse`) over our node layout, the same nodes and triangles in the same
/// order, so the same hit.
#[inline(always)]
pub(super) fn closest(bvh: &Bvh, nodes: &[WideNode], ray: &Ray, k: impl Kernels) -> Option<TriHit> {
    let o = Vec3A::from(ray.o);
    let d = positive_zeros(ray.d);
    let r = BvhRay::new(o, d, 0.0, ray.t_max);
    let mut v = Closest {
        k,
        blocks: &bvh.leaves.blocks,
        shear: RayShear::new(o, d)?,
        oct: octant_inv4(d),
        t_max: r.tmax,
        r,
        best: None,
    };
    stats::query(false);
    traverse(nodes, v.oct, &mut v);
    v.best.map(|(slot, h)| TriHit {
        prim: bvh.leaves.prims[slot],
        t: h.t,
        b: h.b,
        instance: NO_INSTANCE,
    })
}

/// Whether any triangle blocks the ray before `ray.t_max`: the first hit found ends the
/// traversal (obvhs's `CwBvh::ray_traverse_miss`).
#[inline(always)]
pub(super) fn any_hit(bvh: &Bvh, nodes: &[WideNode], ray: &Ray, k: impl Kernels) -> bool {
    let o = Vec3A::from(ray.o);
    let d = positive_zeros(ray.d);
    let Some(shear) = RayShear::new(o, d) else {
        return false;
    };
    let mut v = Any {
        k,
        blocks: &bvh.leaves.blocks,
        r: BvhRay::new(o, d, 0.0, ray.t_max),
        shear,
        oct: octant_inv4(d),
        hit: false,
    };
    stats::query(true);
    traverse(nodes, v.oct, &mut v);
    v.hit
}

/// A query run inside `pulp::x86::V3::vectorize` (AVX2 code generated for it, on CPUs
/// that have it): the closest hit, or (`any`) any hit as `Some` of an arbitrary hit.
#[cfg(target_arch = "x86_64")]
pub(super) struct Query<'a> {
    pub(super) simd: pulp::x86::V3,
    pub(super) bvh: &'a Bvh,
    pub(super) nodes: &'a [WideNode],
    pub(super) ray: &'a Ray,
    pub(super) any: bool,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Query<'_> {
    type Output = Option<TriHit>;

    #[inline(always)]
    fn call(self) -> Option<TriHit> {
        if self.any {
            any_hit(self.bvh, self.nodes, self.ray, self.simd).then_some(TriHit {
                prim: 0,
                t: 0.0,
                b: [0.0; 3],
                instance: NO_INSTANCE,
            })
        } else {
            closest(self.bvh, self.nodes, self.ray, self.simd)
        }
    }
}
