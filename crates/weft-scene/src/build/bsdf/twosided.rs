//! `twosided`: weft's materials scatter on both sides already, so this is its one nested
//! `<bsdf>`. Two nested bsdfs are an error: cloth with a different back is
//! `microcylinder`'s `back`.

use weft_render::Material;

use crate::build::{Build, R};
use crate::props::Props;

/// The nested material of the `twosided` plugin `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let inner = p.objects("bsdf");
    match inner.len() {
        1 => {
            p.finish()?;
            b.material_desc(inner[0])
        }
        0 => Err(p
            .owner
            .error("<bsdf type=\"twosided\"> needs a nested <bsdf>")),
        _ => Err(inner[1].error(
            "weft's materials are already two-sided and take one nested <bsdf>; for cloth with a different back use microcylinder's 'back'",
        )),
    }
}
