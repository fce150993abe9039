//! `normalmap`: Mitsuba 3's adapter that evaluates a nested bsdf in a shading frame tilted
//! by a normal map (weft's `PerturbedMaterial`).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `normalmap` | required | texture (or rgb): the normal `2c - 1` in the shading frame; use a `raw` bitmap |
//! | one nested `bsdf` | required | the material tilted |
//! | `flip_invalid_normals` | true | fold the normal when the viewer is behind it |
//! | `use_shadowing_function` | true | the terminator shadowing term |

use weft_render::{Material, Perturbation};

use super::perturbed;
use crate::build::{Build, R};
use crate::props::Props;

/// The normal-mapped material `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let Some(src) = p.color_or_texture("normalmap")? else {
        return Err(p.error(
            "normalmap",
            "<bsdf type=\"normalmap\"> needs a 'normalmap' texture",
        ));
    };
    let map = b.color(src)?;
    perturbed(b, p, "normalmap", Perturbation::Normal(map))
}
