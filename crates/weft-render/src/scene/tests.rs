//! Tests of scene building and hits.

use super::*;
use crate::material::Material;

#[test]
fn thread_direction_is_continuous_across_triangle_edges() {
    // Rays hitting a curved smooth mesh just either side of shared edges see
    // (nearly) the same thread direction: no seams in the highlight direction.
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    b.object(Mesh::drape(2.0, 0.8, 12), m);
    let scene = b.build().unwrap();
    let mut worst = 0.0f32;
    for i in 0..200 {
        let x = -0.9 + 1.8 * i as f32 / 199.0;
        let y = 0.37 * x + 0.05;
        let frame_at = |x: f32| {
            let hit = scene
                .intersect(&Ray::new(Vec3::new(x, y, 5.0), -Vec3::Z), Leaving::NONE)
                .unwrap_or_else(|| panic!("miss at ({x}, {y})"));
            scene.interaction(&hit).frame
        };
        let (a, c) = (frame_at(x), frame_at(x + 1e-4));
        worst = worst.max((a.x - c.x).length());
        assert!((a.x.dot(a.z)).abs() < 1e-4, "u not orthogonal to n");
    }
    assert!(worst < 1e-2, "thread direction jumps by {worst}");
}

#[test]
fn uv_derivatives_by_hand() {
    // u runs along x over 2 units, v along y over 3: dp/du = (2, 0, 0), dp/dv =
    // (0, 3, 0); the order of the vertices does not matter.
    let p = [
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 3.0, 0.0),
    ];
    let uv = [Vec2::ZERO, Vec2::X, Vec2::Y];
    assert_eq!(
        uv_derivatives(p, uv, Vec3::Z),
        [Vec3::new(2.0, 0.0, 0.0), Vec3::new(0.0, 3.0, 0.0)]
    );
    let [du, dv] = uv_derivatives([p[1], p[2], p[0]], [uv[1], uv[2], uv[0]], Vec3::Z);
    assert!((du - Vec3::new(2.0, 0.0, 0.0)).length() < 1e-6);
    assert!((dv - Vec3::new(0.0, 3.0, 0.0)).length() < 1e-6);
    // uvs on a line: two tangents of the normal.
    let [du, dv] = uv_derivatives(p, [Vec2::ZERO, Vec2::X, Vec2::X * 2.0], Vec3::Z);
    assert!(du.dot(Vec3::Z).abs() < 1e-6 && dv.dot(Vec3::Z).abs() < 1e-6);
    assert!((du.cross(dv) - Vec3::Z).length() < 1e-5);
}

#[test]
fn bad_objects_are_errors() {
    let mut b = SceneBuilder::new();
    b.object(Mesh::rectangle(1.0, 1.0), MaterialId(3));
    assert!(matches!(b.build(), Err(SceneError::UnknownMaterial { .. })));
    let mut b = SceneBuilder::new();
    let m = b.material(Material::Black);
    let mut mesh = Mesh::rectangle(1.0, 1.0);
    mesh.indices.push([0, 1, 7]);
    b.object(mesh, m);
    assert!(matches!(b.build(), Err(SceneError::Mesh { .. })));
}

/// A unit square at z = 0 over [0, 1]^2 with uv = (x, y), flat, counter-clockwise from +z.
fn unit_square() -> Mesh {
    Mesh {
        positions: vec![
            Vec3::ZERO,
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        normals: Vec::new(),
        uvs: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![[0, 1, 2], [0, 2, 3]],
    }
}

/// The square placed by T(1, 2, 3) Rx(90 deg) S(2, 3, 1): (x, y, 0) goes to
/// (2x + 1, 2, 3y + 3), so it stands in the plane y = 2 over x in [1, 3], z in [3, 6];
/// its normal +z goes to -y, dP/du = (1, 0, 0) to (2, 0, 0) and dP/dv = (0, 1, 0) to
/// (0, 0, 3). A tilted triangle in the plane x + z = 1 (normal (1, 0, 1) / sqrt 2),
/// stretched by 2 along x: the plane x / 2 + z = 1, normal (1, 0, 2) / sqrt 5 by the
/// inverse transpose (the transform itself would give (2, 0, 1) / sqrt 5).
fn placed_groups() -> Scene {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    // One object of the scene's own, far away, so that scene triangle numbers shift.
    b.object(
        Mesh::rectangle(1.0, 1.0).transformed(Affine3A::from_translation(Vec3::Z * -50.0)),
        m,
    );
    let square = b.group();
    b.group_object(square, unit_square(), m);
    b.instance(
        square,
        Affine3A::from_translation(Vec3::new(1.0, 2.0, 3.0))
            * Affine3A::from_rotation_x(std::f32::consts::FRAC_PI_2)
            * Affine3A::from_scale(Vec3::new(2.0, 3.0, 1.0)),
    );
    let tilted = b.group();
    let tri = Mesh {
        positions: vec![
            Vec3::new(1.0, -5.0, 0.0),
            Vec3::new(1.0, 5.0, 0.0),
            Vec3::new(0.0, 0.0, 1.0),
        ],
        normals: Vec::new(),
        uvs: Vec::new(),
        indices: vec![[0, 1, 2]],
    };
    b.group_object(tilted, tri, m);
    b.instance(tilted, Affine3A::from_scale(Vec3::new(2.0, 1.0, 1.0)));
    b.build().unwrap()
}

#[test]
fn rays_hit_instanced_groups_where_derived_by_hand() {
    let scene = placed_groups();
    assert_eq!((scene.instance_count(), scene.bvh_count()), (2, 3));
    assert_eq!(scene.triangle_count(), 2 + 2 + 1);
    let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-5;
    // (2, -1, 4.2) along +y: t = 3 at (2, 2, 4.2), uv ((2 - 1) / 2, (4.2 - 3) / 3).
    let ray = Ray::new(Vec3::new(2.0, -1.0, 4.2), Vec3::Y);
    let hit = scene.intersect(&ray, Leaving::NONE).unwrap();
    assert!((hit.t - 3.0).abs() < 1e-5, "{}", hit.t);
    let it = scene.interaction(&hit);
    assert!(close(it.p, Vec3::new(2.0, 2.0, 4.2)), "{}", it.p);
    assert!(
        close(it.ng, -Vec3::Y) && close(it.frame.z, -Vec3::Y),
        "{}",
        it.ng
    );
    assert!((it.uv - Vec2::new(0.5, 0.4)).length() < 1e-5, "{}", it.uv);
    // The group's first triangle (y < x), numbered within the group.
    assert_eq!(it.prim, 0);
    let (dpdu, dpdv) = scene.position_derivatives(&hit);
    assert!(close(dpdu, Vec3::new(2.0, 0.0, 0.0)) && close(dpdv, Vec3::new(0.0, 0.0, 3.0)));
    assert!(it.frame.x.dot(it.frame.z).abs() < 1e-5);
    // A direction of length 2: t = 1.5, at (1.5, 2, 5.7), uv (0.25, 0.9), second triangle.
    let hit = scene
        .intersect(
            &Ray::new(Vec3::new(1.5, -1.0, 5.7), Vec3::Y * 2.0),
            Leaving::NONE,
        )
        .unwrap();
    assert!((hit.t - 1.5).abs() < 1e-5, "{}", hit.t);
    let it = scene.interaction(&hit);
    assert!(close(it.p, Vec3::new(1.5, 2.0, 5.7)), "{}", it.p);
    assert!((it.uv - Vec2::new(0.25, 0.9)).length() < 1e-5, "{}", it.uv);
    assert_eq!(it.prim, 1);
    // Beyond the placed square (x > 3), and where the square is before placing: nothing.
    assert!(
        scene
            .intersect(&Ray::new(Vec3::new(3.5, -1.0, 4.2), Vec3::Y), Leaving::NONE)
            .is_none()
    );
    assert!(!scene.occluded(&Ray::new(Vec3::new(3.5, -1.0, 4.2), Vec3::Y), Leaving::NONE));
    // (Below the tilted triangle, which lies at z = 0.65 there.)
    assert!(
        scene
            .intersect(&Ray::new(Vec3::new(0.7, 0.6, 0.3), -Vec3::Z), Leaving::NONE)
            .is_none()
    );
    // A segment that ends before the square is not blocked; one past it is.
    let seg = |t_max| Ray {
        o: Vec3::new(2.0, -1.0, 4.2),
        d: Vec3::Y,
        t_max,
    };
    assert!(!scene.occluded(&seg(2.9), Leaving::NONE) && scene.occluded(&seg(3.1), Leaving::NONE));
    // The stretched tilted triangle: (1, 0, 5) down -z meets x / 2 + z = 1 at z = 0.5.
    let hit = scene
        .intersect(&Ray::new(Vec3::new(1.0, 0.0, 5.0), -Vec3::Z), Leaving::NONE)
        .unwrap();
    assert!((hit.t - 4.5).abs() < 1e-5, "{}", hit.t);
    let it = scene.interaction(&hit);
    assert!(close(it.p, Vec3::new(1.0, 0.0, 0.5)), "{}", it.p);
    let n = Vec3::new(1.0, 0.0, 2.0) / 5f32.sqrt();
    assert!(close(it.ng, n) && close(it.frame.z, n), "{}", it.ng);
    // The scene's own rectangle is still there, at its own triangle numbers.
    let own = scene
        .intersect(
            &Ray::new(Vec3::new(0.1, 0.1, -40.0), -Vec3::Z),
            Leaving::NONE,
        )
        .unwrap();
    assert!(own.prim < 2 && (own.t - 10.0).abs() < 1e-4);
}

#[test]
fn rays_spawned_on_a_far_instance_do_not_hit_it_again() {
    // A group far from its own origin (a square 700 x 900 at (4e3, -3e3, 2.5e3)) brought
    // near the world's origin by a turned instance: the hit point's error is the group
    // space's (coordinates of thousands) and the world offset must cover it carried
    // through the transform, and the rounding of the transform both ways; the world's own
    // rounding is small there, so nothing else hides a re-hit.
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    let g = b.group();
    let local = Affine3A::from_translation(Vec3::new(4.0e3, -3.0e3, 2.5e3))
        * Affine3A::from_scale(Vec3::new(700.0, 900.0, 1.0));
    b.group_object(g, unit_square().transformed(local), m);
    let place = Affine3A::from_rotation_z(0.3)
        * Affine3A::from_rotation_x(1.1)
        * Affine3A::from_translation(Vec3::new(-4.3e3, 3.4e3, -2.5e3));
    b.instance(g, place);
    let xf = place * local;
    let scene = b.build().unwrap();
    let mut hits = 0;
    for i in 0..40 {
        for j in 0..40 {
            let target = xf.transform_point3(Vec3::new(
                (i as f32 + 0.5) / 40.0,
                (j as f32 + 0.5) / 40.0,
                0.0,
            ));
            let o = target + Vec3::new(-30.0, -200.0, 50.0) + Vec3::X * (i * j) as f32 * 0.1;
            // Unit directions: obvhs's boxes are entered from t = 1e-4 on, which for a long
            // direction would hide a re-hit near the origin.
            let ray = Ray::new(o, (target - o).normalize());
            let Some(hit) = scene.intersect(&ray, Leaving::NONE) else {
                continue;
            };
            hits += 1;
            let it = scene.interaction(&hit);
            // On through the surface, and back to where the ray came from.
            assert!(
                scene
                    .intersect(&it.continue_ray(&ray, Leaving::NONE).0, Leaving::NONE)
                    .is_none(),
                "{i} {j}"
            );
            let back = it.spawn_ray(-ray.d);
            assert!(scene.intersect(&back, Leaving::NONE).is_none(), "{i} {j}");
            assert!(!scene.occluded(&back, Leaving::NONE), "{i} {j}");
        }
    }
    assert!(hits > 1500, "{hits}");
}

#[test]
fn skipping_the_surface_a_ray_leaves_changes_no_hit() {
    // A closed room (a cube seen from inside), a drape in it, and two instances of one
    // group (a small cube) facing each other (top to top), so that rays leaving one instance hit the
    // triangles of the same leaf slots in the other (the skip must name the instance
    // too). From a hit on each triangle (a ray from inside the room at its centroid), rays
    // spawned in 64 directions, the ray carrying on through, and shadow segments to two
    // points must find the same closest hit, bit for bit, and the same occlusion, with
    // and without skipping the surface they leave.
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    let room = Mesh::cube(4.0).flip();
    let drape = Mesh::drape(2.0, 0.8, 6).transformed(Affine3A::from_translation(-Vec3::Z));
    b.object(room.clone(), m);
    b.object(drape.clone(), m);
    let g = b.group();
    let small = Mesh::cube(0.5);
    b.group_object(g, small.clone(), m);
    let places = [
        Affine3A::from_translation(Vec3::new(-0.8, 0.3, 0.9)) * Affine3A::from_rotation_z(0.4),
        // Above the first, upside down: its top faces the first's top.
        Affine3A::from_translation(Vec3::new(-0.7, 0.25, 1.7))
            * Affine3A::from_rotation_x(std::f32::consts::PI)
            * Affine3A::from_rotation_z(0.3),
    ];
    for p in places {
        b.instance(g, p);
    }
    let scene = b.build().unwrap();
    let mut corners = room.triangle_corners();
    corners.extend(drape.triangle_corners());
    for p in places {
        corners.extend(
            small
                .triangle_corners()
                .into_iter()
                .map(|c| c.map(|v| p.transform_point3(v))),
        );
    }
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let eye = [Vec3::new(0.1, 1.7, 0.2), Vec3::new(-1.6, -1.5, -1.7)];
    let same = |a: Option<TriHit>, c: Option<TriHit>| match (a, c) {
        (None, None) => true,
        (Some(a), Some(c)) => {
            (
                a.prim,
                a.instance,
                a.slot,
                a.t.to_bits(),
                a.b.map(f32::to_bits),
            ) == (
                c.prim,
                c.instance,
                c.slot,
                c.t.to_bits(),
                c.b.map(f32::to_bits),
            )
        }
        _ => false,
    };
    let (mut spawned, mut same_slot_other_instance, mut sources) = (0, 0, 0);
    for (k, c) in corners.iter().enumerate() {
        let centroid = (c[0] + c[1] + c[2]) / 3.0;
        for e in eye {
            let Some(hit) = scene.intersect(&Ray::new(e, centroid - e), Leaving::NONE) else {
                continue;
            };
            sources += 1;
            let it = scene.interaction(&hit);
            let from = Leaving::hit(&hit);
            let mut rays = vec![it.continue_ray(&Ray::new(e, centroid - e), from).0];
            for _ in 0..64 {
                let z = 2.0 * next() - 1.0;
                let phi = std::f32::consts::TAU * next();
                let r = (1.0 - z * z).max(0.0).sqrt();
                rays.push(it.spawn_ray(Vec3::new(r * phi.cos(), r * phi.sin(), z)));
            }
            let mut origins = crate::interaction::RayOrigins::default();
            for p in [Vec3::new(0.3, -0.4, 1.9), Vec3::new(-1.9, 0.5, -0.2)] {
                let target = crate::light::LightTarget::Point {
                    p,
                    p_error: Vec3::ZERO,
                    n: Vec3::ZERO,
                };
                rays.push(
                    it.shadow_ray(&mut origins, &target, (p - it.p).normalize(), Leaving::NONE)
                        .0,
                );
            }
            for ray in rays {
                spawned += 1;
                let plain = scene.intersect(&ray, Leaving::NONE);
                let skipped = scene.intersect(&ray, from);
                assert!(
                    same(plain, skipped),
                    "triangle {k}: {plain:?} vs {skipped:?}"
                );
                assert_eq!(
                    scene.occluded(&ray, Leaving::NONE),
                    scene.occluded(&ray, from),
                    "triangle {k}"
                );
                if let Some(h) = plain {
                    let other = h.instance != hit.instance && h.instance != NO_INSTANCE;
                    if other && hit.instance != NO_INSTANCE && h.slot == hit.slot {
                        same_slot_other_instance += 1;
                    }
                }
            }
        }
    }
    // Every triangle of the room faces the eyes inside it, so each is a source at least
    // once; the instances' faces turned away are not.
    assert!(sources >= 12 + 72 + 12, "{sources} sources");
    assert!(spawned > 6_000, "{spawned}");
    assert!(
        same_slot_other_instance > 0,
        "no ray from an instance met the same slot in the other"
    );
}

/// A wavy height field over [-1, 1]^2 (n x n quads) at `x0` along x, with normals and uvs
/// (uv = (s, t) of the grid; the normals are tilted, so not the faces').
fn wavy(n: u32, x0: f32) -> Mesh {
    Mesh::parametric(n, n, |s, t| {
        let (x, y) = (2.0 * s - 1.0, 2.0 * t - 1.0);
        let z = 0.3 * (3.0 * x).sin() * (2.0 * y).cos() + 0.1 * x * y;
        (
            Vec3::new(x + x0, y, z),
            Vec3::new(-0.4 * x, 0.3 * y, 1.0).normalize(),
        )
    })
}

#[test]
fn every_hit_reads_its_own_triangles_records() {
    // Four objects of the scene's own (with normals and uvs, with normals only, with uvs
    // only, with neither) and two instances of a group of two such objects: from above
    // each triangle's centroid (the meshes are height fields far apart, so that is the
    // only surface there), a ray down must hit that triangle, and the interaction must be
    // what the mesh's own arrays give at the hit's barycentrics: the point, the normals,
    // the uv and the thread direction bit for bit on the scene's own objects (the same
    // operations), within rounding of the transform in the instances, and the triangle
    // index within its object's numbering (the scene's, or the group's).
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::ONE));
    let full = wavy(7, 0.0);
    let normals_only = Mesh {
        uvs: Vec::new(),
        ..wavy(6, 10.0)
    };
    let uvs_only = wavy(5, 20.0).flat();
    let neither = Mesh {
        uvs: Vec::new(),
        ..wavy(4, 30.0).flat()
    };
    let own = [full, normals_only, uvs_only, neither];
    for mesh in &own {
        b.object(mesh.clone(), m);
    }
    let g = b.group();
    let grouped = [
        wavy(3, 0.0),
        Mesh {
            uvs: Vec::new(),
            ..wavy(4, 3.0).flat()
        },
    ];
    for mesh in &grouped {
        b.group_object(g, mesh.clone(), m);
    }
    let places = [
        Affine3A::from_translation(Vec3::new(40.0, 5.0, 1.0))
            * Affine3A::from_rotation_z(0.7)
            * Affine3A::from_scale(Vec3::new(2.0, 1.0, 1.5)),
        Affine3A::from_translation(Vec3::new(60.0, -4.0, -2.0)) * Affine3A::from_rotation_z(-2.0),
    ];
    for &xf in &places {
        b.instance(g, xf);
    }
    let scene = b.build().unwrap();

    // What the mesh's arrays give at barycentrics `w` of triangle `k`: point, geometric
    // normal, shading normal, uv, thread direction (all in the mesh's space).
    let expected = |mesh: &Mesh, k: usize, w: [f32; 3]| {
        let v = mesh.indices[k].map(|i| i as usize);
        let p = v.map(|i| mesh.positions[i]);
        let at = |a: [Vec3; 3]| a[0] * w[0] + a[1] * w[1] + a[2] * w[2];
        let ng = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let ns = if mesh.normals.is_empty() {
            ng
        } else {
            at(v.map(|i| mesh.normals[i])).normalize_or(ng)
        };
        let uv = if mesh.uvs.is_empty() {
            Vec2::new(w[1], w[2])
        } else {
            let uv = v.map(|i| mesh.uvs[i]);
            uv[0] * w[0] + uv[1] * w[1] + uv[2] * w[2]
        };
        let t = vertex_tangents(mesh);
        (at(p), ng, ns, uv, at(v.map(|i| t[i])))
    };
    let mut checked = 0;
    let mut first = 0u32;
    for (o, mesh) in own.iter().enumerate() {
        for k in 0..mesh.indices.len() {
            let c = mesh.indices[k].map(|i| mesh.positions[i as usize]);
            let c = (c[0] + c[1] + c[2]) / 3.0;
            let ray = Ray::new(Vec3::new(c.x, c.y, 10.0), -Vec3::Z);
            let hit = scene.intersect(&ray, Leaving::NONE).unwrap();
            assert_eq!(hit.prim, first + k as u32, "object {o} triangle {k}");
            let it = scene.interaction(&hit);
            let (p, ng, ns, uv, t) = expected(mesh, k, hit.b);
            let frame = Frame::from_normal_tangent_lanes(ns.into(), t.into());
            assert_eq!(
                (it.p, it.ng, it.frame.z, it.frame.x, it.uv),
                (p, ng, ns, frame.x, uv),
                "object {o} triangle {k}"
            );
            assert_eq!((it.object, it.prim), (o as u32, first + k as u32));
            checked += 1;
        }
        first += mesh.indices.len() as u32;
    }
    let own_count = first;
    let close = |a: Vec3, b: Vec3| (a - b).length() < 1e-4;
    for (i, xf) in places.iter().enumerate() {
        let normal_matrix = xf.matrix3.inverse().transpose();
        let mut first = 0u32;
        for (o, mesh) in grouped.iter().enumerate() {
            for k in 0..mesh.indices.len() {
                let c = mesh.indices[k].map(|i| mesh.positions[i as usize]);
                let c = xf.transform_point3((c[0] + c[1] + c[2]) / 3.0);
                let ray = Ray::new(Vec3::new(c.x, c.y, 10.0), -Vec3::Z);
                let hit = scene.intersect(&ray, Leaving::NONE).unwrap();
                assert_eq!(
                    (hit.instance, hit.prim),
                    (i as u32, own_count + first + k as u32)
                );
                let it = scene.interaction(&hit);
                let (p, ng, ns, uv, t) = expected(mesh, k, hit.b);
                let world = |n: Vec3| Vec3::from(normal_matrix * Vec3A::from(n)).normalize();
                let frame = Frame::from_normal_tangent_lanes(
                    world(ns).into(),
                    xf.transform_vector3(t).into(),
                );
                let what = format!("instance {i} object {o} triangle {k}");
                assert!(close(it.p, xf.transform_point3(p)), "{what}: {}", it.p);
                assert!(
                    close(it.ng, world(ng)) && close(it.frame.z, world(ns)),
                    "{what}"
                );
                assert!(close(it.frame.x, frame.x), "{what}");
                assert_eq!(it.uv, uv, "{what}");
                assert_eq!((it.object, it.prim), (4 + o as u32, first + k as u32));
                checked += 1;
            }
            first += mesh.indices.len() as u32;
        }
    }
    assert_eq!(
        checked,
        2 * (7 * 7 + 6 * 6 + 5 * 5 + 4 * 4) + 2 * 2 * (3 * 3 + 4 * 4)
    );
}
