//! The image is a function of the scene, the settings and the seed alone: bit-identical
//! for 1 and 2 threads and across runs, and different for a different seed.

use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use weft_bsdf::{Cloth, Fabric};
use weft_render::default_scene::sky_image;
use weft_render::{
    Camera, Emission, EnvMap, Light, Material, Mesh, RenderSettings, Rgb, Scene, SceneBuilder,
    render,
};

fn scene() -> Scene {
    let mut b = SceneBuilder::new();
    let cloth = b.material(Material::cloth(Cloth::new(
        Fabric::preset("polyester-satin-charmeuse").unwrap(),
    )));
    b.object(Mesh::drape(2.0, 0.6, 24), cloth);
    let floor = b.material(Material::diffuse(Rgb::splat(0.3)));
    b.object(
        Mesh::rectangle(6.0, 6.0).transformed(Affine3A::from_translation(-0.01 * Vec3::Z)),
        floor,
    );
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(0.5, 0.5).transformed(
            Affine3A::from_translation(Vec3::new(1.0, -1.0, 2.0)) * Affine3A::from_rotation_x(3.0),
        ),
        black,
        Emission {
            radiance: Rgb::splat(20.0),
            two_sided: false,
        },
    );
    b.light(Light::EnvMap(
        EnvMap::new(
            Arc::new(sky_image(32, 16, Vec3::new(0.3, 0.5, 0.8).normalize())),
            Mat3::IDENTITY,
            1.0,
        )
        .unwrap(),
    ));
    b.light(Light::Point {
        position: Vec3::new(-1.0, -1.0, 1.5),
        intensity: Rgb::splat(2.0),
    });
    b.camera(Camera::perspective(
        Vec3::new(0.0, -4.0, 3.0),
        Vec3::ZERO,
        Vec3::Z,
        40.0,
    ));
    b.build().unwrap()
}

fn bits(s: &Scene, threads: usize, seed: u64) -> Vec<u32> {
    let settings = RenderSettings {
        resolution: (40, 30),
        spp: 4,
        seed,
        threads: Some(threads),
        tile_size: 8,
        ..Default::default()
    };
    let (img, _) = render(s, &settings, &|_, _| {}).unwrap();
    img.pixels
        .iter()
        .chain(img.variance.iter())
        .flat_map(|p| p.to_array().map(f32::to_bits))
        .collect()
}

#[test]
fn one_and_two_threads_give_identical_images() {
    let s = scene();
    assert_eq!(bits(&s, 1, 3), bits(&s, 2, 3));
}

#[test]
fn two_runs_give_identical_images_and_seeds_matter() {
    let s = scene();
    let a = bits(&s, 2, 3);
    assert_eq!(a, bits(&s, 2, 3));
    assert_ne!(a, bits(&s, 2, 4));
}
