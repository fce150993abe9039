//! Loading environment images: OpenEXR (`exr` crate) and Radiance .hdr (`image` crate).

use std::path::Path;

use crate::Rgb;
use crate::texture::ImageTexture;

/// Why an image could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The extension is not .exr or .hdr.
    #[error("{path}: unsupported image format (expected .exr or .hdr)")]
    Format {
        /// Path.
        path: String,
    },
    /// The path is not a file that can be read: missing, a directory, a device.
    #[error("{path} {source}")]
    Input {
        /// Path.
        path: String,
        /// What it is instead.
        source: crate::input::InputError,
    },
    /// The EXR reader failed.
    #[error("{path}: {source}")]
    Exr {
        /// Path.
        path: String,
        /// Cause.
        source: exr::error::Error,
    },
    /// The HDR reader failed.
    #[error("{path}: {source}")]
    Hdr {
        /// Path.
        path: String,
        /// Cause.
        source: image::ImageError,
    },
    /// The image has no pixels or non-finite or negative values.
    #[error("{path}: {reason}")]
    Invalid {
        /// Path.
        path: String,
        /// What is wrong.
        reason: String,
    },
}

/// Load a linear RGB image from an .exr or .hdr file.
pub fn load_hdr_image(path: &Path) -> Result<ImageTexture, LoadError> {
    let name = path.display().to_string();
    crate::input::check_file(path).map_err(|source| LoadError::Input {
        path: name.clone(),
        source,
    })?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let img = match ext.as_deref() {
        Some("exr") => {
            let image = exr::prelude::read_first_rgba_layer_from_file(
                path,
                |res, _| (res.width(), vec![Rgb::ZERO; res.width() * res.height()]),
                |(w, px): &mut (usize, Vec<Rgb>), pos, (r, g, b, _a): (f32, f32, f32, f32)| {
                    px[pos.y() * *w + pos.x()] = Rgb::new(r, g, b);
                },
            )
            .map_err(|source| LoadError::Exr {
                path: name.clone(),
                source,
            })?;
            let (w, pixels) = image.layer_data.channel_data.pixels;
            let h = pixels.len() / w.max(1);
            ImageTexture {
                width: w,
                height: h,
                pixels,
            }
        }
        Some("hdr") => {
            let img = image::open(path)
                .map_err(|source| LoadError::Hdr {
                    path: name.clone(),
                    source,
                })?
                .into_rgb32f();
            let (w, h) = img.dimensions();
            ImageTexture {
                width: w as usize,
                height: h as usize,
                pixels: img.pixels().map(|p| Rgb::new(p[0], p[1], p[2])).collect(),
            }
        }
        _ => return Err(LoadError::Format { path: name }),
    };
    if img.width == 0 || img.height == 0 {
        return Err(LoadError::Invalid {
            path: name,
            reason: "the image is empty".into(),
        });
    }
    if let Some(i) = img
        .pixels
        .iter()
        .position(|p| !p.is_finite() || p.min_element() < 0.0)
    {
        return Err(LoadError::Invalid {
            path: name,
            reason: format!(
                "pixel ({}, {}) is negative or not finite",
                i % img.width,
                i / img.width
            ),
        });
    }
    Ok(img)
}

/// Write a linear RGB image as Radiance .hdr (for tests and tools).
pub fn write_hdr(path: &Path, img: &ImageTexture) -> Result<(), image::ImageError> {
    let data: Vec<f32> = img.pixels.iter().flat_map(|p| p.to_array()).collect();
    let buf = image::Rgb32FImage::from_raw(img.width as u32, img.height as u32, data).ok_or_else(
        || {
            image::ImageError::Parameter(image::error::ParameterError::from_kind(
                image::error::ParameterErrorKind::DimensionMismatch,
            ))
        },
    )?;
    image::DynamicImage::ImageRgb32F(buf).save(path)
}
