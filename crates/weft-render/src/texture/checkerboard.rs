//! The checkerboard texture: two values in alternating squares of uv space.
//!
//! Parameters: the values `a` (even squares, the one at the uv origin) and `b` (odd
//! squares), and `scale`, the squares per unit of uv along each axis (> 0). The edges are
//! hard: the texture is not filtered, so it aliases under minification.

use super::{Texture, TextureContext};

/// A checkerboard of `scale x scale` squares per unit of uv.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Checkerboard<T> {
    /// The value of even squares (the square at the uv origin is even).
    pub a: T,
    /// The value of odd squares.
    pub b: T,
    /// Squares per unit of uv.
    pub scale: f32,
}

impl<T: Copy> Texture<T> for Checkerboard<T> {
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> T {
        let s = (ctx.uv * self.scale).floor();
        if (s.x + s.y) as i64 % 2 == 0 {
            self.a
        } else {
            self.b
        }
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec2;

    use super::*;
    use crate::Rgb;

    #[test]
    fn checker_alternates() {
        let t = Checkerboard {
            a: Rgb::ZERO,
            b: Rgb::ONE,
            scale: 2.0,
        };
        assert_eq!(
            t.eval(&TextureContext::at_uv(Vec2::new(0.1, 0.1))),
            Rgb::ZERO
        );
        assert_eq!(
            t.eval(&TextureContext::at_uv(Vec2::new(0.6, 0.1))),
            Rgb::ONE
        );
        assert_eq!(
            t.eval(&TextureContext::at_uv(Vec2::new(-0.1, 0.1))),
            Rgb::ONE
        );
    }
}
