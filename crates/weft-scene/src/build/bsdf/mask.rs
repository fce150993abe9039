//! `mask`: Mitsuba 3's opacity adapter (weft's `MaskMaterial`): a nested bsdf present
//! where the opacity is 1 and absent where it is 0; rays pass through the rest with
//! probability `1 - opacity`.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `opacity` | 0.5 | float in [0, 1] or texture (its luminance, clamped to [0, 1]) |
//! | one nested `bsdf` | required | the material where the surface is there |

use weft_render::{MaskMaterial, Material};

use super::{float_texture, one_nested};
use crate::build::{Build, R};
use crate::props::Props;

/// The masked material `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let opacity = float_texture(b, p, "opacity", 0.5, (0.0, 1.0, false))?;
    let nested = one_nested(b, p, "mask")?;
    Ok(Material::Mask(MaskMaterial {
        opacity,
        nested: Box::new(nested),
    }))
}
