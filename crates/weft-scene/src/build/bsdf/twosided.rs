//! `twosided`: Mitsuba 3's adapter that makes a one-sided material scatter on both faces.
//! weft's models are symmetric, so with one nested `<bsdf>` of a one-sided plugin it is
//! that model as weft has it; a `blendbsdf` (whose parts are one-sided) gets the blend on
//! each face, the back seen in the frame turned over; a material that already scatters on
//! both faces (a dielectric, weft's cloth) stays as it is. With two (Mitsuba 3's front and
//! back), the first scatters light seen from the side the normal points to and the second
//! light seen from the other side.

use weft_render::{Material, TwoSidedMaterial};

use crate::build::{Build, R};
use crate::props::Props;
use crate::xml::Element;

/// The material of the `twosided` plugin `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let inner = p.objects("bsdf");
    match inner.len() {
        1 => {
            p.finish()?;
            if super::is_one_sided(inner[0])? {
                return b.material_both_sides(inner[0]);
            }
            let m = b.material_desc(inner[0])?;
            Ok(if is_blend(inner[0]) {
                Material::TwoSided(TwoSidedMaterial {
                    front: Box::new(m.clone()),
                    back: Box::new(m),
                })
            } else {
                m
            })
        }
        2 => {
            p.finish()?;
            Ok(Material::TwoSided(TwoSidedMaterial {
                front: Box::new(b.material_both_sides(inner[0])?),
                back: Box::new(b.material_both_sides(inner[1])?),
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

/// Whether bsdf element `e` is a `blendbsdf`.
fn is_blend(e: &Element) -> bool {
    e.attr("type").is_some_and(|a| a.value == "blendbsdf")
}
