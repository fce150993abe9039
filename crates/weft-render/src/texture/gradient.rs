//! The gradient of a texture's luminance with respect to the texture coordinates (u, v):
//! what a bump map tilts the normal by (Mitsuba's `eval_1_grad`).
//!
//! A bilinear image has the exact derivative of its interpolant (piecewise bilinear, so
//! the derivative along u is linear in v inside a texel); a constant, a nearest-pixel
//! image and a checkerboard are piecewise constant, so their gradient is zero (the jumps
//! at texel and square edges have no derivative). A texture looked up through an affine
//! map of uv takes the chain rule through the map's linear part.

use glam::Vec2;

use super::{Bitmap, ImageTexture, LUMINANCE, RgbTexture, TextureContext};
use crate::Rgb;

impl RgbTexture {
    /// d(luminance)/du and d(luminance)/dv at `ctx`.
    pub fn luminance_gradient(&self, ctx: &TextureContext) -> Vec2 {
        match self {
            RgbTexture::Constant(_) | RgbTexture::Checkerboard(_) => Vec2::ZERO,
            // Interpolated over the triangle's corners, not over uv: taken as flat (a bump
            // map of a mesh attribute does not tilt the normal).
            RgbTexture::MeshAttribute(_) => Vec2::ZERO,
            RgbTexture::Image(img) => image_gradient(img, ctx.uv),
            RgbTexture::Bitmap(b) => bitmap_gradient(b, ctx.uv),
            RgbTexture::Mapped(m) => {
                let mut c = *ctx;
                c.uv = m.to_uv.transform_point2(ctx.uv);
                let g = m.inner.luminance_gradient(&c);
                // d f / d uv = J^T (d f / d uv'), J the map's linear part (its columns
                // are d uv' / du and d uv' / dv).
                Vec2::new(g.dot(m.to_uv.matrix2.x_axis), g.dot(m.to_uv.matrix2.y_axis))
            }
        }
    }
}

/// The derivatives of a bilinear interpolant along pixel x and pixel y, at fractional
/// position (`fx`, `fy`) between the texels `f00` (top left), `f10`, `f01`, `f11`.
#[inline]
fn bilinear_slopes(f: [[Rgb; 2]; 2], fx: f32, fy: f32) -> Vec2 {
    let [[f00, f10], [f01, f11]] = f.map(|row| row.map(|c| c.dot(LUMINANCE)));
    Vec2::new(
        (1.0 - fy) * (f10 - f00) + fy * (f11 - f01),
        (1.0 - fx) * (f01 - f00) + fx * (f11 - f10),
    )
}

/// [`ImageTexture`]'s lookup: pixel y runs against v (y = (1 - v) h - 0.5), repeat wrap.
fn image_gradient(img: &ImageTexture, uv: Vec2) -> Vec2 {
    let (w, h) = (img.width, img.height);
    if w == 0 || h == 0 || img.pixels.len() < w * h {
        return Vec2::ZERO;
    }
    let x = uv.x.rem_euclid(1.0) * w as f32 - 0.5;
    let y = (1.0 - uv.y).rem_euclid(1.0) * h as f32 - 0.5;
    if !(x.is_finite() && y.is_finite()) {
        return Vec2::ZERO;
    }
    let (x0, y0) = (x.floor(), y.floor());
    let px = |xi: i64, yi: i64| {
        img.pixels[yi.rem_euclid(h as i64) as usize * w + xi.rem_euclid(w as i64) as usize]
    };
    let (xi, yi) = (x0 as i64, y0 as i64);
    let d = bilinear_slopes(
        [
            [px(xi, yi), px(xi + 1, yi)],
            [px(xi, yi + 1), px(xi + 1, yi + 1)],
        ],
        x - x0,
        y - y0,
    );
    Vec2::new(d.x * w as f32, -d.y * h as f32)
}

/// [`Bitmap`]'s lookup: pixel y runs with v (y = v h - 0.5), its own wrap mode.
fn bitmap_gradient(b: &Bitmap, uv: Vec2) -> Vec2 {
    let img = &b.image;
    let (w, h) = (img.width as i64, img.height as i64);
    if b.nearest || w == 0 || h == 0 || img.pixels.len() < img.width * img.height {
        return Vec2::ZERO;
    }
    let (x, y) = (uv.x * w as f32 - 0.5, uv.y * h as f32 - 0.5);
    if !(x.is_finite() && y.is_finite()) {
        return Vec2::ZERO;
    }
    let px = |x: i64, y: i64| img.pixels[b.wrap.index(y, h) * img.width + b.wrap.index(x, w)];
    let (x0, y0) = (x.floor(), y.floor());
    let (xi, yi) = (x0 as i64, y0 as i64);
    let d = bilinear_slopes(
        [
            [px(xi, yi), px(xi + 1, yi)],
            [px(xi, yi + 1), px(xi + 1, yi + 1)],
        ],
        x - x0,
        y - y0,
    );
    Vec2::new(d.x * w as f32, d.y * h as f32)
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use glam::Affine2;

    use super::*;
    use crate::texture::{Mapped, Texture, Wrap};

    /// A 3 x 2 grey ramp with a bump: luminances 0, 0.25, 1 (top), 0.5, 0.5, 0 (bottom).
    fn image() -> Arc<ImageTexture> {
        Arc::new(ImageTexture {
            width: 3,
            height: 2,
            pixels: [0.0, 0.25, 1.0, 0.5, 0.5, 0.0].map(Rgb::splat).to_vec(),
        })
    }

    /// Central differences of the luminance of `t` at `uv`.
    fn numeric(t: &RgbTexture, uv: Vec2) -> Vec2 {
        let h = 1e-3;
        let f = |d: Vec2| t.eval(&TextureContext::at_uv(uv + d)).dot(LUMINANCE);
        Vec2::new(
            (f(Vec2::X * h) - f(-Vec2::X * h)) / (2.0 * h),
            (f(Vec2::Y * h) - f(-Vec2::Y * h)) / (2.0 * h),
        )
    }

    #[test]
    fn gradients_are_the_derivatives_of_the_lookups() {
        let bitmap = |nearest| {
            RgbTexture::Bitmap(Arc::new(Bitmap {
                image: image(),
                nearest,
                wrap: Wrap::Repeat,
            }))
        };
        let mapped = RgbTexture::Mapped(Arc::new(Mapped {
            // A rotation with a shear and a shift: the chain rule needs the transpose.
            to_uv: Affine2::from_cols(
                Vec2::new(0.8, 0.3),
                Vec2::new(-0.5, 1.2),
                Vec2::new(0.1, 0.2),
            ),
            inner: bitmap(false),
        }));
        let textures = [RgbTexture::Image(image()), bitmap(false), mapped];
        // Points inside texels (away from the kinks at texel centres).
        for uv in [
            Vec2::new(0.3, 0.4),
            Vec2::new(0.71, 0.13),
            Vec2::new(0.05, 0.9),
        ] {
            for t in &textures {
                let (g, n) = (
                    t.luminance_gradient(&TextureContext::at_uv(uv)),
                    numeric(t, uv),
                );
                assert!(
                    (g - n).length() < 2e-2 * n.length().max(1.0),
                    "{t:?} at {uv}: {g} vs {n}"
                );
            }
            // Piecewise constant textures have no gradient.
            assert_eq!(
                bitmap(true).luminance_gradient(&TextureContext::at_uv(uv)),
                Vec2::ZERO
            );
        }
        // By hand: the bitmap at the middle of the top row, halfway between the top-left
        // and top-middle centres in x (fx = 0.5) and at the row's centre (fy = 0): the
        // slope along pixel x is 0.25 per pixel, 3 pixels per unit of u: 0.75.
        let g =
            bitmap(false).luminance_gradient(&TextureContext::at_uv(Vec2::new(1.0 / 3.0, 0.25)));
        assert!((g.x - 0.75).abs() < 1e-5, "{g}");
    }
}
