//! `roughconductor`: a rough metal, Mitsuba 3's microfacet model.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `material`, `eta`, `k`, `specular_reflectance` | | as `conductor` |
//! | `distribution` | `beckmann` | `beckmann` or `ggx` |
//! | `alpha` | 0.1 | float or texture: the roughness, isotropic |
//! | `alpha_u`, `alpha_v` | | float or texture, both or neither, not with `alpha`: anisotropic roughness along the tangent and the bitangent |
//! | `sample_visible` | true | sample visible normals (else the normal distribution) |
//!
//! Roughness below 1e-4 is clamped to 1e-4, as Mitsuba does.

use weft_render::{ConductorMaterial, Material, MicrofacetKind, Roughness};

use super::{conductor, float_texture};
use crate::build::{Build, R};
use crate::props::Props;

/// The rough conductor `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    Ok(Material::Conductor(ConductorMaterial {
        fresnel: conductor::fresnel(b, p)?,
        specular_reflectance: conductor::specular_reflectance(b, p)?,
        roughness: Some(roughness(b, p)?),
    }))
}

/// The microfacet properties Mitsuba's rough plugins share: `distribution`, `alpha` or
/// `alpha_u` and `alpha_v`, `sample_visible`.
pub(super) fn roughness<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Roughness> {
    let kind = match p
        .choice("distribution", "beckmann", &["beckmann", "ggx"])?
        .as_str()
    {
        "ggx" => MicrofacetKind::Ggx,
        _ => MicrofacetKind::Beckmann,
    };
    let range = (0.0, f32::INFINITY, false);
    let (alpha_u, alpha_v) = match (p.has("alpha"), p.has("alpha_u"), p.has("alpha_v")) {
        (true, false, false) | (false, false, false) => {
            let a = float_texture(b, p, "alpha", 0.1, range)?;
            (a.clone(), a)
        }
        (true, _, _) => {
            return Err(p.error("alpha", "give either 'alpha' or 'alpha_u' and 'alpha_v'"));
        }
        (false, true, true) => (
            float_texture(b, p, "alpha_u", 0.1, range)?,
            float_texture(b, p, "alpha_v", 0.1, range)?,
        ),
        (false, true, false) => return Err(p.error("alpha_u", "'alpha_u' needs 'alpha_v' too")),
        (false, false, true) => return Err(p.error("alpha_v", "'alpha_v' needs 'alpha_u' too")),
    };
    Ok(Roughness {
        kind,
        alpha_u,
        alpha_v,
        sample_visible: p.bool("sample_visible", true)?,
    })
}
