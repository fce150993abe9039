//! Building the wide BVH: obvhs's PLOC builder (or the median-split fallback of
//! [`median`](super::median)) converted to obvhs's compressed 8-wide layout.
//!
//! Large meshes are built in parallel: the triangles are cut into eight groups by three
//! levels of median splits of their box centroids, each group gets its own tree on its
//! own rayon task, and a root node with the eight group roots as children joins them.
//! obvhs's builder is single-threaded without its `parallel` feature (which would need
//! two more crates and gives no guarantee of the same tree for any thread count); a
//! group's tree is the serial build of that group, so the result does not depend on the
//! thread count. Below [`PARALLEL_MIN`] triangles the whole mesh is one build as before,
//! so small scenes keep their trees (and their images) exactly.
//!
//! Measured on the benchmark's 1M-triangle wavy sheet (`bvh_build` example): one build
//! took 1.8 s of CPU, 0.58 s of it in PLOC, 0.34 s in reinsertion and 0.96 s in the
//! conversion to the wide layout, whose cost table (7 entries per binary node) falls
//! out of cache at that size; per group of 125,000 triangles it fits better.

use glam::{Vec3, Vec3A};
use obvhs::bvh2::{Bvh2, node::Bvh2Node};
use obvhs::cwbvh::bvh2_to_cwbvh::{Bvh2Converter, bvh2_to_cwbvh};
use obvhs::cwbvh::node::CwBvhNode;
use obvhs::{BvhBuildParams, aabb::Aabb};
use rayon::prelude::*;

use super::median;

/// Meshes with at least this many triangles are built as eight groups in parallel
/// (2^18: above the default scene's 110,596 triangles, which build in about 0.2 s).
pub(super) const PARALLEL_MIN: usize = 1 << 18;

/// Levels of median splits that cut a large mesh into groups: 2^3 = 8, one per child of
/// the root node.
const GROUP_LEVELS: u32 = 3;

/// A compressed wide BVH: its nodes (the root first) and, in leaf order, the global
/// index of each triangle the leaves hold.
pub(super) struct WideTree {
    /// obvhs's nodes; `child_base_idx` and `primitive_base_idx` index these vectors.
    pub(super) nodes: Vec<CwBvhNode>,
    /// The triangle of each leaf slot.
    pub(super) primitive_indices: Vec<u32>,
}

/// The tree over `count` triangles (at least one), `corners(i)` giving triangle `i`'s
/// corners, in eight parallel groups when there are at least `parallel_min` of them.
///
/// No copy of the whole mesh is made: a single build holds one box per triangle, a
/// grouped build one centroid per triangle for the median splits, and each group's
/// boxes only inside that group's task (built from `corners` and dropped with it).
pub(super) fn build(
    count: usize,
    corners: &(impl Fn(usize) -> [Vec3; 3] + Sync),
    parallel_min: usize,
) -> WideTree {
    if count < parallel_min {
        let boxes: Vec<Aabb> = (0..count)
            .into_par_iter()
            .map(|i| triangle_box(corners(i)))
            .collect();
        return build_boxes(&boxes);
    }
    // Centroids exactly as `Aabb::center` gives them, so the splits are those of boxes.
    let centroids: Vec<Vec3> = (0..count)
        .into_par_iter()
        .map(|i| triangle_box(corners(i)).center().into())
        .collect();
    let mut indices: Vec<u32> = (0..count as u32).collect();
    let ranges = split_groups(&centroids, &mut indices, 0, GROUP_LEVELS);
    drop(centroids);
    let groups: Vec<(WideTree, Aabb)> = ranges
        .par_iter()
        .map(|&(first, count)| {
            let members = &indices[first..first + count];
            let group_boxes: Vec<Aabb> = members
                .iter()
                .map(|&i| triangle_box(corners(i as usize)))
                .collect();
            let bounds = group_boxes.iter().fold(Aabb::empty(), |a, b| a.union(b));
            let mut tree = build_boxes(&group_boxes);
            for p in &mut tree.primitive_indices {
                *p = members[*p as usize];
            }
            (tree, bounds)
        })
        .collect();
    drop(indices);
    join(groups)
}

/// The box of a triangle, as obvhs's `Triangle::aabb` computes it (its PLOC builder
/// reads nothing else of a triangle, so a tree over these boxes is the tree over the
/// triangles).
fn triangle_box(corners: [Vec3; 3]) -> Aabb {
    Aabb::from_points(&corners.map(Vec3A::from))
}

/// One serial build over `boxes` (not empty): obvhs's PLOC tree, or the median-split
/// tree where PLOC degrades (many boxes with one centroid, or boxes that nearly all
/// overlap: many triangles of a fan, or many instances in one place). Used for
/// triangles (their boxes) and for the top level of instancing (the instances' boxes).
pub(super) fn build_boxes(boxes: &[Aabb]) -> WideTree {
    let params = build_params(boxes.len());
    let degenerate = median::largest_shared_centroid(boxes) > median::MAX_SHARED_CENTROID
        || median::overlap(boxes) > median::MAX_OVERLAP;
    let bvh = if degenerate {
        // PLOC is quadratic here (see `median`); obvhs's conversion to the wide layout
        // as in `build_cwbvh`, without its reinsertion pass, which brings little on a
        // median-split tree of coincident boxes.
        let bvh2 = median::build(boxes);
        bvh2_to_cwbvh(&bvh2, params.max_prims_per_leaf.clamp(1, 3), true, false)
    } else {
        // obvhs's `build_cwbvh_from_tris` without spatial splits (`pre_split` is off
        // in every preset weft uses) is this call on the triangles' boxes.
        let mut core = std::time::Duration::default();
        obvhs::cwbvh::builder::build_cwbvh(boxes, params, &mut core)
    };
    // obvhs reserves a node per primitive; a tree holds about one per ten. Copied out,
    // so that the spare capacity of each finished group is not held until the join.
    WideTree {
        nodes: bvh.nodes.as_slice().to_vec(),
        primitive_indices: bvh.primitive_indices,
    }
}

/// Below this many boxes the reinsertion pass runs over every node once (instead of
/// `medium_build`'s 5%): cheap at this size, and on the benchmark's 36-triangle Cornell
/// box it takes the nodes tested per query from 1.87 to 1.41 (closest hit) and 1.78 to
/// 1.33 (occlusion), with the triangles tested unchanged (3.6 and 1.6).
pub(super) const FULL_REINSERTION_MAX: usize = 1 << 12;

/// obvhs's build settings for a tree over `count` boxes.
pub(super) fn build_params(count: usize) -> BvhBuildParams {
    // Measured on the 1M-triangle sheet built in groups: `fast_build` gives the same SAH
    // cost (21.22 against 21.23) for 5-10% less CPU time, within the noise of this
    // machine; `very_fast_build` costs 7% more SAH. Kept at `medium_build`.
    let mut params = BvhBuildParams::medium_build();
    if count < FULL_REINSERTION_MAX {
        params.reinsertion_batch_ratio = 1.0;
    }
    params
}

/// Cuts `indices` (the triangles from `first` on) into 2^`levels` groups of nearly equal
/// size by median splits; returns each group's (first, count), in order. The two halves
/// of a split are cut further in parallel (each only reorders its own part, so the
/// groups do not depend on the thread count).
fn split_groups(
    centroids: &[Vec3],
    indices: &mut [u32],
    first: usize,
    levels: u32,
) -> Vec<(usize, usize)> {
    if levels == 0 {
        return vec![(first, indices.len())];
    }
    let half = median::order_by_median(|i| centroids[i as usize].into(), indices);
    let (lo, hi) = indices.split_at_mut(half);
    let (mut groups, high) = rayon::join(
        || split_groups(centroids, lo, first, levels - 1),
        || split_groups(centroids, hi, first + half, levels - 1),
    );
    groups.extend(high);
    groups
}

/// Joins group trees under one root node whose children are the group roots, in the
/// slots obvhs's own conversion would give them (its child ordering by octant).
fn join(groups: Vec<(WideTree, Aabb)>) -> WideTree {
    let bounds = groups.iter().fold(Aabb::empty(), |a, (_, b)| a.union(b));
    // Slot order: obvhs's `order_children` over a BVH2 of the root and the group boxes.
    let mut bvh2_nodes = vec![Bvh2Node::new(bounds, 0, 1)];
    bvh2_nodes.extend(
        groups
            .iter()
            .enumerate()
            .map(|(g, (_, b))| Bvh2Node::new(*b, 1, g as u32)),
    );
    let bvh2 = Bvh2 {
        nodes: bvh2_nodes,
        ..Bvh2::default()
    };
    let mut slots = [u32::MAX; 8];
    for (g, s) in slots.iter_mut().enumerate().take(groups.len()) {
        *s = g as u32 + 1;
    }
    Bvh2Converter::new(&bvh2, true, false).order_children(0, &mut slots, groups.len());

    let mut root = quantised_root(&bounds);
    root.child_base_idx = 1;
    root.primitive_base_idx = 0;
    // Group roots at 1.., in slot order; then each group's other nodes.
    let order: Vec<usize> = slots
        .iter()
        .filter(|&&s| s != u32::MAX)
        .map(|&s| s as usize - 1)
        .collect();
    for (slot, &s) in slots.iter().enumerate() {
        if s == u32::MAX {
            continue;
        }
        let b = &groups[s as usize - 1].1;
        set_child_box(&mut root, slot, b);
        root.imask |= 1 << slot;
        // An inner child: 001 in the high bits, 24 + slot in the low five.
        root.child_meta[slot] = (24 + slot as u8) | 0b0010_0000;
    }
    let total_nodes = 1 + groups.iter().map(|(t, _)| t.nodes.len()).sum::<usize>();
    let mut nodes = vec![CwBvhNode::default(); total_nodes];
    let mut primitive_indices =
        Vec::with_capacity(groups.iter().map(|(t, _)| t.primitive_indices.len()).sum());
    nodes[0] = root;
    let mut next = 1 + order.len();
    for (rank, &g) in order.iter().enumerate() {
        let tree = &groups[g].0;
        let prim_offset = primitive_indices.len() as u32;
        // Local node 0 goes to 1 + rank, local node k >= 1 to `next` + k - 1.
        let offset = next as u32 - 1;
        for (k, n) in tree.nodes.iter().enumerate() {
            let mut n = *n;
            n.child_base_idx += offset;
            n.primitive_base_idx += prim_offset;
            let at = if k == 0 { 1 + rank } else { next + k - 1 };
            nodes[at] = n;
        }
        next += tree.nodes.len() - 1;
        primitive_indices.extend_from_slice(&tree.primitive_indices);
    }
    WideTree {
        nodes,
        primitive_indices,
    }
}

/// A node over `bounds` with no children yet: its origin and the power-of-two step per
/// axis of its 8-bit child planes, chosen as obvhs's conversion chooses them.
fn quantised_root(bounds: &Aabb) -> CwBvhNode {
    let step = step(bounds);
    let e = step.to_array().map(|s| (s.to_bits() >> 23) as u8);
    CwBvhNode {
        p: bounds.min.into(),
        e,
        ..CwBvhNode::default()
    }
}

/// The quantisation step of a node over `bounds`: 2^ceil(log2(extent / 255)).
fn step(bounds: &Aabb) -> Vec3A {
    ((bounds.max - bounds.min).max(Vec3A::splat(1e-20)) * (1.0 / 255.0))
        .log2()
        .ceil()
        .exp2()
}

/// Child `slot`'s planes in `node`: `b` rounded outwards to the node's grid.
fn set_child_box(node: &mut CwBvhNode, slot: usize, b: &Aabb) {
    let p = Vec3A::from(node.p);
    let e = Vec3A::from_array(node.e.map(|x| f32::from_bits(u32::from(x) << 23)));
    let rcp = 1.0 / e;
    let lo = ((b.min - p) * rcp)
        .floor()
        .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
    let hi = ((b.max - p) * rcp)
        .ceil()
        .clamp(Vec3A::ZERO, Vec3A::splat(255.0));
    node.child_min_x[slot] = lo.x as u8;
    node.child_min_y[slot] = lo.y as u8;
    node.child_min_z[slot] = lo.z as u8;
    node.child_max_x[slot] = hi.x as u8;
    node.child_max_y[slot] = hi.y as u8;
    node.child_max_z[slot] = hi.z as u8;
}

#[cfg(test)]
mod tests {
    use glam::Vec3;
    use obvhs::aabb::Aabb;

    use super::super::{Bvh, median};
    use glam::Vec3A;
    use weft_core::Ray;

    /// Triangles whose boxes all have their centroid at the origin, each at its own
    /// depth: triangle `i` spans x in [-1, 1] and y in [-1, 1] and lies in the plane
    /// z = -z_i y with z_i = 1 + i/n, so a ray down the z axis at y = -0.5 meets it at
    /// z = 0.5 z_i (nearest: the last) and at y = 0.5 at z = -0.5 z_i (nearest: the first).
    fn slanted(n: usize) -> Vec<[Vec3; 3]> {
        (0..n)
            .map(|i| {
                let z = 1.0 + i as f32 / n as f32;
                [
                    Vec3::new(-1.0, -1.0, z),
                    Vec3::new(1.0, -1.0, z),
                    Vec3::new(0.0, 1.0, -z),
                ]
            })
            .collect()
    }

    #[test]
    fn coincident_centroids_build_and_hit_the_nearest() {
        let n = 200_000;
        let tris = slanted(n);
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::from_points(&t.map(Vec3A::from)))
            .collect();
        assert_eq!(median::largest_shared_centroid(&boxes), n);
        let bvh = Bvh::build(&tris);
        let down = -Vec3::Z;
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.0, -0.5, 10.0), down))
            .unwrap();
        let z_last = 1.0 + (n - 1) as f32 / n as f32;
        assert_eq!(h.prim, n as u32 - 1);
        assert!((h.t - (10.0 - 0.5 * z_last)).abs() < 1e-4, "t = {}", h.t);
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.0, 0.5, 10.0), down))
            .unwrap();
        assert_eq!(h.prim, 0);
        assert!((h.t - 10.5).abs() < 1e-4, "t = {}", h.t);
        // Outside every triangle (x = 0.9 at y = 0.5 is past the edges), and occlusion.
        assert!(
            bvh.intersect(&Ray::new(Vec3::new(0.9, 0.5, 10.0), down))
                .is_none()
        );
        assert!(bvh.occluded(&Ray::new(Vec3::new(0.0, 0.0, 10.0), down)));
        assert!(!bvh.occluded(&Ray::new(Vec3::new(0.0, 0.0, 10.0), Vec3::Z)));
    }

    #[test]
    fn copies_of_one_triangle_build_and_hit() {
        let t = [
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let bvh = Bvh::build(&vec![t; 200_000]);
        let h = bvh
            .intersect(&Ray::new(Vec3::new(0.25, 0.25, 1.0), -Vec3::Z))
            .unwrap();
        assert!(h.prim < 200_000 && (h.t - 1.0).abs() < 1e-6);
        assert!((h.b[1] - 0.25).abs() < 1e-6 && (h.b[2] - 0.25).abs() < 1e-6);
        assert!(
            bvh.intersect(&Ray::new(Vec3::new(0.8, 0.8, 1.0), -Vec3::Z))
                .is_none()
        );
    }

    #[test]
    fn a_fan_of_65533_triangles_builds_and_hits_the_right_one() {
        // A regular 65,535-gon fanned from corner 0 (as the OBJ reader does): every box
        // holds corner 0. Near the middle of the outer edge k..k+1 only fan triangle k-1
        // is hit.
        let n = 65_535;
        let corner = |k: usize| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            Vec3::new(a.cos() as f32, a.sin() as f32, 0.0)
        };
        let tris: Vec<[Vec3; 3]> = (1..n - 1)
            .map(|k| [corner(0), corner(k), corner(k + 1)])
            .collect();
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::from_points(&t.map(Vec3A::from)))
            .collect();
        let overlap = median::overlap(&boxes);
        assert!(overlap > median::MAX_OVERLAP, "overlap {overlap}");
        let bvh = Bvh::build(&tris);
        // (Edges near corner 0 are skipped: those slivers are collinear in f32.)
        for k in [1000, 20_000, 32_767, 50_000, 64_000] {
            let mid = 0.5 * (corner(k) + corner(k + 1));
            let p = mid + 1e-3 * (corner(0) - mid);
            let h = bvh
                .intersect(&Ray::new(p + Vec3::Z, -Vec3::Z))
                .unwrap_or_else(|| panic!("miss near edge {k}"));
            assert_eq!(h.prim as usize, k - 1, "near edge {k}");
            assert!((h.t - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn ordinary_meshes_stay_below_the_fallback_limits() {
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 200);
        let boxes: Vec<Aabb> = m
            .indices
            .iter()
            .map(|t| Aabb::from_points(&t.map(|i| Vec3A::from(m.positions[i as usize]))))
            .collect();
        let (shared, overlap) = (
            median::largest_shared_centroid(&boxes),
            median::overlap(&boxes),
        );
        println!("drape: largest shared centroid {shared}, overlap {overlap}");
        assert!(shared <= median::MAX_SHARED_CENTROID);
        assert!(overlap < median::MAX_OVERLAP / 100.0);
    }

    /// Every triangle of `tris` the ray hits, by the same watertight test: the nearest
    /// distance.
    fn brute_force(tris: &[[Vec3; 3]], ray: &Ray) -> Option<f32> {
        let (o, d) = (Vec3A::from(ray.o), Vec3A::from(ray.d));
        tris.iter()
            .filter_map(|t| {
                let [p0, p1, p2] = t.map(Vec3A::from);
                super::super::triangle::intersect_triangle(o, d, ray.t_max, p0, p1, p2)
            })
            .map(|h| h.t)
            .min_by(f32::total_cmp)
    }

    #[test]
    fn groups_joined_under_one_root_find_every_nearest_hit() {
        // A wavy sheet of 5,000 triangles built as eight groups (the threshold lowered
        // to 0) and as one tree: both give the brute-force nearest distance for rays
        // from many directions, hits and misses, and the same occlusion answers.
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 50);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let corners = |i: usize| tris[i];
        let grouped = Bvh::build_grouped(tris.len(), &corners, 0);
        let single = Bvh::build_grouped(tris.len(), &corners, usize::MAX);
        assert_eq!(grouped.prims.len(), tris.len());
        let mut sorted = grouped.prims.clone();
        sorted.sort_unstable();
        assert!(sorted.iter().enumerate().all(|(i, &p)| p == i as u32));
        let (mut hits, mut misses) = (0, 0);
        for i in 0..40 {
            for j in 0..40 {
                let o = Vec3::new(-1.3 + 0.065 * i as f32, -1.3 + 0.065 * j as f32, 3.0);
                let d = Vec3::new(
                    0.3 * (i as f32 * 0.37).sin(),
                    0.3 * (j as f32 * 0.71).cos(),
                    -1.0,
                );
                let ray = Ray::new(o, d);
                let want = brute_force(&tris, &ray);
                let got = grouped.intersect(&ray).map(|h| h.t);
                assert_eq!(got, want, "ray {o} {d}");
                assert_eq!(single.intersect(&ray).map(|h| h.t), want);
                assert_eq!(grouped.occluded(&ray), want.is_some());
                if want.is_some() {
                    hits += 1
                } else {
                    misses += 1
                }
            }
        }
        assert!(hits > 100 && misses > 100, "{hits} hits, {misses} misses");
    }

    #[test]
    fn a_small_mesh_gets_obvhs_own_tree_of_its_triangles() {
        // From `FULL_REINSERTION_MAX` up to the parallel threshold the tree is, node for
        // node, the one obvhs's `build_cwbvh_from_tris` gives the triangles themselves
        // (as weft built it before the boxes were computed from the scene's records
        // instead of a copy).
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 60);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let ours = super::build(tris.len(), &|i| tris[i], super::PARALLEL_MIN);
        let obvhs_tris: Vec<obvhs::triangle::Triangle> = tris
            .iter()
            .map(|t| obvhs::triangle::Triangle {
                v0: t[0].into(),
                v1: t[1].into(),
                v2: t[2].into(),
            })
            .collect();
        assert!(tris.len() >= super::FULL_REINSERTION_MAX);
        let theirs = obvhs::cwbvh::builder::build_cwbvh_from_tris(
            &obvhs_tris,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        assert!(ours.nodes.len() > 100, "{} nodes", ours.nodes.len());
        assert_eq!(ours.primitive_indices, theirs.primitive_indices);
        assert!(ours.nodes == theirs.nodes, "the trees differ");
    }

    #[test]
    fn a_small_mesh_gets_a_tree_no_worse_than_medium_build_that_finds_every_nearest_hit() {
        // Below `FULL_REINSERTION_MAX` every node is considered for reinsertion: the
        // surface-area cost (what reinsertion lowers) is at most that of obvhs's
        // `medium_build` tree over the same boxes, and the nearest hits are the brute
        // force's.
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 20);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        assert!(tris.len() < super::FULL_REINSERTION_MAX);
        let bvh = Bvh::build(&tris);
        let boxes: Vec<Aabb> = tris
            .iter()
            .map(|t| Aabb::from_points(&t.map(Vec3A::from)))
            .collect();
        let medium = obvhs::cwbvh::builder::build_cwbvh(
            &boxes,
            obvhs::BvhBuildParams::medium_build(),
            &mut std::time::Duration::default(),
        );
        let medium = super::super::wide::WideBvh::new(&medium.nodes, |k| {
            boxes[medium.primitive_indices[k] as usize]
        });
        let (ours, theirs) = (bvh.sah_cost(), medium.sah_cost());
        assert!(
            ours <= theirs,
            "SAH cost {ours} against medium_build's {theirs}"
        );
        for i in 0..30 {
            for j in 0..30 {
                let o = Vec3::new(-1.3 + 0.09 * i as f32, -1.3 + 0.09 * j as f32, 3.0);
                let d = Vec3::new(0.2 * (i as f32).sin(), 0.2 * (j as f32).cos(), -1.0);
                let ray = Ray::new(o, d);
                let want = brute_force(&tris, &ray);
                assert_eq!(bvh.intersect(&ray).map(|h| h.t), want, "ray {o} {d}");
                assert_eq!(bvh.occluded(&ray), want.is_some());
            }
        }
    }

    #[test]
    fn a_grouped_sheet_holds_at_most_120_bytes_per_triangle() {
        // The bound for nodes plus triangles, on the benchmark's kind of mesh
        // above the parallel threshold (320,000 triangles, built in groups). At least
        // the 40 bytes of a triangle's leaf record and index.
        let m = crate::bench_scenes::wavy_sheet_mesh(400);
        let n = m.indices.len();
        assert!(n >= super::PARALLEL_MIN);
        let bvh = Bvh::build_with(n, |i| m.indices[i].map(|v| m.positions[v as usize]));
        let per_triangle = bvh.memory_bytes() as f64 / n as f64;
        assert!(
            (40.0..=120.0).contains(&per_triangle),
            "{per_triangle} bytes per triangle"
        );
    }

    #[test]
    fn the_grouped_tree_is_the_same_for_any_thread_count() {
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 40);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let build_with = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| super::build(tris.len(), &|i| tris[i], 0))
        };
        let (one, two) = (build_with(1), build_with(2));
        assert_eq!(one.primitive_indices, two.primitive_indices);
        assert!(
            one.nodes == two.nodes,
            "trees differ between 1 and 2 threads"
        );
    }
}
