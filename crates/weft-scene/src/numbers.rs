//! Numbers in scene-file attributes: one finite number, a list, a 3-vector; errors name
//! the element and attribute.

use glam::Vec3;

use crate::error::SceneFileError;
use crate::xml::Element;

type R<T> = Result<T, SceneFileError>;

/// A finite number from attribute `attr` of `el` (text `s`).
pub(crate) fn parse_f32(el: &Element, attr: &crate::xml::Attr, s: &str) -> R<f32> {
    match s.trim().parse::<f32>() {
        Ok(x) if x.is_finite() => Ok(x),
        Ok(_) => Err(el.attr_error(attr, format!("'{s}' is not a finite number"))),
        Err(_) => Err(el.attr_error(attr, format!("'{s}' is not a number"))),
    }
}

/// Numbers separated by commas and/or whitespace.
pub(crate) fn parse_list(el: &Element, attr: &crate::xml::Attr) -> R<Vec<f32>> {
    attr.value
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .map(|s| parse_f32(el, attr, s))
        .collect()
}

/// Three numbers (or, with `allow_scalar`, one for all three).
pub(crate) fn parse_vec3(el: &Element, attr: &crate::xml::Attr, allow_scalar: bool) -> R<Vec3> {
    let v = parse_list(el, attr)?;
    match v.len() {
        3 => Ok(Vec3::new(v[0], v[1], v[2])),
        1 if allow_scalar => Ok(Vec3::splat(v[0])),
        n => Err(el.attr_error(
            attr,
            format!(
                "expected 3 numbers{}, found {n} in '{}'",
                if allow_scalar { " (or 1)" } else { "" },
                attr.value
            ),
        )),
    }
}
