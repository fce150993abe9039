//! `plastic`: a diffuse base under a smooth dielectric coat.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `diffuse_reflectance` | 0.5 | rgb or texture in [0, 1]: the base |
//! | `int_ior`, `ext_ior` | 1.49, 1.000277 | numbers or names of [`tables::ior`]; `int_ior` must exceed `ext_ior` |
//! | `nonlinear` | false | as Mitsuba: divide the base by `1 - albedo Fdr_int` instead of `1 - Fdr_int` |
//! | `specular_reflectance` | 1 | rgb or texture in [0, 1]: a factor on the coat's reflection (its mean also weighs the coat's sampling, as Mitsuba) |
//!
//! [`tables::ior`]: crate::tables::ior

use weft_render::{Material, PlasticMaterial, Rgb, RgbTexture as Texture};

use super::{check_albedo, color_texture, ior};
use crate::build::{Build, R};
use crate::props::Props;

/// The plastic `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let albedo = match p.color_or_texture("diffuse_reflectance")? {
        None => Texture::Constant(Rgb::splat(0.5)),
        Some(src) => b.color(src)?,
    };
    check_albedo(p, "diffuse_reflectance", &albedo)?;
    let int_ior = ior(p, "int_ior", 1.49)?;
    let ext_ior = ior(p, "ext_ior", 1.000277)?;
    let specular = color_texture(b, p, "specular_reflectance", Rgb::ONE)?;
    check_albedo(p, "specular_reflectance", &specular)?;
    let nonlinear = p.bool("nonlinear", false)?;
    let eta = int_ior / ext_ior;
    if eta.is_nan() || eta <= 1.0 {
        return Err(p.error(
            "int_ior",
            format!("weft's plastic needs int_ior > ext_ior, got {int_ior} and {ext_ior}"),
        ));
    }
    Ok(Material::Plastic(PlasticMaterial::new(
        albedo, specular, eta, nonlinear,
    )))
}
