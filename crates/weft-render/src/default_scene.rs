//! The built-in default scene: the six fabric presets of the spec (section 5) side by side
//! on identical draped cloths, under a procedural sky (an importance-sampled environment
//! map with a bright sun region) and a square key light.

use std::f32::consts::PI;
use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use weft_bsdf::{Cloth, Fabric, FabricError, PRESET_KEYS};

use crate::Rgb;
use crate::camera::Camera;
use crate::light::{Emission, EnvMap, EnvMapError, Light, uv_to_dir};
use crate::material::Material;
use crate::mesh::Mesh;
use crate::scene::{Scene, SceneBuilder, SceneError};
use crate::settings::RenderSettings;
use crate::texture::ImageTexture;

/// Why the default scene could not be built.
#[derive(Debug, thiserror::Error)]
pub enum DefaultSceneError {
    /// A preset failed to load.
    #[error("fabric preset: {0}")]
    Fabric(#[from] FabricError),
    /// The sky failed to build.
    #[error("sky: {0}")]
    Sky(#[from] EnvMapError),
    /// The scene failed to build.
    #[error(transparent)]
    Scene(#[from] SceneError),
}

/// Render settings that finish in about a minute on a 2-core machine.
pub fn default_settings() -> RenderSettings {
    RenderSettings {
        resolution: (960, 540),
        spp: 32,
        max_depth: 6,
        rr_depth: 3,
        ..Default::default()
    }
}

/// A procedural sky: blue gradient above the horizon, dark ground, a warm sun region.
pub fn sky_image(width: usize, height: usize, sun: Vec3) -> ImageTexture {
    let mut pixels = Vec::with_capacity(width * height);
    for y in 0..height {
        for x in 0..width {
            let uv = glam::Vec2::new(
                (x as f32 + 0.5) / width as f32,
                (y as f32 + 0.5) / height as f32,
            );
            let d = uv_to_dir(uv);
            let c = if d.z > 0.0 {
                let t = d.z.powf(0.4);
                Rgb::new(0.9, 0.95, 1.0) * (1.0 - t) + Rgb::new(0.25, 0.45, 0.9) * t
            } else {
                Rgb::new(0.12, 0.1, 0.08)
            };
            let cos_sun = d.dot(sun);
            let glow = if cos_sun > 0.995 { 60.0 } else { 0.0 } + 2.0 * cos_sun.max(0.0).powi(32);
            pixels.push(c * 0.6 + Rgb::new(1.0, 0.85, 0.6) * glow);
        }
    }
    ImageTexture {
        width,
        height,
        pixels,
    }
}

/// Build the default scene.
pub fn default_scene() -> Result<Scene, DefaultSceneError> {
    let mut b = SceneBuilder::new();
    // Six identical drapes in a 3 x 2 grid, thread direction u along +x.
    let spacing = 2.1;
    for (i, key) in PRESET_KEYS.iter().enumerate() {
        let fabric = Fabric::preset(key)?;
        let mat = b.material(Material::cloth(Cloth::new(fabric)));
        let col = (i % 3) as f32 - 1.0;
        let row = (i / 3) as f32;
        let xf = Affine3A::from_translation(Vec3::new(col * spacing, row * spacing - 1.0, 0.0))
            * Affine3A::from_rotation_z(PI / 6.0);
        b.object(Mesh::drape(1.9, 0.8, 96).transformed(xf), mat);
    }
    // A dark floor.
    let floor = b.material(Material::diffuse(Rgb::splat(0.08)));
    b.object(
        Mesh::rectangle(12.0, 12.0)
            .transformed(Affine3A::from_translation(Vec3::new(0.0, 0.0, -0.01))),
        floor,
    );
    // Key light: a square emitter above and to the left, facing the cloths.
    let black = b.material(Material::Black);
    let key_pos = Vec3::new(-3.0, -4.0, 5.0);
    let key_xf = Affine3A::from_translation(key_pos)
        * Affine3A::from_mat3(rotation_to(
            Vec3::Z,
            (Vec3::new(0.0, 0.5, 0.0) - key_pos).normalize(),
        ));
    b.emitter(
        Mesh::rectangle(1.5, 1.5).transformed(key_xf),
        black,
        Emission {
            radiance: Rgb::new(1.0, 0.95, 0.9) * 40.0,
            two_sided: false,
        },
    );
    // Sky with the sun behind the cloths (rim light for velvet) and to the right.
    let sun = Vec3::new(0.5, 0.8, 0.35).normalize();
    b.light(Light::EnvMap(EnvMap::new(
        Arc::new(sky_image(256, 128, sun)),
        Mat3::IDENTITY,
        1.0,
    )?));
    b.camera(Camera::perspective(
        Vec3::new(0.0, -5.6, 4.6),
        Vec3::new(0.0, 0.25, 0.0),
        Vec3::Z,
        40.0,
    ));
    Ok(b.build()?)
}

/// The rotation taking unit vector `from` to unit vector `to`.
pub fn rotation_to(from: Vec3, to: Vec3) -> Mat3 {
    Mat3::from_quat(glam::Quat::from_rotation_arc(from, to))
}
