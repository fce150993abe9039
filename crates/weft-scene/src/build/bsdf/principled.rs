//! `principled` and `principledthin`: Mitsuba 3's Disney-style BSDFs, with Mitsuba's
//! property names and defaults. Every weight is a float or a `<texture>` (read as its
//! luminance); weights are in [0, 1] unless said otherwise.
//!
//! `principled`:
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `base_color` | 0.5 | rgb or texture in [0, 1] |
//! | `roughness` | 0.5 | GGX alpha is its square |
//! | `anisotropic` | 0 | stretches alpha along u by `1 / sqrt(1 - 0.9 anisotropic)` |
//! | `metallic` | 0 | |
//! | `spec_trans` | 0 | the transmitting share of the dielectric; given and not 0: a transmission lobe |
//! | `eta` | | number > 0: the index inside over outside, not with `specular` |
//! | `specular` | 0.5 | the Disney specular, index `2 / (1 - sqrt(0.08 specular)) - 1` |
//! | `spec_tint`, `sheen`, `sheen_tint`, `flatness`, `clearcoat`, `clearcoat_gloss` | 0 | |
//! | `main_specular_sampling_rate`, `clearcoat_sampling_rate`, `diffuse_reflectance_sampling_rate` | 1 | numbers >= 0, not all 0 |
//!
//! `principledthin`: `base_color`, `roughness`, `anisotropic`, `spec_trans`, `spec_tint`,
//! `sheen`, `sheen_tint`, `flatness` as above, and
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `eta` | 1.5 | number > 0 or texture: the sheet's index |
//! | `diff_trans` | 0 | in [0, 2]: the diffuse transmission |
//! | `specular_reflectance_sampling_rate`, `specular_transmittance_sampling_rate`, `diffuse_reflectance_sampling_rate`, `diffuse_transmittance_sampling_rate` | 1 | numbers >= 0, not all 0 |

use weft_render::{
    FloatTexture, Material, PrincipledMaterial, PrincipledRates, PrincipledThinMaterial,
    PrincipledThinRates, Rgb, eta_from_specular, eta_given,
};

use super::{check_albedo, color_texture, float_texture};
use crate::build::{Build, R};
use crate::props::Props;

const UNIT: (f32, f32, bool) = (0.0, 1.0, false);

/// A weight Mitsuba switches its lobe on for: `None` when absent or the number 0 (as
/// Mitsuba's `get_flag`), else the texture.
fn flagged<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
    name: &str,
    range: (f32, f32, bool),
) -> R<Option<FloatTexture>> {
    if !p.has(name) {
        return Ok(None);
    }
    Ok(match float_texture(b, p, name, 0.0, range)? {
        FloatTexture::Constant(0.0) => None,
        t => Some(t),
    })
}

/// A sampling rate: a number >= 0, default 1.
fn rate(p: &Props<'_>, name: &str) -> R<f32> {
    p.float_in(name, 1.0, 0.0, f32::INFINITY, false)
}

/// The sampling rates named `names` must not all be 0 (no lobe could be sampled).
fn rates_not_all_zero(p: &Props<'_>, names: &[&str], rates: &[f32]) -> R<()> {
    if rates.iter().all(|&r| r == 0.0) {
        return Err(p.error(
            names[0],
            format!("the sampling rates {} must not all be 0", names.join(", ")),
        ));
    }
    Ok(())
}

/// The base colour, roughness and anisotropy both plugins read.
fn common<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
) -> R<(weft_render::RgbTexture, FloatTexture, Option<FloatTexture>)> {
    let base_color = color_texture(b, p, "base_color", Rgb::splat(0.5))?;
    check_albedo(p, "base_color", &base_color)?;
    let roughness = float_texture(b, p, "roughness", 0.5, UNIT)?;
    let anisotropic = flagged(b, p, "anisotropic", UNIT)?;
    Ok((base_color, roughness, anisotropic))
}

/// The principled material `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let (base_color, roughness, anisotropic) = common(b, p)?;
    let spec_trans = flagged(b, p, "spec_trans", UNIT)?;
    let transmits = spec_trans.is_some();
    let eta = match (p.has("eta"), p.has("specular")) {
        (true, true) => {
            return Err(p.error("specular", "give either 'eta' or 'specular', not both"));
        }
        (true, false) => eta_given(p.float_in("eta", 1.5, 0.0, f32::INFINITY, true)?, transmits),
        (false, _) => eta_from_specular(p.float_in("specular", 0.5, 0.0, 1.0, false)?, transmits),
    };
    let names = [
        "main_specular_sampling_rate",
        "clearcoat_sampling_rate",
        "diffuse_reflectance_sampling_rate",
    ];
    let r = [rate(p, names[0])?, rate(p, names[1])?, rate(p, names[2])?];
    rates_not_all_zero(p, &names, &r)?;
    let mut w = |name| float_texture(b, p, name, 0.0, UNIT);
    Ok(Material::Principled(PrincipledMaterial {
        base_color,
        roughness,
        anisotropic,
        metallic: w("metallic")?,
        spec_trans,
        eta,
        spec_tint: w("spec_tint")?,
        sheen: w("sheen")?,
        sheen_tint: w("sheen_tint")?,
        flatness: w("flatness")?,
        clearcoat: w("clearcoat")?,
        clearcoat_gloss: w("clearcoat_gloss")?,
        rates: PrincipledRates {
            specular: r[0],
            clearcoat: r[1],
            diffuse: r[2],
        },
    }))
}

/// The thin principled material `p` describes.
pub(super) fn build_thin<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let (base_color, roughness, anisotropic) = common(b, p)?;
    let spec_trans = flagged(b, p, "spec_trans", UNIT)?;
    let diff_trans = flagged(b, p, "diff_trans", (0.0, 2.0, false))?;
    let eta = float_texture(b, p, "eta", 1.5, (0.0, f32::INFINITY, true))?;
    let names = [
        "specular_reflectance_sampling_rate",
        "specular_transmittance_sampling_rate",
        "diffuse_reflectance_sampling_rate",
        "diffuse_transmittance_sampling_rate",
    ];
    let r = [
        rate(p, names[0])?,
        rate(p, names[1])?,
        rate(p, names[2])?,
        rate(p, names[3])?,
    ];
    rates_not_all_zero(p, &names, &r)?;
    let mut w = |name| float_texture(b, p, name, 0.0, UNIT);
    Ok(Material::PrincipledThin(PrincipledThinMaterial {
        base_color,
        roughness,
        anisotropic,
        spec_trans,
        eta,
        spec_tint: w("spec_tint")?,
        sheen: w("sheen")?,
        sheen_tint: w("sheen_tint")?,
        flatness: w("flatness")?,
        diff_trans,
        rates: PrincipledThinRates {
            specular_reflection: r[0],
            specular_transmission: r[1],
            diffuse_reflection: r[2],
            diffuse_transmission: r[3],
        },
    }))
}
