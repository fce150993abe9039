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
//!
//! # Where things are
//!
//! A render flows scene -> integrator -> film: a [`SceneBuilder`] compiles meshes,
//! [`Material`]s, [`Light`]s and a [`Camera`] into a [`Scene`] (a BVH over its
//! triangles, and for instanced groups one BVH per group under a tree of the instances);
//! a [`Renderer`] runs passes over the tiles of a [`Film`], tracing each
//! camera sample's path with the integrator, which sees materials through their BSDF and
//! lights through one interface; the film's [`Image`] is written as PNG or EXR, or as a
//! [`Part`] to [`merge`] with others.
//!
//! The modules are private; this page is the API. Inside: `material/` (one file per
//! material), `texture/`, `light/`, `integrator/` (path tracing, debug outputs), `film/`
//! (filters, pixel sums, tiles, regions, images, parts), `settings`, `renderer` (passes),
//! `scene` and `interaction` (hits, BSDFs, spawned rays), `accel` (BVH), `camera`, `mesh`,
//! `checkpoint`, and the shared core in the weft-core crate.

mod accel;
mod atomic;
pub mod bench_scenes;
mod camera;
mod channels;
mod checkpoint;
mod default_scene;
mod differential;
mod distribution;
mod envmap_io;
mod error;
mod film;
pub mod input;
mod integrator;
mod interaction;
mod light;
mod material;
mod math;
mod mesh;
#[cfg(any(test, feature = "ray-sets"))]
pub mod ray_sets;
mod renderer;
mod rng;
mod scene;
mod settings;
mod texture;

pub use accel::Bvh;
#[cfg(feature = "trav-stats")]
pub use accel::{Outcome, TravStats, trav_stats};
pub use atomic::{remove_stale_temporaries, write_all_atomic, write_atomic};
pub use camera::{Camera, FilmWindow, Projection};
pub use channels::{AovKind, ChannelGroup, ChannelSource, SRGB_TO_XYZ, channel_names};
pub use checkpoint::{
    CHECKPOINT_MAGIC, CHECKPOINT_VERSION, Checkpoint, CheckpointError, CheckpointErrorKind,
    CheckpointRef,
};
pub use default_scene::{
    DefaultSceneError, default_scene, default_settings, rotation_to, sky_image,
};
pub use differential::{RayDifferential, UvFootprint};
pub use envmap_io::{LoadError, load_hdr_image, write_hdr};
pub use error::RenderError;
pub use film::{
    Batch, Film, Filter, Image, MergeError, OutputError, PART_ATTRIBUTE, Part, PartError, PartInfo,
    PixelAccumulator, Reconstruction, Region, SPLAT_TILE_SIZE, ToneMap, merge, splat_tile_size,
};
pub use light::{AreaLight, Emission, EnvMap, EnvMapError, Light, ProjectiveKind, ProjectiveLight};
pub use material::{
    BlendMaterial, ClothMaterial, ConductorFresnel, ConductorMaterial, DielectricMaterial,
    DiffuseMaterial, MaskMaterial, Material, MicrofacetKind, Perturbation, PerturbedMaterial,
    PlasticMaterial, RoughDielectricMaterial, RoughPlasticMaterial, Roughness,
    ThinDielectricMaterial, TwoSidedMaterial, WovenClothMaterial,
};
pub use material::{
    PrincipledMaterial, PrincipledRates, PrincipledThinMaterial, PrincipledThinRates,
    eta_from_specular, eta_given,
};
pub use mesh::{MAX_COORDINATE, Mesh, MeshError};
pub use renderer::{PassStats, RenderStats, Renderer, render, stream_seed};
pub use rng::SampleStream;
pub use scene::{GroupId, MAX_INSTANCES, MaterialId, ObjectInfo, Scene, SceneBuilder, SceneError};
pub use settings::{Output, RenderSettings, SamplerKind, Strategy};
pub use texture::{
    Bitmap, Checkerboard, FloatTexture, ImageTexture, LocalGeometry, Mapped, MeshAttribute,
    NO_TRIANGLE, RgbTexture, Texture, TextureContext, Wrap,
};
/// Linear RGB (x = red, y = green, z = blue): weft-core's, the same type as weft-bsdf's.
pub use weft_core::Rgb;
pub use weft_core::{Frame, Ray};
