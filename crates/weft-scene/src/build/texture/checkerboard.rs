//! `checkerboard`: two colours in a checkerboard of 2 x 2 squares over the uv square, as
//! Mitsuba's.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `color0`, `color1` | 0.4, 0.2 | rgb |
//! | `to_uv` | identity | a uniform `<scale>` only: s gives 2 s squares along u and v |

use weft_render::{Checkerboard, Rgb, RgbTexture as Texture};

use crate::build::{Build, R};
use crate::props::Props;

/// The checkerboard `p` describes.
pub(super) fn build(_: &mut Build<'_>, p: &Props<'_>, uv_scale: f32) -> R<Texture> {
    let c0 = p.rgb_opt("color0")?.unwrap_or(Rgb::splat(0.4));
    let c1 = p.rgb_opt("color1")?.unwrap_or(Rgb::splat(0.2));
    Ok(Texture::Checkerboard(Checkerboard {
        a: c0,
        b: c1,
        scale: 2.0 * uv_scale,
    }))
}
