//! `bumpmap`: Mitsuba 3's adapter that evaluates a nested bsdf in a shading frame tilted
//! by the gradient of a height texture (weft's `PerturbedMaterial`).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | one nested `texture` (any name) | required | the height field (its luminance); use a `raw` bitmap |
//! | one nested `bsdf` | required | the material tilted |
//! | `scale` | 1 | the height gradient's multiplier (any finite number) |
//! | `flip_invalid_normals` | true | fold the normal when the viewer is behind it |
//! | `use_shadowing_function` | true | the terminator shadowing term |

use weft_render::{Material, Perturbation};

use super::perturbed;
use crate::build::{Build, R};
use crate::props::Props;

/// The bump-mapped material `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let textures = p.objects("texture");
    let height = match textures.as_slice() {
        [t] => b.texture(t)?,
        [] => {
            return Err(p
                .owner
                .error("<bsdf type=\"bumpmap\"> needs a nested <texture> (the height field)"));
        }
        [_, t, ..] => {
            return Err(t.error("<bsdf type=\"bumpmap\"> takes one nested <texture>, not more"));
        }
    };
    let scale = p.float_in("scale", 1.0, f32::NEG_INFINITY, f32::INFINITY, false)?;
    perturbed(b, p, "bumpmap", Perturbation::Bump { height, scale })
}
