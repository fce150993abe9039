use glam::Vec3;

use super::*;
use crate::accel::triangle::intersect_triangle;
use crate::accel::{octant_inv4, positive_zeros};
use obvhs::ray::Ray as BvhRay;

/// A small deterministic generator (SplitMix64) for the random cases.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f32 {
        (self.next() >> 40) as f32 * (1.0 / (1u64 << 24) as f32)
    }

    /// Uniform in [-s, s).
    fn sym(&mut self, s: f32) -> f32 {
        s * (2.0 * self.unit() - 1.0)
    }

    fn vec(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.sym(s), self.sym(s), self.sym(s))
    }
}

/// obvhs's tree over a drape of 3,200 triangles and its leaf-ordered triangle boxes.
fn drape_tree() -> (super::super::build::WideTree, Vec<Aabb>) {
    let m = crate::mesh::Mesh::drape(2.0, 0.8, 40);
    let tris: Vec<[Vec3; 3]> = m.triangle_corners();
    let tree = super::super::build::build(tris.len(), &|i| tris[i], usize::MAX);
    let boxes = tree
        .primitive_indices
        .iter()
        .map(|&i| Aabb::from_points(&tris[i as usize].map(Vec3A::from)))
        .collect();
    (tree, boxes)
}

#[test]
fn hit_mask_bits_are_obvhs_own() {
    // For every node of the drape's tree, every octant code and every child slot: the bits
    // a hit slot contributes are obvhs's (`get_child_and_index_bits`: the slot's child
    // bits shifted to its bit index), and the node's topology fields are obvhs's.
    let (tree, boxes) = drape_tree();
    let wide = WideBvh::new(&tree.nodes, |k| boxes[k]);
    assert_eq!(wide.nodes.len(), tree.nodes.len());
    let mut inner = 0;
    for (n, ours) in tree.nodes.iter().zip(&wide.nodes) {
        assert_eq!(ours.child_base_idx, n.child_base_idx);
        assert_eq!(ours.primitive_base_idx, n.primitive_base_idx);
        assert_eq!(ours.imask, n.imask);
        for neg in 0..8u32 {
            let oct = (7 - neg) * 0x0101_0101;
            let (child_bits8, bit_index8) = n.get_child_and_index_bits(oct);
            for slot in 0..8 {
                let want = ((child_bits8 >> (8 * slot)) as u32 & 0xff)
                    << ((bit_index8 >> (8 * slot)) as u32 & 0xff);
                assert_eq!(ours.child_bits(1 << slot, oct), want, "slot {slot}");
                inner += usize::from(want >= 1 << 24);
            }
        }
    }
    assert!(inner > 100, "{inner} inner slots");
    // Six planes of eight lanes and the bits: seven 32-byte lines.
    assert_eq!(std::mem::size_of::<WideNode>(), 224);
}

#[test]
fn leaf_bounds_lie_in_obvhs_quantised_boxes() {
    // Each child's recomputed box lies inside obvhs's quantised one (which is rounded
    // outwards from the same child's bounds), and empty slots are empty: a check that
    // each slot reads the right triangles and the right child node. The quantised box's
    // corners are computed in f32 (`p + q * e`), so they get one rounding of slack.
    let (tree, boxes) = drape_tree();
    let wide = WideBvh::new(&tree.nodes, |k| boxes[k]);
    let mut strictly_inside = 0;
    for (n, ours) in tree.nodes.iter().zip(&wide.nodes) {
        for slot in 0..8 {
            let b = ours.child_box(slot);
            if n.is_child_empty(slot) {
                assert!(b.min.cmpgt(b.max).all(), "{b:?}");
                continue;
            }
            let q = n.child_aabb(slot);
            let slack = |v: Vec3A| v.abs() * 1e-6 + 1e-6;
            assert!(
                b.min.cmpge(q.min - slack(q.min)).all() && b.max.cmple(q.max + slack(q.max)).all(),
                "{b:?} not in {q:?}"
            );
            assert!(b.min.cmple(b.max).all(), "{b:?}");
            strictly_inside += usize::from(b.half_area() < q.half_area());
        }
    }
    // Tighter than the quantised boxes somewhere (the point of recomputing them).
    assert!(strictly_inside > 500, "{strictly_inside}");
}

/// A node whose slot 3 is a leaf holding one triangle with box `b` (its hit bit: bit 0),
/// the other slots empty.
fn one_box_node(b: Aabb) -> WideNode {
    let mut n = CwBvhNode::default();
    n.child_meta[3] = 0b0010_0000;
    WideNode::new(&n, &leaf_boxes(&n, &|_| b))
}

#[test]
fn a_ray_that_meets_a_triangle_meets_its_box() {
    // Random triangles (sizes from 1e-4 to 10, some lying in an axis plane, so their box
    // is flat, some far from the origin) and rays aimed at a point of each (inside, on an
    // edge, at a corner), from near and far, with the range end just past the hit: where
    // the watertight test hits, the box test of the triangle's exact box must pass, in
    // the portable and the AVX2 test alike.
    let mut rng = Rng(7);
    let v3 = {
        #[cfg(target_arch = "x86_64")]
        {
            pulp::x86::V3::try_new()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            None::<()>
        }
    };
    let (mut hits, mut grazing) = (0, 0);
    for case in 0..60_000 {
        let size = 10f32.powf(rng.sym(2.5) - 1.5);
        let centre = rng.vec(if case % 3 == 0 { 1000.0 } else { 2.0 });
        let mut p = [0; 3].map(|_| centre + rng.vec(size));
        if case % 4 == 1 {
            let axis = (rng.next() % 3) as usize;
            for v in &mut p {
                v[axis] = centre[axis];
            }
        }
        let mut w = [rng.unit(), rng.unit(), rng.unit()];
        match case % 5 {
            0 => w[(rng.next() % 3) as usize] = 0.0,
            1 => {
                w = [0.0; 3];
                w[(rng.next() % 3) as usize] = 1.0;
            }
            _ => {}
        }
        let sum = w[0] + w[1] + w[2];
        let target = (p[0] * w[0] + p[1] * w[1] + p[2] * w[2]) / sum;
        let dist = 10f32.powf(rng.sym(3.0));
        let mut d = rng.vec(1.0);
        if case % 7 == 0 {
            d[(rng.next() % 3) as usize] = 0.0;
        }
        if d.length_squared() < 1e-6 {
            continue;
        }
        let d = d.normalize();
        let o = target - d * dist;
        let b = Aabb::from_points(&p.map(Vec3A::from));
        let node = one_box_node(b);
        let dz = positive_zeros(d);
        for t_max in [f32::INFINITY, dist * 1.000_001] {
            let Some(h) =
                intersect_triangle(o.into(), dz, t_max, p[0].into(), p[1].into(), p[2].into())
            else {
                continue;
            };
            hits += 1;
            let r = BvhRay::new(o.into(), dz, 0.0, t_max);
            let ray = BoxRay::new(r.origin, r.direction);
            let oct = octant_inv4(r.direction);
            assert_eq!(
                node.hitmask(&ray, t_max, oct),
                1,
                "case {case}: {p:?} from {o} along {d}, hit at {}",
                h.t
            );
            #[cfg(target_arch = "x86_64")]
            if let Some(simd) = v3 {
                let m = simd.vectorize(|| node.hitmask_v3(simd, &ray, t_max, oct));
                assert_eq!(m, 1, "AVX2, case {case}");
            }
            // The range ending at the hit itself: the test still passes (the hit is at
            // most the margin away from the box's exit or entry).
            grazing += usize::from(node.hitmask(&ray, h.t, oct) == 1);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = v3;
    assert!(hits > 50_000, "{hits} hits");
    assert_eq!(grazing, hits);
}

#[test]
fn boxes_the_ray_misses_fail() {
    // The margins are small: a box clearly beside the ray, behind it or beyond the range
    // end is not hit.
    let node = one_box_node(Aabb::new(
        Vec3A::new(1.0, 1.0, 1.0),
        Vec3A::new(2.0, 2.0, 2.0),
    ));
    let test = |o: Vec3A, d: Vec3A, t_max: f32| {
        let r = BvhRay::new(o, positive_zeros(d.into()), 0.0, t_max);
        node.hitmask(
            &BoxRay::new(r.origin, r.direction),
            t_max,
            octant_inv4(r.direction),
        )
    };
    let x = Vec3A::X;
    assert_eq!(test(Vec3A::new(0.0, 1.5, 1.5), x, f32::INFINITY), 1);
    assert_eq!(test(Vec3A::new(0.0, 1.5, 1.5), x, 1.0001), 1);
    assert_eq!(test(Vec3A::new(0.0, 1.5, 1.5), x, 0.9999), 0);
    assert_eq!(test(Vec3A::new(0.0, 2.0001, 1.5), x, f32::INFINITY), 0);
    assert_eq!(test(Vec3A::new(0.0, 2.0, 1.5), x, f32::INFINITY), 1);
    assert_eq!(test(Vec3A::new(2.0001, 1.5, 1.5), x, f32::INFINITY), 0);
    assert_eq!(test(Vec3A::new(3.0, 1.5, 1.5), -x, 0.9999), 0);
    assert_eq!(test(Vec3A::new(3.0, 1.5, 1.5), -x, 1.0001), 1);
}

#[test]
fn rays_leaving_a_box_of_walls_find_the_nearest_hit_even_nearer_than_1e_4() {
    // The walls of a cube, two triangles each (flat, axis-aligned boxes, as the Cornell
    // box's), and rays leaving the floor from points 1e-6 to 1e-2 from a side wall, some
    // towards it: the closest hit's distance is the brute force's over every triangle
    // (the watertight test's own distance, whatever the order), hits nearer than obvhs's
    // 1e-4 included, and occlusion agrees.
    let c = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let quad = |a: Vec3, b: Vec3, cc: Vec3, d: Vec3| [[a, b, cc], [a, cc, d]];
    let (l, h) = (-1.0, 1.0);
    let mut tris: Vec<[Vec3; 3]> = Vec::new();
    for q in [
        quad(c(l, l, l), c(h, l, l), c(h, l, h), c(l, l, h)),
        quad(c(l, h, l), c(l, h, h), c(h, h, h), c(h, h, l)),
        quad(c(l, l, l), c(l, l, h), c(l, h, h), c(l, h, l)),
        quad(c(h, l, l), c(h, h, l), c(h, h, h), c(h, l, h)),
        quad(c(l, l, l), c(l, h, l), c(h, h, l), c(h, l, l)),
        quad(c(l, l, h), c(h, l, h), c(h, h, h), c(l, h, h)),
    ] {
        tris.extend(q);
    }
    let bvh = super::super::Bvh::build(&tris);
    let mut rng = Rng(11);
    let mut near = 0;
    for _ in 0..20_000 {
        let gap = 10f32.powf(-2.0 - 4.0 * rng.unit());
        let o = Vec3::new(l + gap, l, rng.sym(0.9));
        let d = Vec3::new(rng.sym(1.0) - 0.3, 0.05 + rng.unit(), rng.sym(1.0)).normalize();
        let ray = weft_core::Ray::new(o, d);
        let want = tris
            .iter()
            .filter_map(|t| {
                let [p0, p1, p2] = t.map(Vec3A::from);
                intersect_triangle(o.into(), positive_zeros(d), f32::INFINITY, p0, p1, p2)
            })
            .map(|h| h.t)
            .reduce(f32::min);
        let got = bvh.intersect(&ray).map(|h| h.t);
        assert_eq!(got, want, "from {o} along {d}");
        near += usize::from(want.is_some_and(|t| t < 1e-4));
        let short = weft_core::Ray {
            t_max: want.map_or(f32::INFINITY, |t| t * 1.001),
            ..ray
        };
        assert_eq!(bvh.occluded(&short), want.is_some(), "from {o} along {d}");
    }
    assert!(near > 100, "{near} hits nearer than 1e-4");
}
