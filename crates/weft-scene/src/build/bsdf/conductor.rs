//! `conductor`: a smooth metal, or a perfect mirror.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `material` | `none` | `none` (a mirror of `specular_reflectance`) or a name of [`tables::conductor`] |
//! | `eta`, `k` | | rgb complex index of refraction instead of `material` |
//! | `specular_reflectance` | 1 | in [0, 1]; only with `none` (weft has no separate scale) |
//!
//! `roughconductor` reads the same Fresnel properties ([`fresnel`]).
//!
//! [`tables::conductor`]: crate::tables::conductor

use weft_render::{ConductorFresnel, Material, Rgb};

use crate::build::{Build, R};
use crate::error::expected_names;
use crate::props::Props;
use crate::tables;

/// The smooth conductor `p` describes.
pub(super) fn build(_: &mut Build<'_>, p: &Props<'_>) -> R<Material> {
    Ok(Material::conductor(fresnel(p)?, 0.0))
}

/// The Fresnel reflectance of a conductor: `material`, or `eta` and `k`, and
/// `specular_reflectance`.
pub(super) fn fresnel(p: &Props<'_>) -> R<ConductorFresnel> {
    let material = p.string_opt("material")?;
    let eta = p.rgb_opt("eta")?;
    let k = p.rgb_opt("k")?;
    let spec = p.rgb_opt("specular_reflectance")?;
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
        (None | Some("none"), None, None) => {
            let f0 = spec.unwrap_or(Rgb::ONE);
            if f0.min_element() < 0.0 || f0.max_element() > 1.0 {
                return Err(p.error(
                    "specular_reflectance",
                    format!("expected values in [0, 1], got {f0}"),
                ));
            }
            return Ok(ConductorFresnel::Reflectance(f0));
        }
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
    if spec.is_some_and(|s| s != Rgb::ONE) {
        return Err(p.error(
            "specular_reflectance",
            "weft scales only the 'none' conductor; remove 'specular_reflectance'",
        ));
    }
    Ok(fresnel)
}
