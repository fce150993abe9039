//! Masks (`MaskMaterial`): rays pass through where the surface is transparent. Closed
//! forms by hand, each image mean within 4 standard errors (significance about 6e-5 per
//! channel; renders seeded), and determinism.

mod common;

use std::f64::consts::PI;

use common::{assert_close, image_bits, render_mean, settings};
use glam::{Affine3A, Vec3};
use weft_render::{
    Camera, Emission, FloatTexture, Light, MaskMaterial, Material, Mesh, Projection,
    RenderSettings, Rgb, Scene, SceneBuilder, Strategy, render,
};

const STRATEGIES: [Strategy; 3] = [Strategy::Mis, Strategy::BsdfOnly, Strategy::LightOnly];

/// An orthographic camera looking straight down at the origin from height `z`, seeing a
/// tiny patch (so the image mean is the radiance there).
fn down_camera(z: f32) -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 0.0, z),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 1e-3 },
    )
}

/// A mask of constant `opacity` over `nested`.
fn mask(opacity: f32, nested: Material) -> Material {
    Material::Mask(MaskMaterial {
        opacity: FloatTexture::Constant(opacity),
        nested: Box::new(nested),
    })
}

/// A big plane at height `z` with material `m`.
fn plane(b: &mut SceneBuilder, z: f32, m: Material) {
    let id = b.material(m);
    b.object(
        Mesh::rectangle(100.0, 100.0).transformed(Affine3A::from_translation(Vec3::Z * z)),
        id,
    );
}

/// The camera sees an emitter of radiance L through a half-transparent black mask: half
/// of the camera rays pass, the others end on a surface that scatters nothing, so the
/// mean is L / 2 (for every strategy: only the camera ray's crossing matters).
#[test]
fn camera_rays_see_half_through_a_half_mask() {
    let l = Rgb::new(1.0, 0.5, 2.0);
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        let black = b.material(Material::Black);
        b.emitter(
            Mesh::rectangle(100.0, 100.0),
            black,
            Emission {
                radiance: l,
                two_sided: false,
            },
        );
        plane(&mut b, 1.0, mask(0.5, Material::Black));
        b.camera(down_camera(2.0));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 64));
        let expected = (l * 0.5).to_array().map(f64::from);
        assert_close(
            &format!("mask over emitter {strategy:?}"),
            mean,
            se,
            expected,
            4.0,
        );
    }
}

/// A point light of intensity I at height 4 over a diffuse floor of albedo a, with a
/// black mask of opacity 1/4 at height 2 between them and the camera below the mask:
/// the shadow ray's transmittance is 3/4 exactly, so the floor's radiance is
/// 3/4 a / pi I / 16, with no noise (the floor's other paths find nothing).
#[test]
fn shadow_rays_are_attenuated_by_the_mask() {
    let (a, i) = (0.6f32, 8.0f32);
    for strategy in STRATEGIES {
        let mut b = SceneBuilder::new();
        plane(&mut b, 0.0, Material::diffuse(Rgb::splat(a)));
        plane(&mut b, 2.0, mask(0.25, Material::Black));
        b.light(Light::Point {
            position: Vec3::new(0.0, 0.0, 4.0),
            intensity: Rgb::splat(i),
        });
        b.camera(down_camera(1.0));
        let scene = b.build().unwrap();
        let (mean, se) = render_mean(&scene, &settings(strategy, 16));
        let e = 0.75 * f64::from(a) / PI * f64::from(i) / 16.0;
        assert_close(&format!("mask shadow {strategy:?}"), mean, se, [e; 3], 4.0);
    }
}

/// An opaque mask is its nested material, bit for bit; a mask's image does not depend
/// on the number of threads.
#[test]
fn opaque_mask_is_the_material_and_masks_are_deterministic() {
    let scene = |floor: Material| {
        let mut b = SceneBuilder::new();
        plane(&mut b, 0.0, floor);
        plane(&mut b, 2.0, mask(0.3, Material::diffuse(Rgb::splat(0.5))));
        b.light(Light::Point {
            position: Vec3::new(0.5, 0.0, 4.0),
            intensity: Rgb::splat(8.0),
        });
        b.camera(Camera::perspective(
            Vec3::new(0.0, -3.0, 1.0),
            Vec3::ZERO,
            Vec3::Z,
            60.0,
        ));
        b.build().unwrap()
    };
    let diffuse = Material::diffuse(Rgb::new(0.7, 0.6, 0.5));
    let mut s = settings(Strategy::Mis, 8);
    s.threads = Some(1);
    fn bits(scene: Scene, s: &RenderSettings) -> Vec<u32> {
        image_bits(&render(&scene, s, &|_, _| {}).unwrap().0)
    }
    let bare = bits(scene(diffuse.clone()), &s);
    assert_eq!(bare, bits(scene(mask(1.0, diffuse.clone())), &s));
    let masked = scene(mask(0.5, diffuse));
    let one = bits(masked, &s);
    s.threads = Some(3);
    let masked = scene(mask(0.5, Material::diffuse(Rgb::new(0.7, 0.6, 0.5))));
    assert_eq!(one, bits(masked, &s));
    assert_ne!(one, bare);
}
