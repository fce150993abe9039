//! Lights: area lights on shapes, point, spot, directional, and environment lights
//! (constant, or an equirectangular image importance-sampled by a 2D distribution).
//!
//! World up is +z. Environment maps are equirectangular: image column = azimuth phi
//! (atan2(y, x)) over [0, 2 pi), image row = polar angle theta from +z over [0, pi]
//! (the top row is the zenith), after the light's rotation.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use crate::Rgb;
use crate::distribution::{Distribution1D, Distribution2D};
use weft_core::{Frame, sample_uniform_sphere, sample_uniform_triangle};

use crate::math::{gamma, luminance};
use crate::texture::ImageTexture;

/// Emission attached to an object: it becomes an area light.
#[derive(Clone, Copy, Debug)]
pub struct Emission {
    /// Emitted radiance.
    pub radiance: Rgb,
    /// Emit from both sides (otherwise only the front, where the winding's normal points).
    pub two_sided: bool,
}

/// An area light: the triangles of one emissive object, sampled uniformly by area.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// World-space triangles.
    pub triangles: Vec<[Vec3; 3]>,
    /// Global triangle index of `triangles[0]` (the object's triangles are contiguous).
    pub first_prim: u32,
    /// Area distribution over `triangles`.
    pub dist: Distribution1D,
    /// Total area.
    pub area: f32,
    /// Emission.
    pub emission: Emission,
}

/// An equirectangular environment map.
#[derive(Clone, Debug)]
pub struct EnvMap {
    /// The image (linear RGB).
    pub image: Arc<ImageTexture>,
    /// Rotation from the map's frame to the world.
    pub rotation: Mat3,
    /// Radiance scale.
    pub scale: f32,
    dist: Distribution2D,
}

/// Why an environment map cannot be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum EnvMapError {
    /// The image has no pixels, or fewer or more than width x height.
    #[error("the environment image is {width}x{height} but has {pixels} pixels")]
    Size {
        /// Width.
        width: usize,
        /// Height.
        height: usize,
        /// Pixel count.
        pixels: usize,
    },
    /// A pixel is negative or not finite, or the scale is.
    #[error("the environment image or its scale has a negative or non-finite value")]
    Value,
}

impl EnvMap {
    /// An environment map from an image, a rotation (map to world) and a scale.
    pub fn new(
        image: Arc<ImageTexture>,
        rotation: Mat3,
        scale: f32,
    ) -> Result<EnvMap, EnvMapError> {
        let (w, h) = (image.width, image.height);
        if w == 0 || h == 0 || image.pixels.len() != w * h {
            return Err(EnvMapError::Size {
                width: w,
                height: h,
                pixels: image.pixels.len(),
            });
        }
        if !(scale.is_finite() && scale >= 0.0)
            || image
                .pixels
                .iter()
                .any(|p| !p.is_finite() || p.min_element() < 0.0)
        {
            return Err(EnvMapError::Value);
        }
        let mut weights = Vec::with_capacity(w * h);
        for y in 0..h {
            let sin_theta = (PI * (y as f32 + 0.5) / h as f32).sin();
            for x in 0..w {
                weights.push(luminance(image.pixels[y * w + x]).max(0.0) * sin_theta);
            }
        }
        let dist = Distribution2D::new(&weights, w, h);
        Ok(EnvMap {
            image,
            rotation,
            scale,
            dist,
        })
    }

    /// Radiance arriving from world direction `w` (unit).
    #[inline]
    pub fn le(&self, w: Vec3) -> Rgb {
        let d = self.rotation.transpose() * w;
        let uv = dir_to_uv(d);
        let (iw, ih) = (self.image.width, self.image.height);
        let x = ((uv.x * iw as f32) as usize).min(iw - 1);
        let y = ((uv.y * ih as f32) as usize).min(ih - 1);
        self.image.pixels[y * iw + x] * self.scale
    }

    /// Sample a world direction; returns (direction, solid-angle pdf).
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let (uv, pdf_uv) = self.dist.sample(u);
        if pdf_uv == 0.0 {
            return None;
        }
        let theta = uv.y * PI;
        let sin_theta = theta.sin();
        if sin_theta <= 0.0 {
            return None;
        }
        let d = uv_to_dir(uv);
        Some((self.rotation * d, pdf_uv / (2.0 * PI * PI * sin_theta)))
    }

    /// Solid-angle pdf of sampling world direction `w`.
    #[inline]
    pub fn pdf(&self, w: Vec3) -> f32 {
        let d = self.rotation.transpose() * w;
        let uv = dir_to_uv(d);
        let sin_theta = (uv.y * PI).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        self.dist.pdf(uv) / (2.0 * PI * PI * sin_theta)
    }

    /// Integral of luminance over the sphere (for power estimates).
    fn integral_luminance(&self) -> f32 {
        self.dist.integral() * 2.0 * PI * PI * self.scale
    }
}

/// Map-frame direction to equirectangular uv in [0, 1)^2.
#[inline]
pub fn dir_to_uv(d: Vec3) -> Vec2 {
    // atan2 rather than acos: acos loses precision near the poles.
    let theta = (d.x * d.x + d.y * d.y).sqrt().atan2(d.z);
    let mut phi = d.y.atan2(d.x);
    if phi < 0.0 {
        phi += TAU;
    }
    Vec2::new(
        (phi / TAU).min(1.0 - f32::EPSILON),
        (theta / PI).min(1.0 - f32::EPSILON),
    )
}

/// Equirectangular uv to map-frame direction.
#[inline]
pub fn uv_to_dir(uv: Vec2) -> Vec3 {
    let theta = uv.y * PI;
    let phi = uv.x * TAU;
    let st = theta.sin();
    Vec3::new(st * phi.cos(), st * phi.sin(), theta.cos())
}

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

impl AreaLight {
    /// Build from world triangles starting at global index `first_prim`.
    pub fn new(triangles: Vec<[Vec3; 3]>, first_prim: u32, emission: Emission) -> AreaLight {
        let areas: Vec<f32> = triangles.iter().map(tri_area).collect();
        let area = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
        AreaLight {
            dist: Distribution1D::new(&areas),
            triangles,
            first_prim,
            area,
            emission,
        }
    }

    /// Emitted radiance leaving a point with geometric normal `n` in direction `w`.
    #[inline]
    pub fn l(&self, n: Vec3, w: Vec3) -> Rgb {
        if self.emission.two_sided || n.dot(w) > 0.0 {
            self.emission.radiance
        } else {
            Rgb::ZERO
        }
    }

    /// Solid-angle pdf at reference point `p` of sampling the light point `pl` with
    /// geometric normal `nl`.
    #[inline]
    pub fn pdf(&self, p: Vec3, pl: Vec3, nl: Vec3) -> f32 {
        let d = pl - p;
        let dist2 = d.length_squared();
        let cos = nl.dot(d).abs() / dist2.sqrt();
        if cos == 0.0 || self.area == 0.0 {
            return 0.0;
        }
        dist2 / (cos * self.area)
    }
}

#[inline]
fn tri_area(t: &[Vec3; 3]) -> f32 {
    0.5 * (t[1] - t[0]).cross(t[2] - t[0]).length()
}

#[inline]
fn smoothstep(a: f32, b: f32, x: f32) -> f32 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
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

    /// Whether the light is at infinity (environment or directional).
    pub fn is_infinite(&self) -> bool {
        matches!(
            self,
            Light::Directional { .. } | Light::ConstantEnv { .. } | Light::EnvMap(_)
        )
    }

    /// Scalar power estimate (luminance, W) for light selection; `scene_radius` bounds
    /// the scene for lights at infinity.
    pub fn power(&self, scene_radius: f32) -> f32 {
        let disk = PI * scene_radius * scene_radius;
        let p = match self {
            Light::Area(a) => {
                let sides = if a.emission.two_sided { 2.0 } else { 1.0 };
                PI * sides * a.area * luminance(a.emission.radiance)
            }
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
        };
        if p.is_finite() { p.max(0.0) } else { 0.0 }
    }

    /// Sample incident light at reference point `p`.
    #[inline]
    pub fn sample_li(&self, p: Vec3, u: Vec2) -> Option<LightSample> {
        match self {
            Light::Area(a) => {
                let (i, _, rem) = a.dist.sample_discrete(u.x);
                let t = &a.triangles[i];
                let (b0, b1) = sample_uniform_triangle(Vec2::new(rem, u.y));
                let b2 = 1.0 - b0 - b1;
                let pl = t[0] * b0 + t[1] * b1 + t[2] * b2;
                let p_error =
                    gamma(6) * ((t[0] * b0).abs() + (t[1] * b1).abs() + (t[2] * b2).abs());
                let nl = (t[1] - t[0]).cross(t[2] - t[0]).normalize_or_zero();
                let d = pl - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let li = a.l(nl, -wi);
                if li == Rgb::ZERO {
                    return None;
                }
                let pdf = a.pdf(p, pl, nl);
                if !(pdf > 0.0 && pdf.is_finite()) {
                    return None;
                }
                Some(LightSample {
                    li,
                    wi,
                    pdf,
                    delta: false,
                    target: LightTarget::Point {
                        p: pl,
                        p_error,
                        n: nl,
                    },
                })
            }
            Light::Point {
                position,
                intensity,
            } => {
                let d = *position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                Some(LightSample {
                    li: *intensity / dist2,
                    wi: d / dist2.sqrt(),
                    pdf: 1.0,
                    delta: true,
                    target: LightTarget::Point {
                        p: *position,
                        p_error: Vec3::ZERO,
                        n: Vec3::ZERO,
                    },
                })
            }
            Light::Spot {
                position,
                frame,
                intensity,
                cos_falloff_start,
                cos_total_width,
            } => {
                let d = *position - p;
                let dist2 = d.length_squared();
                if dist2 == 0.0 {
                    return None;
                }
                let wi = d / dist2.sqrt();
                let cos = (-wi).dot(frame.z);
                let falloff = smoothstep(*cos_total_width, *cos_falloff_start, cos);
                if falloff == 0.0 {
                    return None;
                }
                Some(LightSample {
                    li: *intensity * (falloff / dist2),
                    wi,
                    pdf: 1.0,
                    delta: true,
                    target: LightTarget::Point {
                        p: *position,
                        p_error: Vec3::ZERO,
                        n: Vec3::ZERO,
                    },
                })
            }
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
            Light::ConstantEnv { radiance } => {
                let wi = sample_uniform_sphere(u);
                Some(LightSample {
                    li: *radiance,
                    wi,
                    pdf: 1.0 / (4.0 * PI),
                    delta: false,
                    target: LightTarget::Infinite,
                })
            }
            Light::EnvMap(e) => {
                let (wi, pdf) = e.sample(u)?;
                Some(LightSample {
                    li: e.le(wi),
                    wi,
                    pdf,
                    delta: false,
                    target: LightTarget::Infinite,
                })
            }
        }
    }

    /// Radiance from an infinite light along a ray that escapes in direction `w`.
    #[inline]
    pub fn le(&self, w: Vec3) -> Rgb {
        match self {
            Light::ConstantEnv { radiance } => *radiance,
            Light::EnvMap(e) => e.le(w),
            _ => Rgb::ZERO,
        }
    }

    /// Solid-angle pdf of `sample_li` returning escaping direction `w` (infinite lights).
    #[inline]
    pub fn pdf_infinite(&self, w: Vec3) -> f32 {
        match self {
            Light::ConstantEnv { .. } => 1.0 / (4.0 * PI),
            Light::EnvMap(e) => e.pdf(w),
            _ => 0.0,
        }
    }
}

/// Picks lights with probability proportional to power.
#[derive(Clone, Debug)]
pub struct LightSampler {
    dist: Distribution1D,
}

impl LightSampler {
    /// Build from the lights' powers.
    pub fn new(lights: &[Light], scene_radius: f32) -> LightSampler {
        let powers: Vec<f32> = lights.iter().map(|l| l.power(scene_radius)).collect();
        LightSampler {
            dist: Distribution1D::new(&powers),
        }
    }

    /// Pick a light; returns (index, probability, remapped u).
    #[inline]
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        self.dist.sample_discrete(u)
    }

    /// Probability of picking light `i`.
    #[inline]
    pub fn pmf(&self, i: usize) -> f32 {
        self.dist.discrete_pdf(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uv_roundtrip() {
        for &uv in &[
            Vec2::new(0.1, 0.3),
            Vec2::new(0.9, 0.7),
            Vec2::new(0.5, 0.5),
        ] {
            let d = uv_to_dir(uv);
            assert!((dir_to_uv(d) - uv).length() < 1e-5);
        }
    }

    #[test]
    fn env_pdf_matches_sample_and_integrates_to_one() {
        let img = ImageTexture {
            width: 8,
            height: 4,
            pixels: (0..32).map(|i| Rgb::splat(1.0 + i as f32)).collect(),
        };
        let e = EnvMap::new(Arc::new(img), Mat3::from_rotation_z(0.3), 1.0).unwrap();
        let empty = ImageTexture {
            width: 0,
            height: 0,
            pixels: vec![],
        };
        assert!(EnvMap::new(Arc::new(empty), Mat3::IDENTITY, 1.0).is_err());
        let (d, pdf) = e.sample(Vec2::new(0.3, 0.6)).unwrap();
        assert!((e.pdf(d) - pdf).abs() < 1e-3 * pdf);
        // Monte Carlo integral of the pdf over the sphere.
        let mut s = crate::rng::SampleStream::new(0, 0, 0, 0);
        let n = 200_000;
        let sum: f64 = (0..n)
            .map(|_| e.pdf(sample_uniform_sphere(s.next_2d())) as f64 * 4.0 * std::f64::consts::PI)
            .sum();
        assert!((sum / n as f64 - 1.0).abs() < 0.01, "{}", sum / n as f64);
    }

    #[test]
    fn power_selection() {
        let lights = vec![
            Light::Point {
                position: Vec3::ZERO,
                intensity: Rgb::ONE,
            },
            Light::Point {
                position: Vec3::ZERO,
                intensity: Rgb::splat(3.0),
            },
        ];
        let s = LightSampler::new(&lights, 1.0);
        assert!((s.pmf(1) - 0.75).abs() < 1e-5);
    }
}
