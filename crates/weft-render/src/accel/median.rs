//! A fallback BVH2 builder for inputs on which obvhs's PLOC builder degrades: many
//! triangles whose bounding boxes share one centroid, or overlap nearly all alike.
//!
//! PLOC sorts primitives by the Morton code of their box centroids and merges a node with
//! its neighbour only when both pick each other as the cheapest merge. Boxes with one
//! centroid get one Morton code, and when their merge costs tie, every node of the run
//! picks a neighbour on the same side (obvhs keeps the last of equal costs), so a pass
//! over all nodes merges one pair per run: k such triangles take about k passes, a
//! quadratic build (30,000 copies of a triangle: 26 s; 200,000 did not finish) and a
//! tree as deep as the run. Here instead: a median split on the longest axis of the
//! centroid bounds, by index where all centroids coincide, so the depth is log2(n) and
//! the build O(n log n).

use std::collections::HashMap;
use std::hash::{BuildHasherDefault, Hasher};

use glam::Vec3A;
use obvhs::aabb::Aabb;
use obvhs::bvh2::{Bvh2, node::Bvh2Node};

/// Above this many triangles with one box centroid, `Bvh::build` uses [`build`]: PLOC's
/// extra passes grow with the largest such group, and up to 64 cost little (a quad's two
/// triangles share their box, so small groups are common in ordinary meshes, whose BVH
/// stays PLOC's).
pub const MAX_SHARED_CENTROID: usize = 64;

/// Above this ratio of the summed half areas of the boxes to the half area of their
/// union, `Bvh::build` uses [`build`]: boxes that overlap this much (a 65,535-corner
/// polygon fanned from one corner: every box holds that corner, ratio about 13,000) make
/// many nodes choose the same cheapest partner in PLOC, one merge per pass again. A
/// mesh of small triangles sums to a few times its bounding box (the Cornell box: below
/// 10; printed by the test of this module), so ordinary meshes stay with PLOC.
pub const MAX_OVERLAP: f64 = 4096.0;

/// The summed half areas of `boxes` over the half area of their union (0 for a
/// flat or point-like union).
pub fn overlap(boxes: &[Aabb]) -> f64 {
    let mut union = Aabb::empty();
    let mut sum = 0.0f64;
    for b in boxes {
        union = union.union(b);
        sum += f64::from(b.half_area());
    }
    let total = f64::from(union.half_area());
    if total > 0.0 { sum / total } else { 0.0 }
}

/// The size of the largest group of boxes with bit-identical centroids.
///
/// Counted in a hash map keyed by the centroid's bits (it was a sort of all the keys:
/// 9% of the 1M-triangle sheet's build, counted by callgrind, for a check that almost
/// always passes).
pub fn largest_shared_centroid(boxes: &[Aabb]) -> usize {
    let mut counts: HashMap<u128, u32, BuildHasherDefault<CentroidHasher>> =
        HashMap::with_capacity_and_hasher(boxes.len(), BuildHasherDefault::default());
    for b in boxes {
        let c = b.min + b.max;
        let key = u128::from(c.x.to_bits())
            | (u128::from(c.y.to_bits()) << 32)
            | (u128::from(c.z.to_bits()) << 64);
        *counts.entry(key).or_insert(0) += 1;
    }
    counts.values().max().map_or(0, |&k| k as usize)
}

/// The hash of a centroid key: its two halves folded and mixed by splitmix64's
/// finaliser (the map's buckets and control bytes use the low and the high bits).
#[derive(Default)]
struct CentroidHasher(u64);

impl Hasher for CentroidHasher {
    fn write(&mut self, bytes: &[u8]) {
        // Only `write_u128` is used; any other key is hashed byte by byte (FNV-1a).
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn write_u128(&mut self, v: u128) {
        let mut x = (v as u64) ^ ((v >> 64) as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        x = (x ^ (x >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x = (x ^ (x >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        self.0 = x ^ (x >> 31);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// Orders `range` (indices of boxes, at least two) so that its first half holds the
/// boxes whose centroids (`center(i)`, as `Aabb::center` gives them) are lowest on the
/// longest axis of the centroids' bounds (ties by index, so the order does not depend on
/// the selection's internals; by index alone where all centroids coincide), and returns
/// the size of that half.
pub fn order_by_median(center: impl Fn(u32) -> Vec3A, range: &mut [u32]) -> usize {
    let centroids = range.iter().fold(Aabb::empty(), |mut c, &i| {
        c.extend(center(i));
        c
    });
    let half = range.len() / 2;
    if centroids.diagonal().max_element() > 0.0 {
        let axis = centroids.largest_axis();
        range.select_nth_unstable_by(half, |&a, &b| {
            let (ca, cb) = (center(a)[axis], center(b)[axis]);
            ca.total_cmp(&cb).then(a.cmp(&b))
        });
    }
    half
}

/// A BVH2 over `boxes` (one primitive per leaf, `primitive_indices` in leaf order) by
/// median splits; `boxes` is not empty.
pub fn build(boxes: &[Aabb]) -> Bvh2 {
    let mut indices: Vec<u32> = (0..boxes.len() as u32).collect();
    let mut nodes = vec![Bvh2Node::default(); 2 * boxes.len() - 1];
    let mut next = 1;
    // (node, first primitive, primitive count): an explicit stack, depth log2(n).
    let mut stack = vec![(0usize, 0usize, boxes.len())];
    while let Some((node, first, count)) = stack.pop() {
        let range = &mut indices[first..first + count];
        let bounds = range
            .iter()
            .fold(Aabb::empty(), |u, &i| u.union(&boxes[i as usize]));
        if count == 1 {
            nodes[node] = Bvh2Node::new(bounds, 1, first as u32);
            continue;
        }
        let half = order_by_median(|i| boxes[i as usize].center(), range);
        nodes[node] = Bvh2Node::new(bounds, 0, next as u32);
        stack.push((next, first, half));
        stack.push((next + 1, first + half, count - half));
        next += 2;
    }
    Bvh2 {
        nodes,
        primitive_indices: indices,
        children_are_ordered_after_parents: false,
        ..Bvh2::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_shared_centroid_counts_boxes_by_their_centre() {
        let cube = |c: f32, half: f32| Aabb::new(Vec3A::splat(c - half), Vec3A::splat(c + half));
        // Centre 0: four boxes of three sizes; centre 1: two; centre 2 and 3: one each.
        let boxes = [
            cube(0.0, 1.0),
            cube(1.0, 0.5),
            cube(0.0, 2.0),
            cube(2.0, 1.0),
            cube(0.0, 1.0),
            cube(1.0, 0.25),
            cube(3.0, 1.0),
            cube(0.0, 0.5),
        ];
        assert_eq!(largest_shared_centroid(&boxes), 4);
        assert_eq!(largest_shared_centroid(&boxes[1..4]), 1);
        assert_eq!(largest_shared_centroid(&[]), 0);
    }
}
