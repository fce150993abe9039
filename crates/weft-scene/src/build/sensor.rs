//! `<sensor>`: the `perspective`, `thinlens` and `orthographic` cameras, with the nested
//! `<film>` (image size and reconstruction filter) and `<sampler>` (samples and seed).

use glam::{Affine3A, Vec2, Vec3};
use weft_render::{Camera, FilmWindow, Filter, Projection, SamplerKind};

use super::{Build, R, plugin_type};
use crate::xml::Element;

/// Sensor types.
pub const SENSORS: &[&str] = &["perspective", "thinlens", "orthographic"];
/// Samplers: `independent` is weft's independent sampler, the others its Sobol sampler.
pub const SAMPLERS: &[&str] = &[
    "independent",
    "stratified",
    "multijitter",
    "orthogonal",
    "ldsampler",
];
/// Reconstruction filters.
pub const FILTERS: &[&str] = &[
    "box",
    "gaussian",
    "tent",
    "lanczos",
    "mitchell",
    "catmullrom",
];

/// How the camera's field of view is given, kept so a new resolution can recompute it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FovAxis {
    /// Horizontal.
    X,
    /// Vertical.
    Y,
    /// Diagonal.
    Diagonal,
    /// The smaller image axis.
    Smaller,
    /// The larger image axis.
    Larger,
}

/// The sensor as given, for [`crate::LoadedScene::set_resolution`].
#[derive(Clone, Copy, Debug)]
pub(crate) enum SensorSpec {
    Perspective {
        fov_deg: f32,
        axis: FovAxis,
        lens_radius: f32,
        focus_distance: f32,
    },
    Orthographic {
        half_width: f32,
    },
}

/// The projection of `spec` for a film of `(w, h)` pixels.
pub(crate) fn projection(spec: SensorSpec, (w, h): (f32, f32)) -> Projection {
    let aspect = w / h;
    match spec {
        SensorSpec::Perspective {
            fov_deg,
            axis,
            lens_radius,
            focus_distance,
        } => {
            let fov_y = match axis {
                FovAxis::Y => fov_deg.to_radians(),
                FovAxis::X => 2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan(),
                FovAxis::Diagonal => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / (1.0 + aspect * aspect).sqrt())
                        .atan()
                }
                FovAxis::Smaller if w < h => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan()
                }
                FovAxis::Larger if w > h => {
                    2.0 * ((fov_deg.to_radians() / 2.0).tan() / aspect).atan()
                }
                FovAxis::Smaller | FovAxis::Larger => fov_deg.to_radians(),
            };
            Projection::Perspective {
                fov_y,
                lens_radius,
                focus_distance,
            }
        }
        SensorSpec::Orthographic { half_width } => Projection::Orthographic {
            height: 2.0 * half_width / aspect,
        },
    }
}

/// The size of the film an image of `resolution` is the `window` of.
pub(crate) fn film_size((w, h): (u32, u32), window: Option<FilmWindow>) -> (f32, f32) {
    let size = Vec2::new(w as f32, h as f32);
    window.map_or(size, |win| size * win.scale).into()
}

impl<'e> Build<'e> {
    /// A warning at element `e`: what the file asks for that weft reads but cannot honour.
    pub(super) fn warn(&mut self, e: &Element, message: &str) {
        self.warnings
            .push(format!("{}:{}: {message}", e.file.name, e.pos));
    }

    pub(super) fn sensor(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SENSORS)?;
        let p = self.props(e)?;
        let to_world = p.transform("to_world")?.unwrap_or(Affine3A::IDENTITY);
        // Film and sampler first: the field of view depends on the image's aspect.
        if let Some(film) = p.object("film")? {
            self.film(film)?;
        }
        if let Some(sampler) = p.object("sampler")? {
            self.sampler(sampler)?;
        }
        // Mitsuba's defaults are 1e-2 and 1e4; weft clips only where the file asks, so a
        // scene without them renders like the same scene built in code.
        let near = p.float_in("near_clip", 0.0, 0.0, f32::INFINITY, false)?;
        let far = p.float_in("far_clip", f32::INFINITY, 0.0, f32::INFINITY, false)?;
        if far <= near {
            return Err(p.error(
                "far_clip",
                format!("expected far_clip > near_clip, got {far} and {near}"),
            ));
        }
        let mut principal_point = Vec2::ZERO;
        let spec = match ty {
            "orthographic" => SensorSpec::Orthographic {
                half_width: Vec3::from(to_world.matrix3.x_axis).length(),
            },
            _ => {
                let fov = p.float_in("fov", 39.597_755, 0.0, 180.0, true)?;
                if fov >= 180.0 {
                    return Err(p.error("fov", "expected a field of view below 180 degrees"));
                }
                let axis = match p
                    .choice(
                        "fov_axis",
                        "x",
                        &["x", "y", "diagonal", "smaller", "larger"],
                    )?
                    .as_str()
                {
                    "x" => FovAxis::X,
                    "y" => FovAxis::Y,
                    "diagonal" => FovAxis::Diagonal,
                    "smaller" => FovAxis::Smaller,
                    _ => FovAxis::Larger,
                };
                // Mitsuba's perspective camera reads focus_distance too (every projective
                // camera has one) but a pinhole has no focal plane, so it changes nothing.
                let focus_distance = p.float_in("focus_distance", 1.0, 0.0, f32::INFINITY, true)?;
                let lens_radius = if ty == "thinlens" {
                    p.float_in("aperture_radius", 0.1, 0.0, f32::INFINITY, false)?
                } else {
                    0.0
                };
                // Mitsuba's perspective camera shifts the position on the film by the
                // offset, in units of the whole film's size (also with a crop, as Mitsuba
                // 3.9.1 renders it), x right, y down; its thin lens does not read it.
                let axes = ["principal_point_offset_x", "principal_point_offset_y"];
                if ty == "perspective" {
                    principal_point = Vec2::new(p.float(axes[0], 0.0)?, p.float(axes[1], 0.0)?);
                } else {
                    for axis in axes {
                        if p.float(axis, 0.0)? != 0.0 {
                            self.warn(
                                e,
                                &format!(
                                    "Mitsuba's thinlens has no principal point shift; '{axis}' is ignored"
                                ),
                            );
                        }
                    }
                }
                SensorSpec::Perspective {
                    fov_deg: fov,
                    axis,
                    lens_radius,
                    focus_distance,
                }
            }
        };
        p.finish()?;
        // Mitsuba's camera looks down its local +z with +x to the image's left and +y up.
        let m = to_world.matrix3;
        let (left, up, forward) = (
            Vec3::from(m.x_axis),
            Vec3::from(m.y_axis),
            Vec3::from(m.z_axis),
        );
        // The orthographic camera's x axis is scaled to give the visible width, so its
        // frame is normalized. The perspective one takes the transform's axes as they
        // are: a look-at's are unit only to rounding (lengths 1 - 2^-24 are common), and
        // renormalizing them would move every camera ray by an ulp and change images.
        let (right, up, forward) = if ty == "orthographic" {
            (-left.normalize(), up.normalize(), forward.normalize())
        } else {
            (-left, up, forward)
        };
        // The image is the film's crop window, shifted by the principal point; the field
        // of view is the whole film's.
        let crop = self.crop.take();
        let window = (crop.is_some() || principal_point != Vec2::ZERO).then(|| {
            let crop = crop.unwrap_or(FilmWindow {
                scale: Vec2::ONE,
                offset: Vec2::ZERO,
            });
            FilmWindow {
                scale: crop.scale,
                offset: crop.offset + principal_point * crop.scale,
            }
        });
        let mut camera = Camera::from_frame(
            Vec3::from(to_world.translation),
            right,
            up,
            forward,
            projection(spec, film_size(self.settings.resolution, window)),
            (near, far),
        );
        camera.window = window;
        // Mitsuba requires near_clip > 0, so 0 here is a file without one.
        camera.depth_from = if near > 0.0 { near } else { 1e-2 };
        self.b.camera(camera);
        self.sensor = Some(spec);
        Ok(())
    }

    fn film(&mut self, e: &'e Element) -> R<()> {
        plugin_type(e, &["hdrfilm"])?;
        let p = self.props(e)?;
        let dim = |name: &'static str, default: i64| -> R<u32> {
            let v = p.int_opt(name)?.unwrap_or(default);
            if !(1..=16384).contains(&v) {
                return Err(p.error(name, format!("expected 1 ..= 16384 pixels, got {v}")));
            }
            Ok(v as u32)
        };
        self.settings.resolution = (dim("width", 768)?, dim("height", 576)?);
        let format = p.choice(
            "pixel_format",
            "rgb",
            &["rgb", "rgba", "luminance", "luminance_alpha", "xyz", "xyza"],
        )?;
        if !matches!(format.as_str(), "rgb" | "rgba") {
            self.warn(
                e,
                &format!("weft writes RGB images; pixel_format '{format}' is not honoured"),
            );
        }
        let component = p.choice(
            "component_format",
            "float16",
            &["float16", "float32", "uint32"],
        )?;
        if p.has("component_format") {
            self.warn(
                e,
                &format!(
                    "weft writes its own EXR layout; component_format '{component}' is not honoured"
                ),
            );
        }
        p.choice("file_format", "openexr", &["openexr", "exr"])?;
        p.bool("sample_border", false)?;
        // The crop window, as Mitsuba's film: the image is the window, the camera the
        // whole film's.
        let (w, h) = self.settings.resolution;
        let crop_int = |name: &'static str, default: u32, max: u32, lo: i64| -> R<u32> {
            let v = p.int_opt(name)?.unwrap_or(default as i64);
            if v < lo || v > max as i64 {
                return Err(p.error(name, format!("expected {lo} ..= {max} pixels, got {v}")));
            }
            Ok(v as u32)
        };
        let (x0, y0) = (
            crop_int("crop_offset_x", 0, w - 1, 0)?,
            crop_int("crop_offset_y", 0, h - 1, 0)?,
        );
        let (cw, ch) = (
            crop_int("crop_width", w, w, 1)?,
            crop_int("crop_height", h, h, 1)?,
        );
        if x0 + cw > w || y0 + ch > h {
            let name = if x0 + cw > w {
                "crop_width"
            } else {
                "crop_height"
            };
            return Err(p.error(
                name,
                format!(
                    "the crop window ({cw}x{ch} at {x0}, {y0}) goes past the {w}x{h} film (Mitsuba's 'invalid crop window')"
                ),
            ));
        }
        if (x0, y0, cw, ch) != (0, 0, w, h) {
            self.settings.resolution = (cw, ch);
            let size = Vec2::new(cw as f32, ch as f32);
            self.crop = Some(FilmWindow {
                scale: Vec2::new(w as f32, h as f32) / size,
                offset: Vec2::new(x0 as f32, y0 as f32) / size,
            });
        } else {
            self.crop = None;
        }
        if let Some(f) = p.object("rfilter")? {
            let ty = plugin_type(f, FILTERS)?;
            let fp = self.props(f)?;
            self.settings.filter = match ty {
                "box" => Filter::Box {
                    radius: fp.float_in("radius", 0.5, 0.0, 16.0, true)?,
                },
                "gaussian" => {
                    let sigma = fp.float_in("stddev", 0.5, 0.0, 4.0, true)?;
                    Filter::Gaussian {
                        sigma,
                        radius: fp.float_in("radius", 4.0 * sigma, 0.0, 16.0, true)?,
                    }
                }
                other => {
                    self.warnings.push(format!(
                        "{}:{}: weft has no '{other}' filter; using a Gaussian of standard deviation 0.5",
                        f.file.name, f.pos
                    ));
                    // The parameters each of Mitsuba's filters reads.
                    match other {
                        "tent" => {
                            fp.float_opt("radius")?;
                        }
                        "lanczos" => {
                            fp.int_opt("lobes")?;
                        }
                        "mitchell" | "catmullrom" => {
                            fp.float_opt("B")?;
                            fp.float_opt("C")?;
                        }
                        _ => {}
                    }
                    Filter::Gaussian {
                        radius: 2.0,
                        sigma: 0.5,
                    }
                }
            };
            fp.finish()?;
        }
        p.finish()
    }

    fn sampler(&mut self, e: &'e Element) -> R<()> {
        let ty = plugin_type(e, SAMPLERS)?;
        let p = self.props(e)?;
        let n = p.int_opt("sample_count")?.unwrap_or(4);
        if !(1..=1 << 20).contains(&n) {
            return Err(p.error("sample_count", format!("expected 1 ..= 1048576, got {n}")));
        }
        self.settings.spp = n as u32;
        let seed = p.int_opt("seed")?.unwrap_or(0);
        if seed < 0 {
            return Err(p.error("seed", format!("expected a seed >= 0, got {seed}")));
        }
        self.settings.seed = seed as u64;
        self.settings.sampler = if ty == "independent" {
            SamplerKind::Independent
        } else {
            SamplerKind::Sobol
        };
        if ty != "independent" {
            p.bool("jitter", true)?;
            p.int_opt("dimension")?;
            p.int_opt("strength")?;
            self.warnings.push(format!(
                "{}:{}: '{ty}' is rendered with weft's Owen-scrambled Sobol sampler",
                e.file.name, e.pos
            ));
        }
        p.finish()
    }
}
