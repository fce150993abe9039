//! Bitmaps for textures and environment maps: PNG, JPEG and BMP through `image` (8- or 16-bit
//! values, decoded from sRGB unless `raw`, as Mitsuba does for such files), OpenEXR and
//! Radiance .hdr through weft-render's loader (linear).

use std::path::Path;

use weft_render::{ImageTexture, Rgb};

/// The sRGB transfer function's inverse.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Load an image as linear RGB. `raw` keeps 8/16-bit values as stored (no sRGB decoding).
/// Errors are messages that name the resolved path.
pub fn load_image(path: &Path, raw: bool) -> Result<ImageTexture, String> {
    let shown = path.display();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase)
        .unwrap_or_default();
    weft_render::input::check_file(path).map_err(|e| format!("image file {shown} {e}"))?;
    match ext.as_str() {
        "exr" | "hdr" => weft_render::load_hdr_image(path).map_err(|e| e.to_string()),
        "png" | "jpg" | "jpeg" | "bmp" => {
            let img =
                image::open(path).map_err(|e| format!("{shown}: cannot decode the image: {e}"))?;
            let rgb = img.into_rgb32f();
            let (w, h) = rgb.dimensions();
            if w == 0 || h == 0 {
                return Err(format!("{shown}: the image is empty"));
            }
            let decode = |c: f32| if raw { c } else { srgb_to_linear(c) };
            Ok(ImageTexture {
                width: w as usize,
                height: h as usize,
                pixels: rgb
                    .pixels()
                    .map(|p| Rgb::new(decode(p[0]), decode(p[1]), decode(p[2])))
                    .collect(),
            })
        }
        _ => Err(format!(
            "{shown}: unsupported image format '.{ext}'; expected .png, .jpg, .jpeg, .exr or .hdr"
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_decoding_matches_the_standard() {
        // IEC 61966-2-1: 0.5 encodes 0.21404; the linear segment below 0.04045.
        assert!((srgb_to_linear(0.5) - 0.214_041).abs() < 1e-5);
        assert!((srgb_to_linear(0.02) - 0.02 / 12.92).abs() < 1e-9);
        assert_eq!(srgb_to_linear(1.0), 1.0);
    }
}
