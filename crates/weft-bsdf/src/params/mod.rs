//! User-facing fabric parameters (spec section 5), in degrees; the evaluation options and
//! their names are in `options`, the checks of every value in the crate's `validate`.

mod options;

pub use options::{FresnelMode, Quadrature};

use crate::Rgb;

/// The parameters of one thread set (spec section 5). Angles are in degrees.
#[derive(Debug, Clone, PartialEq)]
pub struct ThreadParams {
    /// Index of refraction of the fibre, > 1.
    pub eta: f32,
    /// Linear RGB albedo `A` of volume scattering, each channel >= 0.
    pub albedo: Rgb,
    /// Isotropic share of volume scattering, in [0, 1].
    pub kd: f32,
    /// Width (standard deviation) of the surface lobe in degrees, > 0.
    pub gamma_s: f32,
    /// Width of the volume lobe in degrees, > 0.
    pub gamma_v: f32,
    /// Share `a` of the surface covered by this thread set, in [0, 1].
    pub coverage: f32,
    /// Tangent offsets `a_0 .. a_{K-1}` in degrees, K >= 1, each in [-90, 90].
    pub offsets: Vec<f32>,
    /// Lengths of the K - 1 segments between consecutive offsets (0 = jump), each >= 0
    /// with a positive total; `None` means all 1.
    pub lengths: Option<Vec<f32>>,
}

/// Everything that defines one fabric: two thread sets and the evaluation options.
///
/// Set 0 is the warp (threads along `u`), set 1 the weft (threads along `v`).
#[derive(Debug, Clone, PartialEq)]
pub struct FabricParams {
    /// The warp (`u`, spec "set 1") and weft (`v`, spec "set 2") thread sets.
    pub threads: [ThreadParams; 2],
    /// Colour of the Lambertian term seen through the gaps (spec section 4); black by default.
    pub gap: Rgb,
    /// The tangent-curve quadrature.
    pub quadrature: Quadrature,
    /// Node count of every sloped segment of both sets; `None` uses the default rule.
    pub tangent_samples: Option<u32>,
    /// Exact or Schlick Fresnel.
    pub fresnel: FresnelMode,
}

/// The names the two thread sets go by in field paths and fabric files.
pub const SET_NAMES: [&str; 2] = ["warp", "weft"];
