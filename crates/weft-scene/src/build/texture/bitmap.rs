//! `bitmap`: an image file over the uv square, as Mitsuba's.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `filename` | required | PNG, JPEG (8/16-bit, decoded from sRGB) or EXR, HDR (linear) |
//! | `raw` | false | true: no sRGB decoding of 8/16-bit images |
//! | `filter_type` | `bilinear` | `bilinear` or `nearest` |
//! | `wrap_mode` | `repeat` | `repeat`, `mirror` or `clamp` |
//! | `to_uv` | identity | any affine transform of uv |

use std::sync::Arc;

use glam::Affine2;
use weft_render::{Bitmap, Mapped, RgbTexture as Texture, Wrap};

use super::to_mitsuba_uv;
use crate::build::{Build, R};
use crate::props::Props;

/// The bitmap texture `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>, to_uv: Option<Affine2>) -> R<Texture> {
    let Some(name) = p.string_opt("filename")? else {
        return Err(p.error("filename", "a bitmap needs 'filename'"));
    };
    let raw = p.bool("raw", false)?;
    let nearest = p.choice("filter_type", "bilinear", &["bilinear", "nearest"])? == "nearest";
    let wrap = match p
        .choice("wrap_mode", "repeat", &["repeat", "mirror", "clamp"])?
        .as_str()
    {
        "repeat" => Wrap::Repeat,
        "mirror" => Wrap::Mirror,
        _ => Wrap::Clamp,
    };
    let image = b.image(p, "filename", &name, raw)?;
    if to_uv.is_none() && !nearest && wrap == Wrap::Repeat {
        // weft's own image lookup: the same texels, with v flipped in the lookup.
        return Ok(Texture::Image(image));
    }
    Ok(Texture::Mapped(Arc::new(Mapped {
        to_uv: to_uv.unwrap_or(Affine2::IDENTITY) * to_mitsuba_uv(),
        inner: Texture::Bitmap(Arc::new(Bitmap {
            image,
            nearest,
            wrap,
        })),
    })))
}
