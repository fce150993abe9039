//! `diffuse`: Lambertian reflection.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `reflectance` | 0.5 | rgb or texture, in [0, 1]; a constant 0 becomes weft's black material |

use weft_render::{Material, Rgb, RgbTexture as Texture};

use super::check_albedo;
use crate::build::{Build, R};
use crate::props::Props;

/// The diffuse material `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let albedo = match p.color_or_texture("reflectance")? {
        None => Texture::Constant(Rgb::splat(0.5)),
        Some(src) => b.color(src)?,
    };
    check_albedo(p, "reflectance", &albedo)?;
    Ok(match albedo {
        // Reflects nothing: the same as weft's black material, and cheaper.
        Texture::Constant(c) if c == Rgb::ZERO => Material::Black,
        albedo => Material::diffuse(albedo),
    })
}
