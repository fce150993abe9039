//! `conductor`: a smooth metal, or a perfect mirror.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `material` | `none` | `none` (`eta` = 0, `k` = 1: reflects everything) or a name of [`tables::conductor`] |
//! | `eta`, `k` | 0, 1 | rgb complex index of refraction instead of `material` |
//! | `specular_reflectance` | 1 | rgb or texture in [0, 1]: a factor on the Fresnel reflectance |
//!
//! `roughconductor` reads the same Fresnel properties ([`fresnel`]).
//!
//! [`tables::conductor`]: crate::tables::conductor

use weft_render::{ConductorFresnel, ConductorMaterial, Material, Rgb, RgbTexture};

use super::{check_albedo, color_texture};
use crate::build::{Build, R};
use crate::error::expected_names;
use crate::props::Props;
use crate::tables;

/// The smooth conductor `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    Ok(Material::Conductor(ConductorMaterial {
        fresnel: fresnel(p)?,
        specular_reflectance: specular_reflectance(b, p)?,
        roughness: None,
    }))
}

/// `specular_reflectance`, a factor in [0, 1] (rgb or texture).
pub(super) fn specular_reflectance<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<RgbTexture> {
    let t = color_texture(b, p, "specular_reflectance", Rgb::ONE)?;
    check_albedo(p, "specular_reflectance", &t)?;
    Ok(t)
}

/// The Fresnel reflectance of a conductor: `material`, or `eta` and `k`.
pub(super) fn fresnel(p: &Props<'_>) -> R<ConductorFresnel> {
    let material = p.string_opt("material")?;
    let eta = p.rgb_opt("eta")?;
    let k = p.rgb_opt("k")?;
    let fresnel = match (material.as_deref(), eta, k) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(p.error(
                "material",
                "give either 'material' or 'eta' and 'k', not both",
            ));
        }
        (None, Some(eta), Some(k)) => {
            // The Fresnel equations of a conductor divide by eta: eta = k = 0 gave NaN.
            if !(eta.is_finite() && eta.min_element() > 0.0) {
                return Err(p.error(
                    "eta",
                    format!("expected a real index > 0 in every channel, got {eta}"),
                ));
            }
            if !(k.is_finite() && k.min_element() >= 0.0) {
                return Err(p.error(
                    "k",
                    format!("expected an extinction coefficient >= 0 in every channel, got {k}"),
                ));
            }
            ConductorFresnel::Complex { eta, k }
        }
        (None, Some(_), None) => return Err(p.error("eta", "'eta' needs 'k' too")),
        (None, None, Some(_)) => return Err(p.error("k", "'k' needs 'eta' too")),
        // Mitsuba's `none`: eta = 0, k = 1, whose reflectance is exactly 1.
        (None | Some("none"), None, None) => ConductorFresnel::Complex {
            eta: Rgb::ZERO,
            k: Rgb::ONE,
        },
        (Some(m), None, None) => {
            let Some((eta, k)) = tables::conductor::lookup(m) else {
                let names: Vec<&str> = tables::conductor::names().chain(["none"]).collect();
                return Err(p.error(
                    "material",
                    format!("unknown conductor '{m}'{}", expected_names(m, &names)),
                ));
            };
            ConductorFresnel::Complex { eta, k }
        }
    };
    Ok(fresnel)
}
