//! A closed form for the estimator of scenes whose lights split into two groups with an
//! environment map (`light/sampler/groups.rs`): the first vertex takes one sample of the
//! finite lights and two of the map, each weighed by a half, or at a glossy (not
//! Lambertian) BSDF four of the map and two BSDF samples that look for it, with Veach's
//! multi-sample MIS weights. The image mean must lie within 4 standard errors of the
//! closed form.

mod common;

use std::sync::Arc;

use common::{assert_close, render_mean, settings};
use glam::{Affine3A, Mat3, Vec3};
use weft_render::{
    BlendMaterial, Camera, Emission, EnvMap, FloatTexture, ImageTexture, Light, Material, Mesh,
    Projection, Rgb, SceneBuilder, Strategy,
};

#[test]
fn a_plane_under_an_azimuthal_map_beside_a_light_below_it_is_a_times_the_maps_mean() {
    let a = 0.6f64;
    plane_under_azimuthal_map(Material::diffuse(Rgb::splat(a as f32)), [a; 3], "");
}

/// The same with a blend of two Lambertian materials, whose model is not the diffuse one
/// (so the vertex takes the glossy count of samples: four of the map, two BSDF samples
/// for it) and whose albedo is the blend of theirs.
#[test]
fn a_blend_of_two_lambertians_under_the_map_is_its_blended_albedo_times_the_maps_mean() {
    let (a1, a2, t) = ([0.8f64, 0.3, 0.5], [0.2f64, 0.7, 0.4], 0.3f64);
    let lambert = |a: [f64; 3]| Box::new(Material::diffuse(Rgb::from(a.map(|x| x as f32))));
    let blend = Material::Blend(BlendMaterial {
        weight: FloatTexture::Constant(t as f32),
        first: lambert(a1),
        second: lambert(a2),
    });
    let albedo = [0, 1, 2].map(|c| (1.0 - t) * a1[c] + t * a2[c]);
    plane_under_azimuthal_map(blend, albedo, ", blend");
}

/// Renders a plane of `material` (albedo `albedo` per channel) under the map beside the
/// light below it, with each strategy, against the closed form.
fn plane_under_azimuthal_map(material: Material, albedo: [f64; 3], label: &str) {
    // A map constant in theta whose columns vary, one of them a bright strip (a sun at
    // every height): its bilinear blend averages over phi to the columns' mean, so a
    // horizontal plane's irradiance from the upper hemisphere is pi * mean and a diffuse
    // plane of albedo a has radiance a * mean. A one-sided square below the plane, facing
    // up, lights only the plane's underside: it makes the scene split (a finite light
    // beside the map) without adding to the radiance the camera sees from above.
    let (w, h) = (24usize, 12usize);
    let column = |x: usize| {
        let v = 0.3 + ((x * 5) % 7) as f32 * 0.2 + if x == 7 { 80.0 } else { 0.0 };
        Rgb::new(v, 0.6 * v, 0.2 + 0.1 * v)
    };
    let pixels = (0..w * h).map(|k| column(k % w)).collect();
    let img = ImageTexture {
        width: w,
        height: h,
        pixels,
    };
    let scale = 0.5f64;
    let mut mean = [0.0f64; 3];
    for x in 0..w {
        let c = column(x);
        for (m, v) in mean.iter_mut().zip([c.x, c.y, c.z]) {
            *m += f64::from(v) / w as f64;
        }
    }
    let expected = [0, 1, 2].map(|c| albedo[c] * mean[c] * scale);
    for strategy in [Strategy::Mis, Strategy::BsdfOnly, Strategy::LightOnly] {
        let mut b = SceneBuilder::new();
        let m = b.material(material.clone());
        b.object(Mesh::rectangle(1.0, 1.0), m);
        let black = b.material(Material::Black);
        b.emitter(
            Mesh::rectangle(2.0, 2.0).transformed(Affine3A::from_translation(-Vec3::Z)),
            black,
            Emission {
                radiance: Rgb::splat(5.0),
                two_sided: false,
            },
        );
        b.light(Light::EnvMap(
            EnvMap::new(
                Arc::new(img.clone()),
                Mat3::from_rotation_z(0.4),
                scale as f32,
            )
            .unwrap(),
        ));
        b.camera(Camera::look_at(
            Vec3::new(0.0, 0.0, 1.0),
            Vec3::ZERO,
            Vec3::Y,
            Projection::Orthographic { height: 1e-3 },
        ));
        let scene = b.build().unwrap();
        let (got, se) = render_mean(&scene, &settings(strategy, 64));
        assert_close(
            &format!("plane under an azimuthal map, split{label} {strategy:?}"),
            got,
            se,
            expected,
            4.0,
        );
    }
}
