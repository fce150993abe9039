//! Textures: RGB values looked up by texture coordinate.

use std::sync::Arc;

use glam::Vec2;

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

/// A texture: constant, an image, or a checkerboard.
#[derive(Clone, Debug)]
pub enum Texture {
    /// The same value everywhere.
    Constant(Rgb),
    /// An image (shared, so cloning a material does not copy pixels).
    Image(Arc<ImageTexture>),
    /// A checkerboard of `scale x scale` squares per unit of uv.
    Checker {
        /// Colour of even squares.
        a: Rgb,
        /// Colour of odd squares.
        b: Rgb,
        /// Squares per unit uv.
        scale: f32,
    },
}

impl Texture {
    /// The value at uv.
    #[inline]
    pub fn eval(&self, uv: Vec2) -> Rgb {
        match self {
            Texture::Constant(c) => *c,
            Texture::Image(img) => img.lookup(uv),
            Texture::Checker { a, b, scale } => {
                let s = (uv * *scale).floor();
                if (s.x + s.y) as i64 % 2 == 0 { *a } else { *b }
            }
        }
    }
}

impl From<Rgb> for Texture {
    fn from(c: Rgb) -> Texture {
        Texture::Constant(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn image_lookup_interpolates_and_wraps() {
        let img = ImageTexture {
            width: 2,
            height: 1,
            pixels: vec![Rgb::ZERO, Rgb::ONE],
        };
        let t = Texture::Image(Arc::new(img));
        assert!((t.eval(Vec2::new(0.25, 0.5)) - Rgb::ZERO).length() < 1e-6);
        assert!((t.eval(Vec2::new(0.75, 0.5)) - Rgb::ONE).length() < 1e-6);
        assert!((t.eval(Vec2::new(0.5, 0.5)) - Rgb::splat(0.5)).length() < 1e-6);
        assert!((t.eval(Vec2::new(1.25, 0.5)) - Rgb::ZERO).length() < 1e-6);
    }

    #[test]
    fn checker_alternates() {
        let t = Texture::Checker {
            a: Rgb::ZERO,
            b: Rgb::ONE,
            scale: 2.0,
        };
        assert_eq!(t.eval(Vec2::new(0.1, 0.1)), Rgb::ZERO);
        assert_eq!(t.eval(Vec2::new(0.6, 0.1)), Rgb::ONE);
    }
}
