//! `twosided`: weft's materials scatter on both sides already, so with one nested `<bsdf>`
//! it is that material. With two (Mitsuba 3's front and back), the first scatters light
//! seen from the side the normal points to and the second light seen from the other side.

use weft_render::{Material, TwoSidedMaterial};

use crate::build::{Build, R};
use crate::props::Props;

/// The material of the `twosided` plugin `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let inner = p.objects("bsdf");
    match inner.len() {
        1 => {
            p.finish()?;
            b.material_desc(inner[0])
        }
        2 => {
            p.finish()?;
            Ok(Material::TwoSided(TwoSidedMaterial {
                front: Box::new(b.material_desc(inner[0])?),
                back: Box::new(b.material_desc(inner[1])?),
            }))
        }
        0 => Err(p
            .owner
            .error("<bsdf type=\"twosided\"> needs a nested <bsdf>")),
        _ => Err(inner[2].error(
            "<bsdf type=\"twosided\"> takes one or two nested <bsdf>s (front and back), not more",
        )),
    }
}
