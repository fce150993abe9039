//! Instancing (`SceneBuilder::group` and `SceneBuilder::instance`): closed forms by hand
//! for instanced surfaces under transforms (each image mean within 4 standard errors,
//! significance about 6e-5 per channel; renders seeded), the same picture as the
//! shapes written out flattened, memory linear in the instances and not in their
//! triangles, determinism for any thread count, and the builder's refusals.

mod common;

use std::f32::consts::FRAC_PI_2;
use std::f64::consts::PI;

use common::{assert_close, image_bits, render_mean, settings};
use glam::{Affine3A, Mat3, Vec3};
use weft_render::{
    Camera, Emission, FloatTexture, Light, MAX_INSTANCES, MaskMaterial, Material, Mesh, Projection,
    RenderSettings, Rgb, Scene, SceneBuilder, SceneError, Strategy, render,
};

const STRATEGIES: [Strategy; 3] = [Strategy::Mis, Strategy::BsdfOnly, Strategy::LightOnly];

/// An orthographic camera looking straight down at `at` from height `z` above it,
/// seeing a tiny patch (so the image mean is the radiance there).
fn down_camera(at: Vec3, z: f32) -> Camera {
    Camera::look_at(
        at + Vec3::Z * z,
        at,
        Vec3::Y,
        Projection::Orthographic { height: 1e-3 },
    )
}

/// A unit square standing in the xz plane (normal -y): the group's one object.
fn standing_square() -> Mesh {
    Mesh::rectangle(1.0, 1.0).transformed(Affine3A::from_rotation_x(FRAC_PI_2))
}

/// Lays [`standing_square`] flat at height `z`, `sx` by `sy` large: a non-uniform scale
/// of the square (x by `sx`, its height z by `sy`), then a quarter turn about x that
/// takes its z to world y and its -y normal to world +z, then the lift.
fn lay_flat(sx: f32, sy: f32, z: f32) -> Affine3A {
    Affine3A::from_translation(Vec3::Z * z)
        * Affine3A::from_rotation_x(-FRAC_PI_2)
        * Affine3A::from_scale(Vec3::new(sx, 1.0, sy))
}

/// A point light of intensity I at height 4 over an instanced diffuse floor of albedo
/// a: the floor's radiance under the light is a / pi * I / 16, with no noise; with an
/// instanced black mask of opacity 1/4 at height 2 in between (the camera below it), the
/// shadow ray's transmittance is 3/4 exactly.
#[test]
fn instanced_floor_and_mask_under_a_point_light_by_hand() {
    let (a, i) = (0.6f32, 8.0f32);
    let at = Vec3::new(3.0, -2.0, 0.0);
    for masked in [false, true] {
        for strategy in STRATEGIES {
            let mut b = SceneBuilder::new();
            let floor = b.material(Material::diffuse(Rgb::splat(a)));
            let g = b.group();
            b.group_object(g, standing_square(), floor);
            b.instance(g, lay_flat(80.0, 120.0, 0.0));
            if masked {
                let mask = b.material(Material::Mask(MaskMaterial {
                    opacity: FloatTexture::Constant(0.25),
                    nested: Box::new(Material::Black),
                }));
                let m = b.group();
                b.group_object(m, standing_square(), mask);
                b.instance(m, lay_flat(100.0, 90.0, 2.0));
            }
            b.light(Light::Point {
                position: at + Vec3::Z * 4.0,
                intensity: Rgb::splat(i),
            });
            b.camera(down_camera(at, 1.0));
            let scene = b.build().unwrap();
            assert_eq!(scene.instance_count(), 1 + usize::from(masked));
            let (mean, se) = render_mean(&scene, &settings(strategy, 16));
            let t = if masked { 0.75 } else { 1.0 };
            let e = t * f64::from(a) / PI * f64::from(i) / 16.0;
            assert_close(
                &format!("instanced floor, mask {masked}, {strategy:?}"),
                mean,
                se,
                [e; 3],
                4.0,
            );
        }
    }
}

/// A convex diffuse object of albedo a in a constant environment L has radiance a L
/// (nothing else to see): here an ellipsoid, an instanced sphere scaled unevenly and
/// turned, which is right only if the normals go through the inverse transpose and the
/// spawned rays leave the surface.
#[test]
fn instanced_ellipsoid_in_a_constant_environment_is_a_l() {
    let a = 0.6f32;
    let l = Rgb::new(1.0, 2.0, 0.5);
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::splat(a)));
        let g = b.group();
        b.group_object(g, Mesh::uv_sphere(1.0, 48, 24).flat(), m);
        let xf = Affine3A::from_translation(Vec3::new(0.3, 0.0, 0.2))
            * Affine3A::from_rotation_z(0.7)
            * Affine3A::from_scale(Vec3::new(0.5, 2.0, 1.2));
        b.instance(g, xf);
        b.light(Light::ConstantEnv { radiance: l });
        b.camera(Camera::look_at(
            Vec3::new(0.3, -3.0, 0.2),
            Vec3::new(0.3, 0.0, 0.2),
            Vec3::Z,
            Projection::Orthographic { height: 0.3 },
        ));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 32));
        let expected = l.to_array().map(|x| f64::from(x * a));
        assert_close(
            &format!("instanced ellipsoid {strategy:?}"),
            mean,
            se,
            expected,
            4.0,
        );
    }
}

/// The meshes of a small scene: a floor and an area light of its own, and a group of a
/// smooth sphere and a square.
fn group_meshes() -> Vec<Mesh> {
    vec![
        Mesh::uv_sphere(0.4, 24, 12).transformed(Affine3A::from_translation(Vec3::Z * 0.4)),
        Mesh::rectangle(0.6, 0.6).transformed(Affine3A::from_translation(Vec3::new(0.6, 0.0, 0.3))),
    ]
}

/// The instances' transforms: a translation, a turn with a non-uniform scale, and a
/// mirror image (negative determinant).
fn placements() -> [Affine3A; 3] {
    [
        Affine3A::from_translation(Vec3::new(-1.2, 0.5, 0.0)),
        Affine3A::from_translation(Vec3::new(0.4, 0.8, 0.0))
            * Affine3A::from_rotation_z(0.9)
            * Affine3A::from_scale(Vec3::new(1.3, 0.7, 1.1)),
        Affine3A::from_translation(Vec3::new(0.9, -0.6, 0.0))
            * Affine3A::from_mat3(Mat3::from_diagonal(Vec3::new(-1.0, 1.0, 1.0))),
    ]
}

/// The scene with the group instanced (`instanced`) or written out as transformed
/// copies.
fn small_scene(instanced: bool) -> Scene {
    let mut b = SceneBuilder::new();
    let white = b.material(Material::diffuse(Rgb::splat(0.7)));
    let red = b.material(Material::diffuse(Rgb::new(0.8, 0.2, 0.1)));
    let mask = b.material(Material::Mask(MaskMaterial {
        opacity: FloatTexture::Constant(0.5),
        nested: Box::new(Material::diffuse(Rgb::new(0.1, 0.3, 0.9))),
    }));
    b.object(Mesh::rectangle(6.0, 6.0), white);
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(1.0, 1.0).transformed(
            Affine3A::from_translation(Vec3::new(0.0, 0.0, 2.5))
                * Affine3A::from_rotation_x(PI as f32),
        ),
        black,
        Emission {
            radiance: Rgb::splat(6.0),
            two_sided: false,
        },
    );
    b.light(Light::ConstantEnv {
        radiance: Rgb::splat(0.2),
    });
    let materials = [red, mask];
    if instanced {
        let g = b.group();
        for (m, mat) in group_meshes().into_iter().zip(materials) {
            b.group_object(g, m, mat);
        }
        for xf in placements() {
            b.instance(g, xf);
        }
    } else {
        for xf in placements() {
            for (m, mat) in group_meshes().into_iter().zip(materials) {
                b.object(m.transformed(xf), mat);
            }
        }
    }
    b.camera(Camera::perspective(
        Vec3::new(0.0, -4.0, 2.5),
        Vec3::new(0.0, 0.0, 0.3),
        Vec3::Z,
        45.0,
    ));
    b.build().unwrap()
}

fn small_settings(threads: Option<usize>) -> RenderSettings {
    RenderSettings {
        resolution: (48, 36),
        spp: 16,
        seed: 3,
        threads,
        ..Default::default()
    }
}

/// The instanced scene and its flattened copy trace the same paths with the same
/// random numbers; only the rounding of hit points in group space differs, which moves
/// a pixel's value by far less than its noise except where it sends a sample across an
/// edge. So: equal image means within 4 standard errors of their difference, nearly
/// every pixel equal to 1e-3, and every pixel within its own noise.
#[test]
fn instanced_and_flattened_scenes_render_alike() {
    let (inst, flat) = (small_scene(true), small_scene(false));
    assert_eq!(inst.instance_count(), 3);
    assert_eq!(flat.instance_count(), 0);
    let group_tris: usize = group_meshes().iter().map(|m| m.indices.len()).sum();
    assert_eq!(
        flat.triangle_count(),
        inst.triangle_count() + 2 * group_tris
    );
    let s = small_settings(None);
    let (a, _) = render(&inst, &s, &|_, _| {}).unwrap();
    let (b, _) = render(&flat, &s, &|_, _| {}).unwrap();
    let (ma, mb) = (a.mean(), b.mean());
    let (sa, sb) = (a.mean_standard_error(), b.mean_standard_error());
    for c in 0..3 {
        let tol = 4.0 * (sa[c] * sa[c] + sb[c] * sb[c]).sqrt();
        assert!(
            (ma[c] - mb[c]).abs() <= tol,
            "channel {c}: {ma:?} vs {mb:?}"
        );
    }
    let n = a.pixels.len();
    let mut equal = 0;
    for k in 0..n {
        let (p, q) = (a.pixels[k], b.pixels[k]);
        let d = (p - q).abs().max_element();
        if d <= 1e-3 * p.max_element().max(1.0) {
            equal += 1;
        }
        // Within 4 standard errors of the pixel (the two share their samples, so this
        // is loose; it catches a surface missing or misplaced).
        let se = (a.variance[k] + b.variance[k]).max_element().sqrt() / (s.spp as f32).sqrt();
        assert!(d <= 4.0 * se + 1e-3, "pixel {k}: {p} vs {q}");
    }
    eprintln!("{equal} of {n} pixels equal to 1e-3");
    assert!(
        equal as f64 >= 0.97 * n as f64,
        "{equal} of {n} pixels equal"
    );
}

#[test]
fn instanced_renders_are_deterministic_for_any_thread_count() {
    let scene = small_scene(true);
    let one = render(&scene, &small_settings(Some(1)), &|_, _| {})
        .unwrap()
        .0;
    let two = render(&scene, &small_settings(Some(2)), &|_, _| {})
        .unwrap()
        .0;
    assert_eq!(image_bits(&one), image_bits(&two));
}

/// A scene placing `n` instances of a 2,304-triangle sphere in a row.
fn row_of_spheres(n: usize) -> Scene {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::splat(0.5)));
    let g = b.group();
    b.group_object(g, Mesh::uv_sphere(0.4, 48, 24), m);
    for k in 0..n {
        b.instance(g, Affine3A::from_translation(Vec3::X * k as f32));
    }
    b.build().unwrap()
}

/// N instances of a mesh cost O(N) memory: the stored triangles and BVHs do not grow
/// with N, the instanced ones do, and the acceleration memory grows by far less per
/// instance than the mesh's triangles take.
#[test]
fn instances_cost_memory_per_instance_not_per_triangle() {
    let tris = Mesh::uv_sphere(0.4, 48, 24).indices.len();
    let (small, large) = (row_of_spheres(100), row_of_spheres(1000));
    for (s, n) in [(&small, 100), (&large, 1000)] {
        assert_eq!(s.triangle_count(), tris);
        assert_eq!(s.bvh_count(), 2);
        assert_eq!(s.instance_count(), n);
        assert_eq!(s.instanced_triangle_count(), (n * tris) as u64);
    }
    let per_instance = (large.accel_memory_bytes() - small.accel_memory_bytes()) as f64 / 900.0;
    // A triangle takes 40 bytes in a BVH (its vertices and index), before nodes.
    let per_copy = (tris * 40) as f64;
    eprintln!("{per_instance:.0} bytes per instance; a copy of the mesh takes {per_copy:.0}");
    assert!(per_instance < 400.0, "{per_instance} bytes per instance");
    assert!(per_instance * 100.0 < per_copy);
}

#[test]
fn the_builder_refuses_bad_instances() {
    let build = |f: &dyn Fn(&mut SceneBuilder)| {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::ONE));
        let g = b.group();
        b.group_object(g, Mesh::rectangle(1.0, 1.0), m);
        f(&mut b);
        b.build()
    };
    let unknown = build(&|b| {
        b.instance(weft_render::GroupId(5), Affine3A::IDENTITY);
    });
    assert!(matches!(
        unknown,
        Err(SceneError::UnknownGroup { group: 5, .. })
    ));
    let singular = build(&|b| {
        b.instance(
            weft_render::GroupId(0),
            Affine3A::from_scale(Vec3::new(1.0, 0.0, 1.0)),
        );
    });
    assert!(matches!(
        singular,
        Err(SceneError::SingularTransform { instance: 0 })
    ));
    let far = build(&|b| {
        b.instance(
            weft_render::GroupId(0),
            Affine3A::from_translation(Vec3::X * 2e15),
        );
    });
    assert!(matches!(
        far,
        Err(SceneError::InstanceTooFar { instance: 0 })
    ));
    let bad_material = {
        let mut b = SceneBuilder::new();
        let g = b.group();
        b.group_object(g, Mesh::rectangle(1.0, 1.0), weft_render::MaterialId(9));
        b.instance(g, Affine3A::IDENTITY);
        b.build()
    };
    let err = bad_material.err().unwrap();
    assert!(
        matches!(err, SceneError::GroupObject { group: 0, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("material 9"), "{err}");
    let many = build(&|b| {
        for _ in 0..=MAX_INSTANCES {
            b.instance(weft_render::GroupId(0), Affine3A::IDENTITY);
        }
    });
    assert!(matches!(many, Err(SceneError::TooManyInstances(n)) if n == MAX_INSTANCES + 1));
    // A group placed by no instance is not rendered, and not an error.
    let unused = build(&|_| {}).unwrap();
    assert_eq!((unused.instance_count(), unused.bvh_count()), (0, 1));
}
