//! Tests of the BVH queries: negative zeros, octant codes, closest hits and the
//! portable and AVX2 paths.

use obvhs::ray::Ray as BvhRay;

use super::*;

#[test]
fn axis_aligned_rays_with_negative_zeros_hit() {
    // A grid of triangles hit straight down by -Z = (-0, -0, -1): regression test
    // for a traversal miss with negative-zero direction components.
    let m = crate::mesh::Mesh::drape(2.0, 0.8, 12);
    let tris: Vec<[Vec3; 3]> = m.triangle_corners();
    let bvh = Bvh::build(&tris);
    for i in 0..50 {
        for j in 0..50 {
            let o = Vec3::new(-0.95 + 0.038 * i as f32, -0.95 + 0.038 * j as f32, 5.0);
            assert!(
                bvh.intersect(&Ray::new(o, -Vec3::Z)).is_some(),
                "miss at {o}"
            );
            assert!(bvh.occluded(&Ray::new(o, -Vec3::Z)), "unoccluded at {o}");
        }
    }
}

#[test]
fn octant_codes_are_obvhs_own() {
    // obvhs's code: oct = 4 [x < 0] + 2 [y < 0] + [z < 0], and (7 - oct) in each byte.
    // Every sign combination, zeros (not negative) and NaN (no comparison holds).
    let values = [-2.0, -0.25, 0.0, 0.5, 3.0, f32::NAN];
    for &x in &values {
        for &y in &values {
            for &z in &values {
                let oct = 4 * u32::from(x < 0.0) + 2 * u32::from(y < 0.0) + u32::from(z < 0.0);
                let want = (7 - oct) * 0x0101_0101;
                assert_eq!(octant_inv4(Vec3A::new(x, y, z)), want, "{x} {y} {z}");
            }
        }
    }
    assert_eq!(octant_inv4(Vec3A::new(1.0, -1.0, 0.0)), 0x0505_0505);
}

#[test]
fn bvh_finds_closest_and_handles_empty() {
    let tris = vec![
        [
            Vec3::new(-1.0, -1.0, 2.0),
            Vec3::new(1.0, -1.0, 2.0),
            Vec3::new(0.0, 1.0, 2.0),
        ],
        [
            Vec3::new(-1.0, -1.0, 1.0),
            Vec3::new(1.0, -1.0, 1.0),
            Vec3::new(0.0, 1.0, 1.0),
        ],
    ];
    let bvh = Bvh::build(&tris);
    let h = bvh.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).unwrap();
    assert_eq!(h.prim, 1);
    assert!((h.t - 1.0).abs() < 1e-6);
    assert!(bvh.occluded(&Ray {
        o: Vec3::ZERO,
        d: Vec3::Z,
        t_max: 1.5
    }));
    assert!(!bvh.occluded(&Ray {
        o: Vec3::ZERO,
        d: Vec3::Z,
        t_max: 0.5
    }));
    let empty = Bvh::build(&[]);
    assert!(empty.intersect(&Ray::new(Vec3::ZERO, Vec3::Z)).is_none());
    assert!(!empty.occluded(&Ray::new(Vec3::ZERO, Vec3::Z)));
}

#[test]
fn portable_and_avx2_node_tests_agree() {
    // On a CPU with AVX2 every query takes the AVX2 path; the portable one (what a
    // CPU without it runs) must give the same hit mask on every node of a tree for
    // every ray, and the same closest hit and occlusion, forced and dispatched.
    #[cfg(target_arch = "x86_64")]
    {
        let Some(simd) = pulp::x86::V3::try_new() else {
            eprintln!("no AVX2 here: only the portable path exists");
            return;
        };
        let m = crate::mesh::Mesh::drape(2.0, 0.8, 24);
        let tris: Vec<[Vec3; 3]> = m.triangle_corners();
        let bvh = Bvh::build(&tris);
        let wide = bvh.bvh.as_ref().unwrap();
        let (mut agreed, mut hits) = (0, 0);
        for i in 0..40 {
            for j in 0..40 {
                let o = Vec3::new(-1.5 + 0.075 * i as f32, -1.4 + 0.07 * j as f32, 3.0);
                let d = Vec3::new(0.3 - 0.015 * j as f32, 0.01 * i as f32 - 0.2, -1.0);
                let ray = Ray::new(o, d);
                let r = BvhRay::new(o.into(), positive_zeros(d), 0.0, 2.5);
                let oct = octant_inv4(r.direction);
                let boxes = BoxRay::new(r.origin, r.direction);
                for n in &wide.nodes {
                    let portable = n.hitmask(&boxes, r.tmax, oct);
                    let avx = simd.vectorize(|| n.hitmask_v3(simd, &boxes, r.tmax, oct));
                    assert_eq!(portable, avx, "ray {i},{j}");
                    agreed += usize::from(portable != 0);
                }
                let portable = bvh.closest(wide, &ray, Skip::NONE, Portable);
                let key = |h: Option<TriHit>| h.map(|h| (h.prim, h.t.to_bits(), h.slot));
                fn query<'a>(bvh: &'a Bvh, ray: &'a Ray, test: Avx2, any: bool) -> Query<'a> {
                    let wide = bvh.bvh.as_ref().unwrap();
                    let skip = Skip::NONE;
                    Query {
                        test,
                        bvh: wide,
                        tris: bvh,
                        ray,
                        skip,
                        any,
                    }
                }
                let avx2 = simd.vectorize(query(&bvh, &ray, Avx2(simd), false));
                assert_eq!(key(portable), key(avx2), "ray {i},{j}");
                // The dispatched query.
                assert_eq!(key(portable), key(bvh.intersect(&ray)), "ray {i},{j}");
                let short = Ray { t_max: 2.0, ..ray };
                let blocked = bvh.any_hit(wide, &short, Skip::NONE, Portable);
                assert_eq!(
                    blocked,
                    simd.vectorize(query(&bvh, &short, Avx2(simd), true))
                        .is_some()
                );
                assert_eq!(blocked, bvh.occluded(&short));
                hits += usize::from(portable.is_some());
            }
        }
        // Both outcomes occur: nodes hit and missed, rays that hit and miss.
        assert!(agreed > 300 && hits > 100 && hits < 1600, "{agreed} {hits}");
    }
}
