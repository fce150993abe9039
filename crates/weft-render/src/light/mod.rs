//! Lights: area lights on shapes (`area.rs`), point, spot and directional lights,
//! point lights with a textured field of view (`projective.rs`), and environment lights,
//! constant or an equirectangular image (`env.rs`); `sampler.rs`
//! picks one for each light sample: by the light each gives the shading point, an
//! environment map's tiles of directions (`env_tiles.rs`) each as a light of its own, or
//! (for scenes of many or of spot and projector lights) a fixed share for the lights at
//! infinity and power within each group.
//!
//! One interface for every kind, so the integrator never asks which kind a light is:
//! [`Light::sample_li`] samples incident light at a point, [`Light::pdf_li`] is its
//! density for a direction found otherwise (by a BSDF-sampled ray), [`Light::power`]
//! weighs the light for selection, and [`Light::le`] / [`Light::emitted`] give the
//! radiance a ray finds on escaping or on hitting the light's surface.
//!
//! World up is +z.

mod area;
mod atan2;
mod env;
mod env_cells;
mod env_tiles;
#[cfg(test)]
mod group_tests;
mod projective;
mod sampler;
#[cfg(test)]
mod selection_tests;

use std::f32::consts::PI;

use glam::{Vec2, Vec3};
use weft_core::{Frame, sample_uniform_sphere};

pub use area::{AreaLight, Emission};
pub use env::{EnvMap, EnvMapError, uv_to_dir};
pub use projective::{ProjectiveKind, ProjectiveLight};
pub use sampler::{GLOSSY_SKY_BSDF_SAMPLES, LightSampler, ShadingPoint, SkySamples};

use crate::Rgb;
use crate::math::luminance;

/// A light source.
#[derive(Clone, Debug)]
pub enum Light {
    /// Emission from the surface of an object.
    Area(AreaLight),
    /// An isotropic point light.
    Point {
        /// Position.
        position: Vec3,
        /// Radiant intensity (W/sr).
        intensity: Rgb,
    },
    /// A spot light: full intensity inside `cos_falloff_start`, smooth falloff to zero at
    /// `cos_total_width` (pbrt-v4).
    Spot {
        /// Position.
        position: Vec3,
        /// Frame whose z is the spot's axis.
        frame: Frame,
        /// Intensity on the axis.
        intensity: Rgb,
        /// Cosine of the angle where falloff starts.
        cos_falloff_start: f32,
        /// Cosine of the cone's half-angle.
        cos_total_width: f32,
    },
    /// A distant light: parallel rays.
    Directional {
        /// Unit direction towards the light.
        direction: Vec3,
        /// Irradiance on a surface facing the light.
        irradiance: Rgb,
    },
    /// The same radiance from every direction.
    ConstantEnv {
        /// Radiance.
        radiance: Rgb,
    },
    /// An image environment.
    EnvMap(EnvMap),
    /// A point light with a textured field of view: Mitsuba's textured spot, projector.
    Projective(Box<ProjectiveLight>),
}

/// Where a light sample lies.
#[derive(Clone, Copy, Debug)]
pub enum LightTarget {
    /// A point (finite light), with the sample point's error bound.
    Point {
        /// Position.
        p: Vec3,
        /// Absolute error bound.
        p_error: Vec3,
        /// Geometric normal there (zero for point lights).
        n: Vec3,
    },
    /// Infinitely far, in direction `wi`.
    Infinite,
}

/// A sampled light contribution.
#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Radiance arriving at the reference point (before visibility).
    pub li: Rgb,
    /// Unit direction from the reference point to the light.
    pub wi: Vec3,
    /// Solid-angle pdf (1 for delta lights).
    pub pdf: f32,
    /// Whether this is a delta light (cannot be hit by BSDF sampling).
    pub delta: bool,
    /// The sample's position.
    pub target: LightTarget,
}

#[inline]
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// A point light's sample seen from `p`: the radiance `li(wi, dist2)` arriving from
/// `position` (None when none arrives).
#[inline]
fn point_sample(
    position: Vec3,
    p: Vec3,
    li: impl FnOnce(Vec3, f32) -> Option<Rgb>,
) -> Option<LightSample> {
    let d = position - p;
    let dist2 = d.length_squared();
    if dist2 == 0.0 {
        return None;
    }
    let wi = d / dist2.sqrt();
    Some(LightSample {
        li: li(wi, dist2)?,
        wi,
        pdf: 1.0,
        delta: true,
        target: LightTarget::Point {
            p: position,
            p_error: Vec3::ZERO,
            n: Vec3::ZERO,
        },
    })
}

impl Light {
    /// A spot light at `position` pointing at `target`, full intensity within
    /// `falloff_start_deg` of the axis and none beyond `total_width_deg`.
    pub fn spot(
        position: Vec3,
        target: Vec3,
        intensity: Rgb,
        falloff_start_deg: f32,
        total_width_deg: f32,
    ) -> Light {
        let axis = (target - position).normalize_or(Vec3::NEG_Z);
        Light::Spot {
            position,
            frame: Frame::from_normal(axis),
            intensity,
            cos_falloff_start: falloff_start_deg.to_radians().cos(),
            cos_total_width: total_width_deg.to_radians().cos(),
        }
    }

    /// Whether a ray that escapes the scene sees this light, i.e. whether [`Light::le`]
    /// can be non-zero: the environment lights. (A directional light is at infinity too,
    /// but a delta: no escaping ray finds it.)
    pub fn is_environment(&self) -> bool {
        match self {
            Light::ConstantEnv { .. } | Light::EnvMap(_) => true,
            Light::Area(_)
            | Light::Point { .. }
            | Light::Spot { .. }
            | Light::Directional { .. }
            | Light::Projective(_) => false,
        }
    }

    /// Scalar power estimate (luminance, W) for light selection; `scene_radius` bounds
    /// the scene for lights at infinity.
    pub fn power(&self, scene_radius: f32) -> f32 {
        let disk = PI * scene_radius * scene_radius;
        let p = match self {
            Light::Area(a) => a.power(),
            Light::Point { intensity, .. } => 4.0 * PI * luminance(*intensity),
            Light::Spot {
                intensity,
                cos_falloff_start,
                cos_total_width,
                ..
            } => {
                2.0 * PI
                    * luminance(*intensity)
                    * (1.0 - 0.5 * (cos_falloff_start + cos_total_width))
            }
            Light::Directional { irradiance, .. } => disk * luminance(*irradiance),
            Light::ConstantEnv { radiance } => disk * 4.0 * PI * luminance(*radiance),
            Light::EnvMap(e) => disk * e.integral_luminance(),
            Light::Projective(l) => l.power(),
        };
        if p.is_finite() { p.max(0.0) } else { 0.0 }
    }

    /// Sample incident light at reference point `p`.
    #[inline]
    pub(crate) fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Area(a) => a.sample_li(p, u),
            Light::Point {
                position,
                intensity,
            } => point_sample(*position, p, |_, dist2| Some(*intensity / dist2)),
            Light::Spot {
                position,
                frame,
                intensity,
                cos_falloff_start,
                cos_total_width,
            } => point_sample(*position, p, |wi, dist2| {
                let cos = (-wi).dot(frame.z);
                let falloff = smoothstep(*cos_total_width, *cos_falloff_start, cos);
                (falloff != 0.0).then(|| *intensity * (falloff / dist2))
            }),
            Light::Directional {
                direction,
                irradiance,
            } => Some(LightSample {
                li: *irradiance,
                wi: *direction,
                pdf: 1.0,
                delta: true,
                target: LightTarget::Infinite,
            }),
            Light::ConstantEnv { radiance } => Some(LightSample {
                li: *radiance,
                wi: sample_uniform_sphere(u),
                pdf: 1.0 / (4.0 * PI),
                delta: false,
                target: LightTarget::Infinite,
            }),
            Light::EnvMap(e) => e.sample_li(u),
            Light::Projective(l) => point_sample(l.position, p, |_, _| l.li(p)),
        }
    }

    /// The solid-angle density with which [`Light::sample_li`] at `from` returns the
    /// direction `wi` towards `target` (a point on the light's surface, or infinity for
    /// an escaping ray). 0 for delta lights, which no other strategy finds.
    #[inline]
    pub(crate) fn pdf_li(&self, from: Vec3, wi: Vec3, target: &LightTarget) -> f32 {
        match (self, *target) {
            (Light::Area(a), LightTarget::Point { p, n, .. }) => a.pdf(from, p, n),
            (Light::ConstantEnv { .. }, LightTarget::Infinite) => 1.0 / (4.0 * PI),
            (Light::EnvMap(e), LightTarget::Infinite) => e.pdf(wi),
            (Light::Area(_), LightTarget::Infinite)
            | (Light::ConstantEnv { .. } | Light::EnvMap(_), LightTarget::Point { .. })
            | (
                Light::Point { .. }
                | Light::Spot { .. }
                | Light::Directional { .. }
                | Light::Projective(_),
                _,
            ) => 0.0,
        }
    }

    /// Radiance from the light along a ray that escapes the scene in direction `w`.
    #[inline]
    pub fn le(&self, w: Vec3) -> Rgb {
        match self {
            Light::ConstantEnv { radiance } => *radiance,
            Light::EnvMap(e) => e.le(w),
            Light::Area(_)
            | Light::Point { .. }
            | Light::Spot { .. }
            | Light::Directional { .. }
            | Light::Projective(_) => Rgb::ZERO,
        }
    }

    /// Radiance leaving a point of the light's surface with geometric normal `n` in
    /// direction `w` (zero for lights without a surface).
    #[inline]
    pub fn emitted(&self, n: Vec3, w: Vec3) -> Rgb {
        match self {
            Light::Area(a) => a.l(n, w),
            Light::Point { .. }
            | Light::Spot { .. }
            | Light::Directional { .. }
            | Light::ConstantEnv { .. }
            | Light::EnvMap(_)
            | Light::Projective(_) => Rgb::ZERO,
        }
    }
}
