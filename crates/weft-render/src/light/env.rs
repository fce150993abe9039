//! Environment maps: equirectangular images around the scene, importance-sampled by a
//! piecewise-constant 2D distribution of luminance times sin(theta).
//!
//! Image column = azimuth phi (atan2(y, x)) over [0, 2 pi), image row = polar angle theta
//! from +z over [0, pi] (the top row is the zenith), after the light's rotation.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use super::{LightSample, LightTarget};
use crate::Rgb;
use crate::distribution::Distribution2D;
use crate::math::luminance;
use crate::texture::ImageTexture;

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
    pub fn integral_luminance(&self) -> f32 {
        self.dist.integral() * 2.0 * PI * PI * self.scale
    }

    /// Sample a direction of incident light (the same from every reference point).
    #[inline]
    pub(crate) fn sample_li(&self, u: Vec2) -> Option<LightSample> {
        let (wi, pdf) = self.sample(u)?;
        Some(LightSample {
            li: self.le(wi),
            wi,
            pdf,
            delta: false,
            target: LightTarget::Infinite,
        })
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

#[cfg(test)]
mod tests {
    use super::*;
    use weft_core::sample_uniform_sphere;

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
}
