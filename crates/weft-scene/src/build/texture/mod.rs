//! `<texture>`: one file per texture plugin, the table of them, and what they share: a
//! texture built once per element, `to_uv`, and the images (shared with `envmap`).
//!
//! A new texture plugin is a file here with a [`Plugin`] function and its line in
//! [`PLUGINS`].

mod bitmap;
mod checkerboard;

use std::sync::Arc;

use glam::Vec3;
use weft_render::{ImageTexture, RgbTexture as Texture};

use super::{Build, R, key, plugin_index, plugin_names};
use crate::props::{ColorSource, Props};
use crate::xml::Element;

/// Builds the texture whose properties `p` reads; the `f32` is the uniform scale of its
/// `to_uv` (1 without one).
type Plugin = for<'e> fn(&mut Build<'e>, &Props<'e>, f32) -> R<Texture>;

/// Every texture plugin: its type name and its builder.
const PLUGINS: [(&str, Plugin); 2] = [
    ("bitmap", bitmap::build),
    ("checkerboard", checkerboard::build),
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
        let scale = uv_scale(&p)?;
        let tex = build(self, &p, scale)?;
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

/// The scale of a texture's `to_uv`: weft takes a uniform `<scale>` only.
fn uv_scale(p: &Props<'_>) -> R<f32> {
    Ok(match p.transform("to_uv")? {
        None => 1.0,
        Some(t) => {
            let m = t.matrix3;
            let s = m.x_axis.x;
            if m != glam::Mat3A::from_diagonal(Vec3::splat(s))
                || Vec3::from(t.translation) != Vec3::ZERO
            {
                return Err(p.error("to_uv", "weft takes only a uniform <scale> as 'to_uv'"));
            }
            s
        }
    })
}
