//! `microcylinder`: weft's cloth, the microcylinder model of Sadeghi et al. 2013 (the
//! spec's section 5 parameters; the fabric file format is `docs/fabric-format.md`).
//!
//! | property | type | |
//! | --- | --- | --- |
//! | `preset` or `fabric` | string | a preset key, or a `.toml` fabric file (exactly one) |
//! | `warp.albedo`, `weft.albedo` | rgb or texture | a texture makes the albedo vary over the surface (both sides) |
//! | `warp.eta`, ..., `tangent_samples` | as the fabric file | every other key of [`weft_fabric::OVERRIDE_KEYS`]; lists (`warp.offsets`) as strings `"-25, 25"` |
//! | `back` | string | the fabric seen from the back, a preset key or a `.toml` file; default: the front's |
//! | `back.warp.gamma_s`, ... | | every override with `back.` in front applies to the back (constant albedos only) |
//! | `rotation` | float | degrees (-360 .. 360) the thread frame turns about the normal |
//!
//! A fabric file with a `[weave]` table or a `transmission` gives the woven cloth
//! (`docs/weave.md`): the threads resolved under the pixel footprint, see-through gaps.
//! Its back file, if any, must have neither (the back uses the front's weave).
//!
//! The overrides are set with [`weft_fabric::apply_override`], so their names, types and
//! option values are the fabric format's. Invalid values are reported at the override's
//! property, or at the `bsdf` when they come from the preset or file.

use weft_bsdf::weave::{WeaveParams, WovenCloth};
use weft_bsdf::{Cloth, Fabric, FabricParams};
use weft_fabric::{FabricFile, OVERRIDE_KEYS, OverrideKind, OverrideValue, apply_override};
use weft_render::{ClothMaterial, Material, RgbTexture as Texture};

use super::check_albedo;
use crate::build::{Build, R};
use crate::error::{SceneFileError, expected_names};
use crate::props::{ColorSource, Props, degrees_to_radians};

/// The albedo keys, which may be textures (on the front): read before the other keys.
const ALBEDO_KEYS: [&str; 2] = ["warp.albedo", "weft.albedo"];

/// The cloth `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let (preset, file) = (p.string_opt("preset")?, p.string_opt("fabric")?);
    let front_file = fabric_params(b, p, "", preset, file)?;
    for w in &front_file.warnings {
        b.warn(p.owner, w);
    }
    let mut front = front_file.params;
    let mut tex: [Option<Texture>; 2] = [None, None];
    for (set, key) in ALBEDO_KEYS.into_iter().enumerate() {
        if let Some(src) = p.color_or_texture(key)? {
            match src {
                ColorSource::Constant(c) => set_key(p, &mut front, "", key, OverrideValue::Rgb(c))?,
                ColorSource::Texture(t) => tex[set] = Some(b.texture(t)?),
            }
        }
    }
    apply_overrides(p, &mut front, "")?;
    let front_fabric = make_fabric(p, front.clone(), "")?;
    let back_fabric = match p.string_opt("back")? {
        None => {
            for key in OVERRIDE_KEYS {
                let prop = format!("back.{key}");
                if p.has(&prop) {
                    return Err(p.error(
                        &prop,
                        "a back override needs 'back' (a preset key or a .toml fabric file)",
                    ));
                }
            }
            front_fabric.clone()
        }
        Some(arg) => {
            let (preset, file) = if arg.ends_with(".toml") {
                (None, Some(arg))
            } else {
                (Some(arg), None)
            };
            let back_file = fabric_params(b, p, "back", preset, file)?;
            if back_file.weave.is_some() || back_file.transmission != weft_render::Rgb::ZERO {
                return Err(p.error(
                    "back",
                    "a back fabric file must not contain [weave] or transmission: the back face uses the front's weave with the complement pattern, and the front's transmission",
                ));
            }
            let mut back = back_file.params;
            for key in ALBEDO_KEYS {
                let prop = format!("back.{key}");
                match p.color_or_texture(&prop)? {
                    Some(ColorSource::Constant(c)) => {
                        set_key(p, &mut back, "back.", key, OverrideValue::Rgb(c))?;
                    }
                    Some(ColorSource::Texture(_)) => {
                        return Err(p.error(
                            &prop,
                            "albedo textures apply to both sides; give them as warp.albedo / weft.albedo",
                        ));
                    }
                    None => {}
                }
            }
            apply_overrides(p, &mut back, "back.")?;
            make_fabric(p, back, "back.")?
        }
    };
    let rotation = p.float_in("rotation", 0.0, -360.0, 360.0, false)?;
    let albedo = if tex.iter().any(Option::is_some) {
        let [a, b] = tex;
        Some(Box::new([
            a.unwrap_or(Texture::Constant(front.threads[0].albedo)),
            b.unwrap_or(Texture::Constant(front.threads[1].albedo)),
        ]))
    } else {
        None
    };
    if let Some(a) = &albedo {
        for t in a.iter() {
            check_albedo(p, "warp.albedo", t)?;
        }
    }
    if front_file.weave.is_some() || front_file.transmission != weft_render::Rgb::ZERO {
        if albedo.is_some() {
            return Err(p.error(
                "warp.albedo",
                "albedo textures are not supported on a fabric with [weave] or transmission (give constant albedos, or thread colours in the weave)",
            ));
        }
        return woven_cloth(
            p,
            &front,
            back_fabric.params(),
            front_file.weave.as_ref(),
            front_file.transmission,
            degrees_to_radians(rotation),
        );
    }
    Ok(Material::Cloth(ClothMaterial {
        cloth: Box::new(Cloth {
            front: front_fabric,
            back: back_fabric,
            rotation: degrees_to_radians(rotation),
        }),
        albedo,
    }))
}

/// The base fabric of one side (`side` is "" for the front, "back" for the back): a
/// preset key or a fabric file, exactly one.
fn fabric_params<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
    side: &str,
    preset: Option<String>,
    file: Option<String>,
) -> R<FabricFile> {
    let (prop_preset, prop_file) = if side.is_empty() {
        ("preset", "fabric")
    } else {
        ("back", "back")
    };
    match (preset, file) {
        (Some(_), Some(_)) => Err(p.error(prop_file, "give either 'preset' or 'fabric', not both")),
        (None, None) => Err(p.owner.error(format!(
            "{}: the microcylinder bsdf needs 'preset' ({}) or 'fabric' (a .toml fabric file)",
            p.label,
            weft_bsdf::PRESET_KEYS.join(", ")
        ))),
        (Some(key), None) => weft_bsdf::preset(&key).map(FabricFile::far).map_err(|_| {
            p.error(
                prop_preset,
                format!(
                    "unknown preset '{key}'{}",
                    expected_names(&key, &weft_bsdf::PRESET_KEYS)
                ),
            )
        }),
        (None, Some(file)) => {
            let path = p.owner.resolve(&file);
            if let Err(e) = weft_render::input::check_file(&path) {
                return Err(p.error(prop_file, format!("the fabric file {} {e}", path.display())));
            }
            b.inputs
                .read(&path, weft_fabric::load_file)
                .map_err(|err| SceneFileError {
                    file: err.file.clone(),
                    // Scene positions are fabric positions.
                    position: err.position,
                    message: format!(
                        "{} (fabric file of {} at {}:{})",
                        err.kind, p.label, p.owner.file.name, p.owner.pos
                    ),
                })
        }
    }
}

/// The woven cloth of the front's parameters and weave (the back with the complement
/// pattern), its model errors reported at the element.
fn woven_cloth(
    p: &Props<'_>,
    front: &FabricParams,
    back: &FabricParams,
    weave: Option<&WeaveParams>,
    transmission: weft_render::Rgb,
    rotation: f32,
) -> R<Material> {
    WovenCloth::new(front, back, weave, transmission, rotation)
        .map(Material::woven_cloth)
        .map_err(|err| p.owner.error(format!("{}: {err}", p.label)))
}

/// Sets fabric key `key` of `f` to `value`, read from property `prefix` + `key`.
fn set_key(
    p: &Props<'_>,
    f: &mut FabricParams,
    prefix: &str,
    key: &str,
    value: OverrideValue,
) -> R<()> {
    apply_override(f, key, value).map_err(|err| p.error(&format!("{prefix}{key}"), err.to_string()))
}

/// Sets on `f` every override but the albedos (read before) that the element gives,
/// each fabric key with `prefix` ("" or "back.") in front.
fn apply_overrides(p: &Props<'_>, f: &mut FabricParams, prefix: &str) -> R<()> {
    for key in OVERRIDE_KEYS
        .into_iter()
        .filter(|k| !ALBEDO_KEYS.contains(k))
    {
        let prop = format!("{prefix}{key}");
        // Every key of OVERRIDE_KEYS has a kind.
        let Some(kind) = OverrideKind::of(key) else {
            continue;
        };
        let value = match kind {
            OverrideKind::Number => p.float_opt(&prop)?.map(OverrideValue::Number),
            OverrideKind::Rgb => p.rgb_opt(&prop)?.map(OverrideValue::Rgb),
            OverrideKind::Numbers => match p.string_opt(&prop)? {
                Some(s) => Some(OverrideValue::Numbers(number_list(p, &prop, &s)?)),
                None => None,
            },
            OverrideKind::Name(_) => p.string_opt(&prop)?.map(OverrideValue::Name),
            OverrideKind::Count => p.int_opt(&prop)?.map(OverrideValue::Integer),
        };
        if let Some(value) = value {
            set_key(p, f, prefix, key, value)?;
        }
    }
    Ok(())
}

/// The model's validation of one side, reported at the property that set the bad value
/// (`prefix` "" or "back."), or at the element when it came from the preset or file.
fn make_fabric(p: &Props<'_>, params: FabricParams, prefix: &str) -> R<Fabric> {
    Fabric::new(params).map_err(|err| {
        let field = err.field().unwrap_or("").to_owned();
        // "warp.albedo.r" and "warp.offsets[2]" are set by the "warp.albedo" / "warp.offsets" property.
        let base = field.split('[').next().unwrap_or("");
        let base = base
            .strip_suffix(".r")
            .or(base.strip_suffix(".g"))
            .or(base.strip_suffix(".b"))
            .unwrap_or(base);
        let prop = format!("{prefix}{base}");
        if p.has(&prop) {
            p.error(&prop, err.to_string())
        } else {
            p.owner.error(format!(
                "{}: {err} (from the preset or fabric file)",
                p.label
            ))
        }
    })
}

/// A list of numbers written as a string, separated by commas and/or spaces.
fn number_list(p: &Props<'_>, name: &str, s: &str) -> R<Vec<f32>> {
    s.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|w| !w.is_empty())
        .map(|w| match w.parse::<f32>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(p.error(
                name,
                format!(
                    "'{w}' is not a finite number (expected numbers separated by commas or spaces)"
                ),
            )),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_albedo_keys_are_fabric_keys_of_colours() {
        for key in ALBEDO_KEYS {
            assert_eq!(OverrideKind::of(key), Some(OverrideKind::Rgb), "{key}");
        }
    }
}
