//! Tests of the exact coplanarity test and of skipping a triangle's twin.

use glam::{Affine3A, Vec3};

use super::*;
use crate::Rgb;
use crate::accel::{Bvh, Leaving, NO_INSTANCE, TriHit};
use crate::interaction::RayOrigins;
use crate::light::LightTarget;
use crate::material::Material;
use crate::mesh::Mesh;
use crate::scene::SceneBuilder;
use weft_core::Ray;

/// xorshift64 in [0, 1).
fn rng(mut state: u64) -> impl FnMut() -> f32 {
    move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// One unit in the last place up (away from zero for positive values).
fn ulp_up(x: f32) -> f32 {
    f32::from_bits(x.to_bits() + 1)
}

#[test]
fn grid_integers_by_hand() {
    // 1 = 1 * 2^0, 0.5 = 1 * 2^-1, -0.75 = -3 * 2^-2: the least exponent is -2.
    let p = [
        [1.0, 0.5, -0.75],
        [0.0, 2.0, 0.25],
        [0.0; 3],
        [-1.0, 0.0, 3.0],
    ];
    let want = [[4, 2, -3], [0, 8, 1], [0; 3], [-4, 0, 12]];
    assert_eq!(on_grid(&p), Some(want));
    // 2^-40 next to 1 needs 41 bits; 2^-38 next to 1 needs 39.
    let tiny = |e: i32| {
        [
            [1.0, 0.0, 0.0],
            [2f32.powi(e), 0.0, 0.0],
            [0.0; 3],
            [0.0; 3],
        ]
    };
    assert_eq!(on_grid(&tiny(-40)), None);
    assert_eq!(on_grid(&tiny(-38)).map(|g| g[0][0]), Some(1 << 38));
    // Not finite: undecided.
    assert_eq!(
        on_grid(&[[f32::NAN, 0.0, 0.0], [0.0; 3], [0.0; 3], [0.0; 3]]),
        None
    );
    assert_eq!(
        on_grid(&[[f32::INFINITY, 0.0, 0.0], [0.0; 3], [0.0; 3], [0.0; 3]]),
        None
    );
}

#[test]
fn points_in_a_plane_by_hand() {
    // The plane x + 2y + 3z = 6 through (6,0,0), (0,3,0), (0,0,2): (1,1,1) is in it.
    let a = [[6.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, 2.0]];
    assert!(in_plane_exactly(&a, [1.0, 1.0, 1.0]));
    assert!(in_plane_exactly(&a, [3.0, 0.0, 1.0]));
    assert!(!in_plane_exactly(&a, [1.0, 1.0, ulp_up(1.0)]));
    assert!(!in_plane_exactly(&a, [1.0, 1.0, 1.5]));
    // The bench Cornell box's floor: a rectangle turned by -90 degrees about x in f32
    // (cos = -4.37e-8), moved to y = -1: two corners at y = -1, two at y = -0.99999994,
    // so not flat in y, but the four corners lie on one plane (which holds x).
    let y2 = f32::from_bits(0xbf7f_ffff);
    let floor = [[1.0, -1.0, 1.0], [-1.0, -1.0, 1.0], [1.0, y2, -1.0]];
    assert!(in_plane_exactly(&floor, [-1.0, y2, -1.0]));
    assert!(!in_plane_exactly(&floor, [-1.0, -1.0, -1.0]));
    // A triangle with its corners on a line has no plane.
    let line = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
    assert!(!in_plane_exactly(&line, [0.0, 0.0, 0.0]));
    assert!(!in_plane_exactly(&line, [5.0, 0.0, 0.0]));
}

#[test]
fn coplanarity_agrees_with_exact_f64_on_integer_points() {
    // Integer coordinates below 2^12 in magnitude, scaled by a power of two: the f64
    // determinant of their differences is exact (products below 2^39, sums below 2^42),
    // an oracle independent of the grid integers. Half the points are made in the plane.
    let mut next = rng(0x9e37_79b9_7f4a_7c15);
    let mut int = || ((next() * 4096.0) as i32 - 2048) as f32;
    let (mut in_plane, mut off) = (0, 0);
    for case in 0..20_000 {
        let scale = 2f32.powi(case % 41 - 20);
        let p: [[f32; 3]; 3] = std::array::from_fn(|_| [int(), int(), int()]);
        let v = if case % 2 == 0 {
            // p0 + i (p1 - p0) + j (p2 - p0) with small i, j: in the plane (if exact).
            let (i, j) = ((int() / 512.0).round(), (int() / 512.0).round());
            std::array::from_fn(|k| p[0][k] + i * (p[1][k] - p[0][k]) + j * (p[2][k] - p[0][k]))
        } else {
            [int(), int(), int()]
        };
        let d = |x: [f32; 3]| -> [f64; 3] { std::array::from_fn(|k| f64::from(x[k] - p[0][k])) };
        let (u, w, z) = (d(p[1]), d(p[2]), d(v));
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let want = n != [0.0; 3] && n[0] * z[0] + n[1] * z[1] + n[2] * z[2] == 0.0;
        let scaled = |x: [f32; 3]| x.map(|c| c * scale);
        let got = in_plane_exactly(&p.map(scaled), scaled(v));
        assert_eq!(got, want, "case {case}: {p:?} {v:?} at scale {scale}");
        if want {
            in_plane += 1;
        } else {
            off += 1;
        }
    }
    assert!(in_plane > 5_000 && off > 5_000, "{in_plane} {off}");
}

#[test]
fn twins_share_an_edge_and_a_plane() {
    let q = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
    ];
    let (a, b) = ([q[0], q[1], q[2]], [q[0], q[2], q[3]]);
    assert!(is_twin(&a, &b) && is_twin(&b, &a));
    // Folded by one unit in the last place: not a twin.
    let folded = [q[0], q[2], [0.0, 1.0, f32::from_bits(1)]];
    assert!(!is_twin(&a, &folded) && !is_twin(&folded, &a));
    // In the plane but sharing one corner only.
    assert!(!is_twin(&a, &[q[0], [-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]]));
    // The same degenerate triangle twice: no plane, no twin.
    let line = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
    assert!(!is_twin(&line, &line));
}

/// A parallelogram on the grid of 1/16 (exactly flat): `p0`, `p0 + u`, `p0 + u + v`,
/// `p0 + v`, split along its diagonal from `p0`; the last corner lifted by `lift` along
/// the normal (a fold; 0 for flat).
fn quad(next: &mut impl FnMut() -> f32, lift: f32) -> Mesh {
    let mut g = |r: f32| ((next() * 2.0 - 1.0) * r * 16.0).round() / 16.0;
    let p0 = Vec3::new(g(2.0), g(2.0), g(2.0));
    let (u, v) = loop {
        let (u, v) = (
            Vec3::new(g(1.0), g(1.0), g(1.0)),
            Vec3::new(g(1.0), g(1.0), g(1.0)),
        );
        if u.cross(v).length() > 0.2 {
            break (u, v);
        }
    };
    let n = u.cross(v).normalize();
    Mesh {
        positions: vec![p0, p0 + u, p0 + u + v, p0 + v + n * lift],
        normals: Vec::new(),
        uvs: Vec::new(),
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

#[test]
fn skipping_the_twin_changes_no_hit() {
    // Flat quads (on a grid, each half the other's twin), quads folded by 1e-6 to 0.1
    // towards their front (no twins: the fold is hit from the other half), rectangles
    // turned in f32 as the bench's Cornell box is, and two instances of a group of flat
    // quads. From points on every triangle (its centroid, next to the shared diagonal,
    // next to a corner) the ray carrying on, rays spawned at random and at grazing angles
    // (1e-7 to 1e-1 off the plane, towards the twin and away, on both sides), and shadow
    // segments to points just off the plane over the twin must find the same closest hit,
    // bit for bit, and the same occlusion, with and without skipping.
    let mut next = rng(0x2545_f491_4f6c_dd1d);
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    // Global triangle order: the scene's own meshes as added, then the group's.
    let (mut all, mut folded) = (Vec::new(), Vec::new());
    let mut add = |b: &mut SceneBuilder, mesh: Mesh, fold: bool| {
        for c in mesh.triangle_corners() {
            all.push(c);
            folded.push(fold);
        }
        b.object(mesh, m);
    };
    for _ in 0..10 {
        add(&mut b, quad(&mut next, 0.0), false);
    }
    let lifts = [1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 0.1];
    for &lift in lifts.iter().chain(&lifts) {
        add(&mut b, quad(&mut next, lift), true);
    }
    for (axis, angle) in [
        (Vec3::X, 90f32),
        (Vec3::X, -90.0),
        (Vec3::Y, 90.0),
        (Vec3::Y, 17.0),
    ] {
        let xf = Affine3A::from_translation(Vec3::new(0.1, -1.0, 0.3))
            * Affine3A::from_axis_angle(axis, angle.to_radians());
        add(&mut b, Mesh::rectangle(2.0, 2.0).transformed(xf), false);
    }
    let g = b.group();
    let group_first = all.len();
    for _ in 0..3 {
        let q = quad(&mut next, 0.0);
        all.extend(q.triangle_corners());
        folded.extend([false; 2]);
        b.group_object(g, q, m);
    }
    let places = [Vec3::new(4.0, 0.0, 0.0), Vec3::new(4.0, 0.5, 0.25)];
    for t in places {
        b.instance(g, Affine3A::from_translation(t));
    }
    let scene = b.build().unwrap();

    // The twins the trees find: each flat quad's halves are each other's, no folded
    // quad's are; in the scene's own tree (the same build) most flat halves have theirs.
    let twins = |corners: &[[Vec3; 3]]| {
        let bvh = Bvh::build(corners);
        (0..corners.len())
            .map(|k| bvh.twins[k])
            .collect::<Vec<u32>>()
    };
    let none = [Leaving::NO_SLOT; 2];
    for (i, q) in all[..group_first].chunks(2).enumerate() {
        let got = twins(q);
        match i {
            0..10 => assert_eq!(got, [1, 0], "flat quad {i}"),
            10..22 => assert_eq!(got, none, "folded quad {i}"),
            // The turned rectangles: exactly flat (the turn about one axis leaves each
            // corner's coordinate on that axis alone, and the others depend on one
            // corner coordinate each).
            _ => assert_eq!(got, [1, 0], "rectangle {i}"),
        }
    }
    let own = twins(&all[..group_first]);
    let paired = own.iter().filter(|&&t| t != Leaving::NO_SLOT).count();
    assert!(
        paired >= 16,
        "{paired} of {} triangles with twins",
        own.len()
    );

    let key = |h: Option<TriHit>| {
        h.map(|h| {
            (
                h.prim,
                h.instance,
                h.slot,
                h.t.to_bits(),
                h.b.map(f32::to_bits),
            )
        })
    };
    let (mut rays_cast, mut sources, mut fold_hits) = (0, 0, 0);
    // Each triangle where it is placed (the group's once per instance), with the global
    // index of the other half of its quad (quads are consecutive pairs).
    let mut sources_list = Vec::new();
    for (k, c) in all.iter().enumerate() {
        if k < group_first {
            sources_list.push((k, *c, all[k ^ 1], NO_INSTANCE));
        } else {
            for (i, t) in places.iter().enumerate() {
                let w = |c: [Vec3; 3]| c.map(|v| v + *t);
                sources_list.push((k, w(*c), w(all[k ^ 1]), i as u32));
            }
        }
    }
    for (k, c, twin, instance) in sources_list {
        let n = (c[1] - c[0]).cross(c[2] - c[0]).normalize();
        let twin_prim = (k ^ 1) as u32;
        let points = [
            (c[0] + c[1] + c[2]) / 3.0,
            c[0] * 0.49 + c[2] * 0.49 + c[1] * 0.02,
            c[0] * 0.96 + c[1] * 0.02 + c[2] * 0.02,
        ];
        for p in points {
            for side in [1.0, -1.0] {
                let eye = p + (n * 2.0 + (c[1] - c[0]) * 0.3) * side;
                let first = Ray::new(eye, p - eye);
                let Some(hit) = scene.intersect(&first, Leaving::NONE) else {
                    continue;
                };
                if hit.prim != k as u32 || hit.instance != instance {
                    continue;
                }
                sources += 1;
                let it = scene.interaction(&hit);
                let from = Leaving::hit(&hit);
                let mut rays = vec![it.continue_ray(&first, from).0];
                for _ in 0..16 {
                    let z = 2.0 * next() - 1.0;
                    let phi = std::f32::consts::TAU * next();
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    rays.push(it.spawn_ray(Vec3::new(r * phi.cos(), r * phi.sin(), z)));
                }
                let away = (c[0] + c[1] + c[2]) / 3.0 - p;
                let towards = (twin[0] + twin[1] + twin[2]) / 3.0 - p;
                for t in [towards, -towards, away, c[2] - c[1]] {
                    let t = (t - n * t.dot(n)).normalize_or_zero();
                    for eps in [1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1] {
                        for s in [1.0, -1.0] {
                            rays.push(it.spawn_ray(t + n * (eps * s)));
                        }
                    }
                }
                {
                    let mut origins = RayOrigins::default();
                    let over = (twin[0] + twin[1] + twin[2]) / 3.0;
                    for h in [1e-5, 1e-3, 0.1] {
                        for s in [1.0, -1.0] {
                            let target = LightTarget::Point {
                                p: over + n * (h * s),
                                p_error: Vec3::ZERO,
                                n: Vec3::ZERO,
                            };
                            rays.push(
                                it.shadow_ray(&mut origins, &target, Vec3::ZERO, Leaving::NONE)
                                    .0,
                            );
                        }
                    }
                }
                for ray in rays {
                    rays_cast += 1;
                    let plain = scene.intersect(&ray, Leaving::NONE);
                    let skipped = scene.intersect(&ray, from);
                    assert_eq!(key(plain), key(skipped), "triangle {k}, ray {ray:?}");
                    assert_eq!(
                        scene.occluded(&ray, Leaving::NONE),
                        scene.occluded(&ray, from),
                        "triangle {k}, ray {ray:?}"
                    );
                    // A folded quad's other half, hit from this one: the fold is seen.
                    if let Some(h) = plain {
                        if folded[k] && h.prim == twin_prim && h.instance == instance {
                            fold_hits += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(sources > 150 && rays_cast > 10_000, "{sources} {rays_cast}");
    assert!(fold_hits > 50, "{fold_hits} hits on folded halves");
}
