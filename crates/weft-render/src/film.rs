//! The film: pixel filters, per-pixel accumulation, tone mapping and image output.
//!
//! Each camera sample belongs to one pixel: its offset from the pixel centre is drawn
//! from the filter (importance sampled) and weighted by filter / pdf (pbrt-v4's
//! approach), so tiles never share pixels and the image does not depend on scheduling.

use std::path::Path;

use glam::Vec2;

use crate::Rgb;

/// Pixel reconstruction filter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// Box of the given radius in pixels (0.5 = the pixel itself).
    Box {
        /// Radius.
        radius: f32,
    },
    /// Gaussian of standard deviation `sigma`, truncated (and shifted to 0) at `radius`.
    Gaussian {
        /// Radius.
        radius: f32,
        /// Standard deviation.
        sigma: f32,
    },
}

impl Default for Filter {
    fn default() -> Self {
        Filter::Gaussian {
            radius: 1.5,
            sigma: 0.5,
        }
    }
}

impl Filter {
    /// Support radius in pixels.
    pub fn radius(&self) -> f32 {
        match *self {
            Filter::Box { radius } | Filter::Gaussian { radius, .. } => radius.max(1e-3),
        }
    }

    /// Filter value at offset `d` from the pixel centre.
    #[inline]
    pub fn eval(&self, d: Vec2) -> f32 {
        match *self {
            Filter::Box { .. } => 1.0,
            Filter::Gaussian { radius, sigma } => {
                let g = |x: f32| {
                    let e = (-(x * x) / (2.0 * sigma * sigma)).exp();
                    let e_r = (-(radius * radius) / (2.0 * sigma * sigma)).exp();
                    (e - e_r).max(0.0)
                };
                g(d.x) * g(d.y)
            }
        }
    }
}

/// Importance sampling of a (separable) filter: offsets are drawn from a tabulated
/// distribution of |f| per axis and weighted by f / pdf, which is nearly constant, so
/// every sample counts about equally (pbrt-v4's `FilterSampler`).
#[derive(Clone, Debug)]
pub struct FilterSampler {
    filter: Filter,
    dist: Option<crate::distribution::Distribution1D>,
}

impl FilterSampler {
    /// Tabulate `filter`.
    pub fn new(filter: Filter) -> FilterSampler {
        let dist = match filter {
            Filter::Box { .. } => None,
            Filter::Gaussian { radius, .. } => {
                let n = 256;
                let w: Vec<f32> = (0..n)
                    .map(|i| {
                        let x = radius * (2.0 * (i as f32 + 0.5) / n as f32 - 1.0);
                        filter.eval(Vec2::new(x, 0.0))
                    })
                    .collect();
                Some(crate::distribution::Distribution1D::new(&w))
            }
        };
        FilterSampler { filter, dist }
    }

    /// An offset from the pixel centre and its weight, from two uniform numbers.
    #[inline]
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let r = self.filter.radius();
        match &self.dist {
            None => ((2.0 * u - Vec2::ONE) * r, 1.0),
            Some(d) => {
                let (x, px, _) = d.sample_continuous(u.x);
                let (y, py, _) = d.sample_continuous(u.y);
                let off = Vec2::new(x, y) * (2.0 * r) - Vec2::splat(r);
                // Densities of the offsets in pixel units.
                let pdf = px * py / (4.0 * r * r);
                let w = if pdf > 0.0 {
                    self.filter.eval(off) / pdf
                } else {
                    0.0
                };
                (off, w)
            }
        }
    }
}

/// A finished image: the weighted mean per pixel and the variance of that mean.
#[derive(Clone, Debug)]
pub struct Image {
    /// Width.
    pub width: u32,
    /// Height.
    pub height: u32,
    /// Linear RGB, row-major, top row first.
    pub pixels: Vec<Rgb>,
    /// Estimated variance of each pixel's mean (per channel).
    pub variance: Vec<Rgb>,
}

/// A named tone map for PNG output.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum ToneMap {
    /// Clamp to [0, 1].
    Clamp,
    /// Reinhard, x / (1 + x) per channel.
    Reinhard,
    /// The ACES filmic curve (Narkowicz's fit).
    #[default]
    Aces,
}

impl std::str::FromStr for ToneMap {
    type Err = String;
    fn from_str(s: &str) -> Result<ToneMap, String> {
        match s {
            "clamp" | "linear" => Ok(ToneMap::Clamp),
            "reinhard" => Ok(ToneMap::Reinhard),
            "aces" => Ok(ToneMap::Aces),
            _ => Err(format!(
                "unknown tone map '{s}' (expected clamp, reinhard or aces)"
            )),
        }
    }
}

impl ToneMap {
    #[inline]
    fn apply(self, x: f32) -> f32 {
        let x = x.max(0.0);
        match self {
            ToneMap::Clamp => x.min(1.0),
            ToneMap::Reinhard => x / (1.0 + x),
            ToneMap::Aces => {
                ((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
            }
        }
    }
}

/// Linear to sRGB transfer function.
#[inline]
pub fn linear_to_srgb(x: f32) -> f32 {
    if x <= 0.003_130_8 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

/// An error writing an image.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// PNG encoding or file error.
    #[error("cannot write PNG {path}: {source}")]
    Png {
        /// Path.
        path: String,
        /// Cause.
        source: image::ImageError,
    },
    /// EXR encoding or file error.
    #[error("cannot write EXR {path}: {source}")]
    Exr {
        /// Path.
        path: String,
        /// Cause.
        source: exr::error::Error,
    },
}

impl Image {
    /// Mean of all pixels per channel (f64 accumulation).
    pub fn mean(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for p in &self.pixels {
            for (c, v) in s.iter_mut().zip(p.to_array()) {
                *c += v as f64;
            }
        }
        s.map(|c| c / self.pixels.len().max(1) as f64)
    }

    /// Standard error of [`Image::mean`] per channel, from the per-pixel variances.
    pub fn mean_standard_error(&self) -> [f64; 3] {
        let mut s = [0.0f64; 3];
        for v in &self.variance {
            for (c, x) in s.iter_mut().zip(v.to_array()) {
                *c += x as f64;
            }
        }
        let n = self.pixels.len().max(1) as f64;
        s.map(|c| c.sqrt() / n)
    }

    /// 8-bit sRGB pixels after exposure (stops) and tone mapping.
    pub fn to_srgb8(&self, exposure: f32, tone_map: ToneMap) -> Vec<u8> {
        let k = 2f32.powf(exposure);
        let mut out = Vec::with_capacity(self.pixels.len() * 3);
        for p in &self.pixels {
            for c in p.to_array() {
                let v = linear_to_srgb(tone_map.apply(c * k));
                out.push((v * 255.0 + 0.5).clamp(0.0, 255.0) as u8);
            }
        }
        out
    }

    /// The sRGB PNG file's bytes.
    pub fn png_bytes(&self, exposure: f32, tone_map: ToneMap) -> image::ImageResult<Vec<u8>> {
        use image::ImageEncoder;
        let data = self.to_srgb8(exposure, tone_map);
        let mut bytes = Vec::new();
        image::codecs::png::PngEncoder::new(&mut bytes).write_image(
            &data,
            self.width,
            self.height,
            image::ExtendedColorType::Rgb8,
        )?;
        Ok(bytes)
    }

    /// Write an sRGB PNG, atomically: readers see the old file or the new one.
    pub fn write_png(
        &self,
        path: &Path,
        exposure: f32,
        tone_map: ToneMap,
    ) -> Result<(), OutputError> {
        let error = |source| OutputError::Png {
            path: path.display().to_string(),
            source,
        };
        let bytes = self.png_bytes(exposure, tone_map).map_err(error)?;
        crate::atomic::write_atomic(path, &bytes).map_err(|e| error(image::ImageError::IoError(e)))
    }

    /// Write a linear float OpenEXR.
    pub fn write_exr(&self, path: &Path) -> Result<(), OutputError> {
        let w = self.width as usize;
        exr::prelude::write_rgb_file(path, w, self.height as usize, |x, y| {
            let p = self.pixels[y * w + x];
            (p.x, p.y, p.z)
        })
        .map_err(|source| OutputError::Exr {
            path: path.display().to_string(),
            source,
        })
    }
}

/// Per-pixel accumulator for one pixel's samples (f64, so long renders stay exact).
///
/// Samples are added in the order of their index, so a pixel's value depends only on how
/// many samples it has taken, never on how they were split into passes or sessions.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PixelAccumulator {
    pub(crate) sum_w: f64,
    pub(crate) sum_wl: [f64; 3],
    pub(crate) sum_l: [f64; 3],
    pub(crate) sum_l2: [f64; 3],
    /// Finite samples added.
    pub(crate) n: u32,
    /// Samples taken, including those dropped for a non-finite value: the index of the
    /// next sample.
    pub(crate) taken: u32,
}

impl PixelAccumulator {
    /// Add one sample of radiance `l` with filter weight `w`.
    #[inline]
    pub fn add(&mut self, l: Rgb, w: f32) {
        self.sum_w += w as f64;
        self.n += 1;
        self.taken += 1;
        for (c, v) in l.to_array().into_iter().enumerate() {
            let v = v as f64;
            self.sum_wl[c] += w as f64 * v;
            self.sum_l[c] += v;
            self.sum_l2[c] += v * v;
        }
    }

    /// Count a sample that was taken but dropped (its value was not finite).
    #[inline]
    pub fn drop_sample(&mut self) {
        self.taken += 1;
    }

    /// Samples taken so far (the index of the next one).
    #[inline]
    pub fn taken(&self) -> u32 {
        self.taken
    }

    /// Weighted mean and the variance of the mean (estimated from unweighted moments).
    pub fn finish(&self) -> (Rgb, Rgb) {
        let mut mean = [0.0f32; 3];
        let mut var = [0.0f32; 3];
        if self.n == 0 {
            return (Rgb::ZERO, Rgb::ZERO);
        }
        let n = self.n as f64;
        for c in 0..3 {
            mean[c] = if self.sum_w > 0.0 {
                (self.sum_wl[c] / self.sum_w) as f32
            } else {
                0.0
            };
            if self.n > 1 {
                let m = self.sum_l[c] / n;
                let v = ((self.sum_l2[c] / n - m * m) * n / (n - 1.0)).max(0.0);
                var[c] = (v / n) as f32;
            }
        }
        (Rgb::from(mean), Rgb::from(var))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accumulator_mean_and_variance() {
        let mut a = PixelAccumulator::default();
        for v in [1.0, 2.0, 3.0, 4.0] {
            a.add(Rgb::splat(v), 1.0);
        }
        let (m, v) = a.finish();
        assert!((m.x - 2.5).abs() < 1e-6);
        // Sample variance 5/3, variance of the mean 5/12.
        assert!((v.x - 5.0 / 12.0).abs() < 1e-6);
    }

    #[test]
    fn tone_maps_parse_and_stay_in_range() {
        for name in ["clamp", "reinhard", "aces"] {
            let t: ToneMap = name.parse().unwrap();
            for x in [0.0, 0.5, 1.0, 100.0] {
                let y = t.apply(x);
                assert!((0.0..=1.0).contains(&y));
            }
        }
        assert!("filmic".parse::<ToneMap>().is_err());
    }

    #[test]
    fn filter_sampler_weights_are_nearly_constant() {
        let s = FilterSampler::new(Filter::default());
        let mut rng = crate::rng::SampleStream::new(0, 0, 0, 0);
        // Effective sample size (sum w)^2 / sum w^2 close to the sample count.
        let (mut s1, mut s2) = (0.0f64, 0.0f64);
        let n = 10_000;
        for _ in 0..n {
            let (d, w) = s.sample(rng.next_2d());
            assert!(d.abs().max_element() <= 1.5);
            s1 += w as f64;
            s2 += (w * w) as f64;
        }
        let efficiency = s1 * s1 / s2 / n as f64;
        assert!(efficiency > 0.95, "{efficiency}");
    }

    #[test]
    fn gaussian_vanishes_at_radius() {
        let f = Filter::default();
        assert_eq!(f.eval(Vec2::new(1.5, 0.0)), 0.0);
        assert!(f.eval(Vec2::ZERO) > 0.0);
    }
}
