//! Image textures: an RGB image looked up bilinearly with repeat wrapping.
//!
//! Parameters: the image (linear RGB, row-major, top row first). uv (0, 0) is the image's
//! bottom left and (0, 1) its top left, so an image appears upright on a rectangle; outside
//! [0, 1) the image repeats. No mipmaps: the lookup is not filtered for its footprint.

use glam::Vec2;

use super::{Texture, TextureContext};
use crate::Rgb;

/// An RGB image with bilinear lookup and repeat wrapping (an image with fewer pixels
/// than `width * height` looks up as black); (0, 0) is the image's top left
/// at uv (0, 1), so an image appears upright on a rectangle.
#[derive(Clone, Debug)]
pub struct ImageTexture {
    /// Width in pixels (> 0).
    pub width: usize,
    /// Height in pixels (> 0).
    pub height: usize,
    /// Linear RGB pixels, row-major, `width * height` of them.
    pub pixels: Vec<Rgb>,
}

impl ImageTexture {
    /// Bilinear lookup at uv with repeat wrapping.
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        if self.width == 0 || self.height == 0 || self.pixels.len() < self.width * self.height {
            return Rgb::ZERO;
        }
        let x = uv.x.rem_euclid(1.0) * self.width as f32 - 0.5;
        let y = (1.0 - uv.y).rem_euclid(1.0) * self.height as f32 - 0.5;
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let px = |xi: i64, yi: i64| {
            let xi = xi.rem_euclid(self.width as i64) as usize;
            let yi = yi.rem_euclid(self.height as i64) as usize;
            self.pixels[yi * self.width + xi]
        };
        let (xi, yi) = (x0 as i64, y0 as i64);
        let top = px(xi, yi) * (1.0 - fx) + px(xi + 1, yi) * fx;
        let bottom = px(xi, yi + 1) * (1.0 - fx) + px(xi + 1, yi + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

impl Texture<Rgb> for ImageTexture {
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> Rgb {
        self.lookup(ctx.uv)
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::texture::RgbTexture;

    #[test]
    fn image_lookup_interpolates_and_wraps() {
        let img = ImageTexture {
            width: 2,
            height: 1,
            pixels: vec![Rgb::ZERO, Rgb::ONE],
        };
        let t = RgbTexture::Image(Arc::new(img));
        let at = |u: f32| t.eval(&TextureContext::at_uv(Vec2::new(u, 0.5)));
        assert!((at(0.25) - Rgb::ZERO).length() < 1e-6);
        assert!((at(0.75) - Rgb::ONE).length() < 1e-6);
        assert!((at(0.5) - Rgb::splat(0.5)).length() < 1e-6);
        assert!((at(1.25) - Rgb::ZERO).length() < 1e-6);
    }
}
