//! Textures looked up through an affine map of the texture coordinates (Mitsuba's
//! `to_uv`), and bitmaps with a choice of filter and wrap mode.
//!
//! [`Bitmap`] follows Mitsuba's image convention: uv (0, 0) is the top left pixel's
//! corner and v runs down the image, pixel centres at ((i + 0.5) / w, (j + 0.5) / h).

use std::sync::Arc;

use glam::{Affine2, Vec2};

use super::{ImageTexture, RgbTexture, Texture, TextureContext};
use crate::Rgb;

/// A texture evaluated at `to_uv` applied to the surface's texture coordinates.
#[derive(Clone, Debug)]
pub struct Mapped {
    /// The map from surface uv to the inner texture's uv.
    pub to_uv: Affine2,
    /// The texture looked up.
    pub inner: RgbTexture,
}

impl Texture<Rgb> for Mapped {
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> Rgb {
        let mut c = *ctx;
        c.uv = self.to_uv.transform_point2(ctx.uv);
        self.inner.eval(&c)
    }
}

/// What a lookup outside [0, 1) reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    /// The image tiles the plane.
    Repeat,
    /// The image tiles the plane, every other copy mirrored.
    Mirror,
    /// The edge pixels extend outwards.
    Clamp,
}

impl Wrap {
    /// The pixel index `i` wrapped into `0..n` (`n > 0`).
    #[inline]
    pub(super) fn index(self, i: i64, n: i64) -> usize {
        (match self {
            Wrap::Repeat => i.rem_euclid(n),
            Wrap::Clamp => i.clamp(0, n - 1),
            Wrap::Mirror => {
                let m = i.rem_euclid(2 * n);
                if m >= n { 2 * n - 1 - m } else { m }
            }
        }) as usize
    }
}

/// An image looked up with nearest or bilinear filtering and a wrap mode, v down the
/// image (Mitsuba's convention).
#[derive(Clone, Debug)]
pub struct Bitmap {
    /// The pixels.
    pub image: Arc<ImageTexture>,
    /// Nearest-pixel lookup instead of bilinear interpolation.
    pub nearest: bool,
    /// The wrap mode.
    pub wrap: Wrap,
}

impl Bitmap {
    /// The value at `uv`.
    pub fn lookup(&self, uv: Vec2) -> Rgb {
        let img = &self.image;
        let (w, h) = (img.width as i64, img.height as i64);
        if w == 0 || h == 0 || img.pixels.len() < img.width * img.height {
            return Rgb::ZERO;
        }
        let px =
            |x: i64, y: i64| img.pixels[self.wrap.index(y, h) * img.width + self.wrap.index(x, w)];
        let (x, y) = (uv.x * w as f32, uv.y * h as f32);
        if !(x.is_finite() && y.is_finite()) {
            return Rgb::ZERO;
        }
        if self.nearest {
            return px(x.floor() as i64, y.floor() as i64);
        }
        let (x, y) = (x - 0.5, y - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let (xi, yi) = (x0 as i64, y0 as i64);
        let top = px(xi, yi) * (1.0 - fx) + px(xi + 1, yi) * fx;
        let bottom = px(xi, yi + 1) * (1.0 - fx) + px(xi + 1, yi + 1) * fx;
        top * (1.0 - fy) + bottom * fy
    }
}

impl Texture<Rgb> for Bitmap {
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> Rgb {
        self.lookup(ctx.uv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A 2 x 2 image: top row red, green; bottom row blue, white.
    fn image() -> Arc<ImageTexture> {
        Arc::new(ImageTexture {
            width: 2,
            height: 2,
            pixels: vec![
                Rgb::new(1.0, 0.0, 0.0),
                Rgb::new(0.0, 1.0, 0.0),
                Rgb::new(0.0, 0.0, 1.0),
                Rgb::ONE,
            ],
        })
    }

    #[test]
    fn nearest_lookup_has_v_down_the_image_and_wraps_as_asked() {
        let at = |wrap, u: f32, v: f32| {
            Bitmap {
                image: image(),
                nearest: true,
                wrap,
            }
            .lookup(Vec2::new(u, v))
        };
        // v = 0.25 is the top row, v = 0.75 the bottom one.
        assert_eq!(at(Wrap::Repeat, 0.25, 0.25), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(at(Wrap::Repeat, 0.75, 0.75), Rgb::ONE);
        // Just left of u = 0: repeat reads the right column, mirror and clamp the left.
        assert_eq!(at(Wrap::Repeat, -0.25, 0.25), Rgb::new(0.0, 1.0, 0.0));
        assert_eq!(at(Wrap::Mirror, -0.25, 0.25), Rgb::new(1.0, 0.0, 0.0));
        assert_eq!(at(Wrap::Clamp, -3.0, 0.25), Rgb::new(1.0, 0.0, 0.0));
        // Mirror: u in [1, 1.5) reads the right column again, [1.5, 2) the left.
        assert_eq!(at(Wrap::Mirror, 1.25, 0.25), Rgb::new(0.0, 1.0, 0.0));
        assert_eq!(at(Wrap::Mirror, 1.75, 0.25), Rgb::new(1.0, 0.0, 0.0));
    }

    #[test]
    fn bilinear_lookup_is_exact_at_centres_and_halfway_between() {
        let b = Bitmap {
            image: image(),
            nearest: false,
            wrap: Wrap::Clamp,
        };
        assert_eq!(b.lookup(Vec2::new(0.25, 0.25)), Rgb::new(1.0, 0.0, 0.0));
        // Halfway between the top two centres: the mean of red and green.
        assert_eq!(b.lookup(Vec2::new(0.5, 0.25)), Rgb::new(0.5, 0.5, 0.0));
    }

    #[test]
    fn the_map_applies_before_the_lookup() {
        // Mirror u then shift by 1: u' = 1 - u, so u = 0.25 reads the right column.
        let m = Mapped {
            to_uv: Affine2::from_cols(
                Vec2::new(-1.0, 0.0),
                Vec2::new(0.0, 1.0),
                Vec2::new(1.0, 0.0),
            ),
            inner: RgbTexture::Bitmap(Arc::new(Bitmap {
                image: image(),
                nearest: true,
                wrap: Wrap::Repeat,
            })),
        };
        let c = m.eval(&TextureContext::at_uv(Vec2::new(0.25, 0.25)));
        assert_eq!(c, Rgb::new(0.0, 1.0, 0.0));
    }
}
