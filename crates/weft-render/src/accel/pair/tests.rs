//! The paired query against the two single queries, and the interleaved traversal
//! against the single one, step by step.

use glam::Vec3;
use weft_core::{Pcg32, Ray};

use super::super::test_rays::{direction, key, parallel_pair, rays, tris};
use super::super::traverse::{Visitor, traverse};
use super::super::wide::WideNode;
use super::*;
use crate::accel::{Leaving, Portable};
use crate::mesh::Mesh;

#[test]
fn paired_queries_give_the_single_queries_results_bit_for_bit() {
    let bvh = Bvh::build(&tris());
    let wide = bvh.bvh.as_ref().unwrap();
    let (rays, skip) = rays(&bvh, 29, 2000, 10);
    let n = rays.len();
    let (mut hits, mut blocked, mut portable_pairs) = (0, 0, 0);
    // Every ray as the bounce ray, paired with three others as the shadow ray (itself,
    // a neighbour and one far in the list: same and different octants and axes).
    for i in 0..n {
        for j in [i, (i + 1) % n, (i * 7 + n / 2) % n] {
            let (r, s) = (&rays[i], &rays[j]);
            let want = key(bvh.intersect_skipping(r, skip[i]));
            let want_any = bvh.occluded_skipping(s, skip[j]);
            let (got, got_any) = bvh.intersect_and_occluded(r, skip[i], s, skip[j]);
            assert_eq!(key(got), want, "pair ({i}, {j}): {r:?} {s:?}");
            assert_eq!(got_any, want_any, "pair ({i}, {j}): {r:?} {s:?}");
            let (got, got_any) = bvh.intersect_and_occluded_v4(r, skip[i], s, skip[j]);
            assert_eq!(key(got), want, "AVX-512 pair ({i}, {j})");
            assert_eq!(got_any, want_any, "AVX-512 pair ({i}, {j})");
            // The interleaved loop with the portable node test as well (on a CPU with
            // AVX2 the entry above runs the AVX2 one).
            let portable = bvh.pair(wide, r, bvh.skip(skip[i]), s, bvh.skip(skip[j]), Portable);
            if let Some((got, got_any)) = portable {
                assert_eq!(key(got), want, "portable pair ({i}, {j})");
                assert_eq!(got_any, want_any, "portable pair ({i}, {j})");
                portable_pairs += 1;
            } else {
                assert!(r.d == Vec3::ZERO || s.d == Vec3::ZERO, "({i}, {j})");
            }
            hits += usize::from(want.is_some());
            blocked += usize::from(want_any);
        }
    }
    // The cases are mixed: hits and misses, blocked and free, most pairs traversed.
    let all = 3 * n;
    assert!(hits > all / 2 && hits < all, "{hits} of {all}");
    assert!(blocked > all / 4 && blocked < all, "{blocked} of {all}");
    assert!(portable_pairs > all * 3 / 4, "{portable_pairs} of {all}");
}

#[test]
fn a_paired_query_honours_both_skips() {
    // Two parallel triangles at z = 1 and z = 2; rays along +z. Skipping the first's slot,
    // the bounce ray hits the second and a shadow segment ending between them is free;
    // not skipping, both meet the first (a check that each query's skip is its own).
    let bvh = parallel_pair();
    let ray = Ray::new(Vec3::ZERO, Vec3::Z);
    let first = bvh.intersect(&ray).unwrap().slot;
    let short = Ray { t_max: 1.5, ..ray };
    let none = Leaving::NO_SLOT;
    let (h, b) = bvh.intersect_and_occluded(&ray, first, &short, none);
    assert_eq!(h.map(|h| (h.prim, h.t)), Some((1, 2.0)));
    assert!(b);
    let (h, b) = bvh.intersect_and_occluded(&ray, none, &short, first);
    assert_eq!(h.map(|h| (h.prim, h.t)), Some((0, 1.0)));
    assert!(!b);
    let empty = Bvh::build(&[]);
    assert_eq!(
        key(empty.intersect_and_occluded(&ray, none, &short, none).0),
        None
    );
}

/// A visitor that records what the traversal hands it: each node tested (its index) and
/// each leaf group (base, mask), and ends the traversal at the `stop`-th leaf group.
struct Record<'a> {
    nodes: &'a [WideNode],
    ray: BoxRay,
    oct: u32,
    stop: usize,
    log: Vec<(bool, u32, u32)>,
}

impl Record<'_> {
    /// The same ray and stop, nothing recorded.
    fn again(&self) -> Self {
        Record {
            log: Vec::new(),
            ..*self
        }
    }
}

impl Visitor for Record<'_> {
    fn hitmask(&mut self, node: &WideNode) -> u32 {
        let index = self
            .nodes
            .iter()
            .position(|n| std::ptr::eq(n, node))
            .unwrap();
        self.log.push((false, index as u32, 0));
        node.hitmask(&self.ray, f32::INFINITY, self.oct)
    }

    fn leaf(&mut self, base: u32, mask: u32) -> bool {
        self.log.push((true, base, mask));
        self.log.iter().filter(|e| e.0).count() == self.stop
    }
}

#[test]
fn the_interleaved_traversal_visits_what_each_single_one_does_in_order() {
    // On a tree of many nodes: for random pairs of rays, each with a leaf group at which
    // it ends (or none), the nodes and leaves each ray is handed in the paired traversal
    // are exactly those of its single traversal, in the same order.
    let mesh = Mesh::drape(2.0, 0.8, 60);
    let bvh = Bvh::build(&mesh.triangle_corners());
    let nodes = &bvh.bvh.as_ref().unwrap().nodes;
    assert!(nodes.len() > 100, "{}", nodes.len());
    let mut rng = Pcg32::new(5);
    let mut record = |k: usize| {
        let mut u = || 2.0 * rng.next_f32() - 1.0;
        let o = Vec3::new(u(), u(), 1.5 + 0.5 * u());
        // Towards the drape, steeply or grazing (many nodes), now and then any direction.
        let mut d = Vec3::new(u(), u(), 0.0) - o;
        if k % 3 == 1 {
            d.z = -0.05;
        }
        if k % 7 == 0 {
            d = direction(&mut rng, k / 7);
        }
        let d = positive_zeros(d);
        Record {
            nodes,
            ray: BoxRay::new(o.into(), d),
            oct: octant_inv4(d),
            stop: [0, 1, 4, 1000][k % 4],
            log: Vec::new(),
        }
    };
    let (mut longest, mut both_walk) = (0, 0);
    for k in 0..400 {
        let (mut a, mut b) = (record(k), record(k + 1));
        let (mut a1, mut b1) = (a.again(), b.again());
        traverse(nodes, a1.oct, &mut a1);
        traverse(nodes, b1.oct, &mut b1);
        let (oa, ob) = (a.oct, b.oct);
        traverse_pair(nodes, oa, &mut a, ob, &mut b);
        assert_eq!(a.log, a1.log, "ray a of pair {k}");
        assert_eq!(b.log, b1.log, "ray b of pair {k}");
        let shorter = a.log.len().min(b.log.len());
        longest = longest.max(shorter);
        both_walk += usize::from(shorter >= 4);
    }
    // Many pairs had both rays take several steps (the interleaving itself was exercised).
    assert!(longest >= 8 && both_walk > 100, "{longest} {both_walk}");
}
