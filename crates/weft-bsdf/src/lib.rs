//! The microcylinder cloth BSDF of Sadeghi, Bisker, de Deken and Jensen, "A Practical
//! Microcylinder Appearance Model for Cloth Rendering", ACM TOG 32(2), 2013, exactly as
//! weft's specification (`shared/spec/microcylinder.md`, "the spec") defines it.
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
/// Dielectric Fresnel reflectance: weft-core's, and the choice between its exact and
/// Schlick forms that a fabric's [`FresnelMode`] makes.
mod fresnel {
    pub(crate) use weft_core::{fr_exact, fr_schlick};

    use crate::params::FresnelMode;

    /// `F_r(eta, c)` in the chosen mode; an infinite `eta` reflects everything.
    #[inline]
    pub(crate) fn fr(mode: FresnelMode, eta: f32, cos_i: f32) -> f32 {
        if !eta.is_finite() {
            return 1.0;
        }
        match mode {
            FresnelMode::Exact => fr_exact(eta, cos_i),
            FresnelMode::Schlick => fr_schlick(eta, cos_i),
        }
    }

    #[cfg(test)]
    #[test]
    fn an_infinite_index_reflects_everything() {
        assert_eq!(fr(FresnelMode::Exact, f32::INFINITY, 0.7), 1.0);
    }
}
mod params;
mod presets;
mod sample;
mod sample_lobes;
mod sample_math;
mod thread;

pub use albedo::{Albedo, DEFAULT_RESOLUTION, directional_albedo};
pub use cloth::Cloth;
pub use curve::{DEFAULT_MAX_SPACING_DEG, DEFAULT_NODES_PER_WIDTH, Node, default_node_count};
pub use error::FabricError;
pub use fabric::{Fabric, Parts};
pub use glam::{Vec2, Vec3};
pub use params::{FabricParams, FresnelMode, Quadrature, SET_NAMES, ThreadParams};
pub use presets::{PRESET_KEYS, preset};
pub use sample::{BROAD_COSINE_SHARE, BsdfSample, ClothSampler, DEFENSIVE_SHARE, FabricSampler};
pub use weft_core::{fr_exact, fr_schlick};

/// Linear RGB, `x` = red, `y` = green, `z` = blue.
pub type Rgb = glam::Vec3;
