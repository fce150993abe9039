//! `conductor`: a smooth metal, or a perfect mirror.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `material` | `none` | `none` (`eta` = 0, `k` = 1: reflects everything) or a name of [`tables::conductor`] |
//! | `eta`, `k` | 0, 1 | rgb or texture, >= 0: the complex index of refraction, instead of a `material` other than `none` (the one not given takes its default, as in Mitsuba) |
//! | `specular_reflectance` | 1 | rgb or texture in [0, 1]: a factor on the Fresnel reflectance |
//!
//! `roughconductor` reads the same Fresnel properties ([`fresnel`]).
//!
//! [`tables::conductor`]: crate::tables::conductor

use weft_render::{Checkerboard, ConductorFresnel, ConductorMaterial, Material, Rgb, RgbTexture};

use super::{check_albedo, color_texture};
use crate::build::{Build, R};
use crate::error::expected_names;
use crate::props::Props;
use crate::tables;

/// The smooth conductor `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    Ok(Material::Conductor(ConductorMaterial {
        fresnel: fresnel(b, p)?,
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

/// The Fresnel reflectance of a conductor: `material`, or `eta` and `k` (rgb or
/// texture, as Mitsuba reads them: given without `material`, or with `material="none"`,
/// the one missing takes its default, `eta` 0 and `k` 1).
pub(super) fn fresnel<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<ConductorFresnel> {
    let material = p.string_opt("material")?;
    let (has_eta, has_k) = (p.has("eta"), p.has("k"));
    match material.as_deref() {
        Some(m) if m != "none" && (has_eta || has_k) => Err(p.error(
            if has_eta { "eta" } else { "k" },
            format!("give either 'material' ('{m}') or 'eta' and 'k', not both"),
        )),
        // Mitsuba's `none` and the defaults: eta = 0, k = 1, whose reflectance is
        // exactly 1.
        None | Some("none") => {
            let eta = color_texture(b, p, "eta", Rgb::ZERO)?;
            check_nonnegative(p, "eta", "a real index", &eta)?;
            let k = color_texture(b, p, "k", Rgb::ONE)?;
            check_nonnegative(p, "k", "an extinction coefficient", &k)?;
            Ok(ConductorFresnel::Complex { eta, k })
        }
        Some(m) => {
            let Some((eta, k)) = tables::conductor::lookup(m) else {
                let names: Vec<&str> = tables::conductor::names().chain(["none"]).collect();
                return Err(p.error(
                    "material",
                    format!("unknown conductor '{m}'{}", expected_names(m, &names)),
                ));
            };
            Ok(ConductorFresnel::complex(eta, k))
        }
    }
}

/// `eta` or `k` (a constant, or each colour of a checkerboard) is finite and >= 0 in
/// every channel (the Fresnel equations weft and Mitsuba evaluate hold there, `eta = k =
/// 0` included). The match is exhaustive, so a new kind of texture has to say what is
/// checked for it.
fn check_nonnegative(p: &Props<'_>, name: &str, what: &str, t: &RgbTexture) -> R<()> {
    let colours = match t {
        RgbTexture::Constant(c) => vec![*c],
        RgbTexture::Checkerboard(Checkerboard { a, b, .. }) => vec![*a, *b],
        // Image texels and mesh values are not checked (as for reflectances).
        RgbTexture::Image(_) | RgbTexture::Bitmap(_) | RgbTexture::MeshAttribute(_) => vec![],
        RgbTexture::Mapped(m) => return check_nonnegative(p, name, what, &m.inner),
    };
    match colours
        .into_iter()
        .find(|c| !(c.is_finite() && c.min_element() >= 0.0))
    {
        Some(c) => Err(p.error(
            name,
            format!("expected {what} >= 0 in every channel, got {c}"),
        )),
        None => Ok(()),
    }
}
