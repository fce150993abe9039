//! The paired query: the closest hit of one ray and the occlusion of another (a path
//! vertex's bounce ray and its light sample's shadow ray) in one traversal loop that
//! steps the two alternately ([`traverse_pair`]), so that one ray's cache misses overlap
//! the other's work. Each query visits the nodes and tests the triangles its single query
//! would, in the same order, with the same arithmetic: the results are
//! [`Bvh::intersect_skipping`]'s and [`Bvh::occluded_skipping`]'s, bit for bit.
//!
//! Compiled only for tests and the feature `ray-sets` (`ray_sets::run_pairs`): in the
//! path loop (a vertex's last shadow ray deferred to the next bounce ray's query, the
//! patch described in docs/performance.md "Round 10") it did not pay.

use glam::Vec3A;

use weft_core::Ray;

use super::traverse::traverse_pair;
use super::triangle::{RayShear, dominant_axis};
use super::wide::{BoxRay, WideBvh};
use super::{AnyHit, Bvh, Closest, NO_INSTANCE, NodeTest, Skip, TriHit, octant_inv4};
use super::{positive_zeros, stats};

impl Bvh {
    /// [`Bvh::intersect_skipping`] of `ray` (skipping leaf slot `skip`) and
    /// [`Bvh::occluded_skipping`] of `shadow` (skipping `shadow_skip`), their traversals
    /// interleaved on CPUs with AVX2 (elsewhere, the two single queries).
    #[inline]
    pub(crate) fn intersect_and_occluded(
        &self,
        ray: &Ray,
        skip: u32,
        shadow: &Ray,
        shadow_skip: u32,
    ) -> (Option<TriHit>, bool) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(simd), Some(bvh)) = (self.v3, self.bvh.as_ref()) {
            let query = PairQuery {
                test: super::Avx2(simd),
                bvh,
                tris: self,
                ray,
                skip: self.skip(skip),
                shadow,
                shadow_skip: self.skip(shadow_skip),
            };
            if let Some(both) = simd.vectorize(query) {
                return both;
            }
        }
        (
            self.intersect_skipping(ray, skip),
            self.occluded_skipping(shadow, shadow_skip),
        )
    }

    /// [`Bvh::intersect_and_occluded`] compiled for AVX-512 (the same AVX2 node test and
    /// arithmetic; the compiler may keep both rays' state in the 32 vector registers) on
    /// CPUs that have it, else [`Bvh::intersect_and_occluded`].
    pub(crate) fn intersect_and_occluded_v4(
        &self,
        ray: &Ray,
        skip: u32,
        shadow: &Ray,
        shadow_skip: u32,
    ) -> (Option<TriHit>, bool) {
        #[cfg(target_arch = "x86_64")]
        if let (Some(simd), Some(bvh)) = (pulp::x86::V4::try_new(), self.bvh.as_ref()) {
            let query = PairQuery {
                test: super::Avx2(*simd),
                bvh,
                tris: self,
                ray,
                skip: self.skip(skip),
                shadow,
                shadow_skip: self.skip(shadow_skip),
            };
            if let Some(both) = simd.vectorize(query) {
                return both;
            }
        }
        self.intersect_and_occluded(ray, skip, shadow, shadow_skip)
    }

    /// The two queries interleaved with the node test `test`; `None` when either ray has
    /// a zero direction (whose single query returns before traversing: the caller runs
    /// the single queries). Compiled once per pair of axis permutations.
    #[inline(always)]
    fn pair(
        &self,
        bvh: &WideBvh,
        ray: &Ray,
        skip: Skip,
        shadow: &Ray,
        shadow_skip: Skip,
        test: impl NodeTest,
    ) -> Option<(Option<TriHit>, bool)> {
        let d = positive_zeros(ray.d);
        let ds = positive_zeros(shadow.d);
        if d == Vec3A::ZERO || ds == Vec3A::ZERO {
            return None;
        }
        let rays = Rays {
            bvh,
            ray,
            d,
            skip,
            shadow,
            ds,
            shadow_skip,
        };
        // (KX, KY, KZ) of the bounce ray, then of the shadow ray: `closest`'s choice.
        Some(match (dominant_axis(d), dominant_axis(ds)) {
            (0, 0) => self.pair_along::<1, 2, 0, 1, 2, 0>(rays, test),
            (0, 1) => self.pair_along::<1, 2, 0, 2, 0, 1>(rays, test),
            (0, _) => self.pair_along::<1, 2, 0, 0, 1, 2>(rays, test),
            (1, 0) => self.pair_along::<2, 0, 1, 1, 2, 0>(rays, test),
            (1, 1) => self.pair_along::<2, 0, 1, 2, 0, 1>(rays, test),
            (1, _) => self.pair_along::<2, 0, 1, 0, 1, 2>(rays, test),
            (_, 0) => self.pair_along::<0, 1, 2, 1, 2, 0>(rays, test),
            (_, 1) => self.pair_along::<0, 1, 2, 2, 0, 1>(rays, test),
            (_, _) => self.pair_along::<0, 1, 2, 0, 1, 2>(rays, test),
        })
    }

    /// [`Bvh::pair`] for the bounce ray's axis permutation `(KX, KY, KZ)` and the shadow
    /// ray's `(SX, SY, SZ)`: `closest_along`'s and `any_hit_along`'s states, traversed
    /// together.
    #[inline(always)]
    fn pair_along<
        const KX: usize,
        const KY: usize,
        const KZ: usize,
        const SX: usize,
        const SY: usize,
        const SZ: usize,
    >(
        &self,
        r: Rays,
        test: impl NodeTest,
    ) -> (Option<TriHit>, bool) {
        let o = Vec3A::from(r.ray.o);
        let os = Vec3A::from(r.shadow.o);
        // Both `Some`: the directions are not zero, so their dominant components are not.
        let (Some(shear), Some(shadow_shear)) = (
            RayShear::<KX, KY, KZ>::new(o, r.d),
            RayShear::<SX, SY, SZ>::new(os, r.ds),
        ) else {
            return (None, false);
        };
        let mut c = Closest {
            test,
            shear,
            t_max: r.ray.t_max,
            ray: BoxRay::new(o, r.d),
            oct: octant_inv4(r.d),
            tris: &self.tris,
            skip: r.skip,
            best: None,
        };
        let mut a = AnyHit {
            test,
            shear: shadow_shear,
            t_max: r.shadow.t_max,
            ray: BoxRay::new(os, r.ds),
            oct: octant_inv4(r.ds),
            tris: &self.tris,
            skip: r.shadow_skip,
            hit: false,
        };
        stats::query(false);
        stats::query(true);
        let (oct_c, oct_a) = (c.oct, a.oct);
        traverse_pair(&r.bvh.nodes, oct_c, &mut c, oct_a, &mut a);
        let hit = c.best.map(|(id, h)| TriHit {
            prim: self.prims[id],
            t: h.t,
            b: h.b,
            instance: NO_INSTANCE,
            slot: id as u32,
        });
        (hit, a.hit)
    }
}

/// The two rays of a paired query and what their queries skip; `d` and `ds` are their
/// directions without negative zeros.
#[derive(Clone, Copy)]
struct Rays<'a> {
    bvh: &'a WideBvh,
    ray: &'a Ray,
    d: Vec3A,
    skip: Skip,
    shadow: &'a Ray,
    ds: Vec3A,
    shadow_skip: Skip,
}

/// A paired query run inside `pulp::x86::V3::vectorize` (AVX2 code generated for it).
#[cfg(target_arch = "x86_64")]
struct PairQuery<'a> {
    test: super::Avx2,
    bvh: &'a WideBvh,
    tris: &'a Bvh,
    ray: &'a Ray,
    skip: Skip,
    shadow: &'a Ray,
    shadow_skip: Skip,
}

#[cfg(target_arch = "x86_64")]
impl pulp::NullaryFnOnce for PairQuery<'_> {
    type Output = Option<(Option<TriHit>, bool)>;

    #[inline(always)]
    fn call(self) -> Self::Output {
        self.tris.pair(
            self.bvh,
            self.ray,
            self.skip,
            self.shadow,
            self.shadow_skip,
            self.test,
        )
    }
}

#[cfg(test)]
mod tests;
