//! `dielectric`: a smooth glass-like interface, reflecting and refracting.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `int_ior` | 1.5046 (bk7) | a number > 0 or a name of [`tables::ior`] |
//! | `ext_ior` | 1.000277 (air) | likewise; must differ from `int_ior` |
//! | `specular_reflectance`, `specular_transmittance` | 1 | rgb or texture in [0, 1]: factors on the two lobes |
//!
//! [`tables::ior`]: crate::tables::ior

use weft_render::{DielectricMaterial, Material};

use super::{ior, transmittance};
use crate::build::{Build, R};
use crate::props::Props;

/// The dielectric `p` describes.
pub(super) fn build<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<Material> {
    let eta = eta(p)?;
    let (specular_reflectance, specular_transmittance) = transmittance(b, p)?;
    Ok(Material::Dielectric(DielectricMaterial {
        eta,
        specular_reflectance,
        specular_transmittance,
    }))
}

/// `int_ior` over `ext_ior`, the relative index every dielectric plugin reads.
pub(super) fn eta(p: &Props<'_>) -> R<f32> {
    let int = ior(p, "int_ior", 1.5046)?;
    let ext = ior(p, "ext_ior", 1.000277)?;
    let eta = int / ext;
    if (eta - 1.0).abs() < 1e-6 {
        return Err(p.error(
            "int_ior",
            "int_ior equals ext_ior: the interface is invisible",
        ));
    }
    Ok(eta)
}
