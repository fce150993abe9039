//! `blendbsdf`: Mitsuba 3's blend of two nested bsdfs, `(1 - weight) first + weight
//! second`.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `weight` | 0.5 | float in [0, 1] or texture (its luminance, clamped to [0, 1]) |
//! | two nested `bsdf`s | | the first at weight 0, the second at weight 1 |

use weft_render::{BlendMaterial, Material};

use super::float_texture;
use crate::build::{Build, R};
use crate::props::Props;

/// The blend `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let weight = float_texture(b, p, "weight", 0.5, (0.0, 1.0, false))?;
    let inner = p.objects("bsdf");
    if inner.len() != 2 {
        return Err(match inner.get(2) {
            Some(e) => e.error("<bsdf type=\"blendbsdf\"> takes two nested <bsdf>s, not more"),
            None => p.owner.error(format!(
                "<bsdf type=\"blendbsdf\"> needs two nested <bsdf>s, found {}",
                inner.len()
            )),
        });
    }
    Ok(Material::Blend(BlendMaterial {
        weight,
        first: Box::new(b.material_desc(inner[0])?),
        second: Box::new(b.material_desc(inner[1])?),
    }))
}
