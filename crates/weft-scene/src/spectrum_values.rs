//! Spectrum properties as weft reads them into linear sRGB: `wavelength:value` lists,
//! `.spd` files and the `blackbody` and `d65` plugins, converted as Mitsuba 3's RGB
//! variants do (the conversion itself is [`crate::spectra`]).

use glam::Vec3;

use crate::error::SceneFileError;
use crate::numbers::{parse_f32, parse_vec3};
use crate::xml::Element;

type R<T> = Result<T, SceneFileError>;

/// A `wavelength:value, ...` spectrum as linear sRGB, converted as Mitsuba's RGB variants
/// do ([`crate::spectra`]); `bounded` takes it as a reflectance (D65-weighted, clamped to
/// [0, 1]), else as an emission.
pub(crate) fn spectrum_list(c: &Element, a: &crate::xml::Attr, bounded: bool) -> R<Vec3> {
    let mut wavelengths = Vec::new();
    let mut values = Vec::new();
    for pair in a.value.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Some((w, v)) = pair.split_once(':') else {
            return Err(c.attr_error(
                a,
                format!("'{pair}' is not wavelength:value (e.g. 500:0.3)"),
            ));
        };
        let (w, v) = (parse_f32(c, a, w)? as f64, parse_f32(c, a, v)? as f64);
        if wavelengths.last().is_some_and(|&last| w <= last) {
            return Err(c.attr_error(
                a,
                format!(
                    "the wavelengths must increase; {w} follows {}",
                    wavelengths[wavelengths.len() - 1]
                ),
            ));
        }
        wavelengths.push(w);
        values.push(v);
    }
    if wavelengths.len() < 2 {
        return Err(c.attr_error(
            a,
            "a spectrum list needs at least two wavelength:value pairs",
        ));
    }
    Ok(crate::spectra::spectrum_list_to_srgb(&wavelengths, &values, bounded).rgb)
}

/// Largest `.spd` spectrum file read (a measured spectrum is a few kilobytes).
const MAX_SPD_BYTES: u64 = 1 << 20;

/// `<spectrum filename="x.spd">`: a file of `wavelength value` lines (nm, increasing; `#`
/// starts a comment line), found on the search path and converted as a list is.
pub(crate) fn spectrum_file(c: &Element, f: &crate::xml::Attr, bounded: bool) -> R<Vec3> {
    let path = c.resolve(&f.value);
    let shown = path.display().to_string();
    let bytes = weft_render::input::read_file(&path, MAX_SPD_BYTES)
        .map_err(|err| c.attr_error(f, format!("the spectrum file {shown} {err}")))?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|_| c.attr_error(f, format!("the spectrum file {shown} is not text")))?;
    let at = |line: usize, what: String| c.attr_error(f, format!("{shown}:{line}: {what}"));
    let (mut wavelengths, mut values) = (Vec::new(), Vec::new());
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let numbers: Vec<&str> = line.split_whitespace().collect();
        let [w, v] = numbers[..] else {
            return Err(at(
                i + 1,
                format!("expected 'wavelength value', found '{line}'"),
            ));
        };
        let number = |t: &str| match t.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(x),
            _ => Err(at(i + 1, format!("'{t}' is not a finite number"))),
        };
        let (w, v) = (number(w)?, number(v)?);
        if wavelengths.last().is_some_and(|&last| w <= last) {
            return Err(at(
                i + 1,
                format!(
                    "the wavelengths must increase; {w} follows {}",
                    wavelengths[wavelengths.len() - 1]
                ),
            ));
        }
        wavelengths.push(w);
        values.push(v);
    }
    if wavelengths.len() < 2 {
        return Err(c.attr_error(
            f,
            format!("the spectrum file {shown} needs at least two wavelength value lines"),
        ));
    }
    Ok(crate::spectra::spectrum_list_to_srgb(&wavelengths, &values, bounded).rgb)
}

/// `<spectrum type="blackbody">` (an emission only, with one `<float name="temperature">`
/// in kelvin) or `<spectrum type="d65">` as linear sRGB, as Mitsuba's RGB variants give them.
pub(crate) fn typed_spectrum(c: &Element, owner: &Element) -> R<Vec3> {
    let ty = c.require("type")?;
    match ty.value.as_str() {
        "blackbody" => {}
        "d65" => return d65_spectrum(c),
        "regular" | "irregular" => {
            return Err(c.attr_error(
                ty,
                format!(
                    "a '{}' spectrum cannot be rendered in RGB (Mitsuba 3's RGB variants cannot \
                     evaluate it either); give it as value=\"wavelength:value, ...\"",
                    ty.value
                ),
            ));
        }
        other => {
            return Err(c.attr_error(
                ty,
                format!(
                    "unknown spectrum type '{other}'; expected blackbody or d65 (or a value \
                     attribute)"
                ),
            ));
        }
    }
    if owner.tag != "emitter" {
        return Err(c.error("a blackbody spectrum is an emission; it belongs inside an <emitter>"));
    }
    let mut kelvin = None;
    for p in &c.children {
        let is_temperature =
            p.tag == "float" && p.attr("name").is_some_and(|n| n.value == "temperature");
        if !is_temperature {
            return Err(p.error(format!(
                "a blackbody spectrum takes only <float name=\"temperature\">, not <{}>",
                p.tag
            )));
        }
        p.check_attrs(&["name", "value"])?;
        let a = p.require("value")?;
        let t = parse_f32(p, a, &a.value)?;
        if !(t.is_finite() && t > 0.0) {
            return Err(p.attr_error(a, format!("the temperature must be > 0 kelvin, not {t}")));
        }
        kelvin = Some(t);
    }
    let Some(kelvin) = kelvin else {
        return Err(c.error("a blackbody spectrum needs <float name=\"temperature\" value=...>"));
    };
    Ok(crate::spectra::blackbody_to_srgb(kelvin as f64).rgb)
}

/// `<spectrum type="d65">`: in Mitsuba's RGB variants, its `color` (white by default) times
/// its `scale` (1 by default); the illuminant's own shape belongs to spectral rendering.
fn d65_spectrum(c: &Element) -> R<Vec3> {
    let (mut color, mut scale) = (Vec3::ONE, 1.0f32);
    for p in &c.children {
        let name = p.attr("name").map(|n| n.value.as_str());
        match (p.tag.as_str(), name) {
            ("rgb", Some("color")) => {
                p.check_attrs(&["name", "value"])?;
                color = parse_vec3(p, p.require("value")?, true)?;
            }
            ("float", Some("scale")) => {
                p.check_attrs(&["name", "value"])?;
                let a = p.require("value")?;
                scale = parse_f32(p, a, &a.value)?;
            }
            _ => {
                return Err(p.error(format!(
                    "a d65 spectrum takes <rgb name=\"color\"> and <float name=\"scale\">, not <{}>",
                    p.tag
                )));
            }
        }
    }
    let rgb = color * scale;
    if !rgb.is_finite() || rgb.min_element() < 0.0 {
        return Err(c.error(format!(
            "a d65 spectrum needs a finite colour and scale >= 0, got {rgb}"
        )));
    }
    Ok(rgb)
}
