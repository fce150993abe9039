//! `roughplastic`: a diffuse base under a rough dielectric coat (Mitsuba 3's model).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `diffuse_reflectance` | 0.5 | rgb or texture in [0, 1]: the base |
//! | `specular_reflectance` | 1 | rgb or texture in [0, 1]: a factor on the coat's lobe |
//! | `int_ior`, `ext_ior` | 1.49, 1.000277 | numbers or names of [`tables::ior`]; they must differ |
//! | `nonlinear` | false | as `plastic` |
//! | `distribution` | `beckmann` | `beckmann` or `ggx` |
//! | `alpha` | 0.1 | number: the roughness (isotropic only, and not textured, as Mitsuba) |
//! | `sample_visible` | true | sample visible normals (else the normal distribution) |
//!
//! [`tables::ior`]: crate::tables::ior

use weft_render::{Material, MicrofacetKind, Rgb, RoughPlasticMaterial};

use super::{check_albedo, color_texture, ior};
use crate::build::{Build, R};
use crate::props::Props;

/// The rough plastic `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let diffuse = color_texture(b, p, "diffuse_reflectance", Rgb::splat(0.5))?;
    check_albedo(p, "diffuse_reflectance", &diffuse)?;
    let specular = color_texture(b, p, "specular_reflectance", Rgb::ONE)?;
    check_albedo(p, "specular_reflectance", &specular)?;
    let int_ior = ior(p, "int_ior", 1.49)?;
    let ext_ior = ior(p, "ext_ior", 1.000277)?;
    if int_ior == ext_ior {
        return Err(p.error(
            "int_ior",
            format!("int_ior and ext_ior must differ, both are {int_ior}"),
        ));
    }
    let nonlinear = p.bool("nonlinear", false)?;
    let kind = match p
        .choice("distribution", "beckmann", &["beckmann", "ggx"])?
        .as_str()
    {
        "ggx" => MicrofacetKind::Ggx,
        _ => MicrofacetKind::Beckmann,
    };
    for name in ["alpha_u", "alpha_v"] {
        if p.has(name) {
            return Err(p.error(
                name,
                "roughplastic is isotropic (as in Mitsuba 3): give 'alpha'",
            ));
        }
    }
    let alpha = p.float_in("alpha", 0.1, 0.0, f32::INFINITY, false)?;
    let sample_visible = p.bool("sample_visible", true)?;
    Ok(Material::RoughPlastic(RoughPlasticMaterial::new(
        int_ior / ext_ior,
        kind,
        alpha,
        sample_visible,
        diffuse,
        specular,
        nonlinear,
    )))
}
