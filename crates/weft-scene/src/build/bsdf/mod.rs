//! `<bsdf>`: one file per bsdf plugin, the table of them, and the checks they share.
//!
//! A new bsdf plugin is a file here with a [`Plugin`] function, its `mod` line and its
//! line in [`PLUGINS`].

mod blendbsdf;
mod bumpmap;
mod conductor;
mod dielectric;
mod diffuse;
mod mask;
mod microcylinder;
mod normalmap;
mod plastic;
mod principled;
mod roughconductor;
mod roughdielectric;
mod roughplastic;
mod thindielectric;
mod twosided;

use weft_render::{
    Checkerboard, FloatTexture, Material, MaterialId, Perturbation, PerturbedMaterial, Rgb,
    RgbTexture as Texture, TwoSidedMaterial,
};

use super::{Build, R, key, plugin_index, plugin_names};
use crate::error::expected_names;
use crate::props::Props;
use crate::tables;
use crate::xml::Element;

/// Builds the material whose properties `p` reads.
type Plugin = for<'e> fn(&mut Build<'e>, &Props<'e>) -> R<Material>;

/// Every bsdf plugin: its type name and its builder.
const PLUGINS: [(&str, Plugin); 16] = [
    ("diffuse", diffuse::build),
    ("twosided", twosided::build),
    ("conductor", conductor::build),
    ("roughconductor", roughconductor::build),
    ("dielectric", dielectric::build),
    ("roughdielectric", roughdielectric::build),
    ("thindielectric", thindielectric::build),
    ("plastic", plastic::build),
    ("roughplastic", roughplastic::build),
    ("microcylinder", microcylinder::build),
    ("blendbsdf", blendbsdf::build),
    ("principled", principled::build),
    ("principledthin", principled::build_thin),
    ("normalmap", normalmap::build),
    ("bumpmap", bumpmap::build),
    ("mask", mask::build),
];

/// BSDF types.
pub const BSDFS: &[&str] = &plugin_names(&PLUGINS);

impl<'e> Build<'e> {
    /// The material of bsdf element `e`, added to the scene once however often it is
    /// referenced.
    pub(super) fn material(&mut self, e: &'e Element) -> R<MaterialId> {
        if let Some(&id) = self.materials.get(&key(e)) {
            return Ok(id);
        }
        let m = self.material_desc(e)?;
        let id = self.b.material(m);
        self.materials.insert(key(e), id);
        Ok(id)
    }

    /// The material bsdf element `e` describes, as Mitsuba's plugin scatters: black from
    /// behind for the [`ONE_SIDED`] plugins.
    fn material_desc(&mut self, e: &'e Element) -> R<Material> {
        let m = self.material_both_sides(e)?;
        Ok(if is_one_sided(e)? { one_sided(m) } else { m })
    }

    /// The material bsdf element `e` describes with weft's model seen from both sides
    /// (what a `twosided` wrapper makes of it), built once however often it is referenced
    /// (a chain of `twosided` wrappers stays linear).
    fn material_both_sides(&mut self, e: &'e Element) -> R<Material> {
        if let Some(m) = self.material_descs.get(&key(e)) {
            return Ok(m.clone());
        }
        let (_, build) = PLUGINS[plugin_index(e, BSDFS)?];
        let p = self.props(e)?;
        let m = build(self, &p)?;
        p.finish()?;
        self.material_descs.insert(key(e), m.clone());
        Ok(m)
    }
}

/// The plugins Mitsuba 3 makes one-sided: they scatter only light seen from the side the
/// shading normal points to and are black from behind (their `eval` needs both cosines
/// positive). weft's models of them are symmetric, so the loader turns their back face
/// black. The dielectrics scatter on both sides in Mitsuba too, `blendbsdf` takes the
/// sides of its two materials, and `microcylinder` (weft's cloth) keeps its own rules for
/// the back of the fabric.
pub const ONE_SIDED: [&str; 5] = [
    "diffuse",
    "conductor",
    "roughconductor",
    "plastic",
    "roughplastic",
];

/// Whether bsdf element `e` is one of the [`ONE_SIDED`] plugins.
fn is_one_sided(e: &Element) -> R<bool> {
    Ok(ONE_SIDED.contains(&PLUGINS[plugin_index(e, BSDFS)?].0))
}

/// `m` on the front face, black on the back: weft's `twosided` with a black back, which
/// leaves what the front scatters unchanged to the bit.
pub(crate) fn one_sided(m: Material) -> Material {
    Material::TwoSided(TwoSidedMaterial {
        front: Box::new(m),
        back: Box::new(Material::Black),
    })
}

/// A reflectance (a constant or each colour of a checkerboard) is in [0, 1]. The match is
/// exhaustive, so a new kind of texture has to say what is checked for it.
fn check_albedo(p: &Props<'_>, name: &str, t: &Texture) -> R<()> {
    let colours = match t {
        Texture::Constant(c) => vec![*c],
        Texture::Checkerboard(Checkerboard { a, b, .. }) => vec![*a, *b],
        // Image texels and mesh values are not checked (a bitmap may hold any value).
        Texture::Image(_) | Texture::Bitmap(_) | Texture::MeshAttribute(_) => vec![],
        Texture::Mapped(m) => return check_albedo(p, name, &m.inner),
    };
    match colours
        .into_iter()
        .find(|c| c.min_element() < 0.0 || c.max_element() > 1.0)
    {
        Some(c) => Err(p.error(
            name,
            format!("expected a reflectance in [0, 1] per channel, got {c}"),
        )),
        None => Ok(()),
    }
}

/// A scalar property that Mitsuba lets a texture give: a number in `lo..=hi` (`open_lo`
/// excludes `lo`), or a `<texture>` read as its luminance (texels are not checked).
fn float_texture<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
    name: &str,
    default: f32,
    (lo, hi, open_lo): (f32, f32, bool),
) -> R<FloatTexture> {
    if let Some(crate::props::ColorSource::Texture(e)) = p.color_or_texture(name).ok().flatten() {
        return Ok(FloatTexture::Rgb(b.texture(e)?));
    }
    Ok(FloatTexture::Constant(
        p.float_in(name, default, lo, hi, open_lo)?,
    ))
}

/// A colour property that Mitsuba lets a texture give, `default` when absent.
fn color_texture<'e>(b: &mut Build<'e>, p: &Props<'e>, name: &str, default: Rgb) -> R<Texture> {
    match p.color_or_texture(name)? {
        None => Ok(Texture::Constant(default)),
        Some(src) => b.color(src),
    }
}

/// `specular_reflectance` and `specular_transmittance`, factors in [0, 1] (rgb or
/// texture), default 1.
fn transmittance<'e>(b: &mut Build<'e>, p: &Props<'e>) -> R<(Texture, Texture)> {
    let r = color_texture(b, p, "specular_reflectance", Rgb::ONE)?;
    check_albedo(p, "specular_reflectance", &r)?;
    let t = color_texture(b, p, "specular_transmittance", Rgb::ONE)?;
    check_albedo(p, "specular_transmittance", &t)?;
    Ok((r, t))
}

/// An index of refraction: a number > 0 or a name from [`tables::ior`].
fn ior(p: &Props<'_>, name: &str, default: f32) -> R<f32> {
    if let Ok(Some(s)) = p.string_opt(name) {
        return tables::ior::lookup(&s).ok_or_else(|| {
            p.error(
                name,
                format!(
                    "unknown material '{s}'{}",
                    expected_names(&s, &tables::ior::names())
                ),
            )
        });
    }
    p.float_in(name, default, 0.0, f32::INFINITY, true)
}

/// The one nested `<bsdf>` of adapter `plugin` (`normalmap`, `bumpmap`, `mask`).
fn one_nested<'e>(b: &mut Build<'e>, p: &Props<'e>, plugin: &str) -> R<Material> {
    match p.objects("bsdf").as_slice() {
        [e] => b.material_desc(e),
        [] => Err(p
            .owner
            .error(format!("<bsdf type=\"{plugin}\"> needs a nested <bsdf>"))),
        [_, e, ..] => Err(e.error(format!(
            "<bsdf type=\"{plugin}\"> takes one nested <bsdf>, not more"
        ))),
    }
}

/// A normal- or bump-mapped material: `perturbation` of the one nested `<bsdf>`, with
/// Mitsuba's `flip_invalid_normals` and `use_shadowing_function` (both default true).
fn perturbed<'e>(
    b: &mut Build<'e>,
    p: &Props<'e>,
    plugin: &str,
    perturbation: Perturbation,
) -> R<Material> {
    let flip_invalid_normals = p.bool("flip_invalid_normals", true)?;
    let use_shadowing_function = p.bool("use_shadowing_function", true)?;
    let nested = one_nested(b, p, plugin)?;
    Ok(Material::Perturbed(PerturbedMaterial {
        perturbation,
        nested: Box::new(nested),
        flip_invalid_normals,
        use_shadowing_function,
    }))
}
