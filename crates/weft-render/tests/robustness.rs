//! Non-finite samples are dropped and counted, never written; textured cloth albedos
//! reach the BSDF.

use glam::Vec3;
use weft_bsdf::{Cloth, Fabric};
use weft_render::{
    Camera, ClothMaterial, Light, Material, Mesh, Projection, RenderSettings, Rgb, RgbTexture,
    SceneBuilder, render,
};

fn down_camera() -> Camera {
    Camera::look_at(
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::ZERO,
        Vec3::Y,
        Projection::Orthographic { height: 0.5 },
    )
}

#[test]
fn non_finite_samples_are_dropped_and_counted() {
    let mut b = SceneBuilder::new();
    let m = b.material(Material::diffuse(Rgb::splat(0.5)));
    b.object(Mesh::rectangle(4.0, 4.0), m);
    b.light(Light::Point {
        position: Vec3::new(0.0, 0.0, 2.0),
        intensity: Rgb::splat(f32::INFINITY),
    });
    b.camera(down_camera());
    let scene = b.build().unwrap();
    let settings = RenderSettings {
        resolution: (8, 8),
        spp: 4,
        ..Default::default()
    };
    let (img, stats) = render(&scene, &settings, &|_, _| {}).unwrap();
    assert_eq!(stats.dropped, 8 * 8 * 4);
    assert!(
        img.pixels
            .iter()
            .chain(&img.variance)
            .all(|p| p.is_finite())
    );
}

#[test]
fn cloth_albedo_textures_change_the_image() {
    let render_with = |albedo: Option<Box<[RgbTexture; 2]>>| {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::Cloth(ClothMaterial {
            cloth: Box::new(Cloth::new(Fabric::preset("linen-plain").unwrap())),
            albedo,
        }));
        b.object(Mesh::rectangle(4.0, 4.0), m);
        b.light(Light::ConstantEnv { radiance: Rgb::ONE });
        b.camera(down_camera());
        let scene = b.build().unwrap();
        let settings = RenderSettings {
            resolution: (8, 8),
            spp: 16,
            max_depth: 1,
            ..Default::default()
        };
        render(&scene, &settings, &|_, _| {}).unwrap().0.mean()
    };
    let plain = render_with(None);
    let red = Rgb::new(0.9, 0.0, 0.0);
    let textured = render_with(Some(Box::new([
        RgbTexture::Constant(red),
        RgbTexture::Constant(red),
    ])));
    // Linen's own albedo is bluish; a red albedo moves energy from blue to red (the
    // white surface reflection stays).
    assert!(textured[0] > plain[0] * 1.5, "{textured:?} vs {plain:?}");
    assert!(textured[2] < plain[2], "{textured:?} vs {plain:?}");
}

#[test]
fn geometry_beyond_the_coordinate_limit_is_an_error_not_a_bvh_panic() {
    use glam::Affine3A;
    use weft_render::{MAX_COORDINATE, MeshError, SceneError};
    // 1e19 and beyond made the BVH builder panic; 1e14 is within the limit and builds.
    for (scale, ok) in [(1e14f32, true), (1e19, false), (1e20, false), (1e38, false)] {
        let mut b = SceneBuilder::new();
        let m = b.material(Material::diffuse(Rgb::splat(0.5)));
        b.object(
            Mesh::cube(1.0).transformed(Affine3A::from_scale(Vec3::splat(scale))),
            m,
        );
        match b.build() {
            Ok(_) => assert!(ok, "a cube scaled by {scale:e} was accepted"),
            Err(SceneError::Mesh {
                source: MeshError::TooFar { position, .. },
                ..
            }) => {
                assert!(!ok, "a cube scaled by {scale:e} was refused");
                assert!(position.abs().max_element() > MAX_COORDINATE);
            }
            Err(e) => panic!("scale {scale:e}: {e}"),
        }
    }
}
