//! `<texture>`: one file per texture plugin, the table of them, and what they share: a
//! texture built once per element, `to_uv`, and the images (shared with `envmap`).
//!
//! A new texture plugin is a file here with a [`Plugin`] function and its line in
//! [`PLUGINS`].
//!
//! Texture coordinates: weft's meshes carry uv with v up the image (the OBJ convention,
//! which weft's image lookup flips), Mitsuba's with v down the image. A plugin that
//! evaluates in Mitsuba's uv therefore looks up at [`to_mitsuba_uv`] `(u, 1 - v)` before
//! its `to_uv`, so a scene's textures land where Mitsuba 3 puts them.

mod bitmap;
mod checkerboard;

use std::sync::Arc;

use glam::{Affine2, Vec2};
use weft_render::{ImageTexture, RgbTexture as Texture};

use super::{Build, R, key, plugin_index, plugin_names};
use crate::props::{ColorSource, Props};
use crate::xml::Element;

/// Builds the texture whose properties `p` reads, given its `to_uv` (`None` without one).
type Plugin = for<'e> fn(&mut Build<'e>, &Props<'e>, Option<Affine2>) -> R<Texture>;

/// Every texture plugin: its type name and its builder.
const PLUGINS: [(&str, Plugin); 3] = [
    ("bitmap", bitmap::build),
    ("checkerboard", checkerboard::build),
    ("mesh_attribute", super::attributes::build),
];

/// Texture types.
pub const TEXTURES: &[&str] = &plugin_names(&PLUGINS);

impl<'e> Build<'e> {
    /// The texture of element `e`, built once however often it is referenced.
    pub(super) fn texture(&mut self, e: &'e Element) -> R<Texture> {
        if let Some(t) = self.textures.get(&key(e)) {
            return Ok(t.clone());
        }
        let (_, build) = PLUGINS[plugin_index(e, TEXTURES)?];
        let p = self.props(e)?;
        let to_uv = to_uv(&p)?;
        let tex = build(self, &p, to_uv)?;
        p.finish()?;
        self.textures.insert(key(e), tex.clone());
        Ok(tex)
    }

    /// A colour property: a constant, or the texture it names.
    pub(super) fn color(&mut self, src: ColorSource<'e>) -> R<Texture> {
        match src {
            ColorSource::Constant(c) => Ok(Texture::Constant(c)),
            ColorSource::Texture(t) => self.texture(t),
        }
    }

    /// The image file `name` (property `prop` of `p`), read once per path and `raw`.
    pub(super) fn image(
        &mut self,
        p: &Props<'e>,
        prop: &str,
        name: &str,
        raw: bool,
    ) -> R<Arc<ImageTexture>> {
        let path = p.owner.resolve(name);
        if let Some(img) = self.images.get(&(path.clone(), raw)) {
            return Ok(img.clone());
        }
        let img = self
            .inputs
            .read(&path, |path| crate::image_io::load_image(path, raw))
            .map_err(|m| p.error(prop, m))?;
        let img = Arc::new(img);
        self.images.insert((path, raw), img.clone());
        Ok(img)
    }
}

/// A texture's `to_uv`: the 2D affine part of the transform, as Mitsuba takes it (the
/// rows and columns of x, y and the translation).
fn to_uv(p: &Props<'_>) -> R<Option<Affine2>> {
    Ok(p.transform("to_uv")?.map(|t| {
        let (m, o) = (t.matrix3, t.translation);
        Affine2::from_cols(
            Vec2::new(m.x_axis.x, m.x_axis.y),
            Vec2::new(m.y_axis.x, m.y_axis.y),
            Vec2::new(o.x, o.y),
        )
    }))
}

/// The map from weft's uv (v up the image) to Mitsuba's (v down): (u, 1 - v).
pub(crate) fn to_mitsuba_uv() -> Affine2 {
    Affine2::from_cols(Vec2::X, Vec2::NEG_Y, Vec2::Y)
}
