//! Build and render a scene in code: a satin drape on a floor under a sky and a key light.
//!
//! Run with `cargo run --release -p weft-render --example custom_scene [out.png]`.

use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use weft_bsdf::{Cloth, Fabric};
use weft_render::sky_image;
use weft_render::{
    Camera, Emission, EnvMap, Light, Material, Mesh, RenderSettings, Rgb, SceneBuilder, ToneMap,
    render,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "custom_scene.png".into());
    let mut b = SceneBuilder::new();

    // Satin in front, the satin's back face behind, threads turned 30 degrees.
    let cloth = Cloth {
        front: Fabric::preset("polyester-satin-charmeuse")?,
        back: Fabric::preset("polyester-satin-charmeuse-back")?,
        rotation: 30f32.to_radians(),
    };
    let satin = b.material(Material::cloth(cloth));
    b.object(Mesh::drape(2.0, 0.7, 64), satin);

    let floor = b.material(Material::diffuse(Rgb::splat(0.2)));
    b.object(
        Mesh::rectangle(8.0, 8.0).transformed(Affine3A::from_translation(-0.01 * Vec3::Z)),
        floor,
    );

    // A square key light facing down, and a sky.
    let black = b.material(Material::Black);
    b.emitter(
        Mesh::rectangle(1.0, 1.0).transformed(
            Affine3A::from_translation(Vec3::new(-1.5, -1.5, 3.0))
                * Affine3A::from_rotation_x(std::f32::consts::PI),
        ),
        black,
        Emission {
            radiance: Rgb::splat(30.0),
            two_sided: false,
        },
    );
    let sun = Vec3::new(0.4, 0.7, 0.5).normalize();
    b.light(Light::EnvMap(EnvMap::new(
        Arc::new(sky_image(128, 64, sun)),
        Mat3::IDENTITY,
        1.0,
    )?));
    b.camera(Camera::perspective(
        Vec3::new(0.0, -4.5, 3.0),
        Vec3::new(0.0, 0.0, 0.2),
        Vec3::Z,
        40.0,
    ));
    let scene = b.build()?;

    let settings = RenderSettings {
        resolution: (320, 240),
        spp: 16,
        ..Default::default()
    };
    let (image, stats) = render(&scene, &settings, &|_, _| {})?;
    image.write_png(std::path::Path::new(&out), 0.0, ToneMap::Aces)?;
    let mean = image.mean();
    let se = image.mean_standard_error();
    println!(
        "wrote {out}: mean {mean:.4?} +- {se:?}, {:.2} s, {:.2} M rays/s, {} dropped",
        stats.time.as_secs_f64(),
        stats.rays_per_second() / 1e6,
        stats.dropped
    );
    Ok(())
}
