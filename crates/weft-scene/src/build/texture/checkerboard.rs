//! `checkerboard`: two colours in a checkerboard of 2 x 2 squares over the uv square, as
//! Mitsuba's: `color0` where the fractional parts of u and v are both below or both
//! above 1/2 (in Mitsuba's uv, v down the image), `color1` elsewhere.
//!
//! | property | default | |
//! | --- | --- | --- |
//! | `color0`, `color1` | 0.4, 0.2 | rgb |
//! | `to_uv` | identity | any affine transform of uv |

use std::sync::Arc;

use glam::Affine2;
use weft_render::{Checkerboard, Mapped, Rgb, RgbTexture as Texture};

use super::to_mitsuba_uv;
use crate::build::{Build, R};
use crate::props::Props;

/// The checkerboard `p` describes.
pub(super) fn build(_: &mut Build<'_>, p: &Props<'_>, to_uv: Option<Affine2>) -> R<Texture> {
    let c0 = p.rgb_opt("color0")?.unwrap_or(Rgb::splat(0.4));
    let c1 = p.rgb_opt("color1")?.unwrap_or(Rgb::splat(0.2));
    // Squares of 1/2: the one at [0, 1/2)^2 is even (color0).
    let board = Texture::Checkerboard(Checkerboard {
        a: c0,
        b: c1,
        scale: 2.0,
    });
    Ok(Texture::Mapped(Arc::new(Mapped {
        to_uv: to_uv.unwrap_or(Affine2::IDENTITY) * to_mitsuba_uv(),
        inner: board,
    })))
}
