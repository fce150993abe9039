//! Analytic scenes with closed-form answers, for every light type and every direct-light
//! strategy. Each image mean must lie within 4 standard errors of the closed form
//! (significance about 6e-5 per channel; all renders are seeded).

mod common;

use std::f64::consts::PI;
use std::sync::Arc;

use common::{assert_close, render_mean, settings};
use glam::{Affine3A, Mat3, Vec3};
use weft_render::{
    Camera, Emission, EnvMap, ImageTexture, Light, Material, Mesh, Projection, Rgb, SceneBuilder,
    Strategy,
};
use weft_render::{load_hdr_image, write_hdr};

const STRATEGIES: [Strategy; 3] = [Strategy::Mis, Strategy::BsdfOnly, Strategy::LightOnly];

/// An orthographic camera looking straight down at the origin from height `z`, seeing a
/// tiny patch (so the image mean is the radiance at the origin).
fn down_camera(z: f32) -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 0.0, z),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 1e-3 },
    )
}

/// A big diffuse floor of albedo `a` at z = 0.
fn floor(b: &mut SceneBuilder, a: f32) {
    let m = b.material(Material::diffuse(Rgb::splat(a)));
    b.object(Mesh::rectangle(100.0, 100.0), m);
}

#[test]
fn inside_emissive_diffuse_sphere_is_e_over_one_minus_a() {
    // A closed surface of albedo a emitting e: radiance e / (1 - a) everywhere inside.
    // Flat shading so the closed-form holds exactly for the polyhedron.
    let (a, e) = (0.5f32, Rgb::new(0.5, 0.25, 1.0));
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::splat(a)));
        b.emitter(
            Mesh::uv_sphere(1.0, 24, 12).flat(),
            m,
            Emission {
                radiance: e,
                two_sided: true,
            },
        );
        b.camera(Camera::perspective(
            Vec3::new(0.1, 0.2, -0.1),
            Vec3::new(1.0, 0.3, 0.2),
            Vec3::Z,
            90.0,
        ));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 64));
        let expected = (e / (1.0 - a)).to_array().map(f64::from);
        assert_close(
            &format!("emissive sphere {strategy:?}"),
            mean,
            se,
            expected,
            4.0,
        );
    }
}

fn sphere_in_environment(light: Light, l: [f64; 3], name: &str) {
    // A convex diffuse object in a uniform environment: radiance a L, no interreflection.
    let a = 0.6f32;
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::splat(a)));
        b.object(Mesh::uv_sphere(1.0, 48, 24).flat(), m);
        b.light(light.clone());
        b.camera(Camera::look_at(
            Vec3::new(0.3, -3.0, 0.2),
            Vec3::new(0.3, 0.0, 0.2),
            Vec3::Z,
            Projection::Orthographic { height: 0.5 },
        ));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 32));
        let expected = l.map(|x| x * a as f64);
        assert_close(&format!("{name} {strategy:?}"), mean, se, expected, 4.0);
    }
}

#[test]
fn diffuse_sphere_in_constant_environment_is_a_l() {
    sphere_in_environment(
        Light::ConstantEnv {
            radiance: Rgb::new(1.0, 2.0, 0.5),
        },
        [1.0, 2.0, 0.5],
        "constant environment",
    );
}

fn constant_image(path: &std::path::Path, value: Rgb) {
    let img = ImageTexture {
        width: 16,
        height: 8,
        pixels: vec![value; 128],
    };
    write_hdr(path, &img).unwrap();
}

#[test]
fn diffuse_sphere_in_uniform_hdr_and_exr_maps_is_a_l() {
    let dir = std::env::temp_dir().join(format!("weft-furnace-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hdr = dir.join("uniform.hdr");
    constant_image(&hdr, Rgb::new(1.0, 0.5, 2.0));
    let img = load_hdr_image(&hdr).unwrap();
    // The same image through OpenEXR.
    let exr_path = dir.join("uniform.exr");
    let film = weft_render::Image {
        width: img.width as u32,
        height: img.height as u32,
        pixels: img.pixels.clone(),
        variance: vec![Rgb::ZERO; img.pixels.len()],
    };
    film.write_exr(&exr_path).unwrap();
    let img_exr = load_hdr_image(&exr_path).unwrap();
    assert_eq!(img_exr.pixels, img.pixels);
    let scale = 1.5f32;
    let light =
        Light::EnvMap(EnvMap::new(Arc::new(img), Mat3::from_rotation_x(0.7), scale).unwrap());
    sphere_in_environment(light, [1.5, 0.75, 3.0], "uniform env map");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn diffuse_plane_under_varying_rotated_env_map_matches_band_integral() {
    // A horizontal diffuse plane sees the upper hemisphere: L = a / pi * E with
    // E = sum over map rows of mean(row) * pi * (sin^2 theta_1 - sin^2 theta_0), for the
    // rows the rotation brings above the horizon (a half turn about x flips the map).
    let (w, h) = (32usize, 16usize);
    let mut pixels = Vec::new();
    for y in 0..h {
        for x in 0..w {
            let v = 0.2
                + ((x * 7 + y * 13) % 11) as f32 * 0.3
                + if (x, y) == (5, 12) { 40.0 } else { 0.0 };
            pixels.push(Rgb::new(v, 0.5 * v, 1.0));
        }
    }
    let img = ImageTexture {
        width: w,
        height: h,
        pixels,
    };
    let a = 0.5f64;
    let scale = 0.8f64;
    let mut e = [0.0f64; 3];
    for y in h / 2..h {
        // After the half turn, map rows below the map's horizon face world up.
        let t0 = PI * y as f64 / h as f64;
        let t1 = PI * (y + 1) as f64 / h as f64;
        let band = PI * (t1.sin().powi(2) - t0.sin().powi(2)).abs();
        let mut mean = [0.0f64; 3];
        for x in 0..w {
            let p = img.pixels[y * w + x];
            for c in 0..3 {
                mean[c] += p[c] as f64 / w as f64;
            }
        }
        for c in 0..3 {
            e[c] += band * mean[c] * scale;
        }
    }
    let expected = e.map(|x| a / PI * x);
    let rotation = Mat3::from_rotation_x(std::f32::consts::PI);
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        floor(&mut b, a as f32);
        b.light(Light::EnvMap(
            EnvMap::new(Arc::new(img.clone()), rotation, scale as f32).unwrap(),
        ));
        b.camera(down_camera(1.0));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 64));
        assert_close(
            &format!("plane under env map {strategy:?}"),
            mean,
            se,
            expected,
            4.0,
        );
    }
}

#[test]
fn diffuse_plane_under_point_spot_and_directional_lights() {
    // Delta lights: radiance a / pi * E, with E = I cos / d^2 or E cos.
    let a = 0.5f32;
    let cases: Vec<(&str, Light, f64)> = vec![
        (
            "point",
            Light::Point {
                position: Vec3::new(0.0, 0.0, 2.0),
                intensity: Rgb::splat(8.0),
            },
            8.0 / 4.0,
        ),
        (
            "point off-axis",
            Light::Point {
                position: Vec3::new(1.5, 0.0, 2.0),
                intensity: Rgb::splat(8.0),
            },
            8.0 * (2.0 / 2.5) / 6.25,
        ),
        (
            "spot inside the cone",
            Light::spot(
                Vec3::new(0.0, 0.0, 2.0),
                Vec3::ZERO,
                Rgb::splat(8.0),
                20.0,
                30.0,
            ),
            8.0 / 4.0,
        ),
        (
            "spot outside the cone",
            Light::spot(
                Vec3::new(2.0, 0.0, 2.0),
                Vec3::new(2.0, 0.0, 0.0),
                Rgb::splat(8.0),
                20.0,
                30.0,
            ),
            0.0,
        ),
        (
            "directional",
            Light::Directional {
                direction: Vec3::new(0.0, (60f32).to_radians().sin(), (60f32).to_radians().cos()),
                irradiance: Rgb::splat(3.0),
            },
            3.0 * 0.5,
        ),
    ];
    for (name, light, e) in cases {
        for strategy in STRATEGIES {
            let mut b = SceneBuilder::new();
            floor(&mut b, a);
            b.light(light.clone());
            b.camera(down_camera(1.0));
            let scene = b.build().unwrap();
            let (mean, se) = render_mean(&scene, &settings(strategy, 4));
            let expected = [a as f64 / PI * e; 3];
            assert_close(&format!("{name} {strategy:?}"), mean, se, expected, 4.0);
        }
    }
}

/// Form factor from a point to a parallel rectangle a x b at distance c, the point below
/// one corner.
fn corner_form_factor(a: f64, b: f64, c: f64) -> f64 {
    let (x, y) = (a / c, b / c);
    let (sx, sy) = ((1.0 + x * x).sqrt(), (1.0 + y * y).sqrt());
    (x / sx * (y / sx).atan() + y / sy * (x / sy).atan()) / (2.0 * PI)
}

#[test]
fn diffuse_plane_under_square_area_light_matches_form_factor() {
    // A one-sided square emitter of radiance Le, edge 2, at height 1 facing down:
    // radiance of the plane below its centre = a * Le * F, F = 4 corner factors.
    let (a, le, half, c) = (0.5f32, 2.0f32, 1.0f64, 1.0f64);
    let f = 4.0 * corner_form_factor(half, half, c);
    for strategy in STRATEGIES {
        for two_sided in [false, true] {
            let mut b = SceneBuilder::new();
            floor(&mut b, a);
            let black = b.material(Material::Black);
            let xf = Affine3A::from_translation(Vec3::new(0.0, 0.0, c as f32))
                * Affine3A::from_rotation_x(std::f32::consts::PI);
            b.emitter(
                Mesh::rectangle(2.0 * half as f32, 2.0 * half as f32).transformed(xf),
                black,
                Emission {
                    radiance: Rgb::splat(le),
                    two_sided,
                },
            );
            b.camera(down_camera(0.5));
            let scene = b.build().unwrap();
            let (mean, se) = render_mean(&scene, &settings(strategy, 128));
            let expected = [(a * le) as f64 * f; 3];
            assert_close(
                &format!("square light two_sided={two_sided} {strategy:?}"),
                mean,
                se,
                expected,
                4.0,
            );
        }
    }
}

#[test]
fn upward_facing_emitter_does_not_light_the_floor() {
    // The same square light facing away: a one-sided emitter lights nothing below.
    let mut b = SceneBuilder::new();
    floor(&mut b, 0.5);
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(2.0, 2.0).transformed(Affine3A::from_translation(Vec3::Z)),
        black,
        Emission {
            radiance: Rgb::splat(2.0),
            two_sided: false,
        },
    );
    b.camera(down_camera(0.5));
    let scene = b.build().unwrap();
    let (mean, _) = render_mean(&scene, &settings(Strategy::Mis, 16));
    assert_eq!(mean, [0.0; 3]);
}

#[test]
fn glass_mirror_and_white_plastic_spheres_in_constant_environment_are_invisible() {
    // Lossless specular objects in a uniform environment: every path ends in the
    // environment with weight 1 (for glass the eta^2 radiance scaling cancels between
    // entering and leaving), so the image is exactly L. Paths trapped by total internal
    // reflection need a deep max depth.
    let l = Rgb::new(0.5, 1.0, 2.0);
    for (name, material) in [
        ("glass", Material::dielectric(1.5)),
        // A white base under a lossless coat reflects all light: F at the coat, the rest
        // through it ((1 - Fdr_ext) = eta^2 (1 - Fdr_int)), so it vanishes too.
        (
            "white plastic",
            Material::plastic(weft_render::RgbTexture::Constant(Rgb::ONE), 1.5, false),
        ),
        (
            "mirror",
            Material::conductor(weft_render::ConductorFresnel::Reflectance(Rgb::ONE), 0.0),
        ),
    ] {
        for strategy in STRATEGIES {
            let mut b = SceneBuilder::new();
            let m = b.material(material.clone());
            b.object(Mesh::uv_sphere(1.0, 48, 24), m);
            b.light(Light::ConstantEnv { radiance: l });
            b.camera(Camera::perspective(
                Vec3::new(0.0, -4.0, 0.0),
                Vec3::ZERO,
                Vec3::Z,
                30.0,
            ));
            let scene = b.build().unwrap();
            let mut s = settings(strategy, 16);
            s.rr_depth = 1000;
            let (mean, se) = render_mean(&scene, &s);
            let expected = l.to_array().map(f64::from);
            assert_close(&format!("{name} {strategy:?}"), mean, se, expected, 4.0);
        }
    }
}
