//! Finished images: tone mapping, PNG (sRGB) and linear EXR output.

use std::path::Path;

use crate::Rgb;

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

    /// The bytes of a linear float OpenEXR of the image (R, G, B).
    pub fn exr_bytes(&self) -> Result<Vec<u8>, exr::error::Error> {
        use exr::prelude::{Image as ExrImage, SpecificChannels, Vec2, WritableImage};
        let w = self.width as usize;
        let channels = SpecificChannels::rgb(|Vec2(x, y)| {
            let p: Rgb = self.pixels[y * w + x];
            (p.x, p.y, p.z)
        });
        let image = ExrImage::from_channels((w, self.height as usize), channels);
        let mut bytes = std::io::Cursor::new(Vec::new());
        image.write().to_buffered(&mut bytes)?;
        Ok(bytes.into_inner())
    }

    /// Write a linear float OpenEXR, atomically as [`Image::write_png`] does.
    pub fn write_exr(&self, path: &Path) -> Result<(), OutputError> {
        let error = |source| OutputError::Exr {
            path: path.display().to_string(),
            source,
        };
        let bytes = self.exr_bytes().map_err(error)?;
        crate::atomic::write_atomic(path, &bytes).map_err(|e| error(exr::error::Error::Io(e)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
