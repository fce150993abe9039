//! weft's path tracer for cloth scenes.
//!
//! Build a scene in code with [`SceneBuilder`], render it with [`render`], and write the
//! result with [`Image::write_png`] / [`Image::write_exr`]:
//!
//! ```
//! use weft_render::*;
//! use glam::Vec3;
//!
//! let mut b = SceneBuilder::new();
//! let grey = b.material(Material::diffuse(Rgb::splat(0.5)));
//! b.object(Mesh::uv_sphere(1.0, 32, 16), grey);
//! b.light(Light::ConstantEnv { radiance: Rgb::ONE });
//! b.camera(Camera::perspective(Vec3::new(0.0, -4.0, 0.0), Vec3::ZERO, Vec3::Z, 40.0));
//! let scene = b.build().unwrap();
//! let settings = RenderSettings { resolution: (32, 32), spp: 4, ..Default::default() };
//! let (image, stats) = render(&scene, &settings, &|_, _| {}).unwrap();
//! assert_eq!(image.pixels.len(), 32 * 32);
//! assert_eq!(stats.dropped, 0);
//! ```
//!
//! Conventions (docs/conventions.md): world up is +z; `wi` points to the light, `wo` to
//! the viewer; every material's `eval` includes the cosine; pdfs are per solid angle.

pub mod accel;
pub mod atomic;
pub mod bench_scenes;
pub mod camera;
pub mod checkpoint;
pub mod default_scene;
pub mod distribution;
pub mod envmap_io;
pub mod film;
mod interaction;
pub mod light;
pub mod material;
pub mod math;
pub mod mesh;
pub mod part;
pub mod progressive;
pub mod render;
pub mod rng;
pub mod scene;
pub mod texture;

pub use camera::{Camera, Projection};
pub use checkpoint::{Checkpoint, CheckpointError, CheckpointErrorKind, CheckpointRef};
pub use film::{Filter, Image, ToneMap};
pub use light::{Emission, EnvMap, EnvMapError, Light};
pub use material::{
    ClothMaterial, ConductorFresnel, ConductorMaterial, DielectricMaterial, DiffuseMaterial,
    Material, PlasticMaterial,
};
pub use mesh::Mesh;
pub use part::{Batch, MergeError, Part, PartError, PartInfo, merge};
pub use progressive::{Film, PassStats, Region, Renderer};
pub use render::{Output, RenderSettings, RenderStats, Strategy, render};
pub use rng::SampleStream;
pub use scene::{Scene, SceneBuilder};
pub use texture::{Checkerboard, ImageTexture, RgbTexture, Texture, TextureContext};

/// Linear RGB (x = red, y = green, z = blue): weft-core's, the same type as weft-bsdf's.
pub use weft_core::Rgb;
