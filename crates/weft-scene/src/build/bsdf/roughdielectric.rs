//! `roughdielectric`: a rough glass-like interface (Mitsuba 3's microfacet dielectric).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `int_ior`, `ext_ior` | 1.5046 (bk7), 1.000277 (air) | as `dielectric` |
//! | `distribution`, `alpha`, `alpha_u`, `alpha_v`, `sample_visible` | `beckmann`, 0.1, , , true | as `roughconductor` |
//! | `specular_reflectance`, `specular_transmittance` | 1 | rgb or texture in [0, 1]: factors on the two lobes |

use weft_render::{Material, RoughDielectricMaterial};

use super::roughconductor::roughness;
use super::{dielectric, transmittance};
use crate::build::{Build, R};
use crate::props::Props;

/// The rough dielectric `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let eta = dielectric::eta(p)?;
    let (specular_reflectance, specular_transmittance) = transmittance(b, p)?;
    Ok(Material::RoughDielectric(RoughDielectricMaterial {
        eta,
        roughness: roughness(b, p)?,
        specular_reflectance,
        specular_transmittance,
    }))
}
