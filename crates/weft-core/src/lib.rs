//! The small core every weft crate shares: colours, shading frames, rays, Fresnel
//! reflectance, warps from the unit square, the PCG32 generator and the MIS weight.
//!
//! No I/O, no threads, no allocation: only `glam`. Conventions (docs/conventions.md): the
//! local shading frame is (u, v, n) with z the normal; `wi` points to the light, `wo` to
//! the viewer; pdfs are per solid angle.
//!
//! ```
//! use weft_core::{Frame, Pcg32, Vec2, Vec3, power_heuristic, sample_cosine_hemisphere};
//!
//! let frame = Frame::from_normal(Vec3::Z);
//! let mut rng = Pcg32::new(7);
//! let wi = sample_cosine_hemisphere(Vec2::new(rng.next_f32(), rng.next_f32()));
//! assert!(frame.to_world(wi).z >= 0.0);
//! assert_eq!(power_heuristic(1.0, 0.0), 1.0);
//! ```

mod bsdf_sample;
mod direction;
mod frame;
mod fresnel;
mod ray;
mod rng;
mod sampling;

pub use bsdf_sample::BsdfSample;
pub use direction::normalize_f64;
pub use frame::Frame;
pub use fresnel::{fr_complex, fr_dielectric, fr_diffuse_reflectance, fr_exact, fr_schlick};
pub use glam::{Vec2, Vec3};
pub use ray::Ray;
pub use rng::{Pcg32, mix64};
pub use sampling::{
    power_heuristic, sample_cosine_hemisphere, sample_disk_concentric, sample_uniform_sphere,
    sample_uniform_triangle,
};

/// Linear RGB (x = red, y = green, z = blue).
pub type Rgb = glam::Vec3;
