//! Environment maps: equirectangular images around the scene, interpolated bilinearly and
//! importance-sampled by a piecewise-constant 2D distribution over the interpolation cells.
//!
//! Image column = azimuth phi (atan2(y, x)) over [0, 2 pi), image row = polar angle theta
//! from +z over [0, pi] (the top row is the zenith), after the light's rotation. As in
//! Mitsuba 3's `envmap`, the texel centres of a `w x h` image sit at u = (x + 1/2) / w
//! (columns wrap around) and theta = pi y / (h - 1) (the first and last rows lie on the
//! poles); radiance between them is the bilinear blend of the four surrounding texels.
//!
//! Sampling: each cell between four texel centres gets the largest luminance of its
//! corners times the mean of sin(theta) over the cell, and is sampled uniformly in (u, v).
//! The largest corner bounds the bilinear blend, so every cell where the radiance is not
//! zero can be sampled, and the pdf is exactly the density of that piecewise-constant
//! distribution.

use std::f32::consts::{PI, TAU};
use std::sync::Arc;

use glam::{Mat3, Vec2, Vec3};

use super::env_tiles::EnvTiles;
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
    /// The same cells in tiles, for selection at a shading point (`env_tiles.rs`); boxed,
    /// so that a `Light` stays small.
    tiles: Box<EnvTiles>,
    integral: f32,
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
        let lum: Vec<f32> = image
            .pixels
            .iter()
            .map(|&p| luminance(p).max(0.0))
            .collect();
        // Cells: w in u (wrapping), max(h - 1, 1) in v (one row: constant in theta).
        let cells_v = (h - 1).max(1);
        let mut weights = Vec::with_capacity(w * cells_v);
        let mut integral = 0.0f64;
        for j in 0..cells_v {
            let (t0, t1) = (
                std::f64::consts::PI * j as f64 / cells_v as f64,
                std::f64::consts::PI * (j + 1) as f64 / cells_v as f64,
            );
            // Integral of sin(theta) over the cell's theta range, and its mean.
            let sin_integral = t0.cos() - t1.cos();
            let mean_sin = sin_integral / (t1 - t0);
            let (r0, r1) = (j.min(h - 1), (j + 1).min(h - 1));
            for i in 0..w {
                let c = [
                    lum[r0 * w + i],
                    lum[r0 * w + (i + 1) % w],
                    lum[r1 * w + i],
                    lum[r1 * w + (i + 1) % w],
                ];
                let max = c.iter().fold(0.0f32, |a, &b| a.max(b));
                weights.push((max as f64 * mean_sin) as f32);
                // The bilinear blend's mean over a cell is the mean of its corners; the
                // integral over theta weights it by sin(theta) (exact when the corners
                // are equal, which is what the power estimate needs most).
                let mean = c.iter().map(|&x| x as f64).sum::<f64>() / 4.0;
                integral += mean * sin_integral * std::f64::consts::TAU / w as f64;
            }
        }
        let dist = Distribution2D::new(&weights, w, cells_v);
        let tiles = Box::new(EnvTiles::new(&weights, w, cells_v, 0.5 / w as f32));
        Ok(EnvMap {
            image,
            rotation,
            scale,
            dist,
            tiles,
            integral: integral as f32,
        })
    }

    /// Offset in u from the sampling grid to the map's uv: half a texel.
    #[inline]
    fn half_texel(&self) -> f32 {
        0.5 / self.image.width as f32
    }

    /// Bilinear lookup at map uv (u wraps, v in [0, 1]), unscaled.
    #[inline]
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        let (w, h) = (self.image.width, self.image.height);
        let x = uv.x * w as f32 - 0.5;
        let x0f = x.floor();
        let fx = x - x0f;
        let x0 = (x0f as i64).rem_euclid(w as i64) as usize;
        let x1 = (x0 + 1) % w;
        let (y0, y1, fy) = if h == 1 {
            (0, 0, 0.0)
        } else {
            let y = (uv.y * (h - 1) as f32).clamp(0.0, (h - 1) as f32);
            let y0 = (y as usize).min(h - 2);
            (y0, y0 + 1, y - y0 as f32)
        };
        let p = &self.image.pixels;
        // a + (b - a) t: exactly a when a == b, so a constant map stays constant.
        let lerp = |a: Rgb, b: Rgb, t: f32| a + (b - a) * t;
        let top = lerp(p[y0 * w + x0], p[y0 * w + x1], fx);
        let bottom = lerp(p[y1 * w + x0], p[y1 * w + x1], fx);
        lerp(top, bottom, fy)
    }

    /// Radiance arriving from world direction `w` (unit).
    #[inline]
    pub fn le(&self, w: Vec3) -> Rgb {
        let d = self.rotation.transpose() * w;
        self.lookup(dir_to_uv_closed(d)) * self.scale
    }

    /// Sample a world direction; returns (direction, solid-angle pdf).
    #[inline]
    pub fn sample(&self, u: Vec2) -> Option<(Vec3, f32)> {
        let (s, pdf_uv) = self.dist.sample(u);
        if pdf_uv == 0.0 {
            return None;
        }
        let mut uv = s;
        uv.x += self.half_texel();
        if uv.x >= 1.0 {
            uv.x -= 1.0;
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
        let mut uv = dir_to_uv(d);
        let sin_theta = (uv.y * PI).sin();
        if sin_theta <= 0.0 {
            return 0.0;
        }
        uv.x -= self.half_texel();
        if uv.x < 0.0 {
            uv.x += 1.0;
        }
        self.dist.pdf(uv) / (2.0 * PI * PI * sin_theta)
    }

    /// Integral of luminance over the sphere (for power estimates).
    pub fn integral_luminance(&self) -> f32 {
        self.integral * self.scale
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

impl EnvMap {
    /// Number of tiles (selection at a point picks one, then a direction in it).
    #[inline]
    pub(crate) fn tile_count(&self) -> usize {
        self.tiles.len()
    }

    /// Each tile's energy (unscaled; proportional to its share of the map's sampling).
    #[inline]
    pub(crate) fn tile_energies(&self) -> &[f32] {
        &self.tiles.energy
    }

    /// The bin of normals holding world normal `n` (zero: the bin of no normal), by
    /// which tiles are weighed at a point whose BSDF reflects to the side of `n`.
    #[inline]
    pub(crate) fn tile_bin(&self, n: Vec3) -> usize {
        if n == Vec3::ZERO {
            self.tiles.bin(n)
        } else {
            self.tiles.bin(self.rotation.transpose() * n)
        }
    }

    /// Tile `t`'s selection weight in bin `b`.
    #[inline]
    pub(crate) fn bin_weight(&self, b: usize, t: usize) -> f32 {
        self.tiles.bin_weight(b, t) * self.scale
    }

    /// The sum of the tiles' selection weights in bin `b`.
    #[inline]
    pub(crate) fn bin_total(&self, b: usize) -> f32 {
        self.tiles.bin_total(b) * self.scale
    }

    /// The tile of bin `b` where the running sum of weights passes `target`.
    #[inline]
    pub(crate) fn bin_pick(&self, b: usize, target: f32) -> usize {
        self.tiles.bin_pick(b, target / self.scale)
    }

    /// Sample a direction of incident light in tile `t`; the pdf is that of the tile's
    /// own distribution (solid angle).
    #[inline]
    pub(crate) fn sample_tile(&self, t: usize, u: Vec2) -> Option<LightSample> {
        let (grid, pdf_uv) = self.tiles.sample(t, u);
        if pdf_uv == 0.0 {
            return None;
        }
        let mut uv = grid;
        uv.x += self.half_texel();
        if uv.x >= 1.0 {
            uv.x -= 1.0;
        }
        let sin_theta = (uv.y * PI).sin();
        if sin_theta <= 0.0 {
            return None;
        }
        let wi = self.rotation * uv_to_dir(uv);
        Some(LightSample {
            li: self.le(wi),
            wi,
            pdf: pdf_uv / (2.0 * PI * PI * sin_theta),
            delta: false,
            target: LightTarget::Infinite,
        })
    }

    /// The tile holding world direction `w`, and the solid-angle density of
    /// [`EnvMap::sample_tile`] for that tile there.
    #[inline]
    pub(crate) fn tile_pdf(&self, w: Vec3) -> (usize, f32) {
        let d = self.rotation.transpose() * w;
        let mut uv = dir_to_uv(d);
        let sin_theta = (uv.y * PI).sin();
        uv.x -= self.half_texel();
        if uv.x < 0.0 {
            uv.x += 1.0;
        }
        let (t, pdf_uv) = self.tiles.pdf(uv);
        if sin_theta <= 0.0 {
            return (t, 0.0);
        }
        (t, pdf_uv / (2.0 * PI * PI * sin_theta))
    }
}

/// Map-frame direction to equirectangular uv in [0, 1)^2.
#[inline]
pub fn dir_to_uv(d: Vec3) -> Vec2 {
    dir_to_uv_closed(d).min(Vec2::splat(1.0 - f32::EPSILON))
}

/// Map-frame direction to uv with v in [0, 1] (the south pole is v = 1 exactly, where
/// the bilinear lookup must give the last row).
#[inline]
fn dir_to_uv_closed(d: Vec3) -> Vec2 {
    // atan2 rather than acos: acos loses precision near the poles.
    let theta = (d.x * d.x + d.y * d.y).sqrt().atan2(d.z);
    let mut phi = d.y.atan2(d.x);
    if phi < 0.0 {
        phi += TAU;
    }
    Vec2::new(phi / TAU, (theta / PI).min(1.0))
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

    fn image(width: usize, height: usize, f: impl Fn(usize, usize) -> Rgb) -> Arc<ImageTexture> {
        let pixels = (0..height)
            .flat_map(|y| (0..width).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Arc::new(ImageTexture {
            width,
            height,
            pixels,
        })
    }

    #[test]
    fn a_constant_map_gives_exactly_its_constant() {
        let c = Rgb::new(0.37, 1.3, 2.9);
        let e = EnvMap::new(image(7, 5, |_, _| c), Mat3::from_rotation_x(0.7), 1.0).unwrap();
        let mut s = crate::rng::SampleStream::new(0, 0, 0, 0);
        for _ in 0..10_000 {
            let w = sample_uniform_sphere(s.next_2d());
            assert_eq!(e.le(w), c, "{w}");
        }
        for w in [Vec3::X, Vec3::Y, Vec3::Z, -Vec3::X, -Vec3::Y, -Vec3::Z] {
            assert_eq!(e.le(w), c, "{w}");
        }
        // The power is the constant's luminance over the whole sphere.
        let expect = luminance(c) * 4.0 * PI;
        assert!((e.integral_luminance() - expect).abs() < 1e-5 * expect);
    }

    #[test]
    fn bilinear_lookup_between_two_texels() {
        // 4 columns, 3 rows: texel centres at u = 1/8, 3/8, 5/8, 7/8 and theta = 0, pi/2,
        // pi. Column 1 of the middle row is 2, column 2 is 6, the rest 1.
        let e = EnvMap::new(
            image(4, 3, |x, y| match (x, y) {
                (1, 1) => Rgb::splat(2.0),
                (2, 1) => Rgb::splat(6.0),
                _ => Rgb::ONE,
            }),
            Mat3::IDENTITY,
            1.0,
        )
        .unwrap();
        // On the equator, a quarter of the way from u = 3/8 to 5/8 (u = 7/16, so phi =
        // 7 pi / 8): 2 + (6 - 2) / 4 = 3.
        let phi = 7.0 * PI / 8.0;
        let w = Vec3::new(phi.cos(), phi.sin(), 0.0);
        assert!((e.le(w).x - 3.0).abs() < 1e-5, "{}", e.le(w).x);
        // Same u, a quarter of the way from the equator to the zenith (theta = 3 pi / 8):
        // 3 * 3/4 + 1 * 1/4 = 2.5.
        let theta = 3.0 * PI / 8.0;
        let w = Vec3::new(
            theta.sin() * phi.cos(),
            theta.sin() * phi.sin(),
            theta.cos(),
        );
        assert!((e.le(w).x - 2.5).abs() < 1e-5, "{}", e.le(w).x);
        // Across the seam: u = 0 is halfway between columns 3 and 0, both 1.
        assert!((e.le(Vec3::X).x - 1.0).abs() < 1e-6);
        // The zenith is the top row.
        assert_eq!(e.le(Vec3::Z), Rgb::ONE);
    }

    #[test]
    fn every_cell_where_the_blend_is_lit_can_be_sampled() {
        // One bright texel in a black map: the four cells around it have pdf > 0.
        let e = EnvMap::new(
            image(8, 5, |x, y| {
                if (x, y) == (3, 2) {
                    Rgb::ONE
                } else {
                    Rgb::ZERO
                }
            }),
            Mat3::IDENTITY,
            1.0,
        )
        .unwrap();
        let mut s = crate::rng::SampleStream::new(1, 0, 0, 0);
        for _ in 0..20_000 {
            let w = sample_uniform_sphere(s.next_2d());
            if e.le(w).x > 0.0 {
                assert!(e.pdf(w) > 0.0, "{w}");
            }
        }
    }
}
