//! Ray-scene intersection: a compressed wide BVH (CWBVH, from the `obvhs` crate) over all
//! triangles of the scene, with our own watertight ray-triangle test.
//!
//! Why obvhs: it is the maintained Rust BVH crate with a fast builder (PLOC with
//! reinsertion), an 8-wide compressed node layout (80 bytes per node) and SIMD CPU
//! traversal, and it works on glam types, which we use everywhere. We traverse its tree
//! with its algorithm written out (`traverse`), and the triangle test (watertight, with
//! pbrt-v4's conservative error bounds) is ours. On CPUs with AVX2 each query runs in
//! AVX2 code (`pulp::x86::V3::vectorize`, one dispatch per query); the results are the
//! portable code's, bit for bit.
//!
//! Modules: `build` (the tree, in parallel for large meshes), `median` (the fallback
//! builder where PLOC degrades), `wide` (the node layout and the ray-node test),
//! `traverse` (the traversal loop), `triangle` (the ray-triangle test), `instances` (the
//! top level of instancing: a tree over placed copies of groups, each group with its own
//! [`Bvh`]), `leaving` (the surface a ray leaves, whose triangle test a query skips),
//! `twins` (the other half of a flat quad, skipped with it), `pair` (a closest-hit and an
//! occlusion query traversed together, their steps alternated; for measurements only).

use std::time::{Duration, Instant};

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use rayon::prelude::*;

use weft_core::Ray;

use traverse::{Visitor, slots, traverse};
use triangle::{RayShear, TriRecord, TriangleIntersection, dominant_axis};
use wide::{BoxRay, WideBvh, WideNode};

mod build;
mod instances;
mod leaving;
mod median;
// The paired query (a closest hit and an occlusion, traversals interleaved): measured in the
// path loop and by the ray sets (docs/performance.md, "Round 10"); the renderer does not
// use it (it did not pay).
#[cfg(any(test, feature = "ray-sets"))]
mod pair;
// Packet queries: measured against the single-ray ones by the ray sets (docs/performance.md,
// "Packets"); the renderer does not use them (its camera rays in packets did not pay).
#[cfg(any(test, feature = "ray-sets"))]
mod packet;
mod stats;
mod traverse;
mod triangle;
mod twins;
mod wide;

pub(crate) use instances::{GroupAccel, Instance, Instances};
pub(crate) use leaving::Leaving;
#[cfg(any(test, feature = "ray-sets"))]
pub(crate) use packet::{PacketScratch, PacketWidth};
#[cfg(feature = "trav-stats")]
pub use stats::{Outcome, TravStats, trav_stats};

/// [`TriHit::instance`] of a hit on the scene's own triangles (not in an instance).
pub const NO_INSTANCE: u32 = u32::MAX;

/// The closest hit along a ray.
#[derive(Clone, Copy, Debug)]
pub struct TriHit {
    /// Global triangle index.
    pub prim: u32,
    /// Parametric distance.
    pub t: f32,
    /// Barycentric coordinates of the hit (b0 + b1 + b2 = 1).
    pub b: [f32; 3],
    /// The instance whose group holds the triangle (its point and normals are in the
    /// group's space), or [`NO_INSTANCE`].
    pub instance: u32,
    /// The triangle's leaf slot in the BVH that found it (for [`Leaving`]).
    pub slot: u32,
}

/// The direction with -0.0 components turned into +0.0. obvhs's traversal takes the
/// ray octant from the sign of each component but inverts -0.0 to -1/eps, so an
/// axis-aligned direction with a negative zero (`-Vec3::Z` is (-0, -0, -1)) misses
/// boxes it passes through; `x + 0.0` maps -0.0 to +0.0 and leaves all else alone.
#[inline]
fn positive_zeros(d: Vec3) -> Vec3A {
    Vec3A::from(d) + Vec3A::ZERO
}

/// Bounding volume hierarchy over the scene's triangles.
pub struct Bvh {
    bvh: Option<WideBvh>,
    tris: Vec<TriRecord>,
    /// The global triangle index of each of `tris` (read only for the closest hit).
    prims: Vec<u32>,
    /// The twin of each of `tris` (`twins`: the slot of the triangle of its leaf group in
    /// its plane exactly, sharing an edge, or [`Leaving::NO_SLOT`]), skipped with it.
    twins: Vec<u32>,
    /// Wall-clock time the build took (triangle setup included).
    pub build_time: Duration,
    /// The AVX2 token when this CPU has it: queries then run in AVX2 code (one dispatch
    /// per query, not per node).
    #[cfg(target_arch = "x86_64")]
    v3: Option<pulp::x86::V3>,
}

impl Bvh {
    /// Build over world-space triangles; `tris[i]` is global triangle `i`.
    pub fn build(triangles: &[[Vec3; 3]]) -> Bvh {
        Bvh::build_with(triangles.len(), |i| triangles[i])
    }

    /// Build over `count` triangles, `corners(i)` giving global triangle `i`'s corners
    /// (read from the scene's own vertices and triangles, so no copy of the mesh is
    /// made for the build).
    pub(crate) fn build_with(count: usize, corners: impl Fn(usize) -> [Vec3; 3] + Sync) -> Bvh {
        Bvh::build_grouped(count, &corners, build::PARALLEL_MIN)
    }

    /// [`Bvh::build_with`], in parallel groups from `parallel_min` triangles on.
    fn build_grouped(
        count: usize,
        corners: &(impl Fn(usize) -> [Vec3; 3] + Sync),
        parallel_min: usize,
    ) -> Bvh {
        let start = Instant::now();
        if count == 0 {
            return Bvh {
                bvh: None,
                tris: Vec::new(),
                prims: Vec::new(),
                twins: Vec::new(),
                build_time: start.elapsed(),
                #[cfg(target_arch = "x86_64")]
                v3: None,
            };
        }
        let tree = build::build(count, corners, parallel_min);
        // Triangles in leaf order, so a leaf's triangles are adjacent in memory.
        let tris: Vec<TriRecord> = tree
            .primitive_indices
            .par_iter()
            .map(|&i| TriRecord {
                p: corners(i as usize).map(|v| v.to_array()),
            })
            .collect();
        // The child boxes exactly: the bounds of the leaves' triangles.
        let wide = WideBvh::new(&tree.nodes, |k| {
            let p = tris[k].p.map(Vec3A::from_array);
            Aabb::from_points(&p)
        });
        let twins = twins::twins(&tree.nodes, &tris);
        drop(tree.nodes);
        Bvh {
            bvh: Some(wide),
            tris,
            twins,
            prims: tree.primitive_indices,
            build_time: start.elapsed(),
            #[cfg(target_arch = "x86_64")]
            v3: pulp::x86::V3::try_new(),
        }
    }

    /// The same tree with every global triangle index shifted by `base` (a group's
    /// triangles, built from 0, placed after the scene's own).
    pub(crate) fn offset_prims(mut self, base: u32) -> Bvh {
        self.prims.iter_mut().for_each(|p| *p += base);
        self
    }

    /// The corners of the triangle in leaf slot `slot` ([`TriHit::slot`] of a hit this
    /// tree found), the values the triangle test read: the ones it was built from.
    #[inline(always)]
    pub(crate) fn slot_corners(&self, slot: u32) -> [Vec3; 3] {
        self.tris[slot as usize].p.map(Vec3::from_array)
    }

    /// The slots a query skipping leaf slot `slot` does not test: it and its twin.
    #[inline(always)]
    fn skip(&self, slot: u32) -> Skip {
        Skip {
            slot,
            twin: self
                .twins
                .get(slot as usize)
                .copied()
                .unwrap_or(Leaving::NO_SLOT),
        }
    }

    /// The surface-area cost of the tree (node visits and triangle tests, each costing 1,
    /// weighted by the area of the box leading to them, over the root's area); 0 when
    /// empty. For comparing builders: lower is a tree that rays cross with less work.
    pub fn sah_cost(&self) -> f64 {
        self.bvh.as_ref().map_or(0.0, WideBvh::sah_cost)
    }

    /// The number of nodes (index 0) and of leaf children with 1, 2 and 3 triangles
    /// (indices 1 to 3); zeros when empty.
    #[cfg(feature = "trav-stats")]
    pub fn leaf_sizes(&self) -> [u64; 4] {
        self.bvh.as_ref().map_or([0; 4], WideBvh::leaf_sizes)
    }

    /// Bytes held by the BVH nodes and the reordered triangles.
    pub fn memory_bytes(&self) -> usize {
        let nodes = self
            .bvh
            .as_ref()
            .map_or(0, |b| b.nodes.len() * std::mem::size_of::<WideNode>());
        nodes + self.tris.len() * (std::mem::size_of::<TriRecord>() + 8)
    }

    /// The closest hit with `t < ray.t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<TriHit> {
        self.intersect_skipping(ray, Leaving::NO_SLOT)
    }

    /// [`Bvh::intersect`] without testing the triangle in leaf slot `skip` (the surface
    /// the ray leaves, [`Leaving`]; [`Leaving::NO_SLOT`]: none).
    #[inline]
    pub(crate) fn intersect_skipping(&self, ray: &Ray, skip: u32) -> Option<TriHit> {
        let skip = self.skip(skip);
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.v3 {
            let bvh = self.bvh.as_ref()?;
            return simd.vectorize(Query {
                test: Avx2(simd),
                bvh,
                tris: self,
                ray,
                skip,
                any: false,
            });
        }
        self.intersect_portable(ray, skip)
    }

    /// [`Bvh::intersect`] without AVX2 (out of line, so that the AVX2 path's caller stays
    /// a check and a call).
    #[inline(never)]
    fn intersect_portable(&self, ray: &Ray, skip: Skip) -> Option<TriHit> {
        self.closest(self.bvh.as_ref()?, ray, skip, Portable)
    }

    /// Whether anything blocks the ray before `ray.t_max`.
    #[inline]
    pub fn occluded(&self, ray: &Ray) -> bool {
        self.occluded_skipping(ray, Leaving::NO_SLOT)
    }

    /// [`Bvh::occluded`] without testing the triangle in leaf slot `skip`.
    #[inline]
    pub(crate) fn occluded_skipping(&self, ray: &Ray, skip: u32) -> bool {
        let skip = self.skip(skip);
        #[cfg(target_arch = "x86_64")]
        if let Some(simd) = self.v3 {
            let Some(bvh) = self.bvh.as_ref() else {
                return false;
            };
            return simd
                .vectorize(Query {
                    test: Avx2(simd),
                    bvh,
                    tris: self,
                    ray,
                    skip,
                    any: true,
                })
                .is_some();
        }
        self.occluded_portable(ray, skip)
    }

    /// [`Bvh::occluded`] without AVX2.
    #[inline(never)]
    fn occluded_portable(&self, ray: &Ray, skip: Skip) -> bool {
        self.bvh
            .as_ref()
            .is_some_and(|bvh| self.any_hit(bvh, ray, skip, Portable))
    }

    /// The closest hit, with the node test `test`: obvhs's closest-hit traversal
    /// (`CwBvh::ray_traverse`) over our node layout, the same nodes and triangles in the
    /// same order, so the same hit. Compiled once per axis permutation of the triangle
    /// test (the ray's dominant axis), chosen here once per query.
    #[inline(always)]
    fn closest(&self, bvh: &WideBvh, ray: &Ray, skip: Skip, test: impl NodeTest) -> Option<TriHit> {
        let d = positive_zeros(ray.d);
        match dominant_axis(d) {
            0 => self.closest_along::<1, 2, 0>(bvh, ray, d, skip, test),
            1 => self.closest_along::<2, 0, 1>(bvh, ray, d, skip, test),
            _ => self.closest_along::<0, 1, 2>(bvh, ray, d, skip, test),
        }
    }

    /// [`Bvh::closest`] for the axis permutation `(KX, KY, KZ)`; `d` is the direction
    /// without negative zeros.
    #[inline(always)]
    fn closest_along<const KX: usize, const KY: usize, const KZ: usize>(
        &self,
        bvh: &WideBvh,
        ray: &Ray,
        d: Vec3A,
        skip: Skip,
        test: impl NodeTest,
    ) -> Option<TriHit> {
        let o = Vec3A::from(ray.o);
        let mut v = Closest {
            test,
            shear: RayShear::<KX, KY, KZ>::new(o, d)?,
            t_max: ray.t_max,
            ray: BoxRay::new(o, d),
            oct: octant_inv4(d),
            tris: &self.tris,
            skip,
            best: None,
        };
        stats::query(false);
        traverse(&bvh.nodes, v.oct, &mut v);
        v.best.map(|(id, h)| TriHit {
            prim: self.prims[id],
            t: h.t,
            b: h.b,
            instance: NO_INSTANCE,
            slot: id as u32,
        })
    }

    /// Whether any triangle blocks the ray, with the node test `test`: the first hit
    /// found ends the traversal (obvhs's `CwBvh::ray_traverse_miss`). Compiled once per
    /// axis permutation, as [`Bvh::closest`].
    #[inline(always)]
    fn any_hit(&self, bvh: &WideBvh, ray: &Ray, skip: Skip, test: impl NodeTest) -> bool {
        let d = positive_zeros(ray.d);
        match dominant_axis(d) {
            0 => self.any_hit_along::<1, 2, 0>(bvh, ray, d, skip, test),
            1 => self.any_hit_along::<2, 0, 1>(bvh, ray, d, skip, test),
            _ => self.any_hit_along::<0, 1, 2>(bvh, ray, d, skip, test),
        }
    }

    /// [`Bvh::any_hit`] for the axis permutation `(KX, KY, KZ)`.
    #[inline(always)]
    fn any_hit_along<const KX: usize, const KY: usize, const KZ: usize>(
        &self,
        bvh: &WideBvh,
        ray: &Ray,
        d: Vec3A,
        skip: Skip,
        test: impl NodeTest,
    ) -> bool {
        let o = Vec3A::from(ray.o);
        let Some(shear) = RayShear::<KX, KY, KZ>::new(o, d) else {
            return false;
        };
        let mut v = AnyHit {
            test,
            shear,
            t_max: ray.t_max,
            ray: BoxRay::new(o, d),
            oct: octant_inv4(d),
            tris: &self.tris,
            skip,
            hit: false,
        };
        stats::query(true);
        traverse(&bvh.nodes, v.oct, &mut v);
        v.hit
    }
}

/// The two leaf slots a query does not test: the triangle the ray leaves ([`Leaving`])
/// and its twin (`twins`), each [`Leaving::NO_SLOT`] for none.
#[derive(Clone, Copy, Debug)]
struct Skip {
    slot: u32,
    twin: u32,
}

impl Skip {
    /// Nothing skipped.
    #[cfg(any(test, feature = "ray-sets"))]
    const NONE: Skip = Skip {
        slot: Leaving::NO_SLOT,
        twin: Leaving::NO_SLOT,
    };

    /// Whether slot `id` is not tested (for the packets, which test a triangle's rays one
    /// by one).
    #[cfg(any(test, feature = "ray-sets"))]
    #[inline(always)]
    fn skips(self, id: u32) -> bool {
        id == self.slot || id == self.twin
    }

    /// A leaf's hit mask (bit `i`: slot `base + i`) without the skipped slots' bits:
    /// once per leaf instead of a comparison per triangle.
    #[inline(always)]
    fn clear(self, base: u32, mask: u32) -> u32 {
        let bit = |s: u32| 1u32.checked_shl(s.wrapping_sub(base)).unwrap_or(0);
        mask & !(bit(self.slot) | bit(self.twin))
    }
}

/// The ray-node test of a query: portable, or in AVX2 (to be run inside
/// `pulp::x86::V3::vectorize`). A trait with an always-inlined method rather than a
/// closure (see [`Visitor`]).
trait NodeTest: Copy {
    /// The hit mask of `node`'s children for `ray` with range end `t_max`.
    fn hitmask(self, node: &WideNode, ray: &BoxRay, t_max: f32, oct_inv4: u32) -> u32;
}

/// [`WideNode::hitmask`].
#[derive(Clone, Copy)]
struct Portable;

impl NodeTest for Portable {
    #[inline(always)]
    fn hitmask(self, node: &WideNode, ray: &BoxRay, t_max: f32, oct_inv4: u32) -> u32 {
        node.hitmask(ray, t_max, oct_inv4)
    }
}

/// [`WideNode::hitmask_v3`].
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx2(pulp::x86::V3);

#[cfg(target_arch = "x86_64")]
impl NodeTest for Avx2 {
    #[inline(always)]
    fn hitmask(self, node: &WideNode, ray: &BoxRay, t_max: f32, oct_inv4: u32) -> u32 {
        node.hitmask_v3(self.0, ray, t_max, oct_inv4)
    }
}

/// A closest-hit query's state: the range end shrinks to each hit found.
struct Closest<'a, N, const KX: usize, const KY: usize, const KZ: usize> {
    test: N,
    ray: BoxRay,
    shear: RayShear<KX, KY, KZ>,
    t_max: f32,
    oct: u32,
    tris: &'a [TriRecord],
    /// The leaf slots not tested ([`Leaving`] and its twin).
    skip: Skip,
    /// The leaf slot and the intersection of the nearest hit so far.
    best: Option<(usize, TriangleIntersection)>,
}

impl<N: NodeTest, const KX: usize, const KY: usize, const KZ: usize> Visitor
    for Closest<'_, N, KX, KY, KZ>
{
    #[inline(always)]
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        stats::node(false);
        self.test.hitmask(node, &self.ray, self.t_max, self.oct)
    }

    #[inline(always)]
    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        for slot in slots(base, self.skip.clear(base, mask)) {
            stats::triangle(false);
            let id = slot as usize;
            if let Some(h) = self.shear.intersect(self.t_max, &self.tris[id].p) {
                self.best = Some((id, h));
                self.t_max = h.t;
            }
        }
        false
    }
}

/// An occlusion query's state.
struct AnyHit<'a, N, const KX: usize, const KY: usize, const KZ: usize> {
    test: N,
    ray: BoxRay,
    t_max: f32,
    shear: RayShear<KX, KY, KZ>,
    oct: u32,
    tris: &'a [TriRecord],
    /// The leaf slots not tested ([`Leaving`] and its twin).
    skip: Skip,
    hit: bool,
}

impl<N: NodeTest, const KX: usize, const KY: usize, const KZ: usize> Visitor
    for AnyHit<'_, N, KX, KY, KZ>
{
    #[inline(always)]
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        stats::node(true);
        self.test.hitmask(node, &self.ray, self.t_max, self.oct)
    }

    #[inline(always)]
    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        for slot in slots(base, self.skip.clear(base, mask)) {
            stats::triangle(true);
            let p = &self.tris[slot as usize].p;
            if self.shear.intersect(self.t_max, p).is_some() {
                self.hit = true;
                return true;
            }
        }
        false
    }
}

/// obvhs's `ray_get_octant_inv4`: for each axis the direction is not negative on, its bit
/// in every byte (x 4, y 2, z 1).
#[inline(always)]
fn octant_inv4(d: Vec3A) -> u32 {
    // Indexed by the lanes with `d < 0` (bit 0 x, 1 y, 2 z): one comparison of all three
    // components and a table, instead of three compares and selects.
    const OCTANT: [u32; 8] = {
        let mut t = [0; 8];
        let mut neg = 0;
        while neg < 8 {
            let x = if neg & 1 == 0 { 0x0404_0404 } else { 0 };
            let y = if neg & 2 == 0 { 0x0202_0202 } else { 0 };
            let z = if neg & 4 == 0 { 0x0101_0101 } else { 0 };
            t[neg] = x | y | z;
            neg += 1;
        }
        t
    };
    OCTANT[(d.cmplt(Vec3A::ZERO).bitmask() & 7) as usize]
}

/// A query run inside `pulp::x86::V3::vectorize` (AVX2 code generated for it, on CPUs
/// that have it): the closest hit, or (`any`) any hit as `Some` of an arbitrary hit.
#[cfg(target_arch = "x86_64")]
struct Query<'a> {
    test: Avx2,
    bvh: &'a WideBvh,
    tris: &'a Bvh,
    ray: &'a Ray,
    skip: Skip,
    any: bool,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for Query<'_> {
    type Output = Option<TriHit>;

    #[inline(always)]
    fn call(self) -> Option<TriHit> {
        if self.any {
            let hit = self.tris.any_hit(self.bvh, self.ray, self.skip, self.test);
            hit.then_some(TriHit {
                prim: 0,
                t: 0.0,
                b: [0.0; 3],
                instance: NO_INSTANCE,
                slot: 0,
            })
        } else {
            self.tris.closest(self.bvh, self.ray, self.skip, self.test)
        }
    }
}

#[cfg(test)]
mod test_rays;
#[cfg(test)]
mod tests;
