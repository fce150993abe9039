//! `roughconductor`: a rough metal (GGX microfacets).
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `material`, `eta`, `k`, `specular_reflectance` | | as `conductor` |
//! | `alpha` | 0.1 | roughness in (0, 1] |
//! | `alpha_u`, `alpha_v` | `alpha` | must be equal: weft's rough conductor is isotropic |
//! | `distribution` | `beckmann` | `beckmann` or `ggx`, both rendered with GGX |

use weft_render::Material;

use super::conductor;
use crate::build::{Build, R};
use crate::props::Props;

/// The rough conductor `p` describes.
pub(super) fn build(_: &mut Build<'_>, p: &Props<'_>) -> R<Material> {
    let fresnel = conductor::fresnel(p)?;
    p.choice("distribution", "beckmann", &["beckmann", "ggx"])?;
    let a = p.float_in("alpha", 0.1, 0.0, 1.0, true)?;
    let roughness = if p.has("alpha_u") || p.has("alpha_v") {
        let (u, v) = (p.float("alpha_u", a)?, p.float("alpha_v", a)?);
        if u != v {
            return Err(p.error(
                "alpha_u",
                "weft's rough conductor is isotropic: alpha_u must equal alpha_v",
            ));
        }
        u
    } else {
        a
    };
    Ok(Material::conductor(fresnel, roughness))
}
