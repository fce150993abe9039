//! The microcylinder cloth BSDF of Sadeghi, Bisker, de Deken and Jensen, "A Practical
//! Microcylinder Appearance Model for Cloth Rendering", ACM TOG 32(2), 2013, exactly as
//! weft's specification (`docs/model.md`, "the spec") defines it.
//!
//! A woven fabric is two orthogonal sets of threads, each thread a microcylinder whose
//! tangent tilts along the thread by a tangent curve. Each thread sample scatters light
//! by surface reflection and volume scattering, with shadowing/masking and reweighting by
//! visible length; the fabric averages its threads with a fixed quadrature.
//!
//! The crate has no I/O and no threads so any renderer can embed it. All evaluation is in
//! the local frame `(u, v, n)`: `u` the warp, `v = n x u` the weft, `n` the normal;
//! `wi` points to the light, `wo` to the viewer.
//!
//! [`Fabric::eval`] returns the *projected* BSDF F: it already contains the cosine, so a
//! renderer integrates it against incident radiance without another `|wi.n|`.
//! [`Fabric::sample`] and [`Fabric::pdf`] importance-sample it; a *sampler*
//! ([`FabricSampler`], [`ClothSampler`]) is the sampling table of one fixed `wo`, built
//! once for many draws. [`Cloth`] puts a fabric on each side of a surface, in the
//! shading frame.
//!
//! Where things are: `params` (parameters, their validation, and the evaluation options
//! with their names), `presets`, `curve` (tangent curves and their quadrature nodes),
//! `frame` (the thread-set and node frames), `thread` (the sets compiled for evaluation,
//! their nodes packed one per lane, and the sums over them), `kernel` (the scattering of
//! a vector of nodes at once, or one) on the lane types of `lanes`, at the width `simd`
//! picks when the program runs (16 lanes on AVX-512, 8 on AVX2, otherwise 8 as `wide::f32x8`: SSE2,
//! NEON, simd128), `fabric`
//! (F, and in `fabric/` its sampling: the node lobes, the mixture, the per-`wo` table and
//! the sampler), `cloth` (the two sides, their frame map and the cloth's sampler),
//! `albedo`, and the numerics `fastmath` and `warp`.
//!
//! ```
//! use weft_bsdf::{Fabric, Vec3};
//!
//! let satin = Fabric::preset("polyester-satin-charmeuse")?;
//! let wi = Vec3::new(0.5, 0.0, 0.75f32.sqrt());
//! let wo = Vec3::new(-0.5, 0.1, 0.74f32.sqrt()).normalize();
//! let f = satin.eval(wi, wo);
//! assert!(f.x > 0.0 && f.is_finite());
//!
//! // A fabric of your own: start from a preset and change a parameter.
//! let mut params = weft_bsdf::preset("linen-plain")?;
//! params.threads[0].gamma_s = 8.0; // degrees
//! let linen = Fabric::new(params)?;
//! assert!(linen.eval(wi, wo).y > 0.0);
//!
//! // Parameters are validated.
//! let mut bad = weft_bsdf::preset("velvet")?;
//! bad.threads[1].eta = 0.9;
//! let err = Fabric::new(bad).unwrap_err();
//! assert_eq!(err.field(), Some("weft.eta"));
//! # Ok::<(), weft_bsdf::FabricError>(())
//! ```

mod albedo;
mod cloth;
mod curve;
mod error;
mod fabric;
mod fastmath;
mod frame;
mod fresnel;
mod kernel;
mod lanes;
mod params;
mod presets;
mod simd;
#[cfg(test)]
mod test_directions;
mod thread;
mod validate;
mod warp;
pub mod weave;

pub use albedo::{Albedo, DEFAULT_RESOLUTION, directional_albedo};
pub use cloth::{Cloth, ClothSampler};
pub use curve::{
    DEFAULT_MAX_SPACING_DEG, DEFAULT_SPACING_PER_WIDTH, MAX_NODES, Node, default_node_count,
    node_total,
};
pub use error::{FabricError, ParseOptionError};
pub use fabric::{BROAD_COSINE_SHARE, DEFENSIVE_SHARE, Fabric, FabricSampler, Parts};
pub use glam::{Vec2, Vec3};
pub use params::{FabricParams, FresnelMode, Quadrature, SET_NAMES, ThreadParams};
pub use presets::{PRESET_KEYS, preset};
pub use simd::SimdLevel;
pub use weft_core::BsdfSample;
pub use weft_core::{fr_exact, fr_schlick, normalize_f64};

/// Linear RGB, `x` = red, `y` = green, `z` = blue: weft-core's, shared by every crate.
pub use weft_core::Rgb;
