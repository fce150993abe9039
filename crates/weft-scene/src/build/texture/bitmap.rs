//! `bitmap`: an image file over the uv square.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `filename` | required | PNG, JPEG (8/16-bit, decoded from sRGB) or EXR, HDR (linear) |
//! | `raw` | false | true: no sRGB decoding of 8/16-bit images |
//! | `filter_type` | `bilinear` | only bilinear |
//! | `wrap_mode` | `repeat` | only repeat |
//!
//! No `to_uv`: scale the mesh's uvs instead.

use weft_render::RgbTexture as Texture;

use crate::build::{Build, R};
use crate::props::Props;

/// The bitmap texture `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>, uv_scale: f32) -> R<Texture> {
    let Some(name) = p.string_opt("filename")? else {
        return Err(p.error("filename", "a bitmap needs 'filename'"));
    };
    let raw = p.bool("raw", false)?;
    p.choice("filter_type", "bilinear", &["bilinear"])?;
    p.choice("wrap_mode", "repeat", &["repeat"])?;
    if uv_scale != 1.0 {
        return Err(p.error(
            "to_uv",
            "weft's bitmap takes no 'to_uv'; scale the mesh's uvs instead",
        ));
    }
    Ok(Texture::Image(b.image(p, "filename", &name, raw)?))
}
