//! Textures: values that vary over a surface, looked up at a [`TextureContext`].
//!
//! [`Texture<T>`] is the interface: one `eval` at a shading context. Each kind of texture
//! is a type in its own file ([`ImageTexture`] in `image.rs`, [`Checkerboard`] in
//! `checkerboard.rs`, [`MeshAttribute`] in `attribute.rs`); a constant is the value itself. A material holds an [`RgbTexture`],
//! the enum over every kind of RGB texture (static dispatch, no allocation on lookup).
//!
//! Adding a kind of texture: its file here, one line in the `rgb_textures!` list below,
//! and its plugin in the scene loader.

mod attribute;
mod checkerboard;
mod gradient;
mod image;
mod mapped;

use std::sync::Arc;

use glam::{Vec2, Vec3};

pub use attribute::MeshAttribute;
pub use checkerboard::Checkerboard;
pub use image::ImageTexture;
pub use mapped::{Bitmap, Mapped, Wrap};

use crate::Rgb;
use crate::differential::UvFootprint;

/// Where a texture is looked up: the texture coordinates, position and shading normal of
/// a surface point, and the surface's derivatives that a bump map needs.
///
/// The footprint of the lookup (from ray differentials) is set when the camera traces
/// it; the struct is `non_exhaustive` so that adding fields breaks no caller.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub struct TextureContext {
    /// Texture coordinates.
    pub uv: Vec2,
    /// World-space position.
    pub p: Vec3,
    /// Unit shading normal.
    pub n: Vec3,
    /// The texture-space footprint, when the ray carries differentials (only for
    /// scenes with a woven cloth, the one model that reads it).
    pub footprint: Option<UvFootprint>,
    /// The surface's derivatives in the shading frame (see [`LocalGeometry`]).
    pub local: LocalGeometry,
    /// The scene triangle hit ([`NO_TRIANGLE`] for a point on none), for textures stored
    /// with a mesh.
    pub prim: u32,
    /// The hit's barycentric weights of the triangle's second and third corners (the
    /// first has `1 - x - y`).
    pub bary: Vec2,
}

/// dp/du, dp/dv and the geometric normal of a surface point, in the local shading frame
/// (x = tangent u, z = shading normal): what a bump map perturbs. Hits compute them only
/// on objects whose material asks for them ([`LocalGeometry::FLAT`] otherwise).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalGeometry {
    /// dp/du, local frame (not normalised).
    pub dp_du: Vec3,
    /// dp/dv, local frame (not normalised).
    pub dp_dv: Vec3,
    /// Unit geometric normal, local frame.
    pub ng: Vec3,
}

impl LocalGeometry {
    /// A plane parameterised by the shading frame itself: dp/du = x, dp/dv = y, ng = z.
    pub const FLAT: LocalGeometry = LocalGeometry {
        dp_du: Vec3::X,
        dp_dv: Vec3::Y,
        ng: Vec3::Z,
    };
}

/// [`TextureContext::prim`] of a point on no triangle.
pub const NO_TRIANGLE: u32 = u32::MAX;

impl TextureContext {
    /// The context of the surface point `p` with normal `n` and texture coordinates `uv`
    /// (its local geometry [`LocalGeometry::FLAT`]).
    #[inline]
    pub fn new(uv: Vec2, p: Vec3, n: Vec3) -> TextureContext {
        TextureContext {
            uv,
            p,
            n,
            footprint: None,
            local: LocalGeometry::FLAT,
            prim: NO_TRIANGLE,
            bary: Vec2::ZERO,
        }
    }

    /// This context on scene triangle `prim` at barycentric weights `bary` of its second
    /// and third corners.
    #[inline]
    pub fn on_triangle(self, prim: u32, bary: Vec2) -> TextureContext {
        TextureContext { prim, bary, ..self }
    }

    /// A context with only texture coordinates (at the origin, normal +z): for looking up
    /// textures that depend on uv alone.
    #[inline]
    pub fn at_uv(uv: Vec2) -> TextureContext {
        TextureContext::new(uv, Vec3::ZERO, Vec3::Z)
    }
}

/// A texture of values of type `T`.
pub trait Texture<T> {
    /// The value at a surface point.
    fn eval(&self, ctx: &TextureContext) -> T;
}

/// A constant colour is a texture of itself.
impl Texture<Rgb> for Rgb {
    #[inline]
    fn eval(&self, _ctx: &TextureContext) -> Rgb {
        *self
    }
}

/// A constant number is a texture of itself.
impl Texture<f32> for f32 {
    #[inline]
    fn eval(&self, _ctx: &TextureContext) -> f32 {
        *self
    }
}

/// Defines [`RgbTexture`] from one line per kind: the variant and the type it holds.
macro_rules! rgb_textures {
    ($($(#[$doc:meta])* $variant:ident($ty:ty),)*) => {
        /// An RGB texture of any kind, as materials hold them.
        #[derive(Clone, Debug)]
        pub enum RgbTexture {
            $($(#[$doc])* $variant($ty),)*
        }

        impl Texture<Rgb> for RgbTexture {
            #[inline]
            fn eval(&self, ctx: &TextureContext) -> Rgb {
                match self {
                    $(RgbTexture::$variant(t) => t.eval(ctx),)*
                }
            }
        }
    };
}

rgb_textures! {
    /// The same value everywhere.
    Constant(Rgb),
    /// An image (shared, so cloning a material does not copy pixels).
    Image(Arc<ImageTexture>),
    /// A checkerboard of two colours.
    Checkerboard(Checkerboard<Rgb>),
    /// An image with a chosen filter and wrap mode, v down the image.
    Bitmap(Arc<Bitmap>),
    /// A texture looked up through an affine map of uv.
    Mapped(Arc<Mapped>),
    /// Values stored with a mesh, per vertex or per face.
    MeshAttribute(Arc<MeshAttribute>),
}

impl RgbTexture {
    /// The texture's mean as Mitsuba's `mean` (which its plastics weigh their lobes by):
    /// the mean of the channels for a constant, a checkerboard (its two colours weigh
    /// equally) and mesh values, but the mean luminance of an image's pixels (Mitsuba's
    /// bitmap, measured in 3.9.1), whatever maps uv onto it.
    pub fn mean(&self) -> f32 {
        let m = |c: Rgb| c.element_sum() / 3.0;
        match self {
            RgbTexture::Constant(c) => m(*c),
            RgbTexture::Checkerboard(c) => 0.5 * (m(c.a) + m(c.b)),
            RgbTexture::Image(img) => image_mean(img),
            RgbTexture::Bitmap(b) => image_mean(&b.image),
            RgbTexture::Mapped(t) => t.inner.mean(),
            RgbTexture::MeshAttribute(t) => {
                let n = t.values.len().max(1) as f64;
                (t.values.iter().map(|&c| f64::from(m(c))).sum::<f64>() / n) as f32
            }
        }
    }
}

/// The mean luminance of an image's pixels.
fn image_mean(img: &ImageTexture) -> f32 {
    let n = img.pixels.len().max(1) as f64;
    (img.pixels
        .iter()
        .map(|&c| f64::from(c.dot(LUMINANCE)))
        .sum::<f64>()
        / n) as f32
}

/// Mitsuba's luminance weights of linear RGB, with which `eval_1` reads a colour texture.
pub(crate) const LUMINANCE: Rgb = Rgb::new(0.212_671, 0.715_160, 0.072_169);

/// A scalar parameter (a roughness, a weight, an opacity): a constant, or a colour
/// texture read as its luminance ([`LUMINANCE`]), as Mitsuba's `eval_1` reads a colour
/// texture.
#[derive(Clone, Debug)]
pub enum FloatTexture {
    /// The same value everywhere.
    Constant(f32),
    /// The luminance of a colour texture.
    Rgb(RgbTexture),
}

impl Texture<f32> for FloatTexture {
    #[inline]
    fn eval(&self, ctx: &TextureContext) -> f32 {
        match self {
            FloatTexture::Constant(c) => *c,
            FloatTexture::Rgb(t) => t.eval(ctx).dot(LUMINANCE),
        }
    }
}

impl From<f32> for FloatTexture {
    fn from(c: f32) -> FloatTexture {
        FloatTexture::Constant(c)
    }
}

impl From<Rgb> for RgbTexture {
    fn from(c: Rgb) -> RgbTexture {
        RgbTexture::Constant(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Mitsuba 3.9.1's `mean`, by hand: a constant's is its channel mean, a checkerboard's
    /// the mean of its two colours' (0.5333 for the pair below, as Mitsuba prints), an
    /// image's the mean luminance of its pixels (0.6513635 for this 2 x 2 image, which
    /// Mitsuba's bitmap gives too, raw or not; the channel mean would be 0.675).
    #[test]
    fn means_are_mitsubas() {
        let (a, b) = (Rgb::new(0.9, 0.5, 0.2), Rgb::new(0.2, 0.4, 1.0));
        assert!((RgbTexture::Constant(a).mean() - 1.6 / 3.0).abs() < 1e-6);
        let checker = RgbTexture::Checkerboard(Checkerboard { a, b, scale: 2.0 });
        assert!((checker.mean() - 0.533_333_3).abs() < 1e-6);
        let (p, q) = (Rgb::new(1.5, 0.3, 0.05), Rgb::new(0.2, 0.9, 1.1));
        let image = Arc::new(ImageTexture {
            width: 2,
            height: 2,
            pixels: vec![p, q, q, p],
        });
        let lum = |c: Rgb| 0.212_671 * c.x + 0.715_160 * c.y + 0.072_169 * c.z;
        let expect = 0.5 * (lum(p) + lum(q));
        assert!((expect - 0.651_363_5).abs() < 1e-6);
        assert!((RgbTexture::Image(image.clone()).mean() - expect).abs() < 1e-6);
        let bitmap = Bitmap {
            image,
            nearest: true,
            wrap: Wrap::Repeat,
        };
        assert!((RgbTexture::Bitmap(Arc::new(bitmap)).mean() - expect).abs() < 1e-6);
    }
}
