//! `thindielectric`: a thin sheet of glass (Mitsuba 3's): reflects on both faces, passes
//! light straight through.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `int_ior`, `ext_ior` | 1.5046 (bk7), 1.000277 (air) | as `dielectric` |
//! | `specular_reflectance`, `specular_transmittance` | 1 | rgb or texture in [0, 1]: factors on the two lobes |

use weft_render::{Material, ThinDielectricMaterial};

use super::{dielectric, transmittance};
use crate::build::{Build, R};
use crate::props::Props;

/// The thin dielectric `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let eta = dielectric::eta(p)?;
    let (specular_reflectance, specular_transmittance) = transmittance(b, p)?;
    Ok(Material::ThinDielectric(ThinDielectricMaterial {
        eta,
        specular_reflectance,
        specular_transmittance,
    }))
}
