//! `<emitter>`: the `area` emitter of a shape, and the lights of the scene: `point`,
//! `spot` (textured too), `projector`, `directional`, `constant`, `envmap` and weft's
//! procedural sky `weft_sky`.

use std::sync::Arc;

use glam::{Affine3A, Mat3, Vec3};
use weft_render::{
    Emission, EnvMap, Light, ProjectiveKind, ProjectiveLight, Rgb, RgbTexture as Texture, sky_image,
};

use super::{Build, R, plugin_type};
use crate::props::Props;
use crate::xml::Element;

/// Emitter types.
pub const EMITTERS: &[&str] = &[
    "area",
    "point",
    "spot",
    "projector",
    "directional",
    "constant",
    "envmap",
    "weft_sky",
];

impl<'e> Build<'e> {
    /// A light that is not an area light, or `None` for an area emitter.
    pub(super) fn emitter(&mut self, e: &'e Element) -> R<Option<Light>> {
        let ty = plugin_type(e, EMITTERS)?;
        if ty == "area" {
            return Ok(None);
        }
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?;
        let light = match ty {
            "point" => {
                let pos = match (p.point_opt("position")?, to_world) {
                    (Some(_), Some(_)) => {
                        return Err(
                            p.error("position", "give either 'position' or 'to_world', not both")
                        );
                    }
                    (Some(v), None) => v,
                    (None, t) => Vec3::from(t.unwrap_or(Affine3A::IDENTITY).translation),
                };
                let intensity = p.rgb_opt("intensity")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "intensity", intensity)?;
                Light::Point {
                    position: pos,
                    intensity,
                }
            }
            "spot" => {
                let t = to_world.unwrap_or(Affine3A::IDENTITY);
                let intensity = p.rgb_opt("intensity")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "intensity", intensity)?;
                let cutoff = p.float_in("cutoff_angle", 20.0, 0.0, 90.0, true)?;
                let beam = p.float_in("beam_width", cutoff * 0.75, 0.0, cutoff, false)?;
                let pos = Vec3::from(t.translation);
                let dir = Vec3::from(t.matrix3.z_axis).normalize();
                match p.color_or_texture("texture")? {
                    // Mitsuba multiplies by the texture only where it varies.
                    Some(crate::props::ColorSource::Texture(e)) => {
                        Light::Projective(Box::new(ProjectiveLight {
                            position: pos,
                            to_local: rotation_of(&p, to_world)?.transpose(),
                            texture: self.texture(e)?,
                            kind: ProjectiveKind::Spot {
                                intensity,
                                cutoff: cutoff.to_radians(),
                                beam: beam.to_radians(),
                            },
                        }))
                    }
                    Some(_) => {
                        self.warn(
                            e,
                            "Mitsuba's spot ignores a constant 'texture' (it multiplies by textures that vary only); so does weft",
                        );
                        Light::spot(pos, pos + dir, intensity, beam, cutoff)
                    }
                    None => Light::spot(pos, pos + dir, intensity, beam, cutoff),
                }
            }
            "projector" => {
                let t = to_world.unwrap_or(Affine3A::IDENTITY);
                let scale = p.float_in("scale", 1.0, 0.0, f32::INFINITY, false)?;
                let texture = match p.color_or_texture("irradiance")? {
                    None => Texture::Constant(Rgb::ONE),
                    Some(src) => self.color(src)?,
                };
                if let Texture::Constant(c) = texture {
                    nonnegative(&p, "irradiance", c)?;
                }
                // The field of view spans the texture's width (Mitsuba's fov_axis x) at
                // its aspect; a constant is one pixel, square.
                p.choice("fov_axis", "x", &["x"])?;
                let Some(fov) = p.float_opt("fov")? else {
                    return Err(p.error("fov", "a projector needs 'fov' (degrees, horizontal)"));
                };
                if !(fov > 0.0 && fov < 180.0) {
                    return Err(
                        p.error("fov", format!("expected 0 < fov < 180 degrees, got {fov}"))
                    );
                }
                let (w, h) = resolution(&texture);
                Light::Projective(Box::new(ProjectiveLight {
                    position: Vec3::from(t.translation),
                    to_local: rotation_of(&p, to_world)?.transpose(),
                    texture,
                    kind: ProjectiveKind::Projector {
                        scale,
                        tan_half_fov: (fov.to_radians() / 2.0).tan(),
                        aspect: w as f32 / h as f32,
                    },
                }))
            }
            "directional" => {
                let d = match (p.point_opt("direction")?, to_world) {
                    (Some(_), Some(_)) => {
                        return Err(p.error(
                            "direction",
                            "give either 'direction' or 'to_world', not both",
                        ));
                    }
                    (Some(v), None) => v,
                    (None, t) => Vec3::from(t.unwrap_or(Affine3A::IDENTITY).matrix3.z_axis),
                };
                if d.length() == 0.0 {
                    return Err(p.error("direction", "the direction is zero"));
                }
                let irradiance = p.rgb_opt("irradiance")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "irradiance", irradiance)?;
                Light::Directional {
                    direction: -d.normalize(),
                    irradiance,
                }
            }
            "constant" => {
                let radiance = p.rgb_opt("radiance")?.unwrap_or(Rgb::ONE);
                nonnegative(&p, "radiance", radiance)?;
                Light::ConstantEnv { radiance }
            }
            "envmap" => {
                let Some(name) = p.string_opt("filename")? else {
                    return Err(p.error("filename", "an envmap needs 'filename'"));
                };
                let scale = p.float_in("scale", 1.0, 0.0, f32::INFINITY, false)?;
                let image = self.image(&p, "filename", &name, false)?;
                let rot = rotation_of(&p, to_world)?;
                // Mitsuba's map frame: u = atan2(x, -z), v = acos(y); weft's: u = atan2(y, x),
                // v = acos(z). C takes Mitsuba's local direction to weft's: (-z, x, y).
                let c = Mat3::from_cols(
                    Vec3::new(0.0, 1.0, 0.0),
                    Vec3::new(0.0, 0.0, 1.0),
                    Vec3::new(-1.0, 0.0, 0.0),
                );
                Light::EnvMap(
                    EnvMap::new(image, rot * c.transpose(), scale)
                        .map_err(|err| p.error("filename", err.to_string()))?,
                )
            }
            _ => {
                let sun = p.point_opt("sun")?.unwrap_or(Vec3::new(0.5, 0.8, 0.35));
                if sun.length() == 0.0 {
                    return Err(p.error("sun", "the sun direction is zero"));
                }
                let w = p.int_opt("width")?.unwrap_or(256);
                let h = p.int_opt("height")?.unwrap_or(128);
                for (n, v) in [("width", w), ("height", h)] {
                    if !(1..=4096).contains(&v) {
                        return Err(p.error(n, format!("expected 1 ..= 4096, got {v}")));
                    }
                }
                let scale = p.float_in("scale", 1.0, 0.0, f32::INFINITY, false)?;
                let rot = rotation_of(&p, to_world)?;
                let sky = Arc::new(sky_image(w as usize, h as usize, sun.normalize()));
                Light::EnvMap(
                    EnvMap::new(sky, rot, scale).map_err(|err| p.error("sun", err.to_string()))?,
                )
            }
        };
        p.finish()?;
        Ok(Some(light))
    }

    /// The emission of an `area` emitter nested in (or referenced by) a shape.
    pub(super) fn area_emission(&mut self, em: &'e Element) -> R<Emission> {
        let ety = plugin_type(em, EMITTERS)?;
        if ety != "area" {
            return Err(em.error(format!(
                "a <shape> takes only an 'area' emitter, found '{ety}'; put other emitters in <scene>"
            )));
        }
        let ep = self.props(em)?;
        let radiance = ep.rgb_opt("radiance")?.unwrap_or(Rgb::ONE);
        nonnegative(&ep, "radiance", radiance)?;
        ep.finish()?;
        Ok(Emission {
            radiance,
            two_sided: false,
        })
    }
}

/// The pixel size of texture `t` as Mitsuba's `resolution()` gives it: an image's, else
/// one pixel.
fn resolution(t: &Texture) -> (usize, usize) {
    match t {
        Texture::Image(i) => (i.width, i.height),
        Texture::Bitmap(b) => (b.image.width, b.image.height),
        Texture::Mapped(m) => resolution(&m.inner),
        Texture::Constant(_) | Texture::Checkerboard(_) | Texture::MeshAttribute(_) => (1, 1),
    }
}

/// `c` has no negative channel.
fn nonnegative(p: &Props<'_>, name: &str, c: Rgb) -> R<()> {
    if c.min_element() < 0.0 {
        return Err(p.error(name, format!("expected values >= 0, got {c}")));
    }
    Ok(())
}

/// The rotation part of an emitter's `to_world`, which must be a rotation.
fn rotation_of(p: &Props<'_>, t: Option<Affine3A>) -> R<Mat3> {
    let Some(t) = t else {
        return Ok(Mat3::IDENTITY);
    };
    let m = Mat3::from(t.matrix3);
    let err = (m * m.transpose() - Mat3::IDENTITY)
        .abs()
        .to_cols_array()
        .iter()
        .fold(0f32, |a, &b| a.max(b));
    if err > 1e-4 || m.determinant() < 0.0 {
        return Err(p.error(
            "to_world",
            "this emitter's to_world must be a rotation (no scale or mirror)",
        ));
    }
    Ok(m)
}
